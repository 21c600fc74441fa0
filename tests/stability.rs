//! Numerical stability suite, cross-crate cases (issue 9; every test named
//! `stability_*`): the f32 GPU product on long sums of terms spanning
//! 1e-3..1e8 against f64, degenerate and coincident polygons through
//! parse -> mesh -> BVH -> trace, sensors on surfaces and view rays from
//! inside geometry, and NaN in scene and sensor files reported with their
//! file and line.

use daylight::gpu::GpuBackend;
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
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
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

mod gpu_property {
    //! The GPU product is associative within its stated bound (the property
    //! `property_gpu_product_is_associative`): (A.B).C and A.(B.C) are both
    //! within (bound(k1) + bound(k2)) |A| |B| |C| of the exact f64 chain.

    use std::sync::OnceLock;

    use daylight::gpu::GpuBackend;
    use daylight::matrix::{Backend, Matrix};
    use proptest::prelude::*;

    fn gpu() -> Option<&'static GpuBackend> {
        static GPU: OnceLock<Option<GpuBackend>> = OnceLock::new();
        GPU.get_or_init(|| daylight_testkit::gpu_or_skip().map(|c| GpuBackend::new(c).unwrap()))
            .as_ref()
    }

    fn matrix(rows: usize, cols: usize) -> impl Strategy<Value = Matrix> {
        let value = prop_oneof![
            1 => Just(0.0f32),
            6 => (-3.0f64..3.0).prop_map(|e| 10f64.powf(e) as f32),
        ];
        proptest::collection::vec(value, rows * cols * 3)
            .prop_map(move |v| Matrix::from_vec(rows, cols, 3, v).unwrap())
    }

    /// The exact (A.B).C in f64; all values are non-negative, so it is
    /// also |A| |B| |C|.
    fn exact(a: &Matrix, b: &Matrix, c: &Matrix) -> Vec<f64> {
        let ab = daylight::matrix::product::multiply_naive_f64(a, b).unwrap();
        let (m, k, n) = (a.rows(), b.cols(), c.cols());
        let mut out = vec![0f64; m * n * 3];
        for r in 0..m {
            for kk in 0..k {
                for t in 0..n {
                    for ch in 0..3 {
                        out[(r * n + t) * 3 + ch] +=
                            ab[(r * k + kk) * 3 + ch] * c.element(kk, t)[ch] as f64;
                    }
                }
            }
        }
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn property_gpu_product_is_associative(
            (a, b, c) in (1usize..5, 1usize..300, 1usize..40, 1usize..70)
                .prop_flat_map(|(m, k1, k2, n)| (matrix(m, k1), matrix(k1, k2), matrix(k2, n)))
        ) {
            let Some(gpu) = gpu() else {
                return Ok(());
            };
            let want = exact(&a, &b, &c);
            let tol = GpuBackend::relative_error_bound(a.cols()) + GpuBackend::relative_error_bound(b.cols());
            let left = gpu.multiply(&gpu.multiply(&a, &b).unwrap(), &c).unwrap();
            let right = gpu.multiply(&a, &gpu.multiply(&b, &c).unwrap()).unwrap();
            for (name, got) in [("(A.B).C", &left), ("A.(B.C)", &right)] {
                for (i, (&g, &w)) in got.data().iter().zip(&want).enumerate() {
                    prop_assert!(
                        (g as f64 - w).abs() <= tol * w + f32::MIN_POSITIVE as f64,
                        "{}: element {}: {} vs {}", name, i, g, w
                    );
                }
            }
        }
    }
}

mod scenes {
    //! Degenerate geometry, sensors on surfaces and rays from inside
    //! geometry, through parse -> mesh -> BVH -> trace. References: a
    //! uniform sky of unit radiance over an unobstructed sensor gives
    //! E = pi; a closed box lets no sky in; a ray that escapes at once
    //! holds exactly 1 in its sky patch.

    use std::f64::consts::PI;
    use std::path::Path;

    use daylight::matrix::Matrix;
    use daylight_accel::{mesh_scene, Tessellation};
    use daylight_scene::{parse_str, ParseOptions};
    use daylight_sky::ReinhartSky;
    use daylight_trace::{CpuTracer, Receivers, Sender, TraceParams, TraceScene};

    /// The scene of `text` and its number of triangles.
    fn scene(text: &str) -> (usize, TraceScene) {
        let (s, t) = daylight_testkit::scene_from_text(text);
        (mesh_scene(&s, &Tessellation::default()).triangles.len(), t)
    }

