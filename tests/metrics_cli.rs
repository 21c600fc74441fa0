//! `daylight metrics | glare | report` end to end: the glare line of
//! evalglare's test image, metrics of a small CSV against hand counts, the
//! pictures and the report.

use daylight_testkit::{fixture, Fixtures::Workspace};

use crate::harness::{daylight, stderr};

/// The value after `name` in a `names: values` line.
fn value(out: &str, prefix: &str, name: &str) -> f64 {
    let line = out
        .lines()
        .find(|l| l.starts_with(prefix))
        .expect("line printed");
    let (names, values) = line.split_once(": ").unwrap();
    let names: Vec<&str> = names.split(',').collect();
    let values: Vec<&str> = values.split_whitespace().collect();
    let i = names.iter().position(|n| *n == name).unwrap();
    values[i].parse().unwrap()
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn glare_prints_evalglare_values_of_the_test_image() {
    let dir = tempfile::tempdir().unwrap();
    let img = fixture(Workspace, "glare/testimage.hdr");
    let args = [
        "glare", "-d", "-b", "2500", "-B", "0.4", "-L", "400", "500", "0.6", "1.2",
    ];
    let mut all: Vec<&str> = args.to_vec();
    all.push(img.to_str().unwrap());
    let o = daylight(dir.path(), &all);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    // evalglare 3.06: dgp 0.531073, E_v 6124.936725; band omega 2.423399.
    assert!((value(&out, "dgp", "dgp") - 0.531073).abs() < 1e-4, "{out}");
    assert!((value(&out, "dgp", "E_v") - 6124.936725).abs() < 0.1);
    assert!((value(&out, "band", "band:band_omega") - 2.423399).abs() < 1e-4);
    let o = daylight(dir.path(), &["glare", "missing.hdr"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("missing.hdr"), "{}", stderr(&o));
}

#[test]
fn metrics_of_a_small_grid_with_maps_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 2 sensors, 48 hours (2 days); sensor 0 at 500 lux from 8:00 to 11:59
    // (4 of the 10 occupied hours a day), sensor 1 always 50 lux.
    let mut csv = String::from("month,day,hour,s0,s1\n");
    for t in 0..48 {
        let h = t % 24;
        let e0 = if (8..12).contains(&h) { 500.0 } else { 0.0 };
        csv += &format!("1,{},{}.5,{e0},50\n", 1 + t / 24, h);
    }
    std::fs::write(d.join("desk.ill.csv"), csv).unwrap();
    std::fs::write(d.join("desk.pts"), "0 0 0.8 0 0 1\n1 0 0.8 0 0 1\n").unwrap();
    let o = daylight(
        d,
        &[
            "metrics",
            "desk.ill.csv",
            "--sensors",
            "desk.pts",
            "-o",
            "out",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    // DA: sensor 0 40%, sensor 1 0% -> mean 20%; cDA (40 + 50/300) / 2;
    // UDI below (60 + 100) / 2; sDA 0%; 20 occupied hours; no ASE input.
    let row = out.lines().find(|l| l.starts_with("desk")).unwrap();
    let w: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(
        &w[1..],
        ["2", "20", "20.0", "28.3", "80.0", "20.0", "0.0", "0.0", "-"],
        "{row}"
    );
    let per_sensor = std::fs::read_to_string(d.join("out/desk_metrics.csv")).unwrap();
    assert!(
        per_sensor.lines().nth(1).unwrap().starts_with("0,40.00,"),
        "{per_sensor}"
    );
    let png = image::open(d.join("out/desk_da.png")).unwrap();
    assert!(png.width() > 100 && png.height() > 100);
    let o = daylight(d, &["report", "out", "--title", "Desk"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(d.join("out/report.html")).unwrap();
    assert!(html.contains("desk_da.png") && html.contains("metrics_summary.csv"));
    // Mismatched sensor file: an error naming both files.
    std::fs::write(d.join("one.pts"), "0 0 0.8 0 0 1\n").unwrap();
    let o = daylight(
        d,
        &[
            "metrics",
            "desk.ill.csv",
            "--sensors",
            "one.pts",
            "-o",
            "out",
        ],
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("one.pts"), "{}", stderr(&o));
}
