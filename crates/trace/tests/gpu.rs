//! The GPU tracer (shaders/trace_paths.wgsl) against the analytic cases and
//! against the CPU reference. The analytic bodies run on every backend;
//! without an adapter the GPU runs skip with a message (CI sets
//! DAYLIGHT_REQUIRE_GPU=1 and runs them on lavapipe).
//!
//! Agreement test: each backend traces R = 16 independent replicates
//! (different seeds). For every sender alone and all senders pooled, and
//! every group of bins (the total, the ground, four altitude groups of sky
//! patches, each surface bin), the replicate means may differ by at most
//! K = 6 standard errors, the standard error estimated from the spread of
//! the replicates on both sides (Welch: sqrt(s_cpu^2 / R + s_gpu^2 / R)).
//! A true agreement exceeds that in about 1 comparison in 40,000 (Student
//! t, 15 degrees of freedom, the heavier of the two sides), so a few
//! hundred comparisons per test stay green on any driver, whose rounding
//! changes the paths. The power is checked too: the same GPU numbers 5%
//! too bright or too dark fail (`the_agreement_test_detects_a_bias`; they
//! reach about 12 standard errors on the pooled total).

use std::f64::consts::PI;
use std::path::Path;

use daylight_accel::klems;
use daylight_matrix::Matrix;
use daylight_sky::ReinhartSky;
use daylight_testkit::Fixtures::Bsdf;
use daylight_testkit::{demo_room_scene, fixture, office_scene, scene_from_text as scene};
use daylight_trace::{
    window_of_material, CpuTracer, GpuTracer, Receivers, Sender, TraceBackend, TraceParams,
    TraceScene, Window,
};

fn gpu() -> Option<GpuTracer> {
    daylight_testkit::gpu_or_skip().map(|ctx| GpuTracer::new(&ctx).expect("kernel compiles"))
}

/// The CPU, and the GPU when an adapter exists.
fn backends() -> Vec<Box<dyn TraceBackend>> {
    let mut v: Vec<Box<dyn TraceBackend>> = vec![Box::new(CpuTracer)];
    if let Some(g) = gpu() {
        v.push(Box::new(g));
    }
    v
}

const UP: Sender = Sender::Sensor {
    origin: [0.0, 0.0, 0.0],
    normal: [0.0, 0.0, 1.0],
};

#[test]
fn uniform_sky_over_an_open_plane_gives_pi_on_every_backend() {
    let (_, t) = scene("");
    for n in [1, 2, 6] {
        let rec = Receivers::sky(ReinhartSky::new(n).unwrap());
        let params = TraceParams {
            samples: 4096,
            ..TraceParams::default()
        };
        for b in backends() {
            let dc = b.trace(&t, &[UP], &rec, &params).unwrap();
            // Every path escapes with the same weight pi / n: the total
            // has no Monte Carlo variance, only rounding.
            let e: f64 = (1..rec.bins()).map(|p| dc.element(0, p)[1] as f64).sum();
            assert!((e - PI).abs() < 1e-4 * PI, "{} MF:{n}: E = {e}", b.name());
            assert_eq!(
                dc.element(0, 0),
                &[0.0; 3],
                "{}: nothing from below",
                b.name()
            );
        }
    }
}

#[test]
fn a_lit_patch_gives_its_projected_solid_angle_on_every_backend() {
    let (_, t) = scene("");
    let sky = ReinhartSky::new(1).unwrap();
    let rec = Receivers::sky(sky.clone());
    let n = 1u32 << 15;
    let params = TraceParams {
        samples: n,
        ..TraceParams::default()
    };
    for b in backends() {
        let dc = b.trace(&t, &[UP], &rec, &params).unwrap();
        for p in [1, 17, 60, 100, 130, 144, 145] {
            let bd = sky.bounds(p);
            let want =
                (bd.azi_hi - bd.azi_lo) * (bd.alt_hi.sin().powi(2) - bd.alt_lo.sin().powi(2)) / 2.0;
            // A path lands in the patch with probability q = want / pi;
            // the estimate pi * hits / n has at most the binomial standard
            // error pi sqrt(q (1 - q) / n) (stratification only lowers it).
            let q = want / PI;
            let se = PI * (q * (1.0 - q) / n as f64).sqrt();
            let got = dc.element(0, p)[0] as f64;
            assert!(
                (got - want).abs() < 5.0 * se,
                "{} patch {p}: {got} vs {want} (se {se})",
                b.name()
            );
        }
    }
}

#[test]
fn a_closed_white_room_conserves_energy_on_every_backend() {
    // Walls of reflectance 1, the ceiling a glow receiver: every path ends
    // on the ceiling with its unit weight, so a sensor gets pi exactly
    // (up to rounding), whatever the sample count.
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
    for b in backends() {
        let (s, t) = scene(text);
        let glow = s
            .primitives
            .iter()
            .position(|p| p.name == "ceiling_glow")
            .unwrap() as u32;
        let (rec, bin) = Receivers::none().with_surface(glow);
        let p = TraceParams {
            samples: 2000,
            bounces: 10_000,
            ..TraceParams::default()
        };
        let m = b.trace(&t, &sensors, &rec, &p).unwrap();
        for r in 0..2 {
            let e = m.element(r, bin)[0] as f64;
            assert!(
                (e - PI).abs() < 1e-3 * PI,
                "{} sensor {r}: E = {e}",
                b.name()
            );
        }
        // Grey walls: less arrives, and more with more bounces.
        let (s, t) = scene(&text.replace("5 1 1 1 0 0", "5 .5 .5 .5 0 0"));
        let glow = s
            .primitives
            .iter()
            .position(|p| p.name == "ceiling_glow")
            .unwrap() as u32;
        let (rec, bin) = Receivers::none().with_surface(glow);
        let e = |ab| {
            b.trace(&t, &sensors[..1], &rec, &TraceParams { bounces: ab, ..p })
                .unwrap()
                .element(0, bin)[0]
        };
        let (e1, e2, e8) = (e(1), e(2), e(8));
        assert!(
            e1 < e2 && e2 < e8 && e8 < PI as f32,
            "{}: {e1} {e2} {e8}",
            b.name()
        );
    }
}