    fn trace(t: &TraceScene, senders: &[Sender], samples: u32) -> Matrix {
        let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
        let params = TraceParams {
            samples,
            bounces: 2,
            ..TraceParams::default()
        };
        let m = CpuTracer.trace(t, senders, &rec, &params);
        for (i, v) in m.data().iter().enumerate() {
            assert!(v.is_finite() && *v >= 0.0, "value {v} at {i}");
        }
        m
    }

    /// Irradiance under a uniform sky of unit radiance (the ground black).
    fn sky_irradiance(m: &Matrix, row: usize) -> f64 {
        (1..m.cols()).map(|p| m.element(row, p)[1] as f64).sum()
    }

    const UP: Sender = Sender::Sensor {
        origin: [0.0, 0.0, 0.0],
        normal: [0.0, 0.0, 1.0],
    };

    const WHITE: &str = "void plastic white 0 0 5 .7 .7 .7 0 0\n";

    #[test]
    fn stability_degenerate_polygons_block_nothing() {
        // above the sensor: zero area, collinear, all vertices equal,
        // a needle, and a quad with duplicate vertices folding to a line
        let text = format!(
            "{WHITE}\
             white polygon zero 0 0 9 0 0 1  0 0 1  0 0 1\n\
             white polygon line 0 0 12 -1 0 1  0 0 1  1 0 1  2 0 1\n\
             white polygon needle 0 0 9 -1 -1 2  1 1 2  1.0000001 1.0000001 2\n\
             white polygon dup 0 0 12 -1 1 3  -1 1 3  1 -1 3  1 -1 3\n\
             white polygon tiny 0 0 9 0 0 0.5  1e-12 0 0.5  0 1e-12 0.5\n\
             white polygon far 0 0 9 1e39 0 -1  0 1e39 -1  -1e39 -1e39 -1\n"
        );
        let (_, t) = scene(&text);
        let m = trace(&t, &[UP], 4096);
        let e = sky_irradiance(&m, 0);
        // what is left may block at most its (zero) solid angle
        assert!((e - PI).abs() < 2e-3 * PI, "E = {e}, not pi");
    }

    #[test]
    fn stability_coincident_faces_trace_as_one() {
        // a 2 x 2 roof 1 above the sensor, once and twice (the second
        // copy with the opposite winding and another material)
        let roof = "white polygon roof 0 0 12 -1 -1 1  1 -1 1  1 1 1  -1 1 1\n";
        let twin = "void plastic grey 0 0 5 .3 .3 .3 0 0\n\
                    grey polygon roof2 0 0 12 -1 1 1  1 1 1  1 -1 1  -1 -1 1\n";
        let (_, one) = scene(&format!("{WHITE}{roof}"));
        let (n, two) = scene(&format!("{WHITE}{roof}{twin}"));
        assert_eq!(n, 4, "both copies are meshed");
        let (a, b) = (trace(&one, &[UP], 8192), trace(&two, &[UP], 8192));
        // the roof blocks its projected solid angle: a square of side 2 at
        // height 1 seen from below (the form factor of a 1 x 1 corner
        // patch, 4 times), with only the sky around it; the ground is
        // black, so nothing comes back from the roof
        let x = 1.0f64 / (1.0f64 + 1.0).sqrt();
        let corner = (x * (1.0f64).atan2(1.0 / x) * 2.0) / (2.0 * PI); // F of a 1x1 rectangle at distance 1, Hottel
        let blocked = 4.0 * corner * PI;
        for m in [&a, &b] {
            let e = sky_irradiance(m, 0);
            assert!(
                (e - (PI - blocked)).abs() < 0.02 * PI,
                "E = {e}, want {}",
                PI - blocked
            );
        }
        let (ea, eb) = (sky_irradiance(&a, 0), sky_irradiance(&b, 0));
        assert!(
            (ea - eb).abs() < 0.01 * ea,
            "one roof {ea}, two coincident {eb}"
        );
    }

