//! `daylight run` end to end: agreement with Radiance's two-phase result,
//! the plan, the cache, and broken configurations.

use std::path::Path;

use daylight::matrix::io;
use daylight::Project;
use daylight_testkit::{copy_demo_room, copy_office, fixture, Fixtures, Quiet, Weather};

use crate::harness::{daylight, files_in, stderr};

/// A copy of the demo room in `dir`, with the three-day test weather.
fn demo(dir: &Path, simulation: &str) -> std::path::PathBuf {
    copy_demo_room(dir, Weather::Test);
    let cfg = dir.join("daylight.toml");
    std::fs::write(
        &cfg,
        format!(
            "[site]\nweather = \"test.wea\"\n[scene]\nfiles = [\"room.rad\"]\n\
             [[sensors]]\nname = \"desk\"\nfile = \"sensors.pts\"\n[simulation]\nbackend = \"cpu\"\n{simulation}\n"
        ),
    )
    .unwrap();
    cfg
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn two_phase_agrees_with_radiance() {
    let dir = tempfile::tempdir().unwrap();
    // Radiance's settings (-ab 4, MF:1), not a preset's.
    let cfg = demo(
        dir.path(),
        "bounces = 4\nsky_subdivision = 1\nsamples = 262144\nweight_limit = 1e-6",
    );
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    plan.run(&mut Quiet).unwrap();
    let (ours, _) = io::read(dir.path().join("results/desk.ill.mtx")).unwrap();
    // Radiance: rcontrib (-ab 4 -ad 65536) . gendaymtx, via dctimestep
    // (scenes/demo-room/make_dc.sh): sensors x steps; ours is steps x sensors.
    let (theirs, _) = io::read(daylight_testkit::demo_room().join("radiance_ill.mtx")).unwrap();
    assert_eq!((ours.rows(), ours.cols()), (theirs.cols(), theirs.rows()));
    let (mut num, mut den) = (0f64, 0f64);
    for s in 0..theirs.rows() {
        for t in 0..theirs.cols() {
            let (a, b) = (ours.element(t, s)[0] as f64, theirs.element(s, t)[0] as f64);
            num += (a - b).powi(2);
            den += b * b;
        }
    }
    let rmse = (num / den).sqrt();
    assert!(rmse < 0.02, "relative RMSE of annual illuminance {rmse:.4}");
}

#[test]
fn the_plan_says_two_phase_and_the_cache_saves_retracing() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = demo(dir.path(), "preset = \"draft\"");
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let text = plan.describe();
    assert!(text.contains("two-phase (no window has a BSDF"), "{text}");
    assert!(plan.units().iter().all(|u| !u.cached));
    let first = plan.run(&mut Quiet).unwrap();
    assert!(first.stages.iter().all(|s| !s.cached));

    // Same inputs: the sky and DC come from the cache, same numbers.
    let before = std::fs::read(dir.path().join("results/desk.ill.mtx")).unwrap();
    let again = Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    assert_eq!(
        again.stages.iter().filter(|s| s.cached).count(),
        2,
        "{}",
        again.text()
    );
    let after = std::fs::read(dir.path().join("results/desk.ill.mtx")).unwrap();
    assert_eq!(before, after);

    // Only the weather changes: the sky is recomputed, DC is not.
    let wea = std::fs::read_to_string(dir.path().join("test.wea")).unwrap();
    std::fs::write(
        dir.path().join("test.wea"),
        wea.replace("3 21 9.500 382 290", "3 21 9.500 300 300"),
    )
    .unwrap();
    let changed = Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    let cached: Vec<bool> = changed.stages.iter().map(|s| s.cached).collect();
    assert_eq!(cached, vec![false, true, false], "{}", changed.text());
}

