//! `daylight timestep` against the real dctimestep, and its failures.

use daylight_testkit::fixture;
use daylight_testkit::Fixtures::{Bsdf, Workspace};

use crate::harness::{data_tokens, daylight, files_in, stderr};

fn fx(name: &str) -> String {
    fixture(Workspace, &format!("radiance/{name}"))
        .to_string_lossy()
        .into_owned()
}

#[test]
fn two_phase_matches_dctimestep_token_for_token() {
    let dir = tempfile::tempdir().unwrap();
    let out = daylight(
        dir.path(),
        &[
            "timestep",
            &fx("dc.mtx"),
            &fx("sky.smx"),
            "--backend",
            "cpu",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let ours = String::from_utf8(out.stdout).unwrap();
    let theirs =
        std::fs::read_to_string(fixture(Workspace, "radiance/dc_sky.dctimestep.mtx")).unwrap();
    assert!(
        ours.starts_with("#?RADIANCE\ndaylight timestep "),
        "{ours:.80}"
    );
    let (a, b) = (data_tokens(&ours), data_tokens(&theirs));
    assert_eq!(a.len(), 6 * 56 * 3);
    assert_eq!(a, b);
}

#[test]
fn three_phase_matches_dctimestep() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "timestep",
        &fx("v.mtx"),
        &fx("t.mtx"),
        &fx("d.mtx"),
        &fx("sky.smx"),
        "--backend",
        "cpu",
        "-o",
        "res.mtx",
        "--format",
        "double",
    ];
    let out = daylight(dir.path(), &args);
    assert!(out.status.success(), "{}", stderr(&out));
    let (ours, h) = daylight::matrix::io::read(dir.path().join("res.mtx")).unwrap();
    assert!(h.lines[0].starts_with("daylight timestep"));
    let (theirs, _) =
        daylight::matrix::io::read(fixture(Workspace, "radiance/vtds.dctimestep.mtx")).unwrap();
    // Our association ((V.T.D).S) differs from dctimestep's V.(T.(D.S)):
    // equal to rounding of the 7-digit ascii reference.
    for (a, b) in ours.data().iter().zip(theirs.data()) {
        assert!((a - b).abs() <= 2e-6 * b.abs().max(1e-30), "{a} vs {b}");
    }
}

#[test]
fn a_window_xml_file_can_stand_for_t() {
    let dir = tempfile::tempdir().unwrap();
    let xml = fixture(Bsdf, "blinds30.xml").to_string_lossy().into_owned();
    let args = [
        "timestep",
        &fx("v145.mtx"),
        &xml,
        &fx("d.mtx"),
        &fx("sky.smx"),
        "--backend",
        "cpu",
    ];
    let out = daylight(dir.path(), &args);
    assert!(out.status.success(), "{}", stderr(&out));
    let ours = data_tokens(&String::from_utf8(out.stdout).unwrap());
    let theirs = data_tokens(
        &std::fs::read_to_string(fixture(Workspace, "radiance/vtds_xml.dctimestep.mtx")).unwrap(),
    );
    assert_eq!(ours.len(), theirs.len());
    for (a, b) in ours.iter().zip(&theirs) {
        let (a, b): (f64, f64) = (a.parse().unwrap(), b.parse().unwrap());
        assert!((a - b).abs() <= 2e-6 * b.abs().max(1e-30), "{a} vs {b}");
    }
}

#[test]
fn hour_selection_takes_a_column_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = daylight(
        dir.path(),
        &[
            "timestep",
            &fx("dc.mtx"),
            &fx("sky.smx"),
            "--backend",
            "cpu",
            "-n",
            "5",
            "--start",
            "3",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let ours = data_tokens(&String::from_utf8(out.stdout).unwrap());
    let theirs = data_tokens(
        &std::fs::read_to_string(fixture(Workspace, "radiance/dc_sky.dctimestep.mtx")).unwrap(),
    );
    assert_eq!(ours.len(), 6 * 5 * 3);
    for r in 0..6 {
        assert_eq!(
            ours[r * 15..(r + 1) * 15],
            theirs[r * 168 + 9..r * 168 + 24]
        );
    }
}

/// Each broken input fails naming the file and the cause, leaving no output.
#[test]
fn broken_inputs_fail_with_file_and_cause_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let good = std::fs::read_to_string(fixture(Workspace, "radiance/dc.mtx")).unwrap();
    let (head, body) = good.split_once("\n\n").unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "truncated.mtx",
            format!("{head}\n\n{}", &body[..body.len() / 2]),
            "truncated data",
        ),
        (
            "nrows.mtx",
            good.replace("NROWS=6", "NROWS=7"),
            "truncated data",
        ),
        (
            "morerows.mtx",
            good.replace("NROWS=6", "NROWS=5"),
            "more data than",
        ),
        (
            "format.mtx",
            good.replace("FORMAT=ascii", "FORMAT=rgbe"),
            "unknown FORMAT=\"rgbe\"",
        ),
        (
            "nan.mtx",
            format!("{head}\n\nnan {}", body.split_once(' ').unwrap().1),
            "not a finite number: \"nan\"",
        ),
        (
            "dims.mtx",
            good.replace("NCOLS=146", "NCOLS=73")
                .replace("NROWS=6", "NROWS=12"),
            "is 12x73 but SKY",
        ),
    ];
    for (name, text, _) in &cases {
        std::fs::write(p.join(name), text).unwrap();
    }
    let before = files_in(p);
    for (name, _, cause) in &cases {
        let out = daylight(
            p,
            &[
                "timestep",
                name,
                &fx("sky.smx"),
                "-o",
                "out.mtx",
                "--backend",
                "cpu",
            ],
        );
        assert!(!out.status.success(), "{name} should fail");
        let err = stderr(&out);
        assert!(err.contains(name), "{name}: {err}");
        assert!(err.contains(cause), "{name}: expected {cause:?} in {err}");
        assert_eq!(files_in(p), before, "{name} left files behind");
    }
    // The NaN case also names the line (header of 7 lines + blank = line 8).
    let out = daylight(
        p,
        &["timestep", "nan.mtx", &fx("sky.smx"), "--backend", "cpu"],
    );
    assert!(stderr(&out).contains("nan.mtx:8:"), "{}", stderr(&out));
}
