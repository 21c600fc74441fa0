//! Analytic cases of contribution tracing: a furnace (E = pi L under a
//! uniform sky), a single lit patch (its projected solid angle), and a
//! closed white room (energy is conserved).

use std::f64::consts::PI;

use daylight_accel::Tessellation;
use daylight_sky::ReinhartSky;
use daylight_testkit::scene_from_text as scene;
use daylight_trace::{CpuTracer, Receivers, Sender, TraceParams, TraceScene};

const UP: Sender = Sender::Sensor {
    origin: [0.0, 0.0, 0.0],
    normal: [0.0, 0.0, 1.0],
};

#[test]
fn uniform_sky_over_an_open_plane_gives_pi() {
    let (_, t) = scene("");
    let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
    let params = TraceParams {
        samples: 4096,
        ..TraceParams::default()
    };
    let dc = CpuTracer.trace(&t, &[UP], &rec, &params);
    // A sky of unit radiance: every sky patch 1, the ground 0.
    let e: f64 = (1..146).map(|p| dc.element(0, p)[1] as f64).sum();
    assert!((e - PI).abs() < 1e-3 * PI, "E = {e}");
    assert_eq!(
        dc.element(0, 0),
        &[0.0, 0.0, 0.0],
        "nothing from below the horizon"
    );
}

#[test]
fn a_lit_patch_gives_its_projected_solid_angle() {
    let (_, t) = scene("");
    let sky = ReinhartSky::new(1).unwrap();
    let rec = Receivers::sky(sky.clone());
    let params = TraceParams {
        samples: 1 << 18,
        ..TraceParams::default()
    };
    let dc = CpuTracer.trace(&t, &[UP], &rec, &params);
    for p in [1, 17, 60, 100, 130, 144, 145] {
        let b = sky.bounds(p);
        let want = (b.azi_hi - b.azi_lo) * (b.alt_hi.sin().powi(2) - b.alt_lo.sin().powi(2)) / 2.0;
        let got = dc.element(0, p)[0] as f64;
        assert!(
            (got - want).abs() < 0.01 * want,
            "patch {p}: {got} vs {want}"
        );
    }
}

#[test]
fn a_closed_white_room_conserves_energy() {
    // Walls of reflectance 1, the ceiling a glow of unit radiance: at
    // equilibrium every surface has radiance 1, so a sensor sees pi.
    let text = "
void plastic white 0 0 5 1 1 1 0 0
void glow ceiling_glow 0 0 4 1 1 1 0
white polygon floor 0 0 12  0 0 0  0 5 0  4 5 0  4 0 0
ceiling_glow polygon ceiling 0 0 12  0 0 3  4 0 3  4 5 3  0 5 3
white polygon w1 0 0 12  0 0 0  0 0 3  0 5 3  0 5 0
white polygon w2 0 0 12  4 0 0  4 5 0  4 5 3  4 0 3
white polygon w3 0 0 12  0 5 0  0 5 3  4 5 3  4 5 0
white polygon w4 0 0 12  0 0 0  4 0 0  4 0 3  0 0 3
";
    let (s, t) = scene(text);
    let glow = s
        .primitives
        .iter()
        .position(|p| p.name == "ceiling_glow")
        .unwrap() as u32;
    let (rec, bin) = Receivers::none().with_surface(glow);
    let params = TraceParams {
        samples: 4000,
        bounces: 10_000,
        ..TraceParams::default()
    };
    let sensors = [
        Sender::Sensor {
            origin: [2.0, 2.5, 0.01],
            normal: [0.0, 0.0, 1.0],
        },
        Sender::Sensor {
            origin: [0.5, 1.0, 1.5],
            normal: [1.0, 0.0, 0.0],
        },
    ];
    let m = CpuTracer.trace(&t, &sensors, &rec, &params);
    for r in 0..2 {
        let e = m.element(r, bin)[0] as f64;
        assert!((e - PI).abs() < 1e-3 * PI, "sensor {r}: E = {e}");
    }
    // With walls of reflectance 0.5 less arrives, and more with more bounces.
    let grey = text.replace("5 1 1 1 0 0", "5 .5 .5 .5 0 0");
    let (s, t) = scene(&grey);
    let glow = s
        .primitives
        .iter()
        .position(|p| p.name == "ceiling_glow")
        .unwrap() as u32;
    let (rec, bin) = Receivers::none().with_surface(glow);
    let e = |ab| {
        CpuTracer
            .trace(
                &t,
                &sensors[..1],
                &rec,
                &TraceParams {
                    samples: 4000,
                    bounces: ab,
                    ..TraceParams::default()
                },
            )
            .element(0, bin)[0]
    };
    let (e1, e2, e8) = (e(1), e(2), e(8));
    assert!(e1 < e2 && e2 < e8 && e8 < PI as f32, "{e1} {e2} {e8}");
}

