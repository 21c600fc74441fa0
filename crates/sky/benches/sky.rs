//! Criterion benchmarks of sky matrix generation (full year, MF:1 and MF:6).
//!
//! Weather: tests/fixtures/oak.wea (Oakland TMY3, 8760 steps). The side by
//! side timing against gendaymtx is recorded in benches/results/sky.md.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use daylight_sky::{sky_matrix, sun_compact, weather, SkyOptions};

fn bench(c: &mut Criterion) {
    let w = weather::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/oak.wea"
    ))
    .expect("fixture");
    let mut g = c.benchmark_group("sky");
    g.sample_size(10);
    for n in [1usize, 6] {
        let o = SkyOptions {
            subdivision: n,
            ..SkyOptions::default()
        };
        g.bench_function(format!("full year MF:{n}"), |b| {
            b.iter(|| sky_matrix(&w, &o).expect("sky"))
        });
    }
    let o = SkyOptions {
        subdivision: 6,
        ..SkyOptions::default()
    }
    .sun_only()
    .five_phase(0.533)
    .expect("options");
    g.bench_function("full year MF:6 sun only (-5 .533 -d), dense", |b| {
        b.iter(|| sky_matrix(&w, &o).expect("sky"))
    });
    g.bench_function("full year MF:6 sun only, compact", |b| {
        b.iter(|| sun_compact(&w, &o).expect("sky"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
