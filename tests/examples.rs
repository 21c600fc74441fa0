//! The programs under examples/ (which use only the `daylight` facade)
//! run here, and give what the CLI gives.

#[path = "../examples/five_phase.rs"]
mod five_phase;

#[test]
fn the_five_phase_example_writes_the_office_outputs_of_daylight_run() {
    let dir = tempfile::tempdir().unwrap();
    let config = crate::outputs::copy_office(dir.path());
    let written = five_phase::run(&config, &dir.path().join("results")).unwrap();
    assert!(
        written.iter().any(|f| f.ends_with("desks.direct.ill.mtx")),
        "{written:?}"
    );
    // Byte for byte the outputs of the office run through the library
    // before the split (tests/outputs.rs).
    assert_eq!(
        crate::outputs::hashes(dir.path()),
        crate::outputs::fixture_hashes()
    );
}

#[path = "../examples/annual_glare.rs"]
mod annual_glare;

#[test]
fn the_annual_glare_example_matches_evalglare_on_dctimestep_pictures() {
    use daylight_testkit::{fixture, Fixtures::Workspace};
    let fx = fixture(Workspace, "glare");
    let dir = tempfile::tempdir().unwrap();
    let r = annual_glare::run(
        &fx.join("demo_view24.mtx"),
        &fixture(Workspace, "radiance/sky.smx"),
        &fx.join("demo-room-view.vf"),
        (24, 24),
        true,
        dir.path(),
        daylight::backend::Choice::Cpu,
    )
    .unwrap();
    // evalglare 3.06 on dctimestep's pictures of the same matrix and sky
    // (tests/fixtures/glare/make_view_fixture.sh): within 0.01 DGP.
    let text = std::fs::read_to_string(fx.join("demo_view24_evalglare.txt")).unwrap();
    let mut n = 0;
    for line in text.lines() {
        let (step, dgp) = line.split_once(' ').unwrap();
        let (step, want): (usize, f64) = (step.parse().unwrap(), dgp.parse().unwrap());
        let ours = r.glare.hours[step].dgp;
        assert!((ours - want).abs() < 0.01, "step {step}: {ours} vs {want}");
        n += 1;
    }
    assert!(n > 40);
    assert!(dir.path().join("glare.csv").exists());
}