#[test]
fn gpu_sky_bins_are_the_reinhart_patches_for_every_subdivision() {
    let Some(g) = gpu() else {
        return;
    };
    // Radiance rays in an empty scene: each row is 1 in the bin its
    // direction escapes to, and 0 elsewhere.
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut u = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    // One row of up to 5186 bins per ray: a few hundred keep it quick.
    const RAYS: usize = 500;
    let dirs: Vec<[f64; 3]> = (0..RAYS)
        .map(|_| {
            let z = 2.0 * u() - 1.0;
            let phi = 2.0 * PI * u();
            let r = (1.0 - z * z).sqrt();
            [r * phi.cos(), r * phi.sin(), z]
        })
        .collect();
    let senders: Vec<Sender> = dirs
        .iter()
        .map(|&dir| Sender::Ray {
            origin: [0.0; 3],
            dir,
        })
        .collect();
    let (_, t) = scene("");
    for n in 1..=6 {
        let sky = ReinhartSky::new(n).unwrap();
        let rec = Receivers::sky(sky.clone());
        let p = TraceParams {
            samples: 1,
            ..TraceParams::default()
        };
        let m = g.trace_from(&t, 0, &senders, &rec, &p).unwrap();
        let mut off = 0;
        for (r, d) in dirs.iter().enumerate() {
            let lit: Vec<usize> = (0..rec.bins())
                .filter(|&b| m.element(r, b)[0] != 0.0)
                .collect();
            assert_eq!(lit.len(), 1, "MF:{n} ray {r}: bins {lit:?}");
            assert_eq!(m.element(r, lit[0]), &[1.0; 3]);
            if lit[0] != sky.patch_of(*d) {
                off += 1;
            }
        }
        // The shader decides edges against f64 boundaries, so f32 may
        // differ only within about 1e-7 of an edge: no random direction
        // of these comes that close.
        assert_eq!(off, 0, "MF:{n}: {off} of {RAYS} rays in another bin");
    }
}

/// Replicate runs of one backend: R matrices with seeds `seed0 ..`.
fn replicates(
    b: &dyn TraceBackend,
    t: &TraceScene,
    senders: &[Sender],
    rec: &Receivers,
    params: &TraceParams,
    seed0: u64,
) -> Vec<Matrix> {
    (0..R as u64)
        .map(|i| {
            b.trace(
                t,
                senders,
                rec,
                &TraceParams {
                    seed: seed0 + i,
                    ..*params
                },
            )
            .unwrap()
        })
        .collect()
}

const R: usize = 16;
const K: f64 = 6.0;

/// Groups of bins compared, by name: all, the ground, four altitude
/// groups of sky patches, each surface bin.
fn groups(rec: &Receivers, sky: Option<&ReinhartSky>) -> Vec<(String, Vec<usize>)> {
    let mut g = vec![("all".to_string(), (0..rec.bins()).collect())];
    let mut sky_bins = 0;
    if let Some(s) = sky {
        sky_bins = s.len();
        g.push(("ground".into(), vec![0]));
        // Four altitude groups of bands (the zenith cap is the last band).
        let bands = s.band_count();
        for q in 0..4 {
            let (lo, hi) = (bands * q / 4, bands * (q + 1) / 4);
            let bins: Vec<usize> = (lo..hi).flat_map(|b| s.band(b)).collect();
            g.push((format!("bands {lo}..{hi}"), bins));
        }
    }
    for b in sky_bins..rec.bins() {
        g.push((format!("surface bin {b}"), vec![b]));
    }
    g
}

/// Mean and variance over replicates of one group's sum over `rows` and
/// `bins`, channel `c`.
fn stats(reps: &[Matrix], rows: &[usize], bins: &[usize], c: usize) -> (f64, f64) {
    let xs: Vec<f64> = reps
        .iter()
        .map(|m| {
            rows.iter()
                .flat_map(|&r| bins.iter().map(move |&b| m.element(r, b)[c] as f64))
                .sum()
        })
        .collect();
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (xs.len() - 1) as f64;
    (mean, var)
}

/// The worst |difference| / standard error over senders, groups and
/// channels, with its description; `scale` multiplies the GPU side (1 for
/// the real test).
fn worst_z(
    a: &[Matrix],
    b: &[Matrix],
    groups: &[(String, Vec<usize>)],
    scale: f64,
) -> (f64, String) {
    let mut worst = (0.0, String::new());
    // Every sender alone, and all senders pooled (the most sensitive to a
    // bias common to all).
    let mut row_sets: Vec<(String, Vec<usize>)> = (0..a[0].rows())
        .map(|r| (format!("sender {r}"), vec![r]))
        .collect();
    row_sets.push(("all senders".into(), (0..a[0].rows()).collect()));
    for (who, rows) in &row_sets {
        for (name, bins) in groups {
            for c in 0..3 {
                let (ma, va) = stats(a, rows, bins, c);
                let (mb, vb) = stats(b, rows, bins, c);
                let mb = mb * scale;
                let vb = vb * scale * scale;
                // A group with no variance (a pixel that sees one mirror,
                // a group no path reaches) still differs by f32 rounding:
                // the error floor is 1e-6 relative.
                let se = ((va + vb) / R as f64)
                    .sqrt()
                    .max(1e-6 * ma.abs().max(mb.abs()));
                let d = (ma - mb).abs();
                let z = if se > 0.0 { d / se } else { 0.0 };
                if z > worst.0 {
                    worst = (
                        z,
                        format!("{who} {name} channel {c}: cpu {ma} gpu {mb} se {se}"),
                    );
                }
            }
        }
    }
    worst
}

