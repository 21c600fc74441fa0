//! Sensor grids generated from the model (issue 17): `[[sensors]] from`
//! lays a grid over the office's floor, the same points as its hand-made
//! `sensors.pts` (0.5 m cells, 0.5 m from the walls, 0.8 m up); the
//! office in feet (`!xform -s 1/0.3048` of the metre model, lengths in
//! feet) prints the same m2 and the same metrics; names that match
//! nothing and unknown units are refused before tracing, with the file,
//! key and value.

use std::path::{Path, PathBuf};

use daylight::matrix::io;
use daylight::Project;
use daylight_testkit::{copy_office, Quiet, Weather};

/// Feet in a metre (1 / 0.3048, exactly as `scene.units = "ft"` reads).
const FT: f64 = 1.0 / 0.3048;

/// The office (three-day weather, draft, few paths) in `dir` with a
/// config of `scene` (the `[scene]` lines) and `sensors` (the
/// `[[sensors]]` table's lines); returns the config file.
fn office(dir: &Path, scene: &str, sensors: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    copy_office(dir, Weather::Test);
    let cfg = dir.join("daylight.toml");
    std::fs::write(
        &cfg,
        format!(
            "[site]\nweather = \"test.wea\"\n[scene]\n{scene}\n\
             [[sensors]]\n{sensors}\n\
             [simulation]\nbackend = \"cpu\"\ntracer = \"cpu\"\npreset = \"draft\"\nsamples = 64\nseed = 7\n\
             [metrics]\noccupancy = [8, 18]\n"
        ),
    )
    .unwrap();
    cfg
}

const METRES: &str = "files = [\"office.rad\", \"window_blinds_bsdf.rad\"]";

/// The generated grid's lines, lengths given in metres times `k`.
fn floor_grid(k: f64) -> String {
    format!(
        "from = \"floor\"\nspacing = {}\nheight = {}\nmargin = {}",
        0.5 * k,
        0.8 * k,
        0.5 * k
    )
}

fn plan_error(cfg: &Path) -> String {
    match Project::from_config(cfg).and_then(|p| p.plan()) {
        Ok(_) => panic!("{} planned", cfg.display()),
        Err(e) => e.to_string(),
    }
}

/// The positions of a `.pts` text.
fn positions(text: &str) -> Vec<[f64; 3]> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|w| w.parse().unwrap()).collect();
            assert_eq!(v.len(), 6, "{l}");
            assert_eq!(&v[3..], [0.0, 0.0, 1.0], "faces up: {l}");
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// The office's floor is x 0..6 by y 0..8 (room.rad): 0.5 m cells
/// centred in it sit at 0.25 .. 5.75 and 0.25 .. 7.75; 0.5 m from the
/// walls keeps x 0.75 .. 5.25 (10) by y 0.75 .. 7.25 (14), x fastest,
/// 0.8 m up: 140 points, by hand, and the office's own sensors.pts.
fn office_desk_points() -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for j in 0..14 {
        for i in 0..10 {
            v.push([0.75 + 0.5 * i as f64, 0.75 + 0.5 * j as f64, 0.8]);
        }
    }
    v
}

fn summary_row(out: &Path) -> Vec<(String, String)> {
    let s = std::fs::read_to_string(out.join("metrics/summary.csv")).unwrap();
    let mut l = s.lines();
    let head: Vec<String> = l.next().unwrap().split(',').map(String::from).collect();
    let row: Vec<String> = l.next().unwrap().split(',').map(String::from).collect();
    head.into_iter().zip(row).collect()
}

