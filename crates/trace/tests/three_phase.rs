//! The window matrices (V, D) and sun coefficients against analytic cases,
//! and the three-phase chain V . T . D against paths traced straight
//! through the BSDF window: in a black room the two are the same integral,
//! so they must agree within Monte Carlo noise.

use std::f64::consts::PI;

use daylight_accel::klems;
use daylight_matrix::product::{Backend, CpuBackend};
use daylight_scene::{ParseOptions, Scene};
use daylight_sky::ReinhartSky;
use daylight_testkit::{fixture, office, office_scene, scene_from_text as scene, Fixtures};
use daylight_trace::{
    load_scene, sun_solid_angle, CpuTracer, Receivers, Sender, TraceParams, TraceScene, Window,
    SUN_DIAMETER_DEG,
};

/// The window group of every polygon whose name starts with `prefix`.
fn window(scene: &Scene, prefix: &str) -> Window {
    let polys: Vec<(u32, String, Vec<[f64; 3]>)> = scene
        .primitives
        .iter()
        .enumerate()
        .filter(|(_, p)| p.kind == "polygon" && p.name.starts_with(prefix))
        .map(|(i, p)| (i as u32, p.name.clone(), p.vertices().collect()))
        .collect();
    Window::new(prefix, &polys, [0.0, 0.0, 1.0]).unwrap()
}

/// A 4 x 2 m window in the y = 0 plane facing +Y (the room side).
const WINDOW: &str = "
void glow wglow 0 0 4 1 1 1 0
wglow polygon win 0 0 12  -2 0 0  -2 0 2  2 0 2  2 0 0
";

#[test]
fn a_sensor_facing_a_large_window_sees_each_patch_by_its_projected_solid_angle() {
    // A huge window so that every direction of the sensor's hemisphere
    // reaches it; the sensor faces it from 1 mm.
    let (s, t) = scene(
        "void glow wglow 0 0 4 1 1 1 0
         wglow polygon win 0 0 12  -1e4 0 -1e4  -1e4 0 1e4  1e4 0 1e4  1e4 0 -1e4",
    );
    let w = window(&s, "win");
    assert_eq!(w.frame()[2], [0.0, 1.0, 0.0]);
    let (rec, first) = Receivers::none().with_window(w);
    assert_eq!((first, rec.bins()), (0, 145));
    let sensor = Sender::Sensor {
        origin: [0.0, 0.001, 1.0],
        normal: [0.0, -1.0, 0.0],
    };
    let params = TraceParams {
        samples: 1 << 18,
        ..TraceParams::default()
    };
    let v = CpuTracer.trace(&t, &[sensor], &rec, &params);
    let total: f64 = (0..145).map(|j| v.element(0, j)[0] as f64).sum();
    assert!((total - PI).abs() < 1e-3, "{total}");
    for j in 0..145 {
        let want = klems::patch(j).projected_solid_angle();
        let got = v.element(0, j)[1] as f64;
        assert!(
            (got - want).abs() < 0.03 * want,
            "patch {j}: {got} vs {want}"
        );
    }
}

#[test]
fn a_ray_lands_in_the_patch_of_its_reversed_direction() {
    // Frame of a window facing +Y with up +Z: Z = +Y, Y = +Z, X = Y x Z = -X.
    let (s, t) = scene(WINDOW);
    let (rec, _) = Receivers::none().with_window(window(&s, "win"));
    let params = TraceParams {
        samples: 1,
        ..TraceParams::default()
    };
    for d in [
        [0.3, -1.0, 0.2],
        [-0.5, -0.7, -0.2],
        [0.0, -1.0, 0.0],
        [0.25, -1.0, 0.1],
    ] {
        let ray = Sender::Ray {
            origin: [0.0, 2.0, 1.0],
            dir: d,
        };
        let m = CpuTracer.trace(&t, &[ray], &rec, &params);
        // The outgoing direction o = -d in the window frame.
        let l = [d[0], -d[2], -d[1]];
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        let want = klems::patch_of((l[2] / n).acos(), l[1].atan2(l[0]));
        let got: Vec<usize> = (0..145).filter(|&j| m.element(0, j)[0] > 0.0).collect();
        assert_eq!(got, vec![want], "direction {d:?}");
        assert_eq!(m.element(0, want)[0], 1.0);
    }
    // From behind, the window absorbs.
    let back = Sender::Ray {
        origin: [0.0, -2.0, 1.0],
        dir: [0.0, 1.0, 0.0],
    };
    let m = CpuTracer.trace(&t, &[back], &rec, &params);
    assert!((0..145).all(|j| m.element(0, j)[0] == 0.0));
}