/// Runs the agreement test: CPU and GPU replicates within K standard errors.
fn agree(
    t: &TraceScene,
    senders: &[Sender],
    rec: &Receivers,
    groups: &[(String, Vec<usize>)],
    p: &TraceParams,
) {
    let Some(g) = gpu() else {
        return;
    };
    let cpu = replicates(&CpuTracer, t, senders, rec, p, 1);
    let gpu = replicates(&g, t, senders, rec, p, 1001);
    let (z, what) = worst_z(&cpu, &gpu, groups, 1.0);
    eprintln!("worst: {z:.2} standard errors ({what})");
    assert!(
        z < K,
        "GPU and CPU disagree by {z:.1} standard errors: {what}"
    );
    // Not vacuous: something reached the receivers.
    let total: f64 = cpu[0].data().iter().map(|&v| v as f64).sum();
    assert!(total > 0.0, "nothing reached the receivers");
}

#[test]
fn gpu_and_cpu_agree_on_a_dc_of_the_demo_room() {
    let (_, t, senders) = demo_room_scene();
    let sky = ReinhartSky::new(1).unwrap();
    let rec = Receivers::sky(sky.clone());
    let p = TraceParams {
        bounces: 2,
        samples: 1536,
        ..TraceParams::default()
    };
    agree(&t, &senders, &rec, &groups(&rec, Some(&sky)), &p);
}

#[test]
fn gpu_and_cpu_agree_with_the_black_override() {
    let (_, t, senders) = demo_room_scene();
    let sky = ReinhartSky::new(2).unwrap();
    let rec = Receivers::sky(sky.clone());
    let p = TraceParams {
        bounces: 2,
        samples: 1536,
        black: true,
        ..TraceParams::default()
    };
    agree(&t, &senders, &rec, &groups(&rec, Some(&sky)), &p);
}

/// A room with every material the tracer has, a glow receiver and a
/// window; radiance rays (view pixels) and sensors look around it.
const ALL_MATERIALS: &str = "
void plastic rough_white 0 0 5 .7 .7 .7 .05 .1
void metal brushed 0 0 5 .8 .6 .4 .9 .05
void trans blind 0 0 7 .8 .8 .8 .02 0 .4 .3
void glass pane 0 0 3 .96 .96 .96
void mirror silver 0 0 3 .9 .9 .9
void glow lamp 0 0 4 1 1 1 0
void light bulb 0 0 3 5 5 5
void illum ghost 0 0 3 1 1 1
rough_white polygon floor 0 0 12  0 0 0  0 4 0  4 4 0  4 0 0
lamp polygon ceiling 0 0 12  0 0 3  4 0 3  4 4 3  0 4 3
brushed polygon west 0 0 12  0 0 0  0 0 3  0 4 3  0 4 0
silver polygon north 0 0 12  0 4 0  0 4 3  4 4 3  4 4 0
blind polygon east_low 0 0 12  4 0 0  4 4 0  4 4 1.5  4 0 1.5
pane polygon east_high 0 0 12  4 0 1.5  4 4 1.5  4 4 3  4 0 3
rough_white polygon south 0 0 12  0 0 0  4 0 0  4 0 3  0 0 3
ghost polygon veil 0 0 12  1 1 .5  3 1 .5  3 3 .5  1 3 .5
bulb sphere lamp_ball 0 0 4  2 2 2.5 .2
";

#[test]
fn gpu_and_cpu_agree_for_every_material_with_rays_and_a_surface_receiver() {
    let (s, t) = scene(ALL_MATERIALS);
    let lamp = s.primitives.iter().position(|p| p.name == "lamp").unwrap() as u32;
    let sky = ReinhartSky::new(1).unwrap();
    let (rec, _) = Receivers::sky(sky.clone()).with_surface(lamp);
    let senders = [
        Sender::Ray {
            origin: [1.0, 1.0, 1.0],
            dir: [1.0, 0.2, 0.3],
        },
        Sender::Ray {
            origin: [2.0, 3.0, 1.5],
            dir: [0.0, 1.0, 0.0],
        },
        Sender::Ray {
            origin: [2.0, 2.0, 1.2],
            dir: [-1.0, 0.0, -0.2],
        },
        Sender::Sensor {
            origin: [2.0, 2.0, 0.8],
            normal: [1.0, 0.0, 0.0],
        },
        Sender::Sensor {
            origin: [1.0, 2.0, 0.01],
            normal: [0.0, 0.0, 1.0],
        },
    ];
    let p = TraceParams {
        bounces: 3,
        samples: 256,
        ..TraceParams::default()
    };
    agree(&t, &senders, &rec, &groups(&rec, Some(&sky)), &p);
}

/// A fan of view rays from the middle of the all-materials room, as the
/// pixels of a small picture.
fn pixels(count: usize) -> Vec<Sender> {
    (0..count)
        .map(|i| {
            let a = i as f64 * 2.399_963; // golden angle: spread around
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).sqrt();
            Sender::Ray {
                origin: [2.0, 2.0, 1.4],
                dir: [r * a.cos(), r * a.sin(), z],
            }
        })
        .collect()
}

#[test]
fn gpu_and_cpu_agree_for_view_pixels_with_few_paths_each() {
    let (s, t) = scene(ALL_MATERIALS);
    let lamp = s.primitives.iter().position(|p| p.name == "lamp").unwrap() as u32;
    let sky = ReinhartSky::new(1).unwrap();
    let (rec, _) = Receivers::sky(sky.clone()).with_surface(lamp);
    // rfluxmtx-like: 4 paths per pixel, 21 pixels share a workgroup.
    let p = TraceParams {
        bounces: 3,
        samples: 3,
        ..TraceParams::default()
    };
    agree(&t, &pixels(90), &rec, &groups(&rec, Some(&sky)), &p);
}

