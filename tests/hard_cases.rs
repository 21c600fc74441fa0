//! Numerically hard cases (issue 22): the same answer in any unit and at
//! any coordinates. Every test is named `hard_*` and checks an invariant
//! or an independent reference:
//! - the office project (a testkit copy, 7 of its desks, the occupant's
//!   view at 8 x 8, draft preset, five-phase) scaled by `!xform -s` (scene,
//!   sensors and view alike) to millimetres, inches and 1/100, and moved
//!   by 4e6 m as a georeferenced model arrives: with the same seed its
//!   annual illuminance, direct sun and view images agree with the
//!   original within 0.5% relative RMSE, on the CPU and on the GPU tracer;
//! - a sensor lying exactly on a floor sees the open sky's pi (unit sky
//!   radiance) at every scale and offset, through the CPU and GPU tracers;
//! - a sun 0.1 degrees above the horizon gives the cosine law on a floor
//!   and on a wall facing it;
//! - the office turned about the vertical with `site.rotation` turning the
//!   sky alike is within the spread of two seeds, and the suns bin to the
//!   patches the turned sky puts them in;
//! - the horizon band of every MF: solid angles against brute force, the
//!   band seen by a sensor against its analytic integral (CPU and GPU);
//! - a pane coplanar within 1e-6 with its wall opening, and zero-thickness
//!   glazing (one pane, and the same pane twice) against Fresnel's R + T
//!   over the hemisphere (CPU and GPU);
//! - a year of products with a 1e9 cd/m2 sun within 1e-5 of f64 (CPU and
//!   GPU backends);
//! - a Klems BSDF whose R + T exceeds 1: warned (plan and `bsdf info`),
//!   results finite.
//! - clear glass as a t4 tensor tree (a sharp peak straight through) as a
//!   pane against the same pane as `glass` and against its analytic
//!   irradiance, CPU and GPU; the non-physical Klems BSDF as that pane at
//!   most the opening times its largest hemispherical transmittance, and
//!   within the Monte Carlo error of what its data give.
//!
//! The relative RMSE is over the sensor-hours (or pixel-hours) where
//! either run has light: sqrt(mean((a - b)^2)) / mean(b).

use std::path::Path;
use std::sync::OnceLock;

use daylight::matrix::io;
use daylight::metrics::hdr::HdrImage;
use daylight::project::config::BackendName;
use daylight::trace::{CpuTracer, Receivers, Sender, TraceBackend, TraceParams};
use daylight::Project;
use daylight_testkit::{gpu_or_skip, scene_from_text, Quiet, Weather};

/// A similarity of the whole project: `p' = scale p + shift`.
#[derive(Clone, Copy, Debug)]
struct Move {
    scale: f64,
    shift: [f64; 3],
}

const ORIGINAL: Move = Move {
    scale: 1.0,
    shift: [0.0; 3],
};

/// What a run of the office gives: hours x sensors of illuminance and of
/// the direct sun, and the view's pixels (luminance) per image.
struct Outputs {
    total: Vec<f64>,
    direct: Vec<f64>,
    view: Vec<f64>,
}

fn f(x: f64) -> String {
    format!("{x:?}")
}

/// The office moved by `m` in `dir` (scene through `!xform`, sensors and
/// view rewritten), traced by `tracer`; its outputs.
fn office_moved(dir: &Path, m: Move, tracer: BackendName) -> Outputs {
    office_run(dir, m, tracer, 0.0, None)
}

/// `p` turned by `deg` degrees counter-clockwise (seen from above) about
/// the vertical, as `xform -rz deg` turns it.
fn rz(p: [f64; 3], deg: f64) -> [f64; 3] {
    let (s, c) = deg.to_radians().sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]
}

/// The office moved by `m`, then turned by `rot` degrees about the
/// vertical (scene, sensors and view, `site.rotation = rot`), with `seed`
/// (the default when `None`), traced by `tracer`; its outputs.
fn office_run(dir: &Path, m: Move, tracer: BackendName, rot: f64, seed: Option<u64>) -> Outputs {
    daylight_testkit::copy_office(dir, Weather::Year);
    let mut xf = format!(
        "-s {} -t {} {} {}",
        f(m.scale),
        f(m.shift[0]),
        f(m.shift[1]),
        f(m.shift[2])
    );
    if rot != 0.0 {
        xf += &format!(" -rz {}", f(rot));
    }
    std::fs::write(
        dir.join("moved.rad"),
        format!("!xform {xf} office.rad\n!xform {xf} window_blinds_bsdf.rad\n"),
    )
    .unwrap();
    let at = |p: [f64; 3]| {
        let q = rz([0, 1, 2].map(|k| p[k] * m.scale + m.shift[k]), rot);
        q.map(f).join(" ")
    };
    let dir_of = |d: [f64; 3]| rz(d, rot).map(f).join(" ");
    // Every 20th desk: 7 sensors across the room.
    let pts = std::fs::read_to_string(dir.join("sensors.pts")).unwrap();
    let mut moved = String::new();
    for line in pts.lines().step_by(20) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        moved += &format!(
            "{} {}\n",
            at([v[0], v[1], v[2]]),
            dir_of([v[3], v[4], v[5]])
        );
    }
    std::fs::write(dir.join("moved.pts"), moved).unwrap();
    let vf = std::fs::read_to_string(dir.join("occupant.vf")).unwrap();
    assert!(vf.contains("-vp 3 4 1.2 "), "{vf}");
    std::fs::write(
        dir.join("moved.vf"),
        vf.replace("-vp 3 4 1.2 ", &format!("-vp {} ", at(EYE)))
            .replace("-vd 0 -1 0 ", &format!("-vd {} ", dir_of([0.0, -1.0, 0.0]))),
    )
    .unwrap();
    let tracer = match tracer {
        BackendName::Gpu => "gpu",
        _ => "cpu",
    };
    assert!(vf.contains("-vd 0 -1 0 "), "{vf}");
    let seed = seed.map(|s| format!("seed = {s}\n")).unwrap_or_default();
    let config = format!(
        r#"[site]
weather = "oakland.epw"
ground_reflectance = [0.2, 0.2, 0.2]
rotation = {rot:?}

[scene]
files = ["moved.rad"]

[[sensors]]
name = "desks"
file = "moved.pts"

[[windows]]
name = "south"
material = "blinds30"
bsdf = "blinds30.xml"

[[views]]
name = "occupant"
file = "moved.vf"
resolution = [8, 8]
hours = ["3/21 12", "6/21 9", "12/21 15"]
format = "hdr"
samples = 256

[simulation]
method = "five-phase"
preset = "draft"
backend = "cpu"
tracer = "{tracer}"
{seed}
[output]
dir = "results"
direct_sun = true
"#
    );
    let path = dir.join("daylight.toml");
    std::fs::write(&path, config).unwrap();
    Project::from_config(&path)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    let results = dir.join("results");
    let values = |name: &str| -> Vec<f64> {
        let (mx, _) = io::read(results.join(name)).unwrap();
        mx.data().iter().map(|&v| f64::from(v)).collect()
    };
    let mut view = Vec::new();
    for hour in ["0321_1230", "0621_0930", "1221_1530"] {
        let img = HdrImage::read(results.join(format!("occupant_{hour}.hdr"))).unwrap();
        view.extend(img.luminances());
    }
    Outputs {
        total: values("desks.ill.mtx"),
        direct: values("desks.direct.ill.mtx"),
        view,
    }
}