#[test]
fn sensor_grids_office_floor_in_metres_and_feet() {
    let dir = tempfile::tempdir().unwrap();
    let m_dir = dir.path().join("m");
    let cfg_m = office(&m_dir, METRES, &floor_grid(1.0));
    let plan = Project::from_config(&cfg_m).unwrap().plan().unwrap();
    assert_eq!(plan.grids()[0].name, "floor", "the name defaults to from");
    assert!(
        plan.notes()
            .iter()
            .any(|n| n.contains("140 points generated over \"floor\" (35.00 m2")),
        "{:?}",
        plan.notes()
    );
    plan.run(&mut Quiet).unwrap();
    let out_m = m_dir.join("results");
    let pts = std::fs::read_to_string(out_m.join("floor.pts")).unwrap();
    let got = positions(&pts);
    let want = office_desk_points();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert!((0..3).all(|k| (g[k] - w[k]).abs() < 1e-12), "{g:?} {w:?}");
    }
    // The office's hand-made grid is the same points.
    let desks = positions(&std::fs::read_to_string(m_dir.join("sensors.pts")).unwrap());
    assert_eq!(desks.len(), 140);
    for (g, w) in got.iter().zip(&desks) {
        assert!((0..3).all(|k| (g[k] - w[k]).abs() < 1e-9), "{g:?} {w:?}");
    }
    // One area per point, 0.25 m2, summing to the 35 m2 printed.
    let areas: Vec<f64> = std::fs::read_to_string(out_m.join("floor.areas"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(areas, vec![0.25; 140]);
    let row_m = summary_row(&out_m);
    let col =
        |row: &[(String, String)], k: &str| row.iter().find(|(h, _)| h == k).unwrap().1.clone();
    assert_eq!(col(&row_m, "area_m2"), "35.000");
    // The written files are a sensor grid as any other: a config naming
    // them plans the same senders.
    std::fs::copy(out_m.join("floor.pts"), m_dir.join("floor.pts")).unwrap();
    std::fs::copy(out_m.join("floor.areas"), m_dir.join("floor.areas")).unwrap();
    let cfg_f = office(
        &m_dir,
        METRES,
        "name = \"floor\"\nfile = \"floor.pts\"\nareas = \"floor.areas\"",
    );
    let again = Project::from_config(&cfg_f).unwrap().plan().unwrap();
    assert_eq!(again.grids()[0].senders, plan.grids()[0].senders);

    // The same office in feet: the metre model scaled by 1/0.3048, the
    // grid's lengths in feet. The points are the metre points in feet;
    // the areas printed are m2, the same; the illuminance and metrics
    // are those of the metre model (lux do not depend on the unit).
    let ft_dir = dir.path().join("ft");
    std::fs::create_dir_all(&ft_dir).unwrap();
    copy_office(&ft_dir, Weather::Test);
    std::fs::write(
        ft_dir.join("office_ft.rad"),
        format!("!xform -s {FT} office.rad\n!xform -s {FT} window_blinds_bsdf.rad\n"),
    )
    .unwrap();
    let cfg_ft = office(
        &ft_dir,
        "files = [\"office_ft.rad\"]\nunits = \"ft\"",
        &floor_grid(FT),
    );
    let plan_ft = Project::from_config(&cfg_ft).unwrap().plan().unwrap();
    assert!(plan_ft.describe().contains("scene units: ft"));
    plan_ft.run(&mut Quiet).unwrap();
    let out_ft = ft_dir.join("results");
    let got_ft = positions(&std::fs::read_to_string(out_ft.join("floor.pts")).unwrap());
    assert_eq!(got_ft.len(), 140);
    for (g, w) in got_ft.iter().zip(&want) {
        assert!(
            (0..3).all(|k| (g[k] - w[k] * FT).abs() < 1e-9),
            "{g:?} {w:?}"
        );
    }
    let row_ft = summary_row(&out_ft);
    assert_eq!(col(&row_ft, "area_m2"), "35.000");
    let (ill_m, _) = io::read(out_m.join("floor.ill.mtx")).unwrap();
    let (ill_ft, _) = io::read(out_ft.join("floor.ill.mtx")).unwrap();
    assert_eq!(ill_m.data().len(), ill_ft.data().len());
    let (mut worst, mut sum_m, mut sum_ft) = (0.0f64, 0.0f64, 0.0f64);
    for (a, b) in ill_m.data().iter().zip(ill_ft.data()) {
        let (a, b) = (*a as f64, *b as f64);
        sum_m += a;
        sum_ft += b;
        worst = worst.max((a - b).abs() / a.abs().max(1.0));
    }
    eprintln!(
        "metres vs feet: grid total {sum_m:.1} / {sum_ft:.1} lux, worst relative difference {worst:.2e}"
    );
    assert!(
        (sum_m - sum_ft).abs() <= 1e-3 * sum_m,
        "grid totals {sum_m} / {sum_ft}"
    );
    for k in [
        "sensors",
        "occupied_hours",
        "da_pct",
        "cda_pct",
        "udi_within_pct",
        "sda_pct",
    ] {
        assert_eq!(col(&row_m, k), col(&row_ft, k), "{k}");
    }
}

#[test]
fn sensor_grids_bad_input_is_refused_before_tracing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A name no polygon has: the file, key, value and the nearest names.
    let cfg = office(d, METRES, "from = \"flor\"\nspacing = 0.5\nheight = 0.8");
    let e = plan_error(&cfg);
    assert!(e.contains(&cfg.display().to_string()), "{e}");
    assert!(e.contains("sensors[0].from = \"flor\""), "{e}");
    assert!(e.contains("nearest names are floor"), "{e}");
    assert!(!d.join("results").exists(), "nothing written: {e}");
    // An unknown unit: the file, the key's line, the value, the accepted.
    let cfg = office(d, &format!("{METRES}\nunits = \"yd\""), &floor_grid(1.0));
    let e = match Project::from_config(&cfg) {
        Ok(_) => panic!("units = yd read"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains(&cfg.display().to_string()), "{e}");
    assert!(e.contains("units") && e.contains("yd"), "{e}");
    for u in ["`m`", "`ft`", "`mm`", "`in`"] {
        assert!(e.contains(u), "{u} in {e}");
    }
    // Spacing, height and margin out of range, each named with its value.
    for (lines, want) in [
        ("spacing = 0\nheight = 0.8", "sensors[0].spacing = 0"),
        ("spacing = -1\nheight = 0.8", "sensors[0].spacing = -1"),
        ("spacing = nan\nheight = 0.8", "sensors[0].spacing = NaN"),
        ("spacing = inf\nheight = 0.8", "sensors[0].spacing = inf"),
        (
            "height = 0.8",
            "sensors[0].spacing: a grid from \"floor\" needs a spacing (in m",
        ),
        ("spacing = 0.5\nheight = -0.1", "sensors[0].height = -0.1"),
        (
            "spacing = 0.5",
            "sensors[0].height: a grid from \"floor\" needs a height",
        ),
        (
            "spacing = 0.5\nheight = 0.8\nmargin = -1",
            "sensors[0].margin = -1",
        ),
        // The room is 6 m wide: 3 m from every wall leaves no cell centre.
        (
            "spacing = 0.5\nheight = 0.8\nmargin = 3",
            "sensors[0].margin = 3: no point",
        ),
        (
            "spacing = 0.5\nheight = 0.8\narea = 1",
            "sensors[0].area: a generated grid's cell areas are its spacing squared",
        ),
    ] {
        let cfg = office(d, METRES, &format!("from = \"floor\"\n{lines}"));
        let e = plan_error(&cfg);
        assert!(e.contains(want), "{lines:?}: {e}");
        assert!(e.contains(&cfg.display().to_string()), "{e}");
    }
    // Neither a file nor a floor; both.
    let cfg = office(d, METRES, "name = \"x\"");
    assert!(plan_error(&cfg).contains("give a sensor file"));
    let cfg = office(
        d,
        METRES,
        "name = \"x\"\nfile = \"sensors.pts\"\nfrom = \"floor\"\nspacing = 1\nheight = 1",
    );
    assert!(plan_error(&cfg).contains("sensors[0].file: give either file or from"));
    // The scene's own material names a grid too: floor_mat is the floor's.
    let cfg = office(
        d,
        METRES,
        "from = \"floor_mat\"\nspacing = 0.5\nheight = 0.8\nmargin = 0.5",
    );
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    assert_eq!(plan.grids()[0].senders.len(), 140);
}