#[test]
fn an_unobstructed_window_sends_every_path_to_the_sky_and_ground() {
    let (s, t) = scene(WINDOW);
    let w = window(&s, "win");
    let sky = ReinhartSky::new(1).unwrap();
    let rec = Receivers::sky(sky.clone());
    let params = TraceParams {
        samples: 1024,
        ..TraceParams::default()
    };
    let d = CpuTracer.trace_window(&t, &w, &rec, &params);
    assert_eq!((d.rows(), d.cols()), (145, 146));
    for i in 0..145 {
        let sum: f64 = (0..146).map(|p| d.element(i, p)[0] as f64).sum();
        assert!((sum - 1.0).abs() < 1e-5, "row {i} sums to {sum}");
    }
    // Patch 0 (normal incidence) looks straight out, south and level:
    // half its paths go slightly down (ground), the rest to the lowest
    // band's patches around azimuth 180 (south).
    let south = sky.patch_of([0.0, -1.0, 0.01]);
    assert!(d.element(0, 0)[0] > 0.4 && d.element(0, 0)[0] < 0.6);
    assert!(d.element(0, south)[0] > 0.3, "{}", d.element(0, south)[0]);
    // Light travelling into the room upward comes from below the
    // horizon: patches whose incident direction points up see ground only.
    for i in 0..145 {
        let p = klems::patch(i);
        let centre_phi = 2.0 * PI * p.k as f64 / p.n as f64;
        // Local +Y is world +Z: phi near +90 degrees means travel upward.
        if p.ring >= 3 && (centre_phi - PI / 2.0).abs() < 0.3 {
            assert!(d.element(i, 0)[0] > 0.99, "patch {i}");
        }
    }
}

#[test]
fn the_sun_on_an_open_plane_and_behind_glass() {
    let omega = sun_solid_angle(SUN_DIAMETER_DEG);
    assert!((omega - 6.8e-5).abs() < 1e-6);
    let suns = [
        [0.0, -0.5f64.cos(), 0.5f64.sin()],
        [0.0, 0.0, 1.0],
        [0.0, 1.0, -0.1],
    ];
    let up = Sender::Sensor {
        origin: [0.0, 0.0, 0.0],
        normal: [0.0, 0.0, 1.0],
    };
    let (_, open) = scene("");
    let c = CpuTracer.sun_coefficients(&open, &[up], &suns);
    assert!((c.element(0, 0)[0] as f64 - 0.5f64.sin() * omega).abs() < 1e-9);
    assert!((c.element(0, 1)[2] as f64 - omega).abs() < 1e-9);
    assert_eq!(
        c.element(0, 2),
        &[0.0; 3],
        "a sun below the sensor's horizon"
    );
    // A glass roof transmits by its Fresnel transmittance at each angle.
    let (_, roofed) = scene(
        "void glass clear 0 0 3 .96 .96 .96
         clear polygon roof 0 0 12  -50 -50 1  50 -50 1  50 50 1  -50 50 1",
    );
    let c = CpuTracer.sun_coefficients(&roofed, &[up], &suns);
    let (_, t) = daylight_trace::Material::glass_rt([0.96; 3], 1.52, 0.5f64.sin());
    let want = 0.5f64.sin() * omega * t[0];
    assert!((c.element(0, 0)[0] as f64 - want).abs() < 1e-6 * want);
    // An opaque roof blocks; a view ray sees the lit floor by rho / pi.
    let (_, shaded) = scene(
        "void plastic grey 0 0 5 .5 .4 .3 0 0
         grey polygon roof 0 0 12  -50 -50 1  50 -50 1  50 50 1  -50 50 1
         grey polygon floor 0 0 12  -50 -50 -1  50 -50 -1  50 50 -1  -50 50 -1",
    );
    let c = CpuTracer.sun_coefficients(&shaded, &[up], &suns);
    assert_eq!(c.element(0, 1), &[0.0; 3]);
    let (_, floor) = scene(
        "void plastic grey 0 0 5 .5 .4 .3 0 0
         grey polygon floor 0 0 12  -50 -50 -1  50 -50 -1  50 50 -1  -50 50 -1",
    );
    let eye = Sender::Ray {
        origin: [0.0, 0.0, 0.0],
        dir: [0.3, 0.2, -1.0],
    };
    let c = CpuTracer.sun_coefficients(&floor, &[eye], &suns);
    assert!((c.element(0, 1)[0] as f64 - 0.5 / PI * omega).abs() < 1e-9);
    assert!((c.element(0, 1)[2] as f64 - 0.3 / PI * omega).abs() < 1e-9);
}