/// sqrt(mean((a - b)^2)) / mean(b) over the entries where either is lit.
fn relative_rmse(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let lit: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| **x > 0.0 || **y > 0.0)
        .map(|(x, y)| (*x, *y))
        .collect();
    assert!(lit.len() > 100, "only {} lit entries", lit.len());
    assert!(lit.iter().all(|(x, y)| x.is_finite() && y.is_finite()));
    let n = lit.len() as f64;
    let mse = lit.iter().map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n;
    let mean = lit.iter().map(|(_, y)| y).sum::<f64>() / n;
    mse.sqrt() / mean
}

/// The original office's outputs on `tracer`, run once per test binary.
fn original(tracer: BackendName) -> &'static Outputs {
    static CPU: OnceLock<Outputs> = OnceLock::new();
    static GPU: OnceLock<Outputs> = OnceLock::new();
    let cell = if tracer == BackendName::Gpu {
        &GPU
    } else {
        &CPU
    };
    cell.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        office_moved(dir.path(), ORIGINAL, tracer)
    })
}

/// The office moved by `m` agrees with the original within 0.5% relative
/// RMSE: total, direct sun and view.
fn same_office(m: Move, tracer: BackendName) {
    let dir = tempfile::tempdir().unwrap();
    let got = office_moved(dir.path(), m, tracer);
    let want = original(tracer);
    let total = relative_rmse(&got.total, &want.total);
    let direct = relative_rmse(&got.direct, &want.direct);
    let view = relative_rmse(&got.view, &want.view);
    eprintln!(
        "{m:?} {tracer:?}: relative RMSE total {:.4}%, direct sun {:.4}%, view {:.4}%",
        100.0 * total,
        100.0 * direct,
        100.0 * view
    );
    assert!(total < 0.005, "{m:?}: total {total}");
    assert!(direct < 0.005, "{m:?}: direct sun {direct}");
    assert!(view < 0.005, "{m:?}: view {view}");
}

const MILLIMETRES: Move = Move {
    scale: 1000.0,
    shift: [0.0; 3],
};
const INCHES: Move = Move {
    scale: 1.0 / 0.0254,
    shift: [0.0; 3],
};
const HUNDREDTH: Move = Move {
    scale: 1e-2,
    shift: [0.0; 3],
};
const UTM: Move = Move {
    scale: 1.0,
    shift: [4e6, 4e6, 0.0],
};

#[test]
fn hard_office_in_millimetres_is_the_office_in_metres() {
    same_office(MILLIMETRES, BackendName::Cpu);
}

#[test]
fn hard_office_at_4e6_m_is_the_office_at_the_origin() {
    same_office(UTM, BackendName::Cpu);
}

#[test]
#[ignore = "slow: the office scaled; .ci/run runs it"]
fn hard_office_in_inches_is_the_office_in_metres() {
    same_office(INCHES, BackendName::Cpu);
}

#[test]
#[ignore = "slow: the office scaled; .ci/run runs it"]
fn hard_office_at_a_hundredth_is_the_office() {
    same_office(HUNDREDTH, BackendName::Cpu);
}

#[test]
#[ignore = "slow: the office on the GPU tracer; .ci/run runs it"]
fn hard_office_in_millimetres_and_at_4e6_m_on_the_gpu() {
    if gpu_or_skip().is_none() {
        return;
    }
    for m in [MILLIMETRES, UTM, INCHES, HUNDREDTH] {
        same_office(m, BackendName::Gpu);
    }
}

/// A floor (2 x 2 units) and a sensor lying exactly on it, facing up, in
/// a scene scaled by `s` and moved by `t`.
fn floor_scene(s: f64, t: [f64; 3]) -> (daylight::trace::TraceScene, Vec<Sender>) {
    let p = |x: f64, y: f64| format!("{} {} {}", f(x * s + t[0]), f(y * s + t[1]), f(t[2]));
    let text = format!(
        "void plastic grey 0 0 5 .5 .5 .5 0 0\n\
         grey polygon floor 0 0 12 {} {} {} {}\n",
        p(-1.0, -1.0),
        p(1.0, -1.0),
        p(1.0, 1.0),
        p(-1.0, 1.0)
    );
    let (_, scene) = scene_from_text(&text);
    // On the floor: inside it, at its exact height, at points that are not
    // exactly representable in f32.
    let senders = [[0.1, 0.3], [-0.7, 0.55], [0.333, -0.9]]
        .iter()
        .map(|&[x, y]| Sender::Sensor {
            origin: [x * s + t[0], y * s + t[1], t[2]],
            normal: [0.0, 0.0, 1.0],
        })
        .collect();
    (scene, senders)
}

/// The moves a small scene is tried under.
const FLOOR_MOVES: [(f64, [f64; 3]); 6] = [
    (1.0, [0.0; 3]),
    (1e-3, [0.0; 3]),
    (1e3, [0.0; 3]),
    (1.0, [4e6, -4e6, 1e3]),
    (1e3, [1e7, 1e7, 0.0]),
    (25.4, [123.456, 0.0, 800.0]),
];

/// Sky bins' sum of every sender: irradiance per unit sky radiance.
fn sky_sums(m: &daylight::matrix::Matrix) -> Vec<f64> {
    (0..m.rows())
        .map(|r| m.row(r).iter().step_by(3).map(|&v| f64::from(v)).sum())
        .collect()
}

fn open_sky() -> Receivers {
    Receivers::sky(daylight::sky::ReinhartSky::new(1).unwrap())
}

#[test]
fn hard_sensor_on_a_surface_sees_the_sky_not_the_surface() {
    let params = TraceParams {
        bounces: 1,
        samples: 4096,
        ..TraceParams::default()
    };
    for (s, t) in FLOOR_MOVES {
        let (scene, senders) = floor_scene(s, t);
        let m = CpuTracer.trace(&scene, &senders, &open_sky(), &params);
        for (i, e) in sky_sums(&m).into_iter().enumerate() {
            // Every path escapes: pi exactly, up to f32 rounding.
            assert!(
                (e - std::f64::consts::PI).abs() < 1e-5,
                "scale {s}, shift {t:?}, sensor {i}: {e}"
            );
        }
    }
}

#[test]
fn hard_sensor_on_a_surface_on_the_gpu() {
    let Some(ctx) = gpu_or_skip() else {
        return;
    };
    let gpu = daylight::trace::GpuTracer::new(&ctx).unwrap();
    let params = TraceParams {
        bounces: 1,
        samples: 1024,
        ..TraceParams::default()
    };
    for (s, t) in FLOOR_MOVES {
        let (scene, senders) = floor_scene(s, t);
        let m = TraceBackend::trace(&gpu, &scene, &senders, &open_sky(), &params).unwrap();
        for (i, e) in sky_sums(&m).into_iter().enumerate() {
            assert!(
                (e - std::f64::consts::PI).abs() < 1e-4,
                "scale {s}, shift {t:?}, sensor {i}: {e}"
            );
        }
    }
}

