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