/// The office of scenes/office with its blinds as a Klems BSDF and every
/// reflecting surface black: light reaches a sensor only straight through
/// the window's BSDF from the sky.
#[test]
fn black_room_three_phase_equals_tracing_through_the_bsdf() {
    let dir = office();
    let (s, t) = office_scene(&["materials.mat", "room.rad", "window_blinds_bsdf.rad"]);
    let w = window(&s, "window_bsdf");
    let sensors: Vec<Sender> = [[1.0, 1.0], [3.0, 2.0], [5.0, 4.0], [2.0, 6.0]]
        .iter()
        .map(|&[x, y]| Sender::Sensor {
            origin: [x, y, 0.8],
            normal: [0.0, 0.0, 1.0],
        })
        .collect();
    let black = TraceParams {
        bounces: 1,
        samples: 1 << 18,
        black: true,
        ..TraceParams::default()
    };
    let sky = ReinhartSky::new(1).unwrap();
    let dc = CpuTracer.trace(&t, &sensors, &Receivers::sky(sky.clone()), &black);
    let (rec_v, _) = Receivers::none().with_window(w.clone());
    let v = CpuTracer.trace(&t, &sensors, &rec_v, &black);
    let d = CpuTracer.trace_window(
        &t,
        &w,
        &Receivers::sky(sky),
        &TraceParams {
            samples: 1024,
            ..black
        },
    );
    let tm = daylight_bsdf::klems_transmission_matrix(dir.join("blinds30.xml")).unwrap();
    let cpu = CpuBackend::default();
    let vtd = cpu.multiply(&v, &cpu.multiply(&tm, &d).unwrap()).unwrap();
    // Compare the sensors' illuminance under a uniform sky (all patches 1,
    // ground 0) and under one band of low southern patches. Paths traced
    // through the blinds' BSDF are noisy (up to 9% per sensor at 2^18
    // paths); the four sensors together are within 3% (observed up to
    // 1.7%). The eastern sky tells the window frame's handedness: its
    // mirror image (rfluxmtx's h=-kf on this polygon) puts that light on
    // the wrong side of the room, 30% off at sensor 0.
    let east = ReinhartSky::new(1).unwrap();
    let east_half: Vec<f64> = (0..146)
        .map(|p| (p > 0 && p < 145 && east.direction(p)[0] > 0.2) as u8 as f64)
        .collect();
    // Each sky: the radiance of every bin (ground first).
    let skies: [(&str, Vec<f64>); 3] = [
        ("uniform", (0..146).map(|p| (p > 0) as u8 as f64).collect()),
        (
            "low south",
            (0..146)
                .map(|p| (10..=20).contains(&p) as u8 as f64)
                .collect(),
        ),
        ("east half", east_half),
    ];
    for (name, sky_of) in skies {
        let e = |m: &daylight_matrix::Matrix, r: usize| -> f64 {
            (0..146)
                .map(|p| m.element(r, p)[1] as f64 * sky_of[p])
                .sum()
        };
        let (mut ta, mut tb) = (0.0, 0.0);
        for r in 0..sensors.len() {
            let (a, b) = (e(&dc, r), e(&vtd, r));
            assert!(a > 0.0, "{name} sensor {r}: nothing through the window");
            assert!(
                (a - b).abs() < 0.12 * a.max(b),
                "{name} sensor {r}: traced {a:.5} vs V.T.D {b:.5}"
            );
            ta += a;
            tb += b;
        }
        assert!(
            (ta - tb).abs() < 0.03 * ta,
            "{name}: traced {ta:.5} vs V.T.D {tb:.5}"
        );
    }
}