#[test]
fn broken_configs_name_the_problem_and_write_nothing() {
    let cases = [
        ("[site]\nweather = \"test.wea\"\ncolour = 1\n", "unknown field `colour`", "line 3"),
        ("[site]\nweather = \"nope.epw\"\n[scene]\nfiles = []\n", "site.weather = \"nope.epw\": no such file", ""),
        ("[site]\nweather = 3\n", "invalid type", "line 2"),
        (
            "[site]\nweather = \"test.wea\"\n[scene]\nfiles = [\"room.rad\"]\n[[sensors]]\nname = \"a\"\nfile = \"missing.pts\"\n",
            "sensors[0].file = \"missing.pts\"",
            "",
        ),
    ];
    for (text, want, line) in cases {
        let dir = tempfile::tempdir().unwrap();
        demo(dir.path(), "");
        std::fs::write(dir.path().join("daylight.toml"), text).unwrap();
        let before = files_in(dir.path());
        let out = daylight(dir.path(), &["run", "daylight.toml"]);
        assert!(!out.status.success());
        let err = stderr(&out);
        assert!(err.contains("daylight.toml"), "{err}");
        assert!(err.contains(want), "expected {want:?} in {err}");
        assert!(err.contains(line), "expected {line:?} in {err}");
        assert_eq!(files_in(dir.path()), before, "nothing is written");
    }
}

/// A copy of the office (blinds as a Klems BSDF) in `dir`, with the
/// three-day test weather and `extra` appended to the config.
pub(crate) fn office(dir: &Path, extra: &str) -> std::path::PathBuf {
    copy_office(dir, Weather::Test);
    std::fs::copy(
        fixture(Fixtures::Bsdf, "simple_klems_through_trans.xml"),
        dir.join("clear.xml"),
    )
    .unwrap();
    let cfg = dir.join("daylight.toml");
    std::fs::write(
        &cfg,
        format!(
            "[site]\nweather = \"test.wea\"\n[scene]\nfiles = [\"office.rad\", \"window_blinds_bsdf.rad\"]\n\
             [[sensors]]\nname = \"desks\"\nfile = \"sensors.pts\"\n{extra}\n"
        ),
    )
    .unwrap();
    cfg
}

pub(crate) const FAST: &str =
    "[simulation]\nbackend = \"cpu\"\npreset = \"draft\"\nsamples = 256\n";