#[test]
fn pixels_sharing_a_workgroup_give_the_bits_they_give_alone() {
    let Some(g) = gpu() else {
        return;
    };
    let (s, t) = scene(ALL_MATERIALS);
    let lamp = s.primitives.iter().position(|p| p.name == "lamp").unwrap() as u32;
    let (rec, _) = Receivers::sky(ReinhartSky::new(1).unwrap()).with_surface(lamp);
    let p = TraceParams {
        bounces: 3,
        samples: 3,
        ..TraceParams::default()
    };
    let px = pixels(100);
    let (all, st) = g.trace_counted(&t, 0, &px, &rec, &p).unwrap();
    assert_eq!(st.paths, 300);
    // Other packings: from pixel 7 on (the groups of 21 shift), and one
    // workgroup per dispatch with a budget of 3 rows.
    let tail = g.trace_from(&t, 7, &px[7..], &rec, &p).unwrap();
    for r in 7..100 {
        assert_eq!(all.row(r), tail.row(r - 7), "pixel {r}");
    }
    let small = GpuTracer::new(&daylight_testkit::gpu_or_skip().unwrap())
        .unwrap()
        .with_limits((3 * rec.bins() * 3 * 4 * 2 + 4) as u64, 1);
    let (chunked, st) = small.trace_counted(&t, 0, &px, &rec, &p).unwrap();
    assert_eq!(all.data(), chunked.data());
    assert_eq!(
        st.dispatches, 34,
        "3 pixels per workgroup, one per dispatch"
    );
}

#[test]
fn the_agreement_test_detects_a_bias() {
    let Some(g) = gpu() else {
        return;
    };
    let (_, t, senders) = demo_room_scene();
    let sky = ReinhartSky::new(1).unwrap();
    let rec = Receivers::sky(sky.clone());
    let p = TraceParams {
        bounces: 2,
        samples: 1536,
        ..TraceParams::default()
    };
    let cpu = replicates(&CpuTracer, &t, &senders, &rec, &p, 1);
    let gpu = replicates(&g, &t, &senders, &rec, &p, 1001);
    // The same GPU numbers 5% too bright or too dark are caught.
    for f in [0.95, 1.05] {
        let (z, what) = worst_z(&cpu, &gpu, &groups(&rec, Some(&sky)), f);
        assert!(z >= K, "a bias x{f} passed: worst {z:.1} ({what})");
    }
}

#[test]
fn a_seed_repeats_exactly_and_chunking_does_not_change_the_result() {
    let Some(g) = gpu() else {
        return;
    };
    let (_, t, senders) = demo_room_scene();
    let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
    let p = TraceParams {
        bounces: 2,
        samples: 2000,
        ..TraceParams::default()
    };
    let senders = &senders[..3];
    let a = g.trace_from(&t, 5, senders, &rec, &p).unwrap();
    let b = g.trace_from(&t, 5, senders, &rec, &p).unwrap();
    assert_eq!(a.data(), b.data(), "same seed, same numbers");
    let c = g
        .trace_from(&t, 5, senders, &rec, &TraceParams { seed: 2, ..p })
        .unwrap();
    assert_ne!(a.data(), c.data(), "another seed, other numbers");
    // Tracing senders apart keys them by their global index, as on the CPU.
    let d = g.trace_from(&t, 6, &senders[1..], &rec, &p).unwrap();
    assert_eq!(a.row(1), d.row(0));
    // One work item per dispatch (paths per dispatch 1), and a 2-row
    // output budget: same bits.
    let small = GpuTracer::new(&daylight_testkit::gpu_or_skip().unwrap())
        .unwrap()
        .with_limits(2 * (rec.bins() * 3 * 4 * 2 + 4) as u64, 1);
    let (e, st) = small.trace_counted(&t, 5, senders, &rec, &p).unwrap();
    assert_eq!(a.data(), e.data(), "chunking changes nothing");
    let per_sender = 2000u32.div_ceil(daylight_trace::gpu::samples_per_item(2000, rec.bins()));
    assert_eq!(per_sender, 8, "256 paths per item at MF:1");
    assert_eq!(
        st.dispatches,
        3 * per_sender as u64,
        "one item per dispatch"
    );
    assert_eq!(st.paths, 3 * 2000);
    assert!(st.rays > st.paths, "paths in a room bounce: {st:?}");
}

#[test]
fn empty_inputs_give_empty_or_zero_matrices() {
    let Some(g) = gpu() else {
        return;
    };
    let (_, t) = scene("");
    let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
    let m = g
        .trace_from(&t, 0, &[], &rec, &TraceParams::default())
        .unwrap();
    assert_eq!(m.rows(), 0);
    let m = g
        .trace_from(&t, 0, &[UP], &Receivers::none(), &TraceParams::default())
        .unwrap();
    assert_eq!((m.rows(), m.cols()), (1, 0));
    // A budget below one output row is an error, not a wrong matrix.
    let tiny = GpuTracer::new(&daylight_testkit::gpu_or_skip().unwrap())
        .unwrap()
        .with_limits(64, 1);
    let e = tiny
        .trace_from(&t, 0, &[UP], &rec, &TraceParams::default())
        .unwrap_err();
    assert!(e.to_string().contains("146 bins"), "{e}");
    // Under the open sky every path is one ray.
    let (_, st) = g
        .trace_counted(&t, 0, &[UP, UP], &rec, &TraceParams::default())
        .unwrap();
    assert_eq!((st.paths, st.rays), (2048, 2048));
    // A sensor with no direction and a ray of zero length send nothing.
    let zero = [
        Sender::Ray {
            origin: [0.0; 3],
            dir: [0.0; 3],
        },
        Sender::Sensor {
            origin: [0.0; 3],
            normal: [0.0; 3],
        },
    ];
    let m = g
        .trace_from(&t, 0, &zero, &rec, &TraceParams::default())
        .unwrap();
    assert!(m.data().iter().all(|&v| v == 0.0));
}

/// The demo room's window (its glass polygon) as a V receiver.
fn demo_window() -> (TraceScene, Vec<Sender>, Receivers) {
    let (s, t, senders) = demo_room_scene();
    // The glass polygon faces out (-Y); its window group faces the room,
    // as a V receiver must: the same polygon with its vertices reversed.
    let (i, p) = s
        .primitives
        .iter()
        .enumerate()
        .find(|(_, p)| p.kind == "polygon" && p.name == "window")
        .unwrap();
    let mut v: Vec<[f64; 3]> = p.vertices().collect();
    v.reverse();
    let w = Window::new("window", &[(i as u32, p.name.clone(), v)], [0.0, 0.0, 1.0]).unwrap();
    assert_eq!(w.frame()[2], [0.0, 1.0, 0.0]);
    let (rec, _) = Receivers::none().with_window(w);
    (t, senders, rec)
}