/// Office sensors and suns for the per-patch sun tests: the south window
/// with its blinds (or `window_file` instead), and the occupant's desk.
fn office_sun_case(window_file: &str) -> (Scene, TraceScene, Vec<Sender>, Vec<[f64; 3]>) {
    let (s, t) = office_scene(&["materials.mat", "room.rad", window_file]);
    let sensors: Vec<Sender> = [[1.0, 1.0], [3.0, 2.0], [5.0, 4.0]]
        .iter()
        .map(|&[x, y]| Sender::Sensor {
            origin: [x, y, 0.8],
            normal: [0.0, 0.0, 1.0],
        })
        .chain([Sender::Ray {
            origin: [3.0, 5.0, 1.2],
            dir: [0.0, -1.0, -0.1],
        }])
        .collect();
    // Southern suns from low to high, east to west, and one behind.
    let suns: Vec<[f64; 3]> = [
        (10.0, -40.0),
        (30.0, 0.0),
        (45.0, 20.0),
        (60.0, 50.0),
        (20.0, 180.0),
    ]
    .iter()
    .map(|&(alt, az): &(f64, f64)| {
        let (a, z) = (alt.to_radians(), az.to_radians());
        [a.cos() * z.sin(), -a.cos() * z.cos(), a.sin()]
    })
    .collect();
    (s, t, sensors, suns)
}

/// Cds of the office case resolved with `bsdf`, from per-patch coefficients
/// traced at `samples` per sensor with `seed`.
fn resolved(
    t: &TraceScene,
    w: &Window,
    sensors: &[Sender],
    suns: &[[f64; 3]],
    bsdf: &daylight_bsdf::Bsdf,
    samples: u32,
    seed: u64,
) -> daylight_matrix::Matrix {
    let p = TraceParams {
        samples,
        seed,
        ..TraceParams::default()
    };
    CpuTracer
        .sun_coefficients_by_patch(t, sensors, suns, &p, std::slice::from_ref(w))
        .resolve(std::slice::from_ref(w), &[bsdf], suns)
}

/// Relative RMS difference of the sensors' (first three senders) green
/// channel of `a` from the mean of `refs`.
fn rel_rms(a: &daylight_matrix::Matrix, refs: &[daylight_matrix::Matrix], suns: usize) -> f64 {
    let (mut e, mut d) = (0.0, 0.0);
    for i in 0..3 {
        for j in 0..suns {
            let r = refs.iter().map(|m| m.element(i, j)[1] as f64).sum::<f64>() / refs.len() as f64;
            e += (a.element(i, j)[1] as f64 - r).powi(2);
            d += r * r;
        }
    }
    (e / d).sqrt()
}

#[test]
fn sun_coefficients_kept_per_patch_agree_with_tracing_through_the_klems_bsdf() {
    let (s, t, sensors, suns) = office_sun_case("window_blinds_bsdf.rad");
    let w = window(&s, "window_bsdf");
    let dir = office();
    let blinds = daylight_bsdf::Bsdf::load(dir.join("blinds30.xml")).unwrap();
    let p = TraceParams {
        samples: 2048,
        ..TraceParams::default()
    };
    let split =
        CpuTracer.sun_coefficients_by_patch(&t, &sensors, &suns, &p, std::slice::from_ref(&w));
    assert_eq!(split.senders(), sensors.len());
    // Through a file and back unchanged.
    let back = daylight_trace::WindowSunCoefficients::from_matrix(&split.to_matrix()).unwrap();
    assert_eq!(back, split);
    // Per-patch coefficients at 8 x 8192 samples against hemisphere paths
    // traced through the BSDF at 8 x 8192: the same integral (measured
    // 3.4% apart, the hemisphere side's noise).
    let by_patch: Vec<_> = (100..108)
        .map(|seed| resolved(&t, &w, &sensors, &suns, &blinds, 8192, seed))
        .collect();
    let through: Vec<_> = (200..208)
        .map(|seed| {
            let q = TraceParams {
                samples: 8192,
                seed,
                ..TraceParams::default()
            };
            CpuTracer.sun_coefficients_through(&t, &sensors, &suns, &q)
        })
        .collect();
    let mut pooled = through[0].clone();
    for (k, v) in pooled.data_mut().iter_mut().enumerate() {
        *v = through.iter().map(|m| m.data()[k]).sum::<f32>() / through.len() as f32;
    }
    let e = rel_rms(&pooled, &by_patch, suns.len());
    assert!(e < 0.08, "through vs per patch: relative RMS {e:.4}");
    // The view ray sees one direction: the same value either way (for a
    // Klems BSDF, f is constant over the patch), and the sun behind the
    // building lights nothing.
    let one = resolved(&t, &w, &sensors, &suns, &blinds, 2048, 1);
    let ray = sensors.len() - 1;
    for c in 0..suns.len() {
        let (a, b) = (through[0].element(ray, c)[1], one.element(ray, c)[1]);
        assert!(
            (a - b).abs() <= 1e-5 * a.abs().max(1e-12),
            "view ray, sun {c}: {a:e} vs {b:e}"
        );
    }
    for r in 0..sensors.len() {
        assert_eq!(one.element(r, 4), &[0.0; 3], "sender {r}");
    }
    assert!((0..3).all(|r| one.element(r, 0)[1] > 0.0));
}