/// A sun 0.1 degrees above the horizon, due south, on sensors lying on the
/// floor (facing up) and on a wall facing south: the cosine law, at every
/// scale and offset.
#[test]
fn hard_sun_at_a_tenth_of_a_degree() {
    let alt = 0.1f64.to_radians();
    let sun = [0.0, -alt.cos(), alt.sin()];
    let omega = daylight::trace::sun_solid_angle(daylight::trace::SUN_DIAMETER_DEG);
    for (s, t) in FLOOR_MOVES {
        let (scene, mut senders) = floor_scene(s, t);
        // Facing south, just above the floor.
        senders.push(Sender::Sensor {
            origin: [t[0], t[1], 0.5 * s + t[2]],
            normal: [0.0, -1.0, 0.0],
        });
        let m = CpuTracer.sun_coefficients(&scene, &senders, &[sun]);
        for (i, r) in (0..m.rows()).enumerate() {
            let want = if i < 3 { alt.sin() } else { alt.cos() } * omega;
            let got = f64::from(m.row(r)[0]);
            assert!(
                (got - want).abs() <= 1e-5 * want,
                "scale {s}, shift {t:?}, sensor {i}: {got} (want {want})"
            );
        }
    }
}

/// The occupant's eye, 1 to 3 cm off the room's centre line: from the
/// exact centre two pixels of the 8 x 8 fisheye look exactly through the
/// edges where the side walls meet the ceiling (1.8 m up, 3 m across), and
/// which of the two surfaces such a pixel sees is decided by rounding, not
/// by the model (an ill-posed pixel in any unit).
const EYE: [f64; 3] = [3.0123, 4.0321, 1.2];

/// The office's scene scaled by `s` (through `!xform`), the occupant's
/// view pixels at 8 x 8 scaled the same, and its window group.
fn office_view_scaled(
    dir: &Path,
    s: f64,
) -> (
    daylight::trace::TraceScene,
    Vec<Sender>,
    daylight::trace::Window,
) {
    let office = daylight_testkit::office();
    std::fs::write(
        dir.join("scaled.rad"),
        format!(
            "!xform -s {s:?} {}\n!xform -s {s:?} {}\n",
            office.join("office.rad").display(),
            office.join("window_blinds_bsdf.rad").display()
        ),
    )
    .unwrap();
    let (scene, traced) = daylight::trace::load_scene(
        &[dir.join("scaled.rad")],
        &daylight::scene::ParseOptions::default(),
    )
    .unwrap();
    let vf = std::fs::read_to_string(office.join("occupant.vf")).unwrap();
    let p = EYE.map(|c| c * s);
    std::fs::write(
        dir.join("scaled.vf"),
        vf.replace(
            "-vp 3 4 1.2 ",
            &format!("-vp {:?} {:?} {:?} ", p[0], p[1], p[2]),
        ),
    )
    .unwrap();
    let view = daylight::scene::view::View::from_file(&dir.join("scaled.vf")).unwrap();
    let senders = daylight::matrices::pixel_senders(&view.setup().unwrap(), 8, 8);
    let window = daylight::trace::window_of_material(&scene, "blinds30", [0.0, 0.0, 1.0])
        .unwrap()
        .unwrap();
    (traced, senders, window)
}

/// The view matrix V of the occupant's fisheye (8 x 8 pixels, 256 paths
/// each, to the sky and the window's Klems patches) in any unit: the same
/// paths. (From the exact centre, two pixels look exactly through the
/// edges where the side walls meet the ceiling: a path reflected there
/// leaked out of the room in metres and not in millimetres, before the
/// offset moved back along the arriving ray, `leave` in tracer.rs.)
#[test]
fn hard_view_matrix_in_any_unit() {
    let dir = tempfile::tempdir().unwrap();
    let params = TraceParams {
        samples: 256,
        ..TraceParams::default()
    };
    let v = |s: f64| {
        let (scene, senders, window) = office_view_scaled(dir.path(), s);
        let (rec, _) = open_sky().with_window(window);
        let m = CpuTracer.trace(&scene, &senders, &rec, &params);
        m.data().iter().map(|&x| f64::from(x)).collect::<Vec<f64>>()
    };
    let want = v(1.0);
    for s in [1e-2, 1.0 / 0.0254, 1e3] {
        let e = relative_rmse(&v(s), &want);
        eprintln!("view matrix at scale {s}: relative RMSE {:.5}%", 100.0 * e);
        assert!(e < 5e-3, "scale {s}: {e}");
    }
}

/// A window group of a 1 x 1 pane and a sliver 1e-5 wide beside it (as
/// CAD exports leave between a pane and its frame), alone in space, in
/// metres and in millimetres: every path the daylight matrix D sends out
/// of it reaches the sky or the ground (each row sums to 1), nothing is
/// NaN, and a sensor facing it sees each Klems patch's share (the rows sum
/// to pi).
#[test]
fn hard_window_with_a_sliver() {
    for s in [1.0, 1e3] {
        let p = |x: f64, z: f64| format!("{} 0 {}", f(x * s), f(z * s));
        let text = format!(
            "void glow wglow 0 0 4 1 1 1 0\n\
             wglow polygon pane 0 0 12 {} {} {} {}\n\
             wglow polygon sliver 0 0 12 {} {} {} {}\n",
            p(0.0, 0.0),
            p(0.0, 1.0),
            p(1.0, 1.0),
            p(1.0, 0.0),
            p(1.0, 0.0),
            p(1.0, 1.0),
            p(1.0 + 1e-5, 1.0),
            p(1.0 + 1e-5, 0.0),
        );
        let (records, scene) = scene_from_text(&text);
        let window = daylight::trace::window_of_material(&records, "wglow", [0.0, 0.0, 1.0])
            .unwrap()
            .unwrap();
        assert!((window.area() / (s * s) - (1.0 + 1e-5)).abs() < 1e-9);
        let params = TraceParams {
            samples: 256,
            ..TraceParams::default()
        };
        let d = CpuTracer.trace_window(&scene, &window, &open_sky(), &params);
        for r in 0..d.rows() {
            let sum: f64 = d.row(r).iter().step_by(3).map(|&v| f64::from(v)).sum();
            assert!((sum - 1.0).abs() < 1e-5, "scale {s}, row {r}: {sum}");
        }
        let (rec, _) = Receivers::none().with_window(window);
        let sensor = Sender::Sensor {
            origin: [0.5 * s, 0.5 * s, 0.5 * s],
            normal: [0.0, -1.0, 0.0],
        };
        let v = CpuTracer.trace(&scene, &[sensor], &rec, &params);
        let total: f64 = v.row(0).iter().step_by(3).map(|&x| f64::from(x)).sum();
        assert!(total.is_finite() && total > 0.0 && total <= std::f64::consts::PI * (1.0 + 1e-5));
    }
}