    #[test]
    fn stability_sensor_exactly_on_a_surface() {
        // a sensor on the floor plane z = 0, facing up and facing down,
        // and on the inside of a wall of a closed box
        let floor = "white polygon floor 0 0 12 -5 -5 0  5 -5 0  5 5 0  -5 5 0\n";
        let (_, t) = scene(&format!("{WHITE}{floor}"));
        let down = Sender::Sensor {
            origin: [0.3, 0.2, 0.0],
            normal: [0.0, 0.0, -1.0],
        };
        let m = trace(&t, &[UP, down], 4096);
        // facing up: the floor does not hide the sky from a sensor on it
        let e = sky_irradiance(&m, 0);
        assert!(
            (e - PI).abs() < 2e-3 * PI,
            "on the floor facing up: E = {e}"
        );
        // facing down into the floor: finite (checked) and at most pi
        assert!(sky_irradiance(&m, 1) <= PI * (1.0 + 1e-3));
    }

    /// A closed box [0, 4] x [0, 3] x [0, 2.7] of white plastic (genbox).
    const BOX: &str = "void plastic white 0 0 5 .7 .7 .7 0 0\n!genbox white room 4 3 2.7\n";

    #[test]
    fn stability_inside_closed_geometry_sees_no_sky() {
        let (_, t) = scene(BOX);
        let senders = [
            // a sensor on the floor, one on a wall, a view ray from the
            // middle, a ray starting exactly on the ceiling going up
            Sender::Sensor {
                origin: [2.0, 1.5, 0.0],
                normal: [0.0, 0.0, 1.0],
            },
            Sender::Sensor {
                origin: [0.0, 1.5, 1.2],
                normal: [1.0, 0.0, 0.0],
            },
            Sender::Ray {
                origin: [2.0, 1.5, 1.35],
                dir: [0.3, -0.2, 1.0],
            },
            Sender::Ray {
                origin: [2.0, 1.5, 2.7],
                dir: [0.0, 0.0, 1.0],
            },
        ];
        let m = trace(&t, &senders, 512);
        for r in 0..3 {
            assert!(
                m.row(r).iter().all(|&v| v == 0.0),
                "sender {r}: sky light inside a closed box"
            );
        }
        // from the ceiling up: outside at once, straight into the zenith
        let zenith = m.cols() - 1;
        assert!(
            (m.element(3, zenith)[1] - 1.0).abs() < 1e-6,
            "{:?}",
            m.element(3, zenith)
        );
    }

    #[test]
    fn stability_view_ray_from_inside_a_solid() {
        // rays from the centre of a sphere, from inside a box's wall
        // (between two parallel faces 1e-4 apart) and from a shared corner
        let text = "void plastic white 0 0 5 .7 .7 .7 0 0\n\
                    white sphere ball 0 0 4 0 0 5 1\n\
                    white polygon a 0 0 12 -1 -1 10  1 -1 10  1 1 10  -1 1 10\n\
                    white polygon b 0 0 12 -1 -1 10.0001  1 -1 10.0001  1 1 10.0001  -1 1 10.0001\n";
        let (_, t) = scene(text);
        let senders = [
            Sender::Ray {
                origin: [0.0, 0.0, 5.0],
                dir: [0.1, 0.2, 1.0],
            },
            Sender::Ray {
                origin: [0.0, 0.0, 10.00005],
                dir: [0.0, 0.0, 1.0],
            },
            Sender::Ray {
                origin: [1.0, 1.0, 10.0],
                dir: [1.0, 1.0, 1.0],
            },
            Sender::Sensor {
                origin: [0.0, 0.0, 5.0],
                normal: [0.0, 0.0, 1.0],
            },
        ];
        let m = trace(&t, &senders, 256);
        // inside the sphere nothing of the sky arrives
        assert!(m.row(0).iter().all(|&v| v == 0.0));
        assert!(m.row(3).iter().all(|&v| v == 0.0));
        // every row is at most what a white enclosure could pass on
        for r in 0..4 {
            let total: f64 = m.row(r).iter().map(|&v| v as f64).sum();
            assert!(total <= 3.0 * PI + 3.0, "row {r}: {total}");
        }
    }

