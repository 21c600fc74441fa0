//! Numerical stability suite, cross-crate cases (issue 9; every test named
//! `stability_*`): the f32 GPU product on long sums of terms spanning
//! 1e-3..1e8 against f64, degenerate and coincident polygons through
//! parse -> mesh -> BVH -> trace, sensors on surfaces and view rays from
//! inside geometry, and NaN in scene and sensor files reported with their
//! file and line.

use daylight::gpu::{GpuBackend, GpuContext};
use daylight::matrix::{Backend, Matrix};

/// A deterministic xorshift stream of uniform numbers in [0, 1).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `rows x cols` values log-uniform in 10^lo .. 10^hi, all components.
fn log_uniform(rows: usize, cols: usize, lo: f64, hi: f64, seed: u64) -> Matrix {
    let mut u = uniform(seed);
    Matrix::from_fn(rows, cols, |_, _| {
        let mut v = || 10f64.powf(lo + (hi - lo) * u()) as f32;
        [v(), v(), v()]
    })
}

/// Largest |gpu - exact| / sum |a_k b_k| over all elements, the exact
/// product of the f32 inputs computed in f64 here.
fn relative_error(a: &Matrix, b: &Matrix, got: &Matrix) -> f64 {
    let (k, n, nc) = (a.cols(), b.cols(), a.ncomp());
    let mut worst = 0f64;
    for r in 0..a.rows() {
        let mut exact = vec![0f64; n * nc];
        let mut abs = vec![0f64; n * nc];
        for kk in 0..k {
            let ar = a.element(r, kk);
            let br = b.row(kk);
            for t in 0..n {
                for c in 0..nc {
                    let p = ar[c] as f64 * br[t * nc + c] as f64;
                    exact[t * nc + c] += p;
                    abs[t * nc + c] += p.abs();
                }
            }
        }
        for (i, (&e, &s)) in exact.iter().zip(&abs).enumerate() {
            let g = got.row(r)[i] as f64;
            assert!(g.is_finite(), "row {r} element {i}: {g}");
            if s > 0. {
                worst = worst.max((g - e).abs() / s);
            }
        }
    }
    worst
}

/// u, the unit roundoff of f32.
const U: f64 = 1.0 / (1u64 << 24) as f64;

#[test]
fn stability_gpu_product_error_bound_is_stated() {
    // the bound shaders/matmul.wgsl and the crate doc state, worked out by
    // hand: (16 + ceil(log2(ceil(K / 16))) + 1) u
    for (k, ulps) in [
        (1, 17),
        (16, 17),
        (17, 18),
        (146, 21),
        (5186, 26),
        (8760, 27),
    ] {
        let got = GpuBackend::relative_error_bound(k);
        assert!((got - ulps as f64 * U).abs() < 1e-3 * U, "K = {k}: {got:e}");
    }
}

#[test]
fn stability_gpu_product_of_long_sums_spanning_1e_3_to_1e8() {
    let Some(ctx) = GpuContext::for_tests() else {
        return;
    };
    let gpu = GpuBackend::new(ctx).unwrap();
    // (name, A, B): inner 5186 (MF:6 sky patches, 5185 suns) and 8760
    // (a year of hours); terms a_k b_k log-uniform over 1e-3 .. 1e8
    let mut cases = vec![
        (
            "K = 5186, terms 1e-3..1e8",
            log_uniform(2, 5186, -3.0, 4.0, 1),
            log_uniform(5186, 128, 0.0, 4.0, 2),
        ),
        (
            "K = 8760, terms 1e-3..1e8",
            log_uniform(2, 8760, -3.0, 4.0, 3),
            log_uniform(8760, 32, 0.0, 4.0, 4),
        ),
    ];
    // a sun of 1e8 among 5185 sky terms 1e-3 .. 1, somewhere in each column
    let mut sun_b = log_uniform(5186, 64, -3.0, 0.0, 5);
    for t in 0..64 {
        sun_b.element_mut(t * 5186 / 64 + t % 7, t).fill(1e8);
    }
    cases.push((
        "a sun among the sky",
        log_uniform(2, 5186, 0.0, 0.0, 6),
        sun_b,
    ));
    // adversarial for sums in order: 1 first, then 5185 terms of 2^-25,
    // each below half an ulp of the running sum (a sum in order loses all
    // of them, blocks of 64 in order lose 63 of them: 31.5 u)
    let ones = Matrix::from_fn(1, 5186, |_, _| [1.0f32; 3]);
    let tiny = Matrix::from_fn(5186, 8, |k, t| {
        let v = if k == t * 16 { 1.0 } else { 2f32.powi(-25) };
        [v; 3]
    });
    cases.push(("1 then 5185 x 2^-25", ones, tiny));
    for (name, a, b) in &cases {
        let got = gpu.multiply(a, b).unwrap();
        let e = relative_error(a, b, &got);
        let bound = GpuBackend::relative_error_bound(a.cols());
        eprintln!(
            "{name}: max error {:.2} u of sum |a b| (bound {:.0} u; {})",
            e / U,
            bound / U,
            gpu.name()
        );
        assert!(
            e <= bound,
            "{name}: error {e:.3e} above the bound {bound:.3e}"
        );
    }
}