#[test]
fn the_same_seed_repeats_exactly() {
    let (_, t) = scene("void plastic grey 0 0 5 .5 .5 .5 0 0\ngrey polygon wall 0 0 12  -5 3 0  5 3 0  5 3 5  -5 3 5\n");
    let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
    let p = TraceParams {
        samples: 256,
        bounces: 3,
        ..TraceParams::default()
    };
    let a = CpuTracer.trace(&t, &[UP], &rec, &p);
    let b = CpuTracer.trace(&t, &[UP], &rec, &p);
    assert_eq!(a, b);
    let c = CpuTracer.trace(&t, &[UP], &rec, &TraceParams { seed: 2, ..p });
    assert_ne!(a, c);
}

#[test]
fn tracing_in_pieces_equals_tracing_at_once() {
    let (_, t) = scene("void plastic grey 0 0 5 .5 .5 .5 0 0\ngrey polygon wall 0 0 12  -5 3 0  5 3 0  5 3 5  -5 3 5\n");
    let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
    let p = TraceParams {
        samples: 64,
        bounces: 3,
        ..TraceParams::default()
    };
    let senders: Vec<Sender> = (0..5)
        .map(|i| Sender::Sensor {
            origin: [i as f64, 0.0, 0.0],
            normal: [0.0, 0.0, 1.0],
        })
        .collect();
    let whole = CpuTracer.trace(&t, &senders, &rec, &p);
    let head = CpuTracer.trace_from(&t, 0, &senders[..2], &rec, &p);
    let tail = CpuTracer.trace_from(&t, 2, &senders[2..], &rec, &p);
    assert_eq!(whole.row(1), head.row(1));
    assert_eq!(whole.row(4), tail.row(2));
}

#[test]
fn a_sensor_without_a_direction_gets_a_zero_row() {
    let (_, t) = scene("");
    let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
    let s = Sender::Sensor {
        origin: [0.0; 3],
        normal: [0.0; 3],
    };
    let dc = CpuTracer.trace(&t, &[s], &rec, &TraceParams::default());
    assert!(dc.data().iter().all(|&v| v == 0.0));
}

/// A black roof slab 1 m above an upward sensor, 2 km square (what shows
/// past its edges is a millionth of the sky) and 1 cm thick, as six
/// polygons; `cut` adds text cutting a hole through it with antimatter.
fn roof_with(cut: &str) -> String {
    let (z0, z1) = (1.0, 1.01);
    let face = |name: &str, v: [[f64; 3]; 4]| {
        let coords: Vec<String> = v
            .iter()
            .map(|p| format!("{} {} {}", p[0], p[1], p[2]))
            .collect();
        format!("roof_mat polygon {name} 0 0 12 {}\n", coords.join(" "))
    };
    let (a, b) = (-1000.0, 1000.0);
    let mut s = String::from("void plastic roof_mat 0 0 5 0 0 0 0 0\n");
    s += &face("bottom", [[a, a, z0], [a, b, z0], [b, b, z0], [b, a, z0]]);
    s += &face("top", [[a, a, z1], [b, a, z1], [b, b, z1], [a, b, z1]]);
    s += &face("s", [[a, a, z0], [b, a, z0], [b, a, z1], [a, a, z1]]);
    s += &face("n", [[a, b, z0], [a, b, z1], [b, b, z1], [b, b, z0]]);
    s += &face("w", [[a, a, z0], [a, a, z1], [a, b, z1], [a, b, z0]]);
    s += &face("e", [[b, a, z0], [b, b, z0], [b, b, z1], [b, a, z1]]);
    s + cut
}