#[test]
fn the_plan_picks_three_or_five_phase_from_the_scene_and_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path(), FAST);
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let text = plan.describe();
    assert!(text.contains("method: three-phase"), "{text}");
    assert!(text.contains("window blinds30"), "{text}");
    assert!(
        !text.contains("Cds"),
        "no sun terms without an output that needs them: {text}"
    );

    let cfg = office(dir.path(), &format!("{FAST}[output]\ndirect_sun = true\n"));
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let text = plan.describe();
    assert!(text.contains("method: five-phase"), "{text}");
    for unit in ["Vd desks", "Cds desks", "Dd blinds30"] {
        assert!(text.contains(unit), "{unit} in {text}");
    }
    let south = plan.suns().len();
    assert!(south > 0, "{text}");

    // Turn the site so the window faces north: most suns are culled.
    let cfg = office(
        dir.path(),
        &format!("{FAST}[output]\ndirect_sun = true\n").replace("[simulation]", "[simulation]"),
    );
    let text = std::fs::read_to_string(&cfg).unwrap().replace(
        "weather = \"test.wea\"",
        "weather = \"test.wea\"\nrotation = 180",
    );
    std::fs::write(&cfg, text).unwrap();
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let text = plan.describe();
    let culled = text
        .lines()
        .find(|l| l.contains("culled"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(plan.suns().len() < south / 4, "{culled}");
    assert!(!culled.contains(" 0 culled"), "{culled}");
}

#[test]
fn changing_only_the_bsdf_reuses_every_traced_matrix() {
    let dir = tempfile::tempdir().unwrap();
    let windows =
        "[[windows]]\nname = \"south\"\nmaterial = \"blinds30\"\nbsdf = \"blinds30.xml\"\n";
    let cfg = office(
        dir.path(),
        &format!("{windows}{FAST}[output]\ndirect_sun = true\n"),
    );
    let first = Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    assert!(first.stages.iter().all(|s| !s.cached), "{}", first.text());
    let (blinds, _) = io::read(dir.path().join("results/desks.ill.mtx")).unwrap();
    let (blinds_sun, _) = io::read(dir.path().join("results/desks.direct.ill.mtx")).unwrap();

    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("bsdf = \"blinds30.xml\"", "bsdf = \"clear.xml\"");
    std::fs::write(&cfg, text).unwrap();
    let second = Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    for s in &second.stages {
        let product = s.stage.starts_with("annual illuminance");
        assert_eq!(s.cached, !product, "{}", second.text());
    }
    assert!(
        second
            .stages
            .iter()
            .any(|s| s.stage.starts_with("Cds") && s.cached),
        "{}",
        second.text()
    );
    let (clear, _) = io::read(dir.path().join("results/desks.ill.mtx")).unwrap();
    let (clear_sun, _) = io::read(dir.path().join("results/desks.direct.ill.mtx")).unwrap();
    let sum = |m: &daylight::matrix::Matrix| m.data().iter().map(|&v| v as f64).sum::<f64>();
    // Clear glass lets far more light in than closed-ish blinds, the
    // direct sun too: the cached Cds takes the new BSDF.
    assert!(
        sum(&clear) > 1.5 * sum(&blinds),
        "{} vs {}",
        sum(&clear),
        sum(&blinds)
    );
    assert!(
        sum(&clear_sun) > 1.5 * sum(&blinds_sun),
        "direct sun {} vs {}",
        sum(&clear_sun),
        sum(&blinds_sun)
    );
    // The same as a run from scratch with the clear BSDF.
    std::fs::remove_dir_all(dir.path().join("results")).unwrap();
    let fresh = Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    assert!(fresh.stages.iter().all(|s| !s.cached), "{}", fresh.text());
    for (name, swapped) in [
        ("desks.ill.mtx", &clear),
        ("desks.direct.ill.mtx", &clear_sun),
    ] {
        let (m, _) = io::read(dir.path().join("results").join(name)).unwrap();
        assert_eq!(m.data(), swapped.data(), "{name}");
    }
}

#[test]
fn shading_states_follow_their_schedule_in_every_five_phase_term() {
    // Blinds down on even time steps, up (clear) on odd ones: each hour of
    // the scheduled run equals that hour of the run with its state alone,
    // the direct sun included (one Cds, re-weighted per state).
    let dir = tempfile::tempdir().unwrap();
    let run = |windows: &str| {
        let cfg = office(
            dir.path(),
            &format!("{windows}{FAST}[output]\ndirect_sun = true\n"),
        );
        Project::from_config(&cfg)
            .unwrap()
            .plan()
            .unwrap()
            .run(&mut Quiet)
            .unwrap();
        let read = |f: &str| io::read(dir.path().join("results").join(f)).unwrap().0;
        (read("desks.ill.mtx"), read("desks.direct.ill.mtx"))
    };
    let one = |xml: &str| {
        format!("[[windows]]\nname = \"south\"\nmaterial = \"blinds30\"\nbsdf = \"{xml}\"\n")
    };
    let blinds = run(&one("blinds30.xml"));
    let clear = run(&one("clear.xml"));
    let steps = blinds.0.rows();
    let schedule: String = (0..steps)
        .map(|i| if i % 2 == 0 { "down\n" } else { "up\n" })
        .collect();
    std::fs::write(dir.path().join("shades.csv"), schedule).unwrap();
    let both = run(
        "[[windows]]\nname = \"south\"\nmaterial = \"blinds30\"\n\
         states = [{ name = \"up\", bsdf = \"clear.xml\" }, { name = \"down\", bsdf = \"blinds30.xml\" }]\n\
         schedule = \"shades.csv\"\n",
    );
    let (mut sun_hours, mut lit) = (0, [0usize; 2]);
    for (k, (got, a, b)) in [
        (&both.0, &blinds.0, &clear.0),
        (&both.1, &blinds.1, &clear.1),
    ]
    .into_iter()
    .enumerate()
    {
        assert_eq!(got.rows(), steps);
        for h in 0..steps {
            let want = if h % 2 == 0 { a } else { b };
            for (x, y) in got.row(h).iter().zip(want.row(h)) {
                assert!(
                    (x - y).abs() <= 1e-5 * y.abs().max(1e-3),
                    "{} hour {h}: {x} vs {y}",
                    ["illuminance", "direct sun"][k]
                );
            }
            lit[k] += got.row(h).iter().any(|&v| v > 0.0) as usize;
            if k == 1 && a.row(h) != b.row(h) {
                sun_hours += 1;
            }
        }
    }
    // Both states have sun hours, and the BSDF changes their direct sun.
    assert!(lit[1] >= 4 && sun_hours >= 4, "{lit:?} {sun_hours}");
}

#[test]
fn sun_bsdf_klems_changes_only_what_a_tensor_tree_resolves() {
    // simulation.sun_bsdf = "klems" reads the sun through the BSDF's Klems
    // conversion: for a Klems file that is the file itself (the same
    // result), for a tensor tree the sun's direction loses its resolution.
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        fixture(Fixtures::Bsdf, "simple_tensor_d2_trans.xml"),
        dir.path().join("tree.xml"),
    )
    .unwrap();
    let run = |xml: &str, mode: &str| {
        let windows =
            format!("[[windows]]\nname = \"south\"\nmaterial = \"blinds30\"\nbsdf = \"{xml}\"\n");
        let sim = FAST.replace(
            "[simulation]\n",
            &format!("[simulation]\nsun_bsdf = \"{mode}\"\n"),
        );
        let cfg = office(
            dir.path(),
            &format!("{windows}{sim}[output]\ndirect_sun = true\n"),
        );
        let tree_copy = dir.path().join("tree.xml");
        assert!(tree_copy.exists());
        Project::from_config(&cfg)
            .unwrap()
            .plan()
            .unwrap()
            .run(&mut Quiet)
            .unwrap();
        io::read(dir.path().join("results/desks.direct.ill.mtx"))
            .unwrap()
            .0
    };
    let sum = |m: &daylight::matrix::Matrix| m.data().iter().map(|&v| v as f64).sum::<f64>();
    let (exact, klems) = (run("blinds30.xml", "exact"), run("blinds30.xml", "klems"));
    assert!(sum(&exact) > 0.0);
    for (a, b) in exact.data().iter().zip(klems.data()) {
        assert!(
            (a - b).abs() <= 1e-4 * a.abs().max(1e-3),
            "Klems file: {a} vs {b}"
        );
    }
    let (exact, klems) = (run("tree.xml", "exact"), run("tree.xml", "klems"));
    let (a, b) = (sum(&exact), sum(&klems));
    assert!(a > 0.0 && b > 0.0, "{a} {b}");
    let moved = exact
        .data()
        .iter()
        .zip(klems.data())
        .filter(|(x, y)| (*x - *y).abs() > 0.01 * x.abs().max(1.0))
        .count();
    assert!(
        moved > 0,
        "the tree's sun term must change with its Klems conversion"
    );
}