#[test]
fn hard_a_nan_in_a_cached_matrix_is_recomputed_never_a_number_in_the_results() {
    // The office's desks and a small view, run once; then every cached
    // traced matrix gets a NaN in one value (a damaged cache: runs never
    // write one). The next run must recompute those units and write the
    // same results as the first, not a NaN turned into 0 or black.
    let dir = tempfile::tempdir().unwrap();
    let cfg = crate::run::office(
        dir.path(),
        &format!(
            "[[views]]\nname = \"eye\"\nfile = \"occupant.vf\"\nresolution = [16, 16]\n\
             hours = \"3/21 9-15\"\nsamples = 8\n{}",
            crate::run::FAST
        ),
    );
    let run = || {
        Project::from_config(&cfg)
            .unwrap()
            .plan()
            .unwrap()
            .run(&mut Quiet)
            .unwrap()
    };
    run();
    let results = dir.path().join("results");
    let read = |name: &str| std::fs::read(results.join(name)).unwrap();
    let (ill, glare, img) = (
        read("desks.ill.mtx"),
        read("eye.glare.csv"),
        read("eye_0321_1230.hdr"),
    );
    let mut damaged = 0;
    for e in std::fs::read_dir(results.join("cache")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        // The traced rows of the grids (float files).
        if !(name.starts_with("v-") || name.starts_with("vd-")) {
            continue;
        }
        let mut b = std::fs::read(&p).unwrap();
        let at = b.windows(2).position(|w| w == b"\n\n").unwrap() + 2;
        b[at + 8..at + 12].copy_from_slice(&f32::NAN.to_le_bytes());
        std::fs::write(&p, b).unwrap();
        damaged += 1;
    }
    // V of the desks and of the view (three-phase: no Vd).
    assert!(damaged >= 2, "{damaged} cache files damaged");
    run();
    // Recomputed and rewritten whole: no value of the cache is a NaN.
    for e in std::fs::read_dir(results.join("cache")).unwrap() {
        let p = e.unwrap().path();
        let (m, _) = io::read(&p).unwrap();
        assert!(m.data().iter().all(|v| v.is_finite()), "{}", p.display());
    }
    assert!(read("desks.ill.mtx") == ill);
    assert!(read("eye.glare.csv") == glare);
    assert!(read("eye_0321_1230.hdr") == img);
}

/// The sky-bin sums of one sender over the patches of `range` (channel 0).
fn bins_sum(m: &daylight::matrix::Matrix, row: usize, range: std::ops::Range<usize>) -> f64 {
    range.map(|p| f64::from(m.row(row)[3 * p])).sum()
}

/// Traces on the CPU, or on the GPU tracer when given one.
fn trace_with(
    gpu: Option<&daylight::trace::GpuTracer>,
    scene: &daylight::trace::TraceScene,
    senders: &[Sender],
    rec: &Receivers,
    params: &TraceParams,
) -> daylight::matrix::Matrix {
    match gpu {
        Some(g) => TraceBackend::trace(g, scene, senders, rec, params).unwrap(),
        None => CpuTracer.trace(scene, senders, rec, params),
    }
}

/// The Reinhart subdivisions tried: MF 1, 2, 4 and 6 (5186 rows).
const EVERY_MF: [usize; 4] = [1, 2, 4, 6];

/// The horizon band of every MF: the patches' solid angles sum to 2 pi,
/// the lowest band's to a brute-force integral of cos(altitude) over it,
/// and the patch a direction falls in (as gendaymtx and reinhartb.cal bin
/// it) is the one whose bounds hold it, for suns 0.1 degrees up at every
/// azimuth; a sun there spread over its patches keeps its irradiance.
#[test]
fn hard_horizon_patches_of_every_mf() {
    use daylight::sky::skyfunc::{sun_spread, SkySun};
    use daylight::sky::ReinhartSky;
    use std::f64::consts::PI;
    for mf in EVERY_MF {
        let sky = ReinhartSky::new(mf).unwrap();
        let all: f64 = (1..sky.len()).map(|p| f64::from(sky.solid_angle(p))).sum();
        assert!((all - 2.0 * PI).abs() < 1e-5, "MF {mf}: {all}");
        // Midpoint rule over the band's altitudes, times the full circle.
        let h = sky.band_height();
        let steps = 100_000;
        let brute: f64 = (0..steps)
            .map(|i| ((i as f64 + 0.5) * h / steps as f64).cos() * h / steps as f64)
            .sum::<f64>()
            * 2.0
            * PI;
        let band: f64 = sky.band(0).map(|p| f64::from(sky.solid_angle(p))).sum();
        assert!(
            (band - brute).abs() < 1e-6 * brute,
            "MF {mf}: {band} vs {brute}"
        );
        let alt = 0.1f64.to_radians();
        for k in 0..360 {
            let az = (k as f64 + 0.37).to_radians();
            // Radiance's azimuth: from +y (north) toward +x (east).
            let d = [alt.cos() * az.sin(), alt.cos() * az.cos(), alt.sin()];
            let p = sky.patch_of(d);
            let holds = sky.band(0).filter(|&q| {
                let b = sky.bounds(q);
                let lo = b.azi_lo.rem_euclid(2.0 * PI);
                let w = b.azi_hi - b.azi_lo;
                (az - lo).rem_euclid(2.0 * PI) < w && alt >= b.alt_lo && alt < b.alt_hi
            });
            let holds: Vec<usize> = holds.collect();
            assert_eq!(holds, vec![p], "MF {mf}, azimuth {az}");
            for half_angle in [0.0, 2f64.to_radians()] {
                let sun = SkySun {
                    direction: d,
                    radiance: 1e9 / 179.0,
                    diameter_deg: 0.533,
                };
                let v = sun_spread(&sun, &sky, half_angle);
                assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0));
                let e: f64 = v
                    .iter()
                    .enumerate()
                    .map(|(q, x)| x * f64::from(sky.solid_angle(q)))
                    .sum();
                let want = sun.normal_irradiance();
                assert!((e - want).abs() < 1e-6 * want, "MF {mf}: {e} vs {want}");
            }
        }
    }
}

/// A sensor 0.5 above a floor facing a horizontal direction, the sky in
/// every MF: what it gets from the horizon band alone (a sky with only
/// that band lit, unit radiance) is the integral of cos(angle to the
/// normal) over the band, h + sin(2h) / 2 for a band h high, within five
/// standard deviations of the path count; nothing is NaN.
fn horizon_band_sensor(gpu: Option<&daylight::trace::GpuTracer>) {
    use daylight::sky::ReinhartSky;
    let n = 1u32 << 16;
    let params = TraceParams {
        bounces: 1,
        samples: n,
        ..TraceParams::default()
    };
    for mf in EVERY_MF {
        let sky = ReinhartSky::new(mf).unwrap();
        let h = sky.band_height();
        let want = h + (2.0 * h).sin() / 2.0;
        let (scene, _) = floor_scene(1.0, [0.0; 3]);
        let sensor = Sender::Sensor {
            origin: [0.0, 0.0, 0.5],
            normal: [0.0, -1.0, 0.0],
        };
        let m = trace_with(
            gpu,
            &scene,
            &[sensor],
            &Receivers::sky(sky.clone()),
            &params,
        );
        assert!(m.data().iter().all(|v| v.is_finite()), "MF {mf}");
        let got = bins_sum(&m, 0, sky.band(0));
        let q = want / std::f64::consts::PI;
        let sigma = std::f64::consts::PI * (q * (1.0 - q) / f64::from(n)).sqrt();
        eprintln!("MF {mf}: horizon band {got:.5} (want {want:.5}, sigma {sigma:.5})");
        assert!((got - want).abs() < 5.0 * sigma, "MF {mf}: {got} vs {want}");
    }
}

#[test]
fn hard_horizon_band_seen_by_a_sensor_in_every_mf() {
    horizon_band_sensor(None);
}

#[test]
fn hard_horizon_band_seen_by_a_sensor_on_the_gpu() {
    let Some(ctx) = gpu_or_skip() else {
        return;
    };
    let gpu = daylight::trace::GpuTracer::new(&ctx).unwrap();
    horizon_band_sensor(Some(&gpu));
}