#[test]
fn antimatter_cuts_a_hole_that_passes_its_projected_solid_angle() {
    // The hole: a closed cylinder of antimatter (outward normals) from
    // just below the slab to just above it. The first modifier void: the
    // cut's own wall is never shaded.
    let hole = "void antimatter cut 2 void roof_mat 0 0\n\
                cut cylinder side 0 0 7 0 0 0.99 0 0 1.02 0.5\n\
                cut ring below 0 0 8 0 0 0.99 0 0 -1 0 0.5\n\
                cut ring above 0 0 8 0 0 1.02 0 0 1 0 0.5\n";
    let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
    let params = TraceParams {
        samples: 1 << 16,
        ..TraceParams::default()
    };
    let sky_total = |t: &TraceScene| -> f64 {
        let dc = CpuTracer.trace(t, &[UP], &rec, &params);
        (1..146).map(|p| dc.element(0, p)[1] as f64).sum()
    };
    // The top opening limits the beam: E = pi L a^2 / (a^2 + h^2) with
    // h = 1.01, less the inscribed polygon's area (the tessellation's
    // segments at any radius: 71, 0.13%).
    let (a, h) = (0.5f64, 1.01f64);
    let k = Tessellation::default().segments(a) as f64;
    let want = PI * a * a / (a * a + h * h) * (k / (2.0 * PI) * (2.0 * PI / k).sin());
    let (_, cut) = scene(&roof_with(hole));
    let got = sky_total(&cut);
    assert!((got / want - 1.0).abs() < 5e-3, "E = {got}, want {want}");
    // Without the cut the roof is closed; with a cut that names another
    // material it is closed too.
    let (_, closed) = scene(&roof_with(""));
    assert!(sky_total(&closed) < 1e-4);
    let other = hole.replace("void roof_mat", "void other_mat");
    let (_, wrong) = scene(&format!(
        "void plastic other_mat 0 0 5 1 1 1 0 0\n{}",
        roof_with(&other)
    ));
    assert!(sky_total(&wrong) < 1e-4);
}

#[test]
fn a_sun_disk_cut_by_an_edge_gives_the_part_of_the_disk_seen() {
    // An opaque sheet 1 m above an upward sensor covers x < 1 mm: the ray
    // to the zenith sun's centre is blocked, but a chord 1 mm off the
    // centre of the disk (radius tan 0.2665 deg = 4.65 mm there) leaves a
    // segment of it in view: (acos(h) - h sqrt(1 - h^2)) / pi with h =
    // d / R, 36.4% of the disk.
    let (_, t) = scene(
        "void plastic black 0 0 5 0 0 0 0 0\n\
         black polygon sheet 0 0 12 -50 -50 1 0.001 -50 1 0.001 50 1 -50 50 1\n",
    );
    let (_, open) = scene("");
    let zenith = [[0.0, 0.0, 1.0]];
    let full = CpuTracer
        .sun_coefficients_disk(&open, &[UP], &zenith, 1)
        .element(0, 0)[1] as f64;
    assert!(full > 0.0);
    assert_eq!(
        CpuTracer
            .sun_coefficients_disk(&t, &[UP], &zenith, 1)
            .element(0, 0)[1],
        0.0
    );
    let r = (0.533f64 / 2.0).to_radians().tan();
    let h = 0.001 / r;
    let want = ((h).acos() - h * (1.0 - h * h).sqrt()) / PI;
    let got = CpuTracer
        .sun_coefficients_disk(&t, &[UP], &zenith, 1024)
        .element(0, 0)[1] as f64
        / full;
    assert!((got - want).abs() < 0.01, "seen {got:.4}, want {want:.4}");
    // An unobstructed disk sums to the centre's value (cosines within 1e-5).
    let disk = CpuTracer
        .sun_coefficients_disk(&open, &[UP], &zenith, 64)
        .element(0, 0)[1] as f64;
    assert!((disk / full - 1.0).abs() < 1e-5, "{disk} vs {full}");
}
