//! The product backends on the same inputs: CPU against a naive f64
//! product (1e-6), GPU against CPU (1e-5 of each row's largest value).
//! GPU cases skip without an adapter unless DAYLIGHT_REQUIRE_GPU=1.

use daylight::gpu::GpuBackend;
use daylight::matrix::product::multiply_naive_f64;
use daylight::matrix::{Backend, CpuBackend, Matrix};

/// Deterministic values spanning 10^lo .. 10^hi (log-uniform).
fn spanning(rows: usize, cols: usize, lo: f64, hi: f64, seed: u64) -> Matrix {
    let mut s = seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    Matrix::from_fn(rows, cols, |_, _| {
        let mut v = || 10f64.powf(lo + (hi - lo) * next()) as f32;
        [v(), v(), v()]
    })
}

/// The cases: (name, A, B).
fn cases() -> Vec<(&'static str, Matrix, Matrix)> {
    let mut zeroed_a = spanning(9, 31, -6.0, 7.0, 3);
    zeroed_a.row_mut(4).fill(0.0);
    let mut zeroed_b = spanning(31, 70, -6.0, 7.0, 4);
    for r in 0..31 {
        for t in (0..70).step_by(3) {
            zeroed_b.element_mut(r, t).fill(0.0);
        }
    }
    zeroed_b.row_mut(7).fill(0.0);
    vec![
        (
            "1x1",
            spanning(1, 1, -6.0, 7.0, 1),
            spanning(1, 1, -6.0, 7.0, 2),
        ),
        ("zero rows and columns", zeroed_a, zeroed_b),
        (
            "K = 5186 (MF:6)",
            spanning(3, 5186, -6.0, 7.0, 5),
            spanning(5186, 40, -6.0, 7.0, 6),
        ),
        (
            "T = 1",
            spanning(17, 146, -6.0, 7.0, 7),
            spanning(146, 1, -6.0, 7.0, 8),
        ),
        (
            "T = 8760",
            spanning(5, 146, -6.0, 7.0, 9),
            spanning(146, 8760, -3.0, 3.0, 10),
        ),
        ("all zero", Matrix::zeros(4, 5, 3), Matrix::zeros(5, 6, 3)),
    ]
}

fn assert_close_per_row(name: &str, got: &[f32], want: &[f64], row_len: usize, tol: f64) {
    for (r, (g, w)) in got
        .chunks(row_len.max(1))
        .zip(want.chunks(row_len.max(1)))
        .enumerate()
    {
        let scale = w.iter().fold(0f64, |m, v| m.max(v.abs()));
        for (x, y) in g.iter().zip(w) {
            let err = (*x as f64 - y).abs();
            assert!(
                err <= tol * scale || (scale == 0.0 && *x == 0.0),
                "{name}: row {r}: {x} vs {y} (error {:.2e} of the row's largest {scale:.3e})",
                err / scale.max(f64::MIN_POSITIVE)
            );
        }
    }
}

#[test]
fn cpu_equals_naive_f64() {
    for (name, a, b) in cases() {
        let want = multiply_naive_f64(&a, &b).unwrap();
        for cpu in [CpuBackend::new(), CpuBackend::with_band_bytes(4096)] {
            let got = cpu.multiply(&a, &b).unwrap();
            for (g, w) in got.data().iter().zip(&want) {
                let err = (*g as f64 - w).abs();
                assert!(err <= 1e-6 * w.abs(), "{name}: {g} vs {w}");
            }
        }
    }
}

#[test]
fn gpu_equals_cpu() {
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
        return;
    };
    eprintln!("GPU adapter: {}", ctx.adapter_name());
    let full = GpuBackend::new(ctx.clone()).unwrap();
    // A tiny buffer budget forces many row bands and hour chunks.
    let chunked = GpuBackend::new(ctx).unwrap().with_budget(64 * 1024);
    let cpu = CpuBackend::new();
    for (name, a, b) in cases() {
        let want: Vec<f64> = cpu
            .multiply(&a, &b)
            .unwrap()
            .data()
            .iter()
            .map(|&v| v as f64)
            .collect();
        for gpu in [&full, &chunked] {
            if name.starts_with("K = 5186") && std::ptr::eq(gpu, &chunked) {
                continue; // one row of 5186 does not fit 64 KiB by design
            }
            let got = gpu.multiply(&a, &b).unwrap();
            assert_close_per_row(name, got.data(), &want, b.cols() * 3, 1e-5);
        }
    }
}

#[test]
fn gpu_streams_bands_to_the_sink_in_order() {
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
        return;
    };
    let gpu = GpuBackend::new(ctx).unwrap().with_budget(32 * 1024);
    let a = spanning(50, 146, -2.0, 2.0, 11);
    let b = spanning(146, 300, -2.0, 2.0, 12);
    let want = CpuBackend::new().multiply(&a, &b).unwrap();
    let mut next_row = 0;
    let mut sums = vec![0f64; 50];
    let mut sink = daylight::matrix::FnSink(|first: usize, values: &[f32]| {
        assert_eq!(first, next_row);
        for (i, row) in values.chunks(300 * 3).enumerate() {
            sums[first + i] = row.iter().map(|&v| v as f64).sum();
        }
        next_row += values.len() / (300 * 3);
        Ok(())
    });
    gpu.multiply_into(&a, &b, &mut sink).unwrap();
    assert_eq!(next_row, 50);
    for (r, s) in sums.iter().enumerate() {
        let w: f64 = want.row(r).iter().map(|&v| v as f64).sum();
        assert!((s - w).abs() <= 1e-5 * w);
    }
}

#[test]
fn gpu_rejects_what_no_buffer_can_hold() {
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
        return;
    };
    let gpu = GpuBackend::new(ctx).unwrap().with_budget(1024);
    let a = spanning(2, 200, 0.0, 1.0, 13);
    let b = spanning(200, 3, 0.0, 1.0, 14);
    let e = gpu.multiply(&a, &b).unwrap_err().to_string();
    assert!(e.contains("does not fit"), "{e}");
}
