//! `[metrics]` in a run (issue 17): bad tables refused before tracing with
//! the file and key named; the office with two window groups of operable
//! blinds (scenes/office/daylight-blinds.toml) run once, and its outputs
//! checked against each other: the LM-83 state schedule recomputed by
//! brute force from the honeybee-layout direct-sun arrays, the grid's
//! illuminance equal to the sum of each group's array in its scheduled
//! state, sDA, ASE and the LEED points recounted from the written
//! matrices, and every picture report.html names present.

use std::path::{Path, PathBuf};

use daylight::Project;
use daylight_testkit::{copy_office, fixture, Fixtures, Quiet, Weather};

/// A copy of the two-group office in `dir` (its config with `edit`
/// applied to the text); returns the config file.
fn blinds_office(dir: &Path, edit: &Edit) -> PathBuf {
    copy_office(dir, Weather::Year);
    let office = daylight_testkit::office();
    std::fs::copy(
        office.join("window_two_groups.rad"),
        dir.join("window_two_groups.rad"),
    )
    .unwrap();
    std::fs::copy(
        fixture(Fixtures::Bsdf, "simple_klems_through_trans.xml"),
        dir.join("clear.xml"),
    )
    .unwrap();
    let text = std::fs::read_to_string(office.join("daylight-blinds.toml"))
        .unwrap()
        .replace("\"../weather/oakland.epw\"", "\"oakland.epw\"")
        .replace(
            "\"../../crates/bsdf/tests/fixtures/simple_klems_through_trans.xml\"",
            "\"clear.xml\"",
        );
    assert!(text.contains("bsdf = \"clear.xml\""));
    let cfg = dir.join("daylight.toml");
    std::fs::write(&cfg, edit(text)).unwrap();
    cfg
}

/// A change to a config's text.
type Edit = dyn Fn(String) -> String;

