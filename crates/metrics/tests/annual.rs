//! Annual glare from products: the chunked product path against pictures
//! made by a naive f64 product and evaluated one by one, on the CPU and
//! (when an adapter exists; DAYLIGHT_REQUIRE_GPU=1 makes it required) on
//! the GPU; and on a real rcontrib view matrix of the demo room against
//! evalglare on dctimestep's pictures (tests/fixtures/glare/make_view_fixture.sh).

use daylight_gpu::GpuBackend;
use daylight_matrix::{Backend, CpuBackend, Matrix};
use daylight_metrics::annual::{annual_glare, AnnualOptions};
use daylight_metrics::glare::{evaluate, Geometry, GlareOptions};
use daylight_metrics::hdr::luminance;
use daylight_scene::view::View;
use daylight_testkit::{fixture, Fixtures::Workspace};

const W: usize = 32;
const PATCHES: usize = 6;
const HOURS: usize = 40;

/// A view matrix: dim everywhere, bright towards patch `p % PATCHES` in a
/// "window" block of pixels (so some hours have glare sources).
fn view_matrix() -> Matrix {
    Matrix::from_fn(W * W, PATCHES, |p, k| {
        let (row, col) = (p / W, p % W);
        let window = (8..20).contains(&row) && (6..26).contains(&col);
        let v = if window && k == p % PATCHES {
            0.05
        } else {
            0.002
        };
        [v, v * 0.9, v * 0.8]
    })
}

/// A sky: night hours (all zero) every fifth hour, bright hours between.
fn sky() -> Matrix {
    Matrix::from_fn(PATCHES, HOURS, |k, t| {
        if t % 5 == 0 {
            return [0.0; 3];
        }
        let v = 5.0 + 120.0 * ((t * 7 + k * 3) % 11) as f32;
        [v, v, v * 1.1]
    })
}

fn geometry() -> Geometry {
    let v = View::from_args("-vta -vp 0 0 1.2 -vd 0 -1 0 -vu 0 0 1 -vh 180 -vv 180").unwrap();
    Geometry::new(&v, W, W).unwrap()
}

/// The reference: each hour's picture by a naive f64 product, evaluated alone.
fn reference(opts: &GlareOptions) -> Vec<f64> {
    let (vm, s, g) = (view_matrix(), sky(), geometry());
    (0..HOURS)
        .map(|t| {
            let lum: Vec<f64> = (0..W * W)
                .map(|p| {
                    let mut rgb = [0f64; 3];
                    for k in 0..PATCHES {
                        for (c, v) in rgb.iter_mut().enumerate() {
                            *v += vm.element(p, k)[c] as f64 * s.element(k, t)[c] as f64;
                        }
                    }
                    luminance(rgb.map(|v| v as f32))
                })
                .collect();
            evaluate(&g, &lum, opts).unwrap().dgp
        })
        .collect()
}

fn check(backend: &dyn Backend, tol: f64) {
    let opts = AnnualOptions {
        chunk_hours: 7, // several chunks, one partly filled
        ..Default::default()
    };
    let got = annual_glare(backend, &view_matrix(), &sky(), &geometry(), &opts).unwrap();
    let want = reference(&opts.glare);
    assert_eq!(got.hours.len(), HOURS);
    assert_eq!(got.evaluated, HOURS - HOURS / 5);
    let mut with_sources = 0;
    for (t, (h, w)) in got.hours.iter().zip(&want).enumerate() {
        assert!(
            (h.dgp - w).abs() <= tol,
            "{}: hour {t}: {} vs {w}",
            backend.name(),
            h.dgp
        );
        if h.sources > 0 {
            with_sources += 1;
        }
    }
    // The case exercises hours with and without sources.
    assert!(with_sources > 5 && with_sources < HOURS, "{with_sources}");
}

#[test]
fn annual_glare_on_the_cpu_equals_pictures_one_by_one() {
    check(&CpuBackend::new(), 1e-9);
}

#[test]
fn annual_glare_on_the_gpu_equals_the_cpu() {
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
        return;
    };
    let gpu = GpuBackend::new(ctx).unwrap();
    // f32 products: a pixel can land on either side of the threshold.
    check(&gpu, 1e-4);
}

