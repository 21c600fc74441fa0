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
//!   and on a wall facing it.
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
    daylight_testkit::copy_office(dir, Weather::Year);
    let xf = format!(
        "-s {} -t {} {} {}",
        f(m.scale),
        f(m.shift[0]),
        f(m.shift[1]),
        f(m.shift[2])
    );
    std::fs::write(
        dir.join("moved.rad"),
        format!("!xform {xf} office.rad\n!xform {xf} window_blinds_bsdf.rad\n"),
    )
    .unwrap();
    let at = |p: [f64; 3]| [0, 1, 2].map(|k| f(p[k] * m.scale + m.shift[k])).join(" ");
    // Every 20th desk: 7 sensors across the room.
    let pts = std::fs::read_to_string(dir.join("sensors.pts")).unwrap();
    let mut moved = String::new();
    for line in pts.lines().step_by(20) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        moved += &format!("{} {} {} {}\n", at([v[0], v[1], v[2]]), v[3], v[4], v[5]);
    }
    std::fs::write(dir.join("moved.pts"), moved).unwrap();
    let vf = std::fs::read_to_string(dir.join("occupant.vf")).unwrap();
    assert!(vf.contains("-vp 3 4 1.2 "), "{vf}");
    std::fs::write(
        dir.join("moved.vf"),
        vf.replace("-vp 3 4 1.2 ", &format!("-vp {} ", at(EYE))),
    )
    .unwrap();
    let tracer = match tracer {
        BackendName::Gpu => "gpu",
        _ => "cpu",
    };
    let config = format!(
        r#"[site]
weather = "oakland.epw"
ground_reflectance = [0.2, 0.2, 0.2]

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