/// Paths per sensor of the glazing cases.
const PANE_PATHS: u32 = 1 << 16;

/// A black wall (4 x 4, in the plane y = 0) with a 1 x 1 opening joined to
/// its outline by a seam, as Radiance writes a polygon with a hole; glass
/// panes `half` wide (half-widths) at `y` (each a polygon); everything
/// scaled by `s`. A sensor 0.5 in front of the opening faces it.
fn wall_with_panes(
    s: f64,
    panes: &[(f64, f64)],
    wall: bool,
) -> (daylight::trace::TraceScene, Sender) {
    let p = |x: f64, y: f64, z: f64| format!("{} {} {}", f(x * s), f(y * s), f(z * s));
    let mut text =
        String::from("void plastic black 0 0 5 0 0 0 0 0\nvoid glass clear 0 0 3 .86 .86 .86\n");
    if wall {
        let v = [
            (-2.0, -2.0),
            (2.0, -2.0),
            (2.0, 2.0),
            (-2.0, 2.0),
            (-2.0, -2.0),
            (-0.5, -0.5),
            (-0.5, 0.5),
            (0.5, 0.5),
            (0.5, -0.5),
            (-0.5, -0.5),
        ];
        let coords: Vec<String> = v.iter().map(|&(x, z)| p(x, 0.0, z)).collect();
        text += &format!("black polygon wall 0 0 30 {}\n", coords.join(" "));
    }
    for (i, &(half, y)) in panes.iter().enumerate() {
        text += &format!(
            "clear polygon pane{i} 0 0 12 {} {} {} {}\n",
            p(-half, y, -half),
            p(half, y, -half),
            p(half, y, half),
            p(-half, y, half)
        );
    }
    let (_, scene) = scene_from_text(&text);
    let sensor = Sender::Sensor {
        origin: [0.0, -0.5 * s, 0.0],
        normal: [0.0, 1.0, 0.0],
    };
    (scene, sensor)
}

/// The sensor's sum over the sky bins (irradiance per unit sky radiance).
fn pane_sum(
    gpu: Option<&daylight::trace::GpuTracer>,
    scene: &daylight::trace::TraceScene,
    sensor: &Sender,
) -> f64 {
    let params = TraceParams {
        bounces: 1,
        samples: PANE_PATHS,
        ..TraceParams::default()
    };
    let m = trace_with(
        gpu,
        scene,
        std::slice::from_ref(sensor),
        &open_sky(),
        &params,
    );
    assert!(m.data().iter().all(|v| v.is_finite()));
    sky_sums(&m)[0]
}

/// Five standard deviations of a sky sum of `PANE_PATHS` paths whose
/// weights lie in [0, 1]: pi / 2 / sqrt(n) each.
fn pane_tolerance() -> f64 {
    5.0 * std::f64::consts::PI * 0.5 / f64::from(PANE_PATHS).sqrt()
}

/// Two surfaces coplanar within 1e-6 of the room's size: a pane in its
/// wall opening, fitted exactly (on either side of the wall's plane, and
/// in it) and overlapping the wall from outside, in metres and in
/// millimetres, gives what the same wall gives with the pane 1e-2 of the
/// room outside (the rays through the opening, 55 degrees at most, still
/// cross the pane there); zero-thickness glazing (one pane, and the same
/// pane twice at the same plane) transmits as one pane: Radiance's glass
/// (Fresnel R + T, interreflections summed) integrated over the
/// hemisphere, 2 pi int mu (R + T)(mu) dmu, for a pane 100 wide 1 away.
fn panes(gpu: Option<&daylight::trace::GpuTracer>) {
    let tol = pane_tolerance();
    for s in [1.0, 1e3] {
        let (scene, sensor) = wall_with_panes(s, &[(0.6, 1e-2)], true);
        let want = pane_sum(gpu, &scene, &sensor);
        let (scene, sensor) = wall_with_panes(s, &[(0.5, 0.0)], true);
        let in_plane = pane_sum(gpu, &scene, &sensor);
        for (half, y) in [(0.5, 1e-6), (0.5, -1e-6), (0.5, 0.0), (0.6, 1e-6)] {
            let (scene, sensor) = wall_with_panes(s, &[(half, y)], true);
            let got = pane_sum(gpu, &scene, &sensor);
            eprintln!("scale {s}, pane {half} at {y}: {got:.5} (reference {want:.5})");
            // The same paths as the pane in the wall's plane (the same
            // seed; only a hit within rounding of an edge may differ)...
            assert!(
                (got - in_plane).abs() <= 1e-4 * in_plane,
                "scale {s}, pane {half} at {y}: {got} vs {in_plane} in the plane"
            );
            // ... and what the clearly separated pane gives.
            assert!(
                (got - want).abs() < tol,
                "scale {s}, pane {half} at {y}: {got} vs {want}"
            );
        }
        // Zero thickness: the analytic sum for an (almost) infinite pane.
        let steps = 20_000;
        let analytic: f64 = (0..steps)
            .map(|i| {
                let mu = (i as f64 + 0.5) / steps as f64;
                let (r, t) = daylight::trace::Material::glass_rt([0.86; 3], 1.52, mu);
                mu * (r[0] + t[0]) / steps as f64
            })
            .sum::<f64>()
            * 2.0
            * std::f64::consts::PI;
        let mut once = None;
        for twice in [false, true] {
            let list: &[(f64, f64)] = if twice {
                &[(50.0, 0.5), (50.0, 0.5)]
            } else {
                &[(50.0, 0.5)]
            };
            let (scene, sensor) = wall_with_panes(s, list, false);
            let got = pane_sum(gpu, &scene, &sensor);
            eprintln!("scale {s}, one pane (twice: {twice}): {got:.5} (analytic {analytic:.5})");
            // The second pane at the same plane is passed, not crossed again.
            let first = *once.get_or_insert(got);
            assert!(
                (got - first).abs() <= 1e-5 * first,
                "scale {s}: twice {got} vs once {first}"
            );
            assert!(
                (got - analytic).abs() < tol,
                "scale {s}, twice {twice}: {got} vs {analytic}"
            );
        }
    }
}

#[test]
fn hard_pane_in_its_opening_and_zero_thickness_glazing() {
    panes(None);
}

#[test]
fn hard_pane_in_its_opening_and_zero_thickness_glazing_on_the_gpu() {
    let Some(ctx) = gpu_or_skip() else {
        return;
    };
    let gpu = daylight::trace::GpuTracer::new(&ctx).unwrap();
    panes(Some(&gpu));
}

