//! The accuracy study on a tiny ladder: the demo room under the short test
//! weather, a few samples, through the same code as `daylight study
//! accuracy`.

use std::path::Path;

use daylight_study::{Ladder, Options, Products, Rung, Settings, Tracer};

fn demo_config(dir: &Path) -> std::path::PathBuf {
    let scene = daylight_testkit::demo_room();
    let text = format!(
        "[site]\nweather = {:?}\n[scene]\nfiles = [{:?}]\n[[sensors]]\nname = \"desk\"\nfile = {:?}\n",
        daylight_testkit::test_weather(),
        scene.join("room.rad"),
        scene.join("sensors.pts"),
    );
    let path = dir.join("daylight.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn settings(bounces: u32, samples: u32) -> Settings {
    Settings {
        bounces,
        samples,
        sky_subdivision: 1,
        view_resolution: None,
        sun_klems: false,
    }
}

/// Rungs `ad<N>` at -ab 2 for each sample count, against a reference at
/// -ad 8192, on the given tracers and products.
fn samples_ladder(samples: &[u32], tracers: Vec<Tracer>, products: Vec<Products>) -> Ladder {
    Ladder {
        rungs: samples
            .iter()
            .map(|&ad| Rung {
                name: format!("ad{ad}"),
                group: "samples".into(),
                settings: settings(2, ad),
            })
            .collect(),
        reference: settings(2, 8192),
        reference_seed: daylight_study::REFERENCE_SEED,
        tracers,
        products,
        view_hours: Vec::new(),
        notes: Vec::new(),
    }
}

#[test]
fn study_tiny_ladder_on_the_demo_room() {
    let dir = tempfile::tempdir().unwrap();
    let config = demo_config(dir.path());
    let samples = [16, 64, 256, 1024];
    let ladder = samples_ladder(
        &samples,
        vec![Tracer::Cpu],
        vec![Products::Cpu, Products::Gpu],
    );
    let out = dir.path().join("study");
    let opts = Options {
        out: out.clone(),
        budget_s: None,
    };
    let mut lines = 0;
    let study = daylight_study::run(&config, &ladder, &opts, &mut |_| lines += 1).unwrap();
    assert!(lines > samples.len());

    // The reference first, with zero error; the others not.
    let r = &study.rows[0];
    assert_eq!(r.rung, "reference");
    assert_eq!(r.errors.rmse_rel, 0.0);
    assert_eq!(r.errors.max_annual_rel, 0.0);
    assert_eq!((r.errors.da_pp, r.errors.sda_pp), (0.0, 0.0));
    assert_eq!(r.errors.ase_pp, None);
    assert_eq!(r.errors.dgp_rmse, None);
    assert_eq!(r.paths, 12 * 8192);

    // Errors fall with samples: over the CPU rows in ladder order, the
    // last two sum to less than half the first two, and the last is below
    // a quarter of the first (noise goes as 1 / sqrt(samples): 1/8 here).
    let cpu: Vec<f64> = study
        .rows
        .iter()
        .filter(|r| r.products == "cpu" && r.rung != "reference")
        .map(|r| r.errors.rmse_rel)
        .collect();
    assert_eq!(cpu.len(), samples.len(), "{:?}", study.skipped);
    assert!(cpu.iter().all(|&e| e > 0.0 && e.is_finite()), "{cpu:?}");
    let (first, second) = cpu.split_at(2);
    assert!(
        second.iter().sum::<f64>() < first.iter().sum::<f64>() / 2.0,
        "{cpu:?}"
    );
    assert!(cpu[3] < cpu[0] / 4.0, "{cpu:?}");

    // GPU rows (when an adapter exists) trace nothing new: the same paths
    // and errors within the f32 product's rounding of the CPU row's.
    for g in study.rows.iter().filter(|r| r.products == "gpu") {
        let c = study
            .rows
            .iter()
            .find(|r| r.products == "cpu" && r.rung == g.rung)
            .unwrap();
        assert_eq!((g.paths, g.trace_s), (c.paths, c.trace_s));
        assert!((g.errors.rmse_rel - c.errors.rmse_rel).abs() < 1e-3 * c.errors.rmse_rel);
    }

    // The front: on it is the most accurate rung, and no row off it is
    // both faster and more accurate than a row on it.
    assert!(!study.front.is_empty() && !study.front.contains(&0));
    let best = (1..study.rows.len())
        .min_by(|&a, &b| {
            let (ra, rb) = (&study.rows[a], &study.rows[b]);
            ra.errors.rmse_rel.total_cmp(&rb.errors.rmse_rel)
        })
        .unwrap();
    assert!(study.front.contains(&best));

    // The reports.
    let title = "tiny study";
    let w = daylight_study::write(&study, &out, title).unwrap();
    let csv = std::fs::read_to_string(&w.csv).unwrap();
    assert_eq!(csv.lines().count(), 1 + study.rows.len());
    assert!(csv.lines().nth(1).unwrap().starts_with("reference,"));
    let md = std::fs::read_to_string(&w.markdown).unwrap();
    assert!(md.contains("| ad1024 |") && md.contains(title));
    let png = image::open(&w.png).unwrap();
    assert_eq!(
        (png.width(), png.height()),
        daylight_study::report::PLOT_SIZE
    );
    let svg = std::fs::read_to_string(&w.svg).unwrap();
    assert!(svg.contains("<svg") && svg.contains("relative RMSE"));

    // A second study reads the reference from its cache.
    let again = daylight_study::run(
        &config,
        &Ladder {
            rungs: Vec::new(),
            ..ladder
        },
        &opts,
        &mut |_| {},
    )
    .unwrap();
    assert!(
        again.rows[0].note.contains("cache"),
        "{}",
        again.rows[0].note
    );
    assert!((again.rows[0].trace_s - study.rows[0].trace_s).abs() < 1e-9);
}

#[test]
fn study_rungs_run_on_the_gpu_tracer_too() {
    // The same rungs traced by the GPU tracer: the same expectation, other
    // random streams, so errors of the same size as the CPU tracer's.
    if daylight_testkit::gpu_or_skip().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let config = demo_config(dir.path());
    let ladder = samples_ladder(
        &[256, 1024],
        vec![Tracer::Cpu, Tracer::Gpu],
        vec![Products::Cpu],
    );
    let opts = Options {
        out: dir.path().join("study"),
        budget_s: None,
    };
    let study = daylight_study::run(&config, &ladder, &opts, &mut |_| {}).unwrap();
    assert_eq!(study.rows[0].tracer, "cpu", "the reference is the CPU's");
    for rung in ["ad256", "ad1024"] {
        let err = |t: &str| {
            study
                .rows
                .iter()
                .find(|r| r.rung == rung && r.tracer == t)
                .unwrap_or_else(|| panic!("{rung} on {t}: {:?}", study.skipped))
                .errors
                .rmse_rel
        };
        let (c, g) = (err("cpu"), err("gpu"));
        assert!(g > 0.0 && g.is_finite(), "{rung}: gpu {g}");
        assert!(g < 2.0 * c && c < 2.0 * g, "{rung}: cpu {c}, gpu {g}");
    }
    let md = daylight_study::report::markdown(&study);
    assert!(
        md.contains("| ad256 | 2 | 256 | 1 | - | gpu | cpu |"),
        "{md}"
    );
}
