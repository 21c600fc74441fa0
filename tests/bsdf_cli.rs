//! `daylight bsdf info | klems | eval` run as a user would.

use std::process::Command;

use daylight_testkit::{fixture, Fixtures::Bsdf};

fn daylight(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_daylight"))
        .args(args)
        .output()
        .expect("run daylight");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn eval_prints_the_straight_through_value() {
    let f = fixture(Bsdf, "blinds_20deg_t45_tensortree4.xml");
    let (ok, out, err) = daylight(&[
        "bsdf",
        "eval",
        f.to_str().unwrap(),
        "--in",
        "0",
        "0",
        "--out",
        "180",
        "0",
    ]);
    assert!(ok, "{err}");
    let v: f64 = out.trim().parse().unwrap();
    // the file's straight-through cell holds 151.9 (pyradiance: 151.9158)
    assert!((v - 151.9).abs() < 1e-3, "{v}");
}

#[test]
fn klems_writes_t_that_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let t = dir.path().join("T.mtx");
    let f = fixture(Bsdf, "blinds30.xml");
    let (ok, _, err) = daylight(&[
        "bsdf",
        "klems",
        f.to_str().unwrap(),
        "-o",
        t.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let (m, _) = daylight_matrix::io::read(&t).unwrap();
    assert_eq!((m.rows(), m.cols()), (145, 145));
    let (want, _) = daylight_matrix::io::read(fixture(Bsdf, "blinds30.T.mtx")).unwrap();
    // as rmtxop -ff within 1e-6 relative
    for (a, b) in m.data().iter().zip(want.data()) {
        assert!((a - b).abs() <= 1e-6 * b.abs(), "{a} vs {b}");
    }
}

#[test]
fn info_reports_totals_and_warns_when_non_physical() {
    let (ok, out, err) = daylight(&[
        "bsdf",
        "info",
        fixture(Bsdf, "blinds30.xml").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("normal incidence from the front: R 0.2368  T 0.3665"),
        "{out}"
    );
    assert!(!out.contains("warning"), "{out}");
    let (ok, out, _) = daylight(&[
        "bsdf",
        "info",
        fixture(Bsdf, "simple_klems_spot_trans.xml")
            .to_str()
            .unwrap(),
    ]);
    assert!(ok);
    assert!(out.contains("warning: non-physical"), "{out}");
}

#[test]
fn malformed_file_is_an_error_with_location() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.xml");
    std::fs::write(&bad, "<WindowElement><Optical><Layer>").unwrap();
    let (ok, _, err) = daylight(&["bsdf", "info", bad.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("bad.xml") && err.contains("at byte"), "{err}");
}