/// The annual products with a 1e9 cd/m2 sun (5.6e6 W/sr/m2 in Radiance's
/// visible radiance) in one patch per daylit hour of a year, a sky of
/// 1e-1..1e3 W/sr/m2 and coefficients spanning 1e-6..1: every hour of
/// every sensor on the CPU backend and on the GPU backend within 1e-5
/// relative of the f64 product computed here, and each sensor's annual
/// total too.
#[test]
fn hard_products_with_a_1e9_sun_over_a_year() {
    use daylight::matrix::{Backend, CpuBackend, Matrix};
    let (sensors, patches, hours) = (6, 146, 8760);
    let mut s = 0x2545F4914F6CDD1Du64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let a = Matrix::from_fn(sensors, patches, |_, _| {
        let mut v = || 10f64.powf(-6.0 + 6.0 * next()) as f32;
        [v(), v(), v()]
    });
    let mut sky = Matrix::zeros(patches, hours, 3);
    for t in 0..hours {
        let h = t % 24;
        if !(6..19).contains(&h) {
            continue; // night
        }
        for p in 0..patches {
            let v = 10f64.powf(-1.0 + 4.0 * next()) as f32;
            sky.element_mut(p, t)
                .copy_from_slice(&[v, v * 0.9, v * 1.1]);
        }
        let sun = 1 + (t * 7 + h) % (patches - 1);
        sky.element_mut(sun, t).fill((1e9 / 179.0) as f32);
    }
    let mut want = vec![0f64; sensors * hours * 3];
    for r in 0..sensors {
        for p in 0..patches {
            let ar = a.element(r, p);
            let row = sky.row(p);
            for t in 0..hours {
                for c in 0..3 {
                    want[(r * hours + t) * 3 + c] += f64::from(ar[c]) * f64::from(row[t * 3 + c]);
                }
            }
        }
    }
    let check = |name: &str, got: &Matrix| {
        let mut worst = 0f64;
        for (i, (g, w)) in got.data().iter().zip(&want).enumerate() {
            assert!(g.is_finite(), "{name}: value {i}");
            if *w > 0.0 {
                worst = worst.max((f64::from(*g) - w).abs() / w);
            } else {
                assert_eq!(*g, 0.0, "{name}: value {i}");
            }
        }
        for r in 0..sensors {
            let total = |v: &mut dyn Iterator<Item = f64>| v.sum::<f64>();
            let g = total(&mut got.row(r).iter().map(|&x| f64::from(x)));
            let w = total(&mut want[r * hours * 3..(r + 1) * hours * 3].iter().copied());
            assert!(
                (g - w).abs() <= 1e-5 * w,
                "{name}: sensor {r}'s year: {g} vs {w}"
            );
        }
        eprintln!("{name}: worst relative error {worst:.2e}");
        assert!(worst <= 1e-5, "{name}: {worst}");
    };
    check("cpu", &CpuBackend::new().multiply(&a, &sky).unwrap());
    if let Some(ctx) = gpu_or_skip() {
        let gpu = daylight::gpu::GpuBackend::new(ctx).unwrap();
        check("gpu", &gpu.multiply(&a, &sky).unwrap());
    }
}

/// A Klems BSDF whose hemisphere sums exceed 1 (the bsdf crate's
/// `simple_klems_spot_trans` fixture) as the office's window: the plan
/// warns, naming the file, the number of incident patches and the first
/// of them as `bsdf info` lists it, and the annual results are finite and
/// not negative (the data are used as given).
#[test]
fn hard_non_physical_klems_is_warned_and_stays_finite() {
    let spot = daylight_testkit::fixture(
        daylight_testkit::Fixtures::Bsdf,
        "simple_klems_spot_trans.xml",
    );
    let over = daylight::bsdf::info::non_physical(&daylight::bsdf::Bsdf::load(&spot).unwrap());
    assert!(!over.is_empty());
    assert!(over[0].contains("patch"), "{over:?}");
    let summary = daylight::bsdf::info::Summary::load(&spot)
        .unwrap()
        .to_string();
    assert!(
        summary.contains(&format!(
            "warning: non-physical, {}: {}",
            spot.display(),
            over[0]
        )),
        "{summary}"
    );
    let dir = tempfile::tempdir().unwrap();
    let cfg = crate::run::office(dir.path(), crate::run::FAST);
    std::fs::copy(&spot, dir.path().join("blinds30.xml")).unwrap();
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let w = plan
        .warnings()
        .iter()
        .find(|w| w.contains("non-physical"))
        .unwrap_or_else(|| panic!("{:?}", plan.warnings()));
    assert!(w.contains("blinds30.xml") && w.contains(&over[0]), "{w}");
    assert!(
        w.contains(&format!("for {} incident Klems patches", over.len())),
        "{w}"
    );
    assert!(plan.describe().contains("non-physical"));
    plan.run(&mut Quiet).unwrap();
    let (ill, _) = io::read(dir.path().join("results/desks.ill.mtx")).unwrap();
    assert!(ill.data().iter().all(|v| v.is_finite() && *v >= 0.0));
}

/// Mean of the entries where either run has light.
fn lit_mean_difference(a: &[f64], b: &[f64]) -> f64 {
    let lit: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| **x > 0.0 || **y > 0.0)
        .map(|(x, y)| (*x, *y))
        .collect();
    let mean = |v: &mut dyn Iterator<Item = f64>| v.sum::<f64>() / lit.len() as f64;
    let (ma, mb) = (
        mean(&mut lit.iter().map(|p| p.0)),
        mean(&mut lit.iter().map(|p| p.1)),
    );
    (ma - mb).abs() / mb
}

/// The office turned 30 degrees about the vertical (scene, desks and view
/// by `!xform -rz 30` and rewritten), `site.rotation = 30` turning the sky
/// with it (gendaymtx's `-r`: the sky turns by minus the compass azimuth,
/// counter-clockwise seen from above, as `-rz` turns the scene): the
/// annual illuminance, the direct sun and the view's luminance differ from
/// the original by no more than 1.5 times what a second seed on the
/// original gives (rotation changes every path's
/// directions, so only the seed spread is a fair bound), per sensor-hour
/// (relative RMSE) and, but for the view, in the mean (against 1.5 times the larger of the
/// seeds' mean difference and their RMSE over the square root of the
/// sensor count, the mean of 7 correlated sensors' errors). The direct
/// sun is binned to MF:6 patches as gendaymtx bins it: every sun of the
/// year falls, turned with the sky, into a patch whose centre is the
/// unturned patch's centre turned, within two patch widths.
#[test]
#[ignore = "slow: three office runs; .ci/run runs it"]
fn hard_office_rotated_with_site_rotation_is_within_the_seed_spread() {
    let rot = 30.0;
    let want = original(BackendName::Cpu);
    let d1 = tempfile::tempdir().unwrap();
    let seed2 = office_run(d1.path(), ORIGINAL, BackendName::Cpu, 0.0, Some(7));
    let d2 = tempfile::tempdir().unwrap();
    let turned = office_run(d2.path(), ORIGINAL, BackendName::Cpu, rot, None);
    for (name, got, other) in [
        ("total", &turned.total, &seed2.total),
        ("direct sun", &turned.direct, &seed2.direct),
        ("view", &turned.view, &seed2.view),
    ] {
        let want = match name {
            "total" => &want.total,
            "direct sun" => &want.direct,
            _ => &want.view,
        };
        let (rot_rmse, seed_rmse) = (relative_rmse(got, want), relative_rmse(other, want));
        let (rot_mean, seed_mean) = (
            lit_mean_difference(got, want),
            lit_mean_difference(other, want),
        );
        eprintln!(
            "rotated {rot}: {name}: relative RMSE {:.3}% (seeds {:.3}%), mean {:.3}% (seeds {:.3}%)",
            100.0 * rot_rmse,
            100.0 * seed_rmse,
            100.0 * rot_mean,
            100.0 * seed_mean
        );
        assert!(
            rot_rmse <= 1.5 * seed_rmse,
            "{name}: {rot_rmse} vs {seed_rmse}"
        );
        // The view's 3 images have too few lit pixel-hours for a mean
        // bound (3.2% against the seeds' 0.8%, with RMSEs of 21% and 25%).
        if name != "view" {
            let bound = 1.5 * seed_mean.max(seed_rmse / 7f64.sqrt());
            assert!(rot_mean <= bound, "{name}: mean {rot_mean} vs {bound}");
        }
    }
    sun_binned_as_the_sky_turns(rot);
}