#[test]
fn five_phase_agrees_with_three_phase_on_the_annual_total() {
    // With a Klems BSDF both carry the same light: the five-phase swaps the
    // sun spread over sky patches for the sun itself. Annual totals agree
    // within a few percent; hours differ.
    let dir = tempfile::tempdir().unwrap();
    let fast = "[simulation]\nbackend = \"cpu\"\npreset = \"draft\"\nsamples = 2048\n";
    let cfg = office(dir.path(), fast);
    Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    let (three, _) = io::read(dir.path().join("results/desks.ill.mtx")).unwrap();
    let cfg = office(dir.path(), &format!("{fast}[output]\ndirect_sun = true\n"));
    Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    let (five, _) = io::read(dir.path().join("results/desks.ill.mtx")).unwrap();
    assert!(five.data().iter().all(|v| v.is_finite()));
    let sum = |m: &daylight::matrix::Matrix| m.data().iter().map(|&v| v as f64).sum::<f64>();
    let (a, b) = (sum(&three), sum(&five));
    assert!(
        (a - b).abs() < 0.1 * a,
        "three-phase {a:.0} vs five-phase {b:.0}"
    );
}

#[test]
fn views_write_the_chosen_hours_as_images() {
    let dir = tempfile::tempdir().unwrap();
    let views = "[[views]]\nname = \"eye\"\nfile = \"occupant.vf\"\nresolution = [32, 24]\n\
                 hours = [\"3/21 12\", \"6/21 9\"]\nsamples = 8\n";
    let cfg = office(dir.path(), &format!("{views}{FAST}"));
    let summary = Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    let images: Vec<&String> = summary
        .outputs
        .iter()
        .filter(|o| o.ends_with(".hdr"))
        .collect();
    assert_eq!(images.len(), 2, "{}", summary.text());
    for path in images {
        let img = image::open(path).unwrap().to_rgb32f();
        assert_eq!(img.dimensions(), (32, 24));
        let px: Vec<f32> = img.pixels().flat_map(|p| p.0).collect();
        assert!(px.iter().all(|v| v.is_finite() && *v >= 0.0));
        // A fisheye at noon sees the lit room: well above black.
        let mean = px.iter().map(|&v| v as f64).sum::<f64>() / px.len() as f64;
        assert!(mean * 179.0 > 1.0, "{path}: mean {mean}");
        let header = std::fs::read(path).unwrap();
        assert!(String::from_utf8_lossy(&header[..200]).contains("VIEW= -vta"));
    }
}

