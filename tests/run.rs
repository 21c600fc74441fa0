//! `daylight run` end to end: agreement with Radiance's two-phase result,
//! the plan, the cache, and broken configurations.

use std::path::Path;

use daylight::matrix::io;
use daylight::project::Observer;
use daylight::Project;

use crate::harness::{daylight, files_in, stderr};

struct Quiet;
impl Observer for Quiet {}

/// A copy of the demo room in `dir`, with the three-day test weather.
fn demo(dir: &Path, simulation: &str) -> std::path::PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo-room");
    for f in ["room.rad", "sensors.pts", "test.wea"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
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
fn two_phase_agrees_with_radiance() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = demo(dir.path(), "samples = 262144\nweight_limit = 1e-6");
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    plan.run(&mut Quiet).unwrap();
    let (ours, _) = io::read(dir.path().join("results/desk.ill.mtx")).unwrap();
    // Radiance: rcontrib (-ab 4 -ad 65536) . gendaymtx, via dctimestep
    // (scenes/demo-room/make_dc.sh): sensors x steps; ours is steps x sensors.
    let (theirs, _) =
        io::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo-room/radiance_ill.mtx"))
            .unwrap();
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
    assert!(plan.units.iter().all(|u| !u.cached));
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