fn plan_error(cfg: &Path) -> String {
    match Project::from_config(cfg).and_then(|p| p.plan()) {
        Ok(_) => panic!("{} was accepted", cfg.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_metrics_tables_name_the_file_and_the_key_before_tracing() {
    let d = tempfile::tempdir().unwrap();
    let cases: [(&str, &Edit, &str); 8] = [
        (
            "unknown key",
            &|t| t.replace("leed = true", "leed = true\nsda_percent = 50"),
            "sda_percent",
        ),
        (
            "occupancy",
            &|t| t.replace("occupancy = [8, 18]", "occupancy = [18, 8]"),
            "metrics.occupancy = [18, 8]",
        ),
        (
            "da",
            &|t| t.replace("# da = 300", "da = -300"),
            "metrics.da = -300",
        ),
        (
            "sda fraction",
            &|t| t.replace("# sda_fraction = 0.5", "sda_fraction = 50"),
            "metrics.sda_fraction = 50",
        ),
        (
            "lm83 without the direct sun",
            &|t| t.replace("direct_sun = true", "direct_sun = false"),
            "output.direct_sun",
        ),
        (
            "a schedule lm83 would overwrite",
            &|t| t.replace("name = \"east\"", "name = \"east\"\nschedule = \"s.csv\""),
            "windows[1].schedule",
        ),
        (
            "a cell area of zero",
            &|t| t.replace("area = 0.25", "area = 0"),
            "sensors[0].area = 0",
        ),
        (
            "a missing daylight hours file",
            &|t| {
                t.replace(
                    "# daylight_hours = \"daylight.csv\"",
                    "daylight_hours = \"none.csv\"",
                )
            },
            "metrics.daylight_hours",
        ),
    ];
    for (what, edit, expect) in cases {
        let cfg = blinds_office(d.path(), edit);
        let e = plan_error(&cfg);
        assert!(
            e.contains(expect) && e.contains(&cfg.display().to_string()),
            "{what}: {e}"
        );
    }
    // Nothing was traced or written.
    assert!(!d.path().join("results-blinds").exists());
}

/// A `.npy` of float32 as (rows, cols, values).
fn npy(path: &Path) -> (usize, usize, Vec<f32>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x93NUMPY\x01\x00", "{}", path.display());
    let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
    let h = std::str::from_utf8(&b[10..10 + hl]).unwrap();
    assert!(h.contains("'descr': '<f4'"), "{h}");
    let shape = &h[h.find("'shape': (").unwrap() + 10..];
    let shape = &shape[..shape.find(')').unwrap()];
    let dims: Vec<usize> = shape
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let data: Vec<f32> = b[10 + hl..]
        .chunks(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    assert_eq!(data.len(), dims[0] * dims[1]);
    (dims[0], dims[1], data)
}

#[test]
fn operated_blinds_schedule_products_metrics_and_report_agree() {
    let d = tempfile::tempdir().unwrap();
    let cfg = blinds_office(d.path(), &|t| {
        t.replace(
            "preset = \"draft\"\nbackend = \"auto\"",
            "preset = \"draft\"\nbackend = \"cpu\"\nsamples = 256",
        )
    });
    Project::from_config(&cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap();
    let out = d.path().join("results-blinds");
    let up: Vec<usize> = std::fs::read_to_string(out.join("sun-up-hours.txt"))
        .unwrap()
        .lines()
        .map(|l| l.parse::<f64>().unwrap().floor() as usize)
        .collect();
    let groups = ["west", "east"];
    // arrays[group][state] = (total, direct), sensors x sun-up hours.
    let arrays: Vec<Vec<(Vec<f32>, Vec<f32>)>> = groups
        .iter()
        .map(|g| {
            (0..2)
                .map(|s| {
                    let dir = out.join(format!("{g}/{s}_{g}"));
                    let (n, m, total) = npy(&dir.join("total/desks.npy"));
                    let (n2, m2, direct) = npy(&dir.join("direct/desks.npy"));
                    assert_eq!((n, m, n2, m2), (140, up.len(), 140, up.len()));
                    (total, direct)
                })
                .collect()
        })
        .collect();
    let n = 140;
    let m = up.len();
    let at = |a: &[f32], s: usize, j: usize| a[s * m + j] as f64;
    // LM-83 by brute force: the share of sensors (equal areas) at 1000 lux
    // or more with the groups as given; more than 2% fails.
    let sunlit = |closed: [bool; 2], j: usize| {
        (0..n)
            .filter(|&s| {
                (0..2)
                    .map(|g| at(&arrays[g][usize::from(closed[g])].1, s, j))
                    .sum::<f64>()
                    >= 1000.0
            })
            .count()
    };
    let mut expect = [vec!["open"; 8760], vec!["open"; 8760]];
    let mut failing = 0;
    for (j, &h) in up.iter().enumerate() {
        if !(8..18).contains(&(h % 24)) || sunlit([false, false], j) * 50 <= n {
            continue; // count / n > 0.02  <=>  count * 50 > n
        }
        let own = |g: usize| {
            (0..n)
                .filter(|&s| at(&arrays[g][0].1, s, j) >= 1000.0)
                .count()
        };
        let first = if own(1) > own(0) { 1 } else { 0 };
        let mut closed = [false; 2];
        closed[first] = true;
        if sunlit(closed, j) * 50 > n {
            closed = [true, true];
        }
        for g in 0..2 {
            if closed[g] {
                expect[g][h] = "closed";
            }
        }
        if sunlit(closed, j) * 50 > n {
            failing += 1;
        }
    }
    for (g, name) in groups.iter().enumerate() {
        let got = std::fs::read_to_string(out.join(format!("metrics/{name}.states.csv"))).unwrap();
        let got: Vec<&str> = got.lines().collect();
        assert_eq!(got.len(), 8760);
        let diff = (0..8760).filter(|&h| got[h] != expect[g][h]).count();
        assert_eq!(
            diff, 0,
            "{name}: {diff} hours differ from the brute-force schedule"
        );
    }
    assert!(expect[0].contains(&"closed") && expect[1].contains(&"closed"));
    let fail_lines = std::fs::read_to_string(out.join("metrics/failing_hours.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(fail_lines, failing);

    // The grid's illuminance is each group's array in its scheduled state.
    let (ill, _) = daylight_matrix::io::read(out.join("desks.ill.mtx")).unwrap();
    assert_eq!((ill.rows(), ill.cols()), (8760, n));
    let mut worst = 0.0f64;
    for (j, &h) in up.iter().enumerate() {
        for s in 0..n {
            let sum: f64 = (0..2)
                .map(|g| at(&arrays[g][usize::from(expect[g][h] == "closed")].0, s, j))
                .sum();
            let e = ill.element(h, s)[0] as f64;
            worst = worst.max((e - sum).abs() / (1.0 + sum));
        }
    }
    assert!(worst < 1e-4, "illuminance against the groups' sum: {worst}");

    // sDA, ASE and the LEED points recounted from the matrices.
    let occ: Vec<usize> = (0..8760).filter(|h| (8..18).contains(&(h % 24))).collect();
    let sda = (0..n)
        .filter(|&s| {
            occ.iter()
                .filter(|&&h| ill.element(h, s)[0] >= 300.0)
                .count()
                * 2
                >= occ.len()
        })
        .count() as f64
        / n as f64;
    let index: std::collections::HashMap<usize, usize> =
        up.iter().enumerate().map(|(j, &h)| (h, j)).collect();
    let ase = (0..n)
        .filter(|&s| {
            occ.iter()
                .filter(|h| {
                    index.get(h).is_some_and(|&j| {
                        at(&arrays[0][0].1, s, j) + at(&arrays[1][0].1, s, j) >= 1000.0
                    })
                })
                .count()
                > 250
        })
        .count() as f64
        / n as f64;
    let summary = std::fs::read_to_string(out.join("metrics/summary.csv")).unwrap();
    let head: Vec<&str> = summary.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = summary.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| row[head.iter().position(|h| *h == name).unwrap()];
    assert_eq!(col("sda_pct"), format!("{:.2}", 100.0 * sda));
    assert_eq!(col("ase_pct"), format!("{:.2}", 100.0 * ase));
    assert_eq!(col("failing_hours"), failing.to_string());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics/summary.json")).unwrap())
            .unwrap();
    let points = json["leed_option1"]["points"].as_u64().unwrap();
    let table = if sda >= 0.75 {
        3
    } else if sda >= 0.55 {
        2
    } else if sda >= 0.40 {
        1
    } else {
        0
    };
    let extra = u64::from(sda >= 0.55 && table < 3);
    assert_eq!(points, if failing > 0 { 0 } else { table + extra });

    // Every picture the report names exists and is a PNG; every picture
    // written is named.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let named: Vec<&str> = html
        .split("<img src=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert!(named.len() >= 7, "{named:?}");
    for p in &named {
        let bytes = std::fs::read(out.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
        assert_eq!(&bytes[..4], b"\x89PNG", "{p}");
    }
    for e in std::fs::read_dir(out.join("report")).unwrap() {
        let name = format!("report/{}", e.unwrap().file_name().to_string_lossy());
        assert!(
            named.contains(&name.as_str()),
            "{name} is not in the report"
        );
    }
    for must in [
        "blinds_west.png",
        "blinds_east.png",
        "desks_da.png",
        "desks_sunlit_share.png",
    ] {
        assert!(named.iter().any(|p| p.ends_with(must)), "{must}");
    }
}

/// Every file of a results folder below `dir`, as (relative name, bytes),
/// sorted; report.html and the pictures are left out (the report names
/// the folder it was written in).
fn files_below(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, d: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let name = p.strip_prefix(root).unwrap().display().to_string();
                let skip = name.starts_with('.')
                    || name.ends_with(".html")
                    || name.ends_with(".png")
                    || name.ends_with(".svg")
                    || name.starts_with("summary.");
                if !skip {
                    out.push((name, std::fs::read(&p).unwrap()));
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Issue 23: the metrics, the LM-83 blinds (whose 2% is of the grid's
/// whole area) and the honeybee layout's arrays are gathered a block of
/// sensors at a time, and come out the same, byte for byte, with blocks
/// of 32 sensors (five blocks, the last of 12) as with the grid whole.
#[test]
fn metrics_blinds_and_honeybee_arrays_are_the_same_whatever_the_block_size() {
    let d = tempfile::tempdir().unwrap();
    let cfg = blinds_office(d.path(), &|t| {
        t.replace(
            "preset = \"draft\"\nbackend = \"auto\"",
            "preset = \"draft\"\nbackend = \"cpu\"\nsamples = 64",
        )
    });
    let mut folders = Vec::new();
    for (block, out) in [(140, "whole"), (32, "blocks")] {
        let mut p = Project::from_config(&cfg).unwrap();
        p.simulation_mut().block_sensors = Some(block);
        p.set_output_dir(out);
        let plan = p.plan().unwrap();
        assert_eq!(plan.resources().block_sensors, block);
        plan.run(&mut Quiet).unwrap();
        folders.push(files_below(&d.path().join(out)));
    }
    let names: Vec<&str> = folders[0].iter().map(|(n, _)| n.as_str()).collect();
    for want in [
        "metrics/desks.csv",
        "metrics/west.states.csv",
        "metrics/failing_hours.csv",
        "dynamic_schedule.json",
        "west/1_west/direct/desks.npy",
        "east/0_east/total/desks.npy",
        "desks.ill.mtx",
    ] {
        assert!(names.contains(&want), "{want} written: {names:?}");
    }
    assert_eq!(
        names,
        folders[1]
            .iter()
            .map(|(n, _)| n.as_str())
            .collect::<Vec<_>>()
    );
    for ((name, a), (_, b)) in folders[0].iter().zip(&folders[1]) {
        assert!(
            a == b,
            "{name} differs between blocks of 32 and the grid whole"
        );
    }
    // The blinds do close: the schedule is not all open.
    let states = std::fs::read_to_string(d.path().join("whole/metrics/west.states.csv")).unwrap();
    assert!(
        states.contains("closed") && states.contains("open"),
        "{}",
        &states[..200.min(states.len())]
    );
}