#[test]
fn a_non_planar_window_is_refused_with_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(
        dir.path(),
        "[[windows]]\nname = \"bent\"\nmaterial = \"bent_glass\"\nbsdf = \"blinds30.xml\"\n",
    );
    std::fs::write(
        dir.path().join("bent.rad"),
        "void glass bent_glass 0 0 3 .9 .9 .9\n\
         bent_glass polygon bent_pane 0 0 12  0.5 0 0.9  0.5 0 2.7  5.5 0.4 2.7  5.5 0 0.9\n",
    )
    .unwrap();
    let text = std::fs::read_to_string(&cfg).unwrap().replace(
        "\"window_blinds_bsdf.rad\"]",
        "\"window_blinds_bsdf.rad\", \"bent.rad\"]",
    );
    std::fs::write(&cfg, text).unwrap();
    let before = files_in(dir.path());
    let out = daylight(dir.path(), &["run", "daylight.toml"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("daylight.toml"), "{err}");
    assert!(
        err.contains("bent_pane") && err.contains("not planar"),
        "{err}"
    );
    assert_eq!(files_in(dir.path()), before, "nothing is written");
}

#[test]
fn an_interrupted_run_resumes_from_its_cache() {
    // Each unit's matrix is in the cache as soon as it finishes; a run
    // stopped before the last units (here: the cache files of D and D . S
    // and the outputs are gone) redoes only what is missing.
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path(), FAST);
    let first = Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    let (before, _) = io::read(dir.path().join("results/desks.ill.mtx")).unwrap();
    let d = first
        .stages
        .iter()
        .find(|s| s.stage.starts_with("D "))
        .unwrap();
    let ds = first
        .stages
        .iter()
        .find(|s| s.stage.starts_with("D . S"))
        .unwrap();
    let cache = dir.path().join("results/cache");
    for key in [&d.key, &ds.key] {
        let file = std::fs::read_dir(&cache)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .contains(key.as_str())
            })
            .unwrap();
        std::fs::remove_file(file).unwrap();
    }
    std::fs::remove_file(dir.path().join("results/desks.ill.mtx")).unwrap();
    let second = Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    for s in &second.stages {
        let redo = s.stage.starts_with("D ") || s.stage.starts_with("annual");
        assert_eq!(s.cached, !redo, "{}", second.text());
    }
    let (after, _) = io::read(dir.path().join("results/desks.ill.mtx")).unwrap();
    assert_eq!(
        before.data(),
        after.data(),
        "the same seed gives the same D"
    );
}

#[test]
fn the_gpu_tracer_runs_the_pipeline_and_agrees_with_the_cpu() {
    if daylight_testkit::gpu_or_skip().is_none() {
        return;
    }
    let total = |tracer: &str| {
        let dir = tempfile::tempdir().unwrap();
        let cfg = demo(
            dir.path(),
            &format!("preset = \"draft\"\nsamples = 8192\ntracer = \"{tracer}\""),
        );
        let summary = Project::from_config(&cfg)
            .unwrap()
            .plan()
            .unwrap()
            .run(&mut Quiet)
            .unwrap();
        let (m, _) = io::read(dir.path().join("results/desk.ill.mtx")).unwrap();
        (
            m.data().iter().map(|&v| v as f64).sum::<f64>(),
            summary.stages[1].key.clone(),
        )
    };
    let (cpu, cpu_key) = total("cpu");
    let (gpu, gpu_key) = total("gpu");
    // 12 sensors x 8192 paths: the annual totals differ by noise (about
    // 0.5% measured); the tracer is part of the cache key.
    assert!((cpu - gpu).abs() < 0.03 * cpu, "cpu {cpu:.0} gpu {gpu:.0}");
    assert_ne!(cpu_key, gpu_key);
}