#[test]
fn sampling_each_window_patch_beats_sampling_the_hemisphere() {
    // The blinds send a low sun's light into a few Klems patches: a
    // sensor's cosine-weighted samples find them by chance, its per-patch
    // samples cover each patch's cone. At 2048 samples per sensor the
    // per-patch error is measured 8x smaller (1.7% against 13.4%).
    let (s, t, sensors, suns) = office_sun_case("window_blinds_bsdf.rad");
    let w = window(&s, "window_bsdf");
    let dir = office();
    let blinds = daylight_bsdf::Bsdf::load(dir.join("blinds30.xml")).unwrap();
    let reference: Vec<_> = (100..108)
        .map(|seed| resolved(&t, &w, &sensors, &suns, &blinds, 8192, seed))
        .collect();
    let p = TraceParams {
        samples: 2048,
        ..TraceParams::default()
    };
    let hemisphere = rel_rms(
        &CpuTracer.sun_coefficients_through(&t, &sensors, &suns, &p),
        &reference,
        suns.len(),
    );
    let patches = rel_rms(
        &resolved(&t, &w, &sensors, &suns, &blinds, 2048, 1),
        &reference,
        suns.len(),
    );
    assert!(
        patches < 0.35 * hemisphere && patches < 0.05,
        "per patch {patches:.4}, hemisphere {hemisphere:.4}"
    );
}

#[test]
fn per_patch_sun_coefficients_take_another_bsdf_without_tracing_again() {
    // Traced once through the blinds' window, resolved with a clear Klems
    // BSDF: the window's own material never enters, so this is what the
    // scene with the clear BSDF as its window material gives, and the
    // direct sun changes with the BSDF.
    let (s, t, sensors, suns) = office_sun_case("window_blinds_bsdf.rad");
    let w = window(&s, "window_bsdf");
    let clear_xml = fixture(Fixtures::Bsdf, "simple_klems_through_trans.xml");
    let clear = daylight_bsdf::Bsdf::load(&clear_xml).unwrap();
    let swapped_cds = resolved(&t, &w, &sensors, &suns, &clear, 2048, 1);
    let dir = office();
    let text = std::fs::read_to_string(dir.join("window_blinds_bsdf.rad"))
        .unwrap()
        .replace("blinds30.xml", clear_xml.to_str().unwrap());
    let tmp = tempfile::tempdir().unwrap();
    let swapped = tmp.path().join("window.rad");
    std::fs::write(&swapped, text).unwrap();
    let files = [dir.join("materials.mat"), dir.join("room.rad"), swapped];
    let (s2, t2) = load_scene(&files, &ParseOptions::default()).unwrap();
    let want = resolved(
        &t2,
        &window(&s2, "window_bsdf"),
        &sensors,
        &suns,
        &clear,
        2048,
        1,
    );
    assert_eq!(want.data(), swapped_cds.data());
    let blinds = daylight_bsdf::Bsdf::load(dir.join("blinds30.xml")).unwrap();
    let with_blinds = resolved(&t, &w, &sensors, &suns, &blinds, 2048, 1);
    let total = |m: &daylight_matrix::Matrix| m.data().iter().map(|&v| v as f64).sum::<f64>();
    assert!(
        total(&swapped_cds) > 1.5 * total(&with_blinds),
        "clear {} vs blinds {}",
        total(&swapped_cds),
        total(&with_blinds)
    );
}