/// Klems rings as bin groups (9 of them), and all bins.
fn ring_groups() -> Vec<(String, Vec<usize>)> {
    let mut g = vec![("all".to_string(), (0..145).collect())];
    let mut first = 0;
    for (r, &n) in klems::PATCHES_PER_RING.iter().enumerate() {
        g.push((format!("ring {r}"), (first..first + n).collect()));
        first += n;
    }
    g
}

#[test]
fn a_sensor_facing_a_large_window_sees_each_klems_patch_on_every_backend() {
    let (s, t) = scene(
        "void glow wglow 0 0 4 1 1 1 0
         wglow polygon win 0 0 12  -1e4 0 -1e4  -1e4 0 1e4  1e4 0 1e4  1e4 0 -1e4",
    );
    let w = window_of_material(&s, "wglow", [0.0, 0.0, 1.0])
        .unwrap()
        .unwrap();
    let (rec, _) = Receivers::none().with_window(w);
    let sensor = Sender::Sensor {
        origin: [0.0, 0.001, 1.0],
        normal: [0.0, -1.0, 0.0],
    };
    let n = 1u32 << 16;
    let params = TraceParams {
        samples: n,
        ..TraceParams::default()
    };
    for b in backends() {
        let v = b.trace(&t, &[sensor], &rec, &params).unwrap();
        let total: f64 = (0..145).map(|j| v.element(0, j)[0] as f64).sum();
        assert!((total - PI).abs() < 1e-3, "{}: {total}", b.name());
        for j in 0..145 {
            let want = klems::patch(j).projected_solid_angle();
            // Binomial bound, as for the sky patches.
            let q = want / PI;
            let se = PI * (q * (1.0 - q) / n as f64).sqrt();
            let got = v.element(0, j)[1] as f64;
            assert!(
                (got - want).abs() < 5.0 * se,
                "{} patch {j}: {got} vs {want} (se {se})",
                b.name()
            );
        }
    }
}

#[test]
fn gpu_rays_land_in_the_cpus_klems_patch() {
    let Some(g) = gpu() else {
        return;
    };
    // Rays from inside the demo room toward its window: one path each,
    // no randomness on either side, so the bins must be the same.
    let (t, _, rec) = demo_window();
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut u = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    // The window spans x 0.8..3.2, z 0.8..2.2 of the wall y = 0.
    let rays: Vec<Sender> = (0..400)
        .map(|_| {
            let o = [0.3 + 3.4 * u(), 1.0 + 3.5 * u(), 0.2 + 2.6 * u()];
            let target = [0.85 + 2.3 * u(), 0.0, 0.85 + 1.3 * u()];
            Sender::Ray {
                origin: o,
                dir: [target[0] - o[0], target[1] - o[1], target[2] - o[2]],
            }
        })
        .collect();
    let p = TraceParams {
        samples: 1,
        bounces: 0,
        ..TraceParams::default()
    };
    let cpu = CpuTracer.trace(&t, &rays, &rec, &p);
    let gpu = g.trace_from(&t, 0, &rays, &rec, &p).unwrap();
    let lit = |m: &Matrix, r: usize| -> Vec<usize> {
        (0..145).filter(|&b| m.element(r, b)[0] != 0.0).collect()
    };
    for r in 0..rays.len() {
        let c = lit(&cpu, r);
        assert_eq!(c.len(), 1, "ray {r} reaches the window on the CPU");
        assert_eq!(lit(&gpu, r), c, "ray {r}");
    }
}

#[test]
fn gpu_and_cpu_agree_on_a_v_matrix_of_the_demo_room() {
    let (t, senders, rec) = demo_window();
    let p = TraceParams {
        bounces: 2,
        samples: 1536,
        ..TraceParams::default()
    };
    agree(&t, &senders, &rec, &ring_groups(), &p);
}

#[test]
fn passing_surfaces_are_transparent_and_bsdf_surfaces_scatter_or_receive_on_the_gpu() {
    let Some(g) = gpu() else {
        return;
    };
    // A black roof over the sensor: dark, until the roof passes paths.
    let (s, t) = scene(
        "void plastic black 0 0 5 0 0 0 0 0
         black polygon roof 0 0 12  -5 -5 1  5 -5 1  5 5 1  -5 5 1",
    );
    let roof = s.primitives.iter().position(|p| p.name == "roof").unwrap() as u32;
    let sky = Receivers::sky(ReinhartSky::new(1).unwrap());
    let p = TraceParams {
        samples: 1024,
        ..TraceParams::default()
    };
    let total = |m: &Matrix| -> f64 { (0..146).map(|b| m.element(0, b)[1] as f64).sum() };
    let dark = total(&g.trace_from(&t, 0, &[UP], &sky, &p).unwrap());
    let open = total(
        &g.trace_from(&t, 0, &[UP], &sky.clone().passing(&[roof]), &p)
            .unwrap(),
    );
    // Only the paths past the roof's edge reach the sky under it.
    assert!(dark < 0.2 * PI, "{dark}");
    assert!((open - PI).abs() < 1e-4 * PI, "{open}");
    // A BSDF surface scatters the paths (it used to be refused); as a
    // window receiver it collects them.
    let (s, t) = office_scene(&["window_blinds_bsdf.rad"]);
    let sensor = Sender::Sensor {
        origin: [1.0, 1.0, 1.5],
        normal: [0.0, -1.0, 0.0],
    };
    let m = g.trace_from(&t, 0, &[sensor], &sky, &p).unwrap();
    assert!(m.data().iter().any(|&x| x > 0.0));
    let w = daylight_trace::bsdf_windows(&s).unwrap().remove(0);
    let (v, _) = Receivers::none().with_window(w);
    let m = g.trace_from(&t, 0, &[sensor], &v, &p).unwrap();
    assert!(m.data().iter().any(|&x| x > 0.0));
}