#[test]
fn glare_reduce_kernel_on_the_gpu_equals_its_cpu_twin() {
    use daylight_metrics::annual::{pixel_weights, CpuReducer, HourReducer};
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
        return;
    };
    let k = daylight_gpu::glare::GlareReduce::new(&ctx).unwrap();
    let (vm, s, g) = (view_matrix(), sky(), geometry());
    let w = pixel_weights(&g);
    let cpu = CpuReducer.reduce(&vm, &s, &w, 2000.0).unwrap();
    let gpu = k.reduce(&vm, &s, &w, 2000.0).unwrap();
    for (t, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
        for q in [0, 1, 3] {
            assert!(
                (c[q] - g[q]).abs() <= 1e-4 * c[q].abs().max(1.0),
                "hour {t} [{q}]: {c:?} {g:?}"
            );
        }
        assert_eq!(c[2], g[2], "hour {t}: pixels above threshold");
    }
    // The CPU twin's Ev is the full evaluation's Ev.
    let one = annual_glare(&CpuBackend::new(), &vm, &s, &g, &AnnualOptions::default()).unwrap();
    for (t, h) in one.hours.iter().enumerate() {
        assert!((h.ev - cpu[t][0]).abs() <= 1e-6 * h.ev.max(1.0), "hour {t}");
    }
}

#[test]
fn screened_annual_glare_equals_the_full_path() {
    use daylight_metrics::annual::{annual_glare_screened, CpuReducer};
    let (vm, s, g) = (view_matrix(), sky(), geometry());
    let opts = AnnualOptions {
        chunk_hours: 5,
        ..Default::default()
    };
    let full = annual_glare(&CpuBackend::new(), &vm, &s, &g, &opts).unwrap();
    let cpu = annual_glare_screened(&CpuBackend::new(), &CpuReducer, &vm, &s, &g, &opts).unwrap();
    for (a, b) in full.hours.iter().zip(&cpu.hours) {
        assert!((a.dgp - b.dgp).abs() < 1e-9, "{a:?} {b:?}");
        assert_eq!(a.sources, b.sources);
    }
    assert_eq!(full.evaluated, cpu.evaluated);
    if let Some(ctx) = daylight_testkit::gpu_or_skip() {
        let k = daylight_gpu::glare::GlareReduce::new(&ctx).unwrap();
        let gpu_backend = GpuBackend::new(ctx).unwrap();
        let gpu = annual_glare_screened(&gpu_backend, &k, &vm, &s, &g, &opts).unwrap();
        for (a, b) in full.hours.iter().zip(&gpu.hours) {
            assert!((a.dgp - b.dgp).abs() < 1e-4, "{a:?} {b:?}");
        }
    }
}

#[test]
fn annual_glare_of_an_rcontrib_view_matrix_matches_evalglare_on_dctimestep_pictures() {
    let fx = fixture(Workspace, "glare");
    let (vm, _) = daylight_matrix::io::read(fx.join("demo_view24.mtx")).unwrap();
    // gendaymtx -m 1 of the three-day test weather
    let (sky, _) = daylight_matrix::io::read(fixture(Workspace, "radiance/sky.smx")).unwrap();
    let view = View::from_file(&fx.join("demo-room-view.vf")).unwrap();
    let g = Geometry::new(&view, 24, 24).unwrap();
    let mut opts = AnnualOptions::default();
    // evalglare 3.06 prints DGP without the low-light correction.
    opts.glare.low_light_correction = false;
    let got = annual_glare(&CpuBackend::new(), &vm, &sky, &g, &opts).unwrap();
    let text = std::fs::read_to_string(fx.join("demo_view24_evalglare.txt")).unwrap();
    let mut worst: f64 = 0.0;
    let mut n = 0;
    for line in text.lines() {
        let (step, dgp) = line.split_once(' ').unwrap();
        let (step, want): (usize, f64) = (step.parse().unwrap(), dgp.parse().unwrap());
        let ours = got.hours[step].dgp;
        assert!(
            (ours - want).abs() < 0.01,
            "step {step}: ours {ours}, evalglare {want}"
        );
        worst = worst.max((ours - want).abs());
        n += 1;
    }
    assert!(n > 40, "{n} daylight steps");
    // 0.0046 when made: evalglare reads dctimestep's RGBE pictures (1%
    // steps in luminance) where ours uses the float products.
    eprintln!("max |DGP ours - evalglare| over {n} steps: {worst:.6}");
}
