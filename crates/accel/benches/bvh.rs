//! BVH build time and closest-hit rays per second on a 1M-triangle terrain
//! (707 x 707 cells of two triangles over 100 m x 100 m), with 100,000 rays
//! cast down from 10 m. benches/scene_vs_rtrace.sh writes the same terrain
//! and rays for rtrace; both print the hit count and the sum of hit
//! distances as the correctness check.

use criterion::{criterion_main, Criterion};
use daylight_accel::{Accel, Mesh, Quality, Ray, Triangle};
use std::hint::black_box;

const N: usize = 707;

fn height(x: f64, y: f64) -> f64 {
    2.0 * (0.3 * x).sin() * (0.2 * y).cos() + 0.5 * (1.1 * x + 0.7 * y).sin()
}

fn terrain() -> Mesh {
    let s = 100.0 / N as f64;
    let p = |i: usize, j: usize| {
        let (x, y) = (i as f64 * s, j as f64 * s);
        [x, y, height(x, y)]
    };
    let mut triangles = Vec::with_capacity(2 * N * N);
    for j in 0..N {
        for i in 0..N {
            let k = (2 * (j * N + i)) as u32;
            triangles.push(Triangle {
                v: [p(i, j), p(i + 1, j), p(i + 1, j + 1)],
                primitive: k,
                material: 0,
            });
            triangles.push(Triangle {
                v: [p(i, j), p(i + 1, j + 1), p(i, j + 1)],
                primitive: k + 1,
                material: 0,
            });
        }
    }
    Mesh {
        triangles,
        ..Default::default()
    }
}

fn splitmix(mut x: u64) -> f64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 31;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

fn rays(n: u64) -> Vec<Ray> {
    (0..n)
        .map(|i| {
            let u: Vec<f64> = (0..4).map(|k| splitmix(8 * i + k)).collect();
            let d = [u[2] * 0.5 - 0.25, u[3] * 0.5 - 0.25, -1.0];
            let l = (d[0] * d[0] + d[1] * d[1] + 1.0f64).sqrt();
            Ray::new(
                [
                    (10.0 + 80.0 * u[0]) as f32,
                    (10.0 + 80.0 * u[1]) as f32,
                    10.0,
                ],
                d.map(|c| (c / l) as f32),
                0.0,
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mesh = terrain();
    let rays = rays(100_000);
    let accel = Accel::build(&mesh, Quality::Medium);
    let (mut hits, mut sum) = (0usize, 0f64);
    for r in &rays {
        if let Some(h) = accel.closest_hit(r) {
            hits += 1;
            sum += f64::from(h.t);
        }
    }
    eprintln!(
        "terrain: {} triangles, {} nodes; {} rays: {hits} hits, sum of t {sum:.6e}",
        mesh.triangles.len(),
        accel.node_count(),
        rays.len()
    );
    let mut g = c.benchmark_group("terrain_1m");
    g.sample_size(10);
    g.bench_function("build_medium", |b| {
        b.iter(|| black_box(Accel::build(&mesh, Quality::Medium)))
    });
    g.throughput(criterion::Throughput::Elements(rays.len() as u64));
    g.bench_function("closest_hit_100k_rays", |b| {
        b.iter(|| {
            let mut n = 0u32;
            for r in &rays {
                n += u32::from(accel.closest_hit(r).is_some());
            }
            black_box(n)
        })
    });
    g.finish();
}

// The macro's generated function has no doc comment of its own.
#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::bench);
}
use group::benches;
criterion_main!(benches);