#[test]
fn gpu_sun_coefficients_equal_the_cpus() {
    let Some(g) = gpu() else {
        return;
    };
    // The demo room (glass window) and the all-materials room (trans,
    // mirror, metal): sensors and view rays, the 5185 MF:6 suns.
    let sky = ReinhartSky::new(6).unwrap();
    let suns: Vec<[f64; 3]> = (1..sky.len()).map(|p| sky.direction(p)).collect();
    let (_, demo, mut senders) = demo_room_scene();
    senders.extend(pixels(20).iter().map(|s| match *s {
        Sender::Ray { dir, .. } => Sender::Ray {
            origin: [2.0, 2.5, 1.2],
            dir,
        },
        other => other,
    }));
    let (_, all) = scene(ALL_MATERIALS);
    for (name, t) in [("demo room", &demo), ("all materials", &all)] {
        let cpu = CpuTracer.sun_coefficients(t, &senders, &suns);
        let gpu = g.sun_coefficients(t, &senders, &suns).unwrap();
        let (mut off, mut lit) = (0, 0);
        let (mut sc, mut sg) = (0f64, 0f64);
        for (a, b) in cpu.data().iter().zip(gpu.data()) {
            let (a, b) = (*a as f64, *b as f64);
            sc += a;
            sg += b;
            lit += (a > 0.0) as usize;
            // f32 rounding, or a shadow ray grazing an edge (0 vs not).
            if (a - b).abs() > 1e-4 * a.abs().max(b.abs()) + 1e-9 {
                off += 1;
            }
        }
        assert!(lit > 1000, "{name}: the sun reaches {lit} pairs");
        assert!(off * 1000 <= lit, "{name}: {off} of {lit} pairs differ");
        assert!((sc - sg).abs() <= 1e-3 * sc, "{name}: sums {sc} vs {sg}");
    }
    // Chunked over senders: the same numbers.
    let small = GpuTracer::new(&daylight_testkit::gpu_or_skip().unwrap())
        .unwrap()
        .with_limits((suns.len() * 12 * 5) as u64, 1 << 20);
    assert_eq!(
        small
            .sun_coefficients(&demo, &senders, &suns)
            .unwrap()
            .data(),
        g.sun_coefficients(&demo, &senders, &suns).unwrap().data()
    );
}

/// Sums the rows of `m` within each group of rows.
fn fold_rows(m: &Matrix, groups: &[(String, Vec<usize>)]) -> Matrix {
    let mut out = Matrix::zeros(groups.len(), m.cols(), 3);
    for (g, (_, rows)) in groups.iter().enumerate() {
        for &r in rows {
            for (d, &v) in out.row_mut(g).iter_mut().zip(m.row(r)) {
                *d += v;
            }
        }
    }
    out
}

#[test]
fn gpu_and_cpu_agree_on_daylight_matrices() {
    let Some(g) = gpu() else {
        return;
    };
    // The demo room's window (paths leave through it to the sky) and the
    // all-materials room's pane (its frame faces out of the room, so the
    // paths go in and bounce among every material). Rows are Klems
    // patches, compared summed by ring.
    let sky = ReinhartSky::new(1).unwrap();
    let (demo, _, _) = demo_window();
    let (ds, _, _) = demo_room_scene();
    let demo_w = window_of_material(&ds, "glass_mat", [0.0, 0.0, 1.0])
        .unwrap()
        .unwrap();
    let (s, all) = scene(ALL_MATERIALS);
    let pane = window_of_material(&s, "pane", [0.0, 0.0, 1.0])
        .unwrap()
        .unwrap();
    let rings = ring_groups()[1..].to_vec();
    let lamp = s.primitives.iter().position(|p| p.name == "lamp").unwrap() as u32;
    let cases = [
        ("demo room", &demo, demo_w, Receivers::sky(sky.clone())),
        (
            "all materials",
            &all,
            pane,
            Receivers::sky(sky.clone()).with_surface(lamp).0,
        ),
    ];
    for (name, t, w, rec) in cases {
        let p = TraceParams {
            bounces: 3,
            samples: 32,
            ..TraceParams::default()
        };
        let reps = |gpu: bool| -> Vec<Matrix> {
            (0..R as u64)
                .map(|i| {
                    let p = TraceParams {
                        seed: 1 + i + 1000 * gpu as u64,
                        ..p
                    };
                    let m = if gpu {
                        g.trace_window(t, &w, &rec, &p).unwrap()
                    } else {
                        CpuTracer.trace_window(t, &w, &rec, &p)
                    };
                    assert_eq!((m.rows(), m.cols()), (145, rec.bins()));
                    fold_rows(&m, &rings)
                })
                .collect()
        };
        let (cpu, gpu) = (reps(false), reps(true));
        let (z, what) = worst_z(&cpu, &gpu, &groups(&rec, Some(&sky)), 1.0);
        eprintln!("{name}: worst {z:.2} standard errors ({what})");
        assert!(z < K, "{name}: D differs by {z:.1} standard errors: {what}");
        let total: f64 = cpu[0].data().iter().map(|&v| v as f64).sum();
        assert!(total > 0.0, "{name}: nothing reached the receivers");
    }
}

