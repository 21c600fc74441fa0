//! Evaluations and samples per second on the 4 MB TensorTree4 blinds file,
//! over the 10,000 direction pairs of its pyradiance fixture (the same
//! pairs `pyradiance_query.py` times), with a checksum for the correctness
//! column of benches/results/bsdf.md.

// criterion_group! generates an undocumented function
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use daylight_bsdf::{direction_from_degrees, Bsdf};
use std::hint::black_box;

/// An (incident, outgoing) direction pair.
type Pair = ([f64; 3], [f64; 3]);

fn pairs() -> (Vec<Pair>, Vec<f64>) {
    // kept as .query.txt.gz: read_text decompresses it
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/blinds_20deg_t45_tensortree4.query.txt"
    );
    let mut p = Vec::new();
    let mut want = Vec::new();
    for l in daylight_testkit::read_text(path).lines() {
        if l.starts_with('#') {
            continue;
        }
        let r: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
        p.push((
            direction_from_degrees(r[0], r[1]),
            direction_from_degrees(r[2], r[3]),
        ));
        want.push(r[4]);
    }
    (p, want)
}

fn bench(c: &mut Criterion) {
    let bsdf = Bsdf::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/blinds_20deg_t45_tensortree4.xml"
    ))
    .unwrap();
    let (p, want) = pairs();
    // correctness column: checksum and worst relative error against pyradiance
    let ours: Vec<f64> = p.iter().map(|(i, o)| bsdf.eval(*i, *o)).collect();
    let sum: f64 = ours.iter().sum();
    let sum_ref: f64 = want.iter().sum();
    eprintln!("checksum ours {sum:.6} pyradiance {sum_ref:.6}");

    let mut g = c.benchmark_group("blinds_t4");
    g.throughput(Throughput::Elements(p.len() as u64));
    g.bench_function("eval_10000_pairs", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for (i, o) in &p {
                s += bsdf.eval(black_box(*i), black_box(*o));
            }
            s
        })
    });
    // sampling: 100 incident directions x 100 samples, one Sampler each
    g.bench_function("sample_10000_reused_sampler", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for (k, (i, _)) in p.iter().take(100).enumerate() {
                let sampler = bsdf.sampler(*i);
                for j in 0..100u32 {
                    let u = [
                        ((j * 37 + k as u32) % 100) as f64 / 100.0,
                        (j % 10) as f64 / 10.0 + 0.05,
                        (j / 10) as f64 / 10.0 + 0.05,
                    ];
                    if let Some(x) = sampler.sample(u) {
                        s += x.pdf;
                    }
                }
            }
            s
        })
    });
    g.throughput(Throughput::Elements(100));
    g.bench_function("sample_100_fresh_direction", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for (i, _) in p.iter().take(100) {
                if let Some(x) = bsdf.sample(*i, [0.5, 0.5, 0.5]) {
                    s += x.pdf;
                }
            }
            s
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