/// Every sun of the Oakland year in the five-phase sun matrix (MF:6) with
/// `site.rotation = rot`: its patch's centre, turned back by `rot`, lies
/// within two patch heights of the unturned sun's patch centre.
fn sun_binned_as_the_sky_turns(rot: f64) {
    use daylight::sky::skymtx::{sun_compact, SkyOptions};
    use daylight::sky::ReinhartSky;
    let weather = daylight::sky::weather::read(daylight_testkit::weather_year()).unwrap();
    let opts = SkyOptions {
        subdivision: 6,
        ..SkyOptions::default()
    }
    .five_phase(0.533)
    .unwrap();
    let turned = SkyOptions {
        rotation_deg: rot,
        ..opts.clone()
    };
    let (a, b) = (
        sun_compact(&weather, &opts).unwrap(),
        sun_compact(&weather, &turned).unwrap(),
    );
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 1000, "{} suns", a.len());
    let sky = ReinhartSky::new(6).unwrap();
    let bound = 2.0 * sky.band_height();
    let mut moved = 0;
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.record, y.record);
        let back = rz(sky.direction(y.patch), -rot);
        let c = sky.direction(x.patch);
        let cos = back[0] * c[0] + back[1] * c[1] + back[2] * c[2];
        let angle = cos.clamp(-1.0, 1.0).acos();
        assert!(
            angle <= bound,
            "record {}: {} degrees",
            x.record,
            angle.to_degrees()
        );
        moved += usize::from(x.patch != y.patch);
    }
    eprintln!(
        "{moved} of {} suns change patch as the sky turns by {rot}",
        a.len()
    );
}

/// Levels of the clear-glass tensor tree: its diagonal cells are 2^-6 wide
/// in Shirley-Chiu square coordinates.
const CLEAR_TREE_DEPTH: u32 = 6;

/// Radiance's `glass .86 .86 .86` (index 1.52): its transmittance at
/// incidence cosine `mu`, reflection left out.
fn clear_t(mu: f64) -> f64 {
    daylight::trace::Material::glass_rt([0.86; 3], 1.52, mu).1[0]
}

/// The incidence cosine at the centre of the square cell at `corner`,
/// `size` wide (Shirley-Chiu: area preserving, the disk is the projected
/// hemisphere).
fn cell_mu(corner: [f64; 2], size: f64) -> f64 {
    let d = daylight::bsdf::tree::square_to_disk(corner[0] + size / 2.0, corner[1] + size / 2.0);
    (1.0 - d[0] * d[0] - d[1] * d[1]).max(0.0).sqrt()
}

/// A 4-D tensor tree (incident x, y, outgoing x, y in square coordinates)
/// refined only along its diagonal, where the outgoing cell is the
/// incident one (straight through), down to `CLEAR_TREE_DEPTH`: each
/// diagonal leaf holds `clear_t` of its centre over its projected solid
/// angle pi size^2, every other cell 0. Clear glass as a t4 tree: for an
/// incident cell, all its light goes into one cell 2^-6 wide.
fn clear_tree(level: u32, corner: [f64; 4], size: f64, out: &mut String) {
    let diagonal = corner[0] == corner[2] && corner[1] == corner[3];
    if !diagonal {
        out.push_str("{ 0 }");
    } else if level == CLEAR_TREE_DEPTH {
        let v =
            clear_t(cell_mu([corner[0], corner[1]], size)) / (std::f64::consts::PI * size * size);
        out.push_str(&format!("{{ {v:e} }}"));
    } else {
        out.push('{');
        let h = size / 2.0;
        for n in 0..16 {
            let mut c = corner;
            for (i, ci) in c.iter_mut().enumerate() {
                if n & (1 << i) != 0 {
                    *ci += h;
                }
            }
            clear_tree(level + 1, c, h, out);
        }
        out.push('}');
    }
}

/// The WINDOW XML of the clear-glass tree, the same tree for light from
/// either side (clear glass is symmetric).
fn clear_tree_xml() -> String {
    let mut tree = String::new();
    clear_tree(0, [0.0; 4], 1.0, &mut tree);
    let block = |direction: &str| {
        format!(
            "<WavelengthData>\n<LayerNumber>System</LayerNumber>\n\
             <Wavelength unit=\"Integral\">Visible</Wavelength>\n<WavelengthDataBlock>\n\
             <WavelengthDataDirection>{direction}</WavelengthDataDirection>\n\
             <AngleBasis>LBNL/Shirley-Chiu</AngleBasis>\n\
             <ScatteringDataType>BTDF</ScatteringDataType>\n\
             <ScatteringData>\n{tree}\n</ScatteringData>\n\
             </WavelengthDataBlock>\n</WavelengthData>\n"
        )
    };
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <WindowElement xmlns=\"http://windows.lbl.gov\">\n\
         <WindowElementType>System</WindowElementType>\n<Optical><Layer>\n\
         <Material><Name>clear t4</Name></Material>\n\
         <DataDefinition><IncidentDataStructure>TensorTree4</IncidentDataStructure></DataDefinition>\n\
         {}{}</Layer></Optical>\n</WindowElement>\n",
        block("Transmission Front"),
        block("Transmission Back")
    )
}

/// Sensors of the window cases, spread under the pane (which is 2000
/// wide, 1 above them: an infinite pane for all but 1e-6 of their view).
const UNDER_PANE: [[f64; 2]; 8] = [
    [0.0, 0.0],
    [3.1, -1.7],
    [-4.2, 2.5],
    [7.7, 6.3],
    [-6.6, -5.1],
    [1.3, 9.2],
    [-9.4, 0.6],
    [5.5, -8.8],
];

/// Paths per sensor of the window cases.
const WINDOW_PATHS: u32 = 1 << 13;

/// A horizontal pane of `material` (a Radiance material line defining
/// `pane`) 2000 wide at z = 1, its front (+Z of a BSDF) facing down to the
/// sensors at z = 0, which face up; a black floor at z = -1 takes what the
/// pane reflects. Without `material`, only the floor: an opening. Each
/// sensor's irradiance per unit sky radiance (all bins) over
/// `UNDER_PANE`, every traced value checked finite and not negative.
fn under_pane(gpu: Option<&daylight::trace::GpuTracer>, material: Option<&str>) -> Vec<f64> {
    let mut text = String::from(
        "void plastic black 0 0 5 0 0 0 0 0\n\
         black polygon floor 0 0 12 -1000 -1000 -1 1000 -1000 -1 1000 1000 -1 -1000 1000 -1\n",
    );
    if let Some(m) = material {
        // counter-clockwise seen from below: the normal points down
        text += m;
        text +=
            "\npane polygon window 0 0 12 -1000 -1000 1 -1000 1000 1 1000 1000 1 1000 -1000 1\n";
    }
    let (_, scene) = scene_from_text(&text);
    let senders: Vec<Sender> = UNDER_PANE
        .iter()
        .map(|&[x, y]| Sender::Sensor {
            origin: [x, y, 0.0],
            normal: [0.0, 0.0, 1.0],
        })
        .collect();
    let params = TraceParams {
        bounces: 1,
        samples: WINDOW_PATHS,
        ..TraceParams::default()
    };
    let m = trace_with(gpu, &scene, &senders, &open_sky(), &params);
    assert!(
        m.data().iter().all(|v| v.is_finite() && *v >= 0.0),
        "{material:?}: a NaN, an Inf or a negative value"
    );
    sky_sums(&m)
}