    #[test]
    fn stability_non_finite_scene_input_is_reported_with_file_and_line() {
        let opts = ParseOptions::default();
        for (text, line) in [
            ("# colour\nvoid plastic m 0 0 5 nan .5 .5 0 0\n", 2),
            (
                "void plastic m 0 0 5 .5 .5 .5 0 0\n\nm polygon p 0 0 9 0 0 0 1 0 0 0 inf 0\n",
                3,
            ),
            (
                "void plastic m 0 0 5 .5 .5 .5 0 0\nm sphere s 0 0 4 0 0 0 -NaN\n",
                2,
            ),
        ] {
            let e = parse_str(text, Path::new("bad.rad"), &opts)
                .expect_err(text)
                .to_string();
            assert!(e.starts_with(&format!("bad.rad:{line}:")), "{e}");
        }
        // a transform by NaN, read from a file through !xform
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("box.rad"),
            "void plastic m 0 0 5 .5 .5 .5 0 0\n!genbox m b 1 1 1\n",
        )
        .unwrap();
        for bad in ["-t nan 0 0", "-rz inf", "-s nan", "-t 0 1e999 0"] {
            let main = dir.path().join("main.rad");
            std::fs::write(&main, format!("# scene\n!xform {bad} box.rad\n")).unwrap();
            let e = daylight_scene::parse_files(&[&main], &opts)
                .expect_err(bad)
                .to_string();
            assert!(e.contains("main.rad:2:"), "{bad}: {e}");
        }
        // sensors and views
        let pts = "0 0 0.8 0 0 1\n1 nan 0.8 0 0 1\n";
        let e = daylight_scene::sensors::parse_pts(pts, Path::new("grid.pts"))
            .expect_err("nan sensor")
            .to_string();
        assert!(e.starts_with("grid.pts:2:") && e.contains("nan"), "{e}");
        let mut v = daylight_scene::view::View::default();
        let e = v
            .apply_file_text(
                "# desk view\nrvu -vtv -vp 1 2 1.2 -vd 0 1 nan\n",
                Path::new("desk.vf"),
            )
            .expect_err("nan view")
            .to_string();
        assert!(e.starts_with("desk.vf:2:") && e.contains("nan"), "{e}");
        for args in ["-vp nan 0 0", "-vd 0 inf 1", "-vh NaN"] {
            let e = daylight_scene::view::View::from_args(args)
                .expect_err(args)
                .to_string();
            assert!(e.contains("not a number"), "{args}: {e}");
        }
    }

    /// A coordinate from a small set, so that random polygons are often
    /// coincident, collinear, zero-area or share vertices and edges.
    fn coord() -> impl proptest::strategy::Strategy<Value = f64> {
        use proptest::prelude::*;
        prop_oneof![
            Just(-1.0),
            Just(0.0),
            Just(0.5),
            Just(1.0),
            Just(1.0 + 1e-7),
            -2.0f64..2.0
        ]
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Random polygons of white plastic, glass and mirror, many of them
        /// degenerate or coincident, seen by sensors and rays from random
        /// places (on vertices too): every value finite and non-negative.
        #[test]
        fn property_trace_is_finite_on_random_degenerate_scenes(
            polys in proptest::collection::vec(
                proptest::collection::vec([coord(), coord(), coord()], 3..6), 1..12),
            origin in [coord(), coord(), coord()],
            dir in [coord(), coord(), coord()],
        ) {
            let mut text = String::from(WHITE);
            text.push_str("void glass clear 0 0 3 .9 .9 .9\nvoid mirror shiny 0 0 3 .8 .8 .8\n");
            for (i, p) in polys.iter().enumerate() {
                let m = ["white", "clear", "shiny"][i % 3];
                text.push_str(&format!("{m} polygon p{i} 0 0 {}", 3 * p.len()));
                for v in p {
                    text.push_str(&format!(" {} {} {}", v[0], v[1], v[2]));
                }
                text.push('\n');
            }
            let (_, t) = scene(&text);
            let senders = [
                Sender::Sensor { origin, normal: [0.0, 0.0, 1.0] },
                Sender::Sensor { origin: polys[0][0], normal: dir },
                Sender::Ray { origin, dir },
                Sender::Ray { origin: polys[0][1], dir: [0.0, 0.0, 1.0] },
            ];
            // a zero direction is no sender at all
            let senders: Vec<Sender> = senders
                .into_iter()
                .filter(|s| !matches!(s, Sender::Sensor { normal: [0.0, 0.0, 0.0], .. } | Sender::Ray { dir: [0.0, 0.0, 0.0], .. }))
                .collect();
            let m = trace(&t, &senders, 64); // finite and non-negative, checked
            for r in 0..m.rows() {
                let total: f64 = m.row(r).iter().map(|&v| v as f64).sum();
                proptest::prop_assert!(total <= 30.0 * PI, "row {}: {}", r, total);
            }
        }
    }
}