#[test]
fn view_rays_onto_a_wall_ceiling_edge_let_no_sun_into_a_closed_room() {
    // The office with its BSDF window (opaque to shadow rays, as in
    // Radiance): no surface in the room sees the sun directly. View rays
    // that land exactly on the edge where the east wall meets the ceiling
    // (x = 6, z = 3) used to start their shadow rays on that edge and skip
    // the wall: those pixels saw the whole sky's suns.
    let (_, t) = office_scene(&["office.rad", "window_blinds_bsdf.rad"]);
    let eye = [3.0, 4.0, 1.2];
    let senders: Vec<Sender> = [0.1, 1.76, 4.0, 6.5, 7.9]
        .iter()
        .chain(&[2.0, 5.0])
        .enumerate()
        .map(|(k, &y)| {
            // onto the east wall-ceiling edge, and two onto the west one
            let x = if k < 5 { 6.0 } else { 0.0 };
            let d = [x - eye[0], y - eye[1], 3.0 - eye[2]];
            Sender::Ray {
                origin: eye,
                dir: d,
            }
        })
        .collect();
    let sky = ReinhartSky::new(6).unwrap();
    let suns: Vec<[f64; 3]> = (1..sky.len()).map(|p| sky.direction(p)).collect();
    let cpu = CpuTracer.sun_coefficients(&t, &senders, &suns);
    assert!(
        cpu.data().iter().all(|&v| v == 0.0),
        "CPU: sun in the corner"
    );
    if let Some(g) = gpu() {
        let gpu = g.sun_coefficients(&t, &senders, &suns).unwrap();
        assert!(
            gpu.data().iter().all(|&v| v == 0.0),
            "GPU: sun in the corner"
        );
    }
}

// ---- BSDF materials scattering paths (Klems, tensor trees t3 and t4) ----

/// A 3 x 3 x 2.5 room of grey walls whose wall y = 0 has an opening
/// (x 0.5 .. 2.5, z 0.5 .. 2) filled by a pane of `pane` (a material
/// definition named `pane_mat`) facing into the room (+Y, Radiance's front
/// of a BSDF) with up +Z; `extra` adds more.
fn bsdf_room(pane: &str, extra: &str) -> String {
    format!(
        "void plastic grey 0 0 5 .5 .5 .5 0 0
{pane}
grey polygon floor 0 0 12  0 0 0  0 3 0  3 3 0  3 0 0
grey polygon ceiling 0 0 12  0 0 2.5  3 0 2.5  3 3 2.5  0 3 2.5
grey polygon west 0 0 12  0 0 0  0 0 2.5  0 3 2.5  0 3 0
grey polygon east 0 0 12  3 0 0  3 3 0  3 3 2.5  3 0 2.5
grey polygon north 0 0 12  0 3 0  0 3 2.5  3 3 2.5  3 3 0
grey polygon s_low 0 0 12  0 0 0  3 0 0  3 0 .5  0 0 .5
grey polygon s_high 0 0 12  0 0 2  3 0 2  3 0 2.5  0 0 2.5
grey polygon s_west 0 0 12  0 0 .5  .5 0 .5  .5 0 2  0 0 2
grey polygon s_east 0 0 12  2.5 0 .5  3 0 .5  3 0 2  2.5 0 2
pane_mat polygon pane 0 0 12  .5 0 .5  .5 0 2  2.5 0 2  2.5 0 .5
{extra}"
    )
}

fn bsdf_pane(path: &str) -> String {
    format!("void BSDF pane_mat 6 0 {path} 0 0 1 . 0 0")
}

