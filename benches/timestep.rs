//! Criterion benchmarks of the hourly products on the CPU and (when an
//! adapter exists) the GPU: DC(192 x 146) . S(146 x 8760), and the sun
//! product Cds(192 x 5186) . Ssun as a gather. `daylight bench timestep`
//! is the side-by-side harness with checksums and the comparison with
//! Radiance; these track regressions.

use criterion::{criterion_group, criterion_main, Criterion};
use daylight::bench;
use daylight::gpu::{GpuBackend, GpuContext};
use daylight::matrix::{Backend, CpuBackend};

fn products(c: &mut Criterion) {
    let dc = bench::coefficients(192, 146, 1);
    let sky = bench::sky(146, 2);
    let mut g = c.benchmark_group("timestep");
    g.sample_size(10);
    let cpu = CpuBackend::new();
    g.bench_function("cpu dc192 x sky146x8760", |b| {
        b.iter(|| bench::time_products(&[&cpu], &dc, &sky).unwrap())
    });
    if let Ok(Some(ctx)) = GpuContext::request() {
        let gpu = GpuBackend::new(ctx).unwrap();
        g.bench_function("gpu dc192 x sky146x8760", |b| {
            b.iter(|| bench::time_products(&[&gpu as &dyn Backend], &dc, &sky).unwrap())
        });
    }
    let cds = bench::coefficients(192, 5186, 3);
    let sun = bench::sun_sky(5186, 4);
    g.bench_function("cpu sun gather cds192x5186", |b| {
        b.iter(|| bench::time_sun(&cds, &sun, None).unwrap())
    });
    g.finish();
}

criterion_group!(benches, products);
criterion_main!(benches);