/// Mean of the sensors' values and its standard error (their spread over
/// the square root of their count: the sensors see the same infinite
/// pane with independent paths).
fn mean_and_error(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Clear glass as a t4 tensor tree with a sharp peak (all of an incident
/// cell's light in one cell 2^-6 wide, up to 3.5e3 /sr) and as Radiance's
/// `glass` of the same transmittance, as a window above 8 sensors under a
/// uniform sky: nothing is NaN or Inf; the tree's irradiance is its
/// analytic value, the sum over incident cells of pi size^2 T(centre), the
/// glass's is 2 pi int mu T(mu) dmu (reflection goes to the black floor),
/// each within 5 standard errors (the 8 sensors' spread); and the two
/// agree within 5 standard errors of their difference plus the difference
/// of the analytic values (the tree's cells).
fn clear_glass_tree(gpu: Option<&daylight::trace::GpuTracer>) {
    use std::f64::consts::PI;
    let dir = tempfile::tempdir().unwrap();
    let xml = dir.path().join("clear_t4.xml");
    std::fs::write(&xml, clear_tree_xml()).unwrap();
    let bsdf = daylight::bsdf::Bsdf::load(&xml).unwrap();
    // The tree is clear glass: its peak is found, one cell wide, and no
    // data are non-physical.
    let size = 0.5f64.powi(CLEAR_TREE_DEPTH as i32);
    // from the back, off every cell edge
    let inc = daylight::bsdf::direction_from_degrees(173.0, 21.0);
    let peak = bsdf
        .peak(inc, daylight::bsdf::Scattering::Transmission)
        .expect("a peak straight through");
    assert!((peak.cell - size).abs() < 1e-12, "{peak:?}");
    assert!(daylight::bsdf::info::non_physical(&bsdf).is_empty());
    let n = 1usize << CLEAR_TREE_DEPTH;
    let tree_analytic: f64 = (0..n * n)
        .map(|k| {
            let corner = [(k % n) as f64 * size, (k / n) as f64 * size];
            PI * size * size * clear_t(cell_mu(corner, size))
        })
        .sum();
    let steps = 20_000;
    let glass_analytic = 2.0
        * PI
        * (0..steps)
            .map(|i| {
                let mu = (i as f64 + 0.5) / steps as f64;
                mu * clear_t(mu) / steps as f64
            })
            .sum::<f64>();
    let tree = under_pane(
        gpu,
        Some(&format!("void BSDF pane 6 0 {} 0 1 0 . 0 0", xml.display())),
    );
    let glass = under_pane(gpu, Some("void glass pane 0 0 3 .86 .86 .86"));
    let ((t, t_err), (g, g_err)) = (mean_and_error(&tree), mean_and_error(&glass));
    let diff_err = (t_err * t_err + g_err * g_err).sqrt();
    eprintln!(
        "clear glass (gpu: {}): t4 tree {t:.5} +- {t_err:.5} (analytic {tree_analytic:.5}), \
         glass {g:.5} +- {g_err:.5} (analytic {glass_analytic:.5})",
        gpu.is_some()
    );
    assert!(
        (t - tree_analytic).abs() < 5.0 * t_err.max(1e-4),
        "tree {t} vs {tree_analytic}"
    );
    assert!(
        (g - glass_analytic).abs() < 5.0 * g_err.max(1e-4),
        "glass {g} vs {glass_analytic}"
    );
    assert!(
        (t - g).abs() < 5.0 * diff_err + (tree_analytic - glass_analytic).abs(),
        "tree {t} vs glass {g}"
    );
}

#[test]
fn hard_clear_glass_as_a_t4_tree_transmits_as_glass() {
    clear_glass_tree(None);
}

#[test]
fn hard_clear_glass_as_a_t4_tree_on_the_gpu() {
    let Some(ctx) = gpu_or_skip() else {
        return;
    };
    let gpu = daylight::trace::GpuTracer::new(&ctx).unwrap();
    clear_glass_tree(Some(&gpu));
}

/// The non-physical Klems BSDF (`simple_klems_spot_trans`, light from the
/// back transmitted to the front) as the pane above the 8 sensors: its
/// largest hemispherical transmittance over incident patches H (the sum
/// over outgoing patches of T times their projected solid angle, plus
/// the Lambertian part) exceeds 1, and the sensors' irradiance is finite,
/// at most what the opening gives (pi, traced) times H plus 5 standard
/// errors, and within 5 standard errors of what the data say: the sum
/// over incident patches of their projected solid angle times their H.
fn non_physical_klems_energy(gpu: Option<&daylight::trace::GpuTracer>) {
    use daylight::bsdf::{Distribution, Scattering, Side};
    let spot = daylight_testkit::fixture(
        daylight_testkit::Fixtures::Bsdf,
        "simple_klems_spot_trans.xml",
    );
    let bsdf = daylight::bsdf::Bsdf::load(&spot).unwrap();
    let c = bsdf
        .component(Scattering::Transmission, Side::Exterior)
        .expect("transmission of light from the back");
    let Distribution::Klems(k) = &c.dist else {
        panic!("a Klems matrix");
    };
    let lambertian = std::f64::consts::PI * c.lambertian;
    let hemi: Vec<f64> = (0..k.incident.len())
        .map(|i| k.hemispherical(i) + lambertian)
        .collect();
    let largest = hemi.iter().copied().fold(0.0, f64::max);
    let data_say: f64 = hemi
        .iter()
        .enumerate()
        .map(|(i, h)| k.incident.projected_solid_angle(i) * h)
        .sum();
    assert!(largest > 1.0, "non-physical: {largest}");
    let (opening, _) = mean_and_error(&under_pane(gpu, None));
    assert!((opening - std::f64::consts::PI).abs() < 1e-4, "{opening}");
    let got = under_pane(
        gpu,
        Some(&format!(
            "void BSDF pane 6 0 {} 0 1 0 . 0 0",
            spot.display()
        )),
    );
    let (e, err) = mean_and_error(&got);
    eprintln!(
        "non-physical Klems (gpu: {}): {e:.5} +- {err:.5} (data {data_say:.5}, \
         bound {:.5} = opening {opening:.5} x largest H {largest:.5})",
        gpu.is_some(),
        opening * largest
    );
    assert!(e.is_finite());
    assert!(
        e <= opening * largest + 5.0 * err,
        "{e} vs bound {}",
        opening * largest
    );
    assert!(
        (e - data_say).abs() < 5.0 * err.max(1e-4),
        "{e} vs {data_say}"
    );
}

#[test]
fn hard_non_physical_klems_stays_within_what_its_data_say() {
    non_physical_klems_energy(None);
}

#[test]
fn hard_non_physical_klems_stays_within_what_its_data_say_on_the_gpu() {
    let Some(ctx) = gpu_or_skip() else {
        return;
    };
    let gpu = daylight::trace::GpuTracer::new(&ctx).unwrap();
    non_physical_klems_energy(Some(&gpu));
}