/// An isotropic (t3) tree that transmits: the shipped t3 transmission
/// fixtures keep their light in the unused half of the incident
/// coordinate, so a 2 x 2 x 2 grid with values in the used half is written
/// into `dir` from one of them.
fn t3_transmitting(dir: &Path) -> String {
    let text = std::fs::read_to_string(fixture(Bsdf, "simple_tensor_spot_t3_trans.xml")).unwrap();
    let text = text.replace(
        "{ 0 0 0 0 0 0 0 0.254647909 }",
        "{ 0.3 0.1 0.05 0.2 0 0 0 0 }",
    );
    assert!(text.contains("0.3 0.1 0.05 0.2"), "the fixture changed");
    let path = dir.join("t3_transmitting.xml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// Sensors in the BSDF room: on the floor, and facing the pane.
fn room_sensors() -> Vec<Sender> {
    [
        ([1.5, 1.5, 0.8], [0.0, 0.0, 1.0]),
        ([1.5, 2.5, 1.2], [0.0, -1.0, 0.0]),
        ([0.7, 1.0, 1.0], [0.0, -1.0, 0.2]),
        ([2.3, 0.5, 0.3], [0.0, 0.0, 1.0]),
    ]
    .map(|(origin, normal)| Sender::Sensor { origin, normal })
    .to_vec()
}

/// GPU vs CPU within K standard errors; returns the replicates (CPU, GPU)
/// and prints the worst z and the relative error of the pooled total.
fn agree_bsdf(
    name: &str,
    t: &TraceScene,
    senders: &[Sender],
    rec: &Receivers,
    groups: &[(String, Vec<usize>)],
    p: &TraceParams,
) -> Option<(Vec<Matrix>, Vec<Matrix>)> {
    let g = gpu()?;
    let cpu = replicates(&CpuTracer, t, senders, rec, p, 1);
    let gpu = replicates(&g, t, senders, rec, p, 1001);
    let (z, what) = worst_z(&cpu, &gpu, groups, 1.0);
    let rows: Vec<usize> = (0..senders.len()).collect();
    let all: Vec<usize> = (0..rec.bins()).collect();
    let (mc, vc) = stats(&cpu, &rows, &all, 1);
    let (mg, vg) = stats(&gpu, &rows, &all, 1);
    let se = ((vc + vg) / R as f64).sqrt();
    eprintln!(
        "{name}: worst {z:.2} standard errors ({what}); pooled total cpu {mc:.5} gpu {mg:.5}, \
         relative difference {:.4} (standard error {:.4})",
        (mg - mc) / mc,
        se / mc
    );
    assert!(
        z < K,
        "{name}: GPU and CPU differ by {z:.1} standard errors: {what}"
    );
    assert!(mc > 0.0, "{name}: nothing reached the receivers");
    Some((cpu, gpu))
}

#[test]
fn gpu_and_cpu_agree_on_a_v_matrix_through_a_klems_bsdf_pane() {
    // A window receiver just outside the pane: every path reaching it has
    // been transmitted by the BSDF (or reflected by it and the walls on
    // the way); the open room would give far more.
    let glow = "void glow wglow 0 0 4 1 1 1 0
wglow polygon win 0 0 12  .5 -.05 .5  .5 -.05 2  2.5 -.05 2  2.5 -.05 .5";
    let (s, t) = scene(&bsdf_room(
        &bsdf_pane(&fixture(Bsdf, "blinds30.xml").display().to_string()),
        glow,
    ));
    let w = window_of_material(&s, "wglow", [0.0, 0.0, 1.0])
        .unwrap()
        .unwrap();
    assert_eq!(w.frame()[2], [0.0, 1.0, 0.0], "the receiver faces the room");
    let (rec, _) = Receivers::none().with_window(w.clone());
    let p = TraceParams {
        bounces: 2,
        samples: 512,
        ..TraceParams::default()
    };
    let Some((cpu, _)) = agree_bsdf("V, Klems", &t, &room_sensors(), &rec, &ring_groups(), &p)
    else {
        return;
    };
    // The same room with the pane ignored (invisible, the primitives
    // numbered as before): the agreement test tells it apart by far.
    let open = bsdf_room(
        &bsdf_pane(&fixture(Bsdf, "blinds30.xml").display().to_string()),
        glow,
    )
    .replace("pane_mat polygon pane", "void polygon pane");
    let (_, t_open) = scene(&open);
    let open = replicates(&gpu_tracer(), &t_open, &room_sensors(), &rec, &p, 2001);
    let (z, what) = worst_z(&cpu, &open, &ring_groups(), 1.0);
    eprintln!("V, pane ignored: {z:.1} standard errors ({what})");
    assert!(
        z > 4.0 * K,
        "ignoring the BSDF went unnoticed: {z:.1} ({what})"
    );
}

fn gpu_tracer() -> GpuTracer {
    gpu().expect("an adapter")
}

#[test]
fn gpu_and_cpu_agree_on_a_dc_through_tensor_tree_panes() {
    let sky = ReinhartSky::new(1).unwrap();
    let rec = Receivers::sky(sky.clone());
    let p = TraceParams {
        bounces: 2,
        samples: 512,
        ..TraceParams::default()
    };
    // Blinds as an anisotropic tree (t4: transmission, both reflections)
    // and an isotropic one (t3, transmission).
    let tmp = tempfile::tempdir().unwrap();
    for file in [
        fixture(Bsdf, "blinds_20deg_t45_tensortree4.xml")
            .display()
            .to_string(),
        t3_transmitting(tmp.path()),
    ] {
        let (_, t) = scene(&bsdf_room(&bsdf_pane(&file), ""));
        agree_bsdf(
            &format!("DC, {}", Path::new(&file).display()),
            &t,
            &room_sensors(),
            &rec,
            &groups(&rec, Some(&sky)),
            &p,
        );
    }
}

#[test]
fn under_the_black_override_a_bsdf_passes_only_its_transmission() {
    // A horizontal pane over sensors facing up, its front (+Z of the
    // BSDF, the data's incident side) toward them: transmission reaches
    // the sky above, reflection the ground bin below. Klems, t4, and a t3
    // tree that only reflects.
    let sky = ReinhartSky::new(1).unwrap();
    let rec = Receivers::sky(sky.clone());
    for file in [
        "blinds30.xml",
        "blinds_20deg_t45_tensortree4.xml",
        "testBSDF_tensortree_t3.xml",
    ] {
        let text = format!(
            "void BSDF pane_mat 6 0 {} 0 1 0 . 0 0
pane_mat polygon pane 0 0 12  -20 -20 1  -20 20 1  20 20 1  20 -20 1",
            fixture(Bsdf, file).display()
        );
        let (_, t) = scene(&text);
        let sensors = [
            Sender::Sensor {
                origin: [0.0, 0.0, 0.5],
                normal: [0.0, 0.0, 1.0],
            },
            // Facing up too: no sensor sees the ground bin directly.
            Sender::Sensor {
                origin: [1.0, 2.0, 0.2],
                normal: [0.0, 0.0, 1.0],
            },
        ];
        let p = TraceParams {
            bounces: 2,
            samples: 1024,
            ..TraceParams::default()
        };
        let g = groups(&rec, Some(&sky));
        for black in [false, true] {
            let p = TraceParams { black, ..p };
            let Some((cpu, gpu)) = agree_bsdf(
                &format!("{file}, black {black}"),
                &t,
                &sensors,
                &rec,
                &g,
                &p,
            ) else {
                return;
            };
            // The ground bin holds what the pane reflected: under the
            // override nothing, on both sides; without it, something.
            for (side, reps) in [("cpu", &cpu), ("gpu", &gpu)] {
                let ground: f64 = reps
                    .iter()
                    .map(|m| (0..2).map(|r| m.element(r, 0)[1] as f64).sum::<f64>())
                    .sum();
                if black {
                    assert_eq!(ground, 0.0, "{file} {side}: reflection passed");
                } else {
                    assert!(ground > 0.0, "{file} {side}: no reflection");
                }
            }
        }
    }
}

#[test]
fn the_gpu_refuses_antimatter_so_that_the_cpu_traces_it() {
    // Its paths carry no clip state: a cut would be a closed wall there.
    let (_, t) = scene(
        "void plastic wall 0 0 5 .5 .5 .5 0 0\n\
         wall polygon roof 0 0 12 -9 -9 1 9 -9 1 9 9 1 -9 9 1\n\
         void antimatter cut 1 wall 0 0\n\
         cut sphere hole 0 0 4 0 0 1 0.5\n",
    );
    let Some(g) = gpu() else { return };
    let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
    let p = TraceParams::default();
    for r in [
        g.trace(&t, &[UP], &rec, &p).map(|_| ()),
        TraceBackend::sun_coefficients(&g, &t, &[UP], &[[0.0, 0.0, 1.0]]).map(|_| ()),
    ] {
        let e = r.expect_err("refused").to_string();
        assert!(e.contains("antimatter"), "{e}");
    }
}
