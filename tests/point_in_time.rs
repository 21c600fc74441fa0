//! `[[point_in_time]]` (issue 17): one moment's sky (gensky's CIE skies,
//! gendaylit's Perez sky) at the sensor grids and views, and daylight
//! factors. Analytic checks on an open plane (an unobstructed horizontal
//! sensor under the CIE overcast sky reads `7/9 pi Lz`, less the 0.142%
//! gensky's horizon blend takes; its daylight factor is 100% less the
//! same; under a clear sky with the sun, the sky's integral plus the
//! sun's `L omega sin(altitude)`), the demo room against Radiance 6.0a's
//! rtrace through the same skies (tests/fixtures/point_in_time,
//! make_fixtures.sh), and bad tables refused with the file and key.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use daylight::project::PointInTimeGrid;
use daylight::Project;
use daylight_sky::gensky::{Brightness, CieSky, GenskyOptions, SunPlace};
use daylight_sky::{Gensky, SkyFunction};
use daylight_testkit::{fixture, root, Fixtures, Quiet};

fn weather() -> String {
    root()
        .join("scenes/weather/oakland.epw")
        .display()
        .to_string()
}

/// A project in `dir` with `scene` (text), `sensors` (.pts text) and the
/// rest of the config `extra`.
fn project(dir: &Path, scene: &str, sensors: &str, extra: &str) -> PathBuf {
    std::fs::write(dir.join("scene.rad"), scene).unwrap();
    std::fs::write(dir.join("grid.pts"), sensors).unwrap();
    let cfg = dir.join("daylight.toml");
    std::fs::write(
        &cfg,
        format!(
            "[site]\nweather = {:?}\n[scene]\nfiles = [\"scene.rad\"]\n\
             [[sensors]]\nname = \"grid\"\nfile = \"grid.pts\"\n{extra}",
            weather()
        ),
    )
    .unwrap();
    cfg
}

fn moments(cfg: &Path) -> Vec<PointInTimeGrid> {
    Project::from_config(cfg)
        .unwrap()
        .plan()
        .unwrap()
        .point_in_time(&mut Quiet)
        .unwrap()
}

const PLANE: &str = "void plastic ground_mat\n0\n0\n5 .2 .2 .2 0 0\n\
    ground_mat polygon ground\n0\n0\n12 -1000 -1000 0  1000 -1000 0  1000 1000 0  -1000 1000 0\n";

/// The Oakland site as gensky takes it (`-a 37.72 -o 122.22 -m 120`).
fn oakland() -> daylight_sky::solar::Site {
    daylight_sky::solar::Site::from_degrees(37.72, 122.22, 120.0)
}

/// The horizontal irradiance of `f` over the upper hemisphere, by a fine
/// midpoint rule in (sin altitude, azimuth).
fn horizontal(f: &dyn SkyFunction) -> f64 {
    let (nz, na) = (2000, 720);
    let mut e = 0.0;
    for i in 0..nz {
        let z = (i as f64 + 0.5) / nz as f64;
        let c = (1. - z * z).sqrt();
        for j in 0..na {
            let a = 2. * PI * (j as f64 + 0.5) / na as f64;
            e += f.radiance([c * a.sin(), c * a.cos(), z]) * z;
        }
    }
    e * 2. * PI / (nz * na) as f64
}

#[test]
fn point_in_time_open_plane_overcast_is_seven_ninths_pi_lz_and_its_daylight_factor_100_percent() {
    let d = tempfile::tempdir().unwrap();
    let cfg = project(
        d.path(),
        PLANE,
        "0 0 0.8 0 0 1\n30 -20 0.01 0 0 1\n",
        "[simulation]\npreset = \"draft\"\n\
         [[point_in_time]]\nname = \"df\"\nsky = \"cie-overcast\"\n\
         [[point_in_time]]\nname = \"zenith\"\nsky = \"cie-overcast\"\nzenith_radiance = 30.0\n",
    );
    let r = moments(&cfg);
    assert_eq!(r.len(), 2);
    assert_eq!(r[0].command, "gensky -ang 45 0 -c -B 558.659 -g 0.2");
    // gensky's horizon blend: the upper hemisphere's sky fades into the
    // ground within about 15 degrees of the horizon, 0.142% of 7/9 pi Lz.
    let blend = 0.99858;
    for df in r[0].daylight_factor.as_ref().unwrap() {
        assert!((df / 100.0 / blend - 1.0).abs() < 2e-3, "DF {df}%");
    }
    // -b 30: E = 7/9 pi Lz, 179 lm/W.
    let analytic = 7.0 / 9.0 * PI * 30.0 * 179.0;
    for lux in &r[1].lux {
        assert!(
            (lux / analytic / blend - 1.0).abs() < 2e-3,
            "{lux} lux, analytic {analytic}"
        );
    }
}

#[test]
fn point_in_time_open_plane_under_a_clear_sky_is_the_sky_integral_plus_the_sun() {
    let d = tempfile::tempdir().unwrap();
    let cfg = project(
        d.path(),
        PLANE,
        "0 0 0.8 0 0 1\n",
        "[simulation]\npreset = \"draft\"\n\
         [[point_in_time]]\nname = \"clear\"\nsky = \"cie-clear\"\ntime = \"6/21 10:30\"\n",
    );
    let r = moments(&cfg);
    assert_eq!(
        r[0].command,
        "gensky 6 21 10.5 -a 37.72 -o 122.22 -m 120 +s -g 0.2"
    );
    let o = GenskyOptions {
        site: oakland(),
        ..GenskyOptions::new(
            CieSky::Clear,
            SunPlace::Time {
                month: 6,
                day: 21,
                hour: 10.5,
                solar_time: false,
                year: None,
            },
        )
    };
    let g = Gensky::new(&o).unwrap();
    let sun = g.sun().unwrap();
    let expected = 179.0 * (horizontal(&g) + sun.normal_irradiance() * sun.direction[2]);
    let lux = r[0].lux[0];
    assert!(
        (lux / expected - 1.0).abs() < 5e-3,
        "{lux} lux, expected {expected}"
    );
    let _ = Brightness::Default;
}

/// Radiance's mean and standard error per (sky, index) of a fixture.
fn reference(name: &str) -> Vec<(String, Vec<f64>)> {
    let text = std::fs::read_to_string(fixture(Fixtures::Workspace, name)).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let t: Vec<&str> = l.split_whitespace().collect();
            (
                t[0].to_string(),
                t[1..].iter().map(|v| v.parse().unwrap()).collect(),
            )
        })
        .collect()
}

/// Our runs of the demo room, each with its own seed.
const SEEDS: u64 = 8;

/// The mean of `v` and its standard error.
fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// The demo room's studies, as make_fixtures.sh makes them with Radiance.
const STUDIES: &str = r#"
[[point_in_time]]
name = "overcast"
sky = "cie-overcast"
[[point_in_time]]
name = "clear-sun"
sky = "cie-clear"
time = "12/21 12:00"
[[point_in_time]]
name = "clear-no-sun"
sky = "cie-clear"
sun = false
time = "12/21 12:00"
[[point_in_time]]
name = "intermediate-sun"
sky = "cie-intermediate"
time = "3/21 10:00"
[[point_in_time]]
name = "perez-cloudy"
sky = "perez"
weather_hour = "3/21 11"
[[point_in_time]]
name = "perez-sunny"
sky = "perez"
weather_hour = "1/8 11"
"#;

/// The demo room with its desks and the view of the fixtures, at `seed`.
fn demo_room(dir: &Path, seed: u64) -> PathBuf {
    let demo = root().join("scenes/demo-room");
    let cfg = dir.join("daylight.toml");
    std::fs::write(
        &cfg,
        format!(
            "[site]\nweather = {:?}\n[scene]\nfiles = [{:?}]\n\
             [[sensors]]\nname = \"desk\"\nfile = {:?}\n\
             [[views]]\nname = \"view\"\nfile = {:?}\nresolution = [32, 24]\nsamples = 1024\n\
             [simulation]\nbounces = 7\nsamples = 32768\nseed = {seed}\n{STUDIES}",
            weather(),
            demo.join("room.rad").display().to_string(),
            demo.join("sensors.pts").display().to_string(),
            fixture(Fixtures::Workspace, "point_in_time/view.vf")
                .display()
                .to_string(),
        ),
    )
    .unwrap();
    cfg
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn point_in_time_demo_room_matches_rtrace_within_monte_carlo_noise() {
    let sensors = reference("point_in_time/demo_room.txt");
    let blocks = reference("point_in_time/demo_room_view.txt");
    let d = tempfile::tempdir().unwrap();
    // Eight seeds: our own noise, measured.
    let runs: Vec<Vec<PointInTimeGrid>> = (1..=SEEDS)
        .map(|seed| {
            let sub = d.path().join(format!("seed{seed}"));
            std::fs::create_dir_all(&sub).unwrap();
            moments(&demo_room(&sub, seed))
        })
        .collect();
    let commands: Vec<String> = std::fs::read_to_string(fixture(
        Fixtures::Workspace,
        "point_in_time/make_fixtures.sh",
    ))
    .unwrap()
    .lines()
    .filter_map(|l| l.trim().strip_prefix('"').map(str::to_string))
    .collect();
    let mut report = String::new();
    let mut failures = Vec::new();
    for study in [
        "overcast",
        "clear-sun",
        "clear-no-sun",
        "intermediate-sun",
        "perez-cloudy",
        "perez-sunny",
    ] {
        let of = |run: &[PointInTimeGrid], grid: &str| {
            run.iter()
                .find(|r| r.study == study && r.grid == grid)
                .unwrap()
                .clone()
        };
        let desks: Vec<PointInTimeGrid> = runs.iter().map(|r| of(r, "desk")).collect();
        let a = &desks[0];
        // The fixture's command line is ours, with $OAK spelled out.
        let theirs = commands
            .iter()
            .find(|c| c.starts_with(&format!("{study}|")))
            .unwrap()
            .trim_end_matches('"')
            .split_once('|')
            .unwrap()
            .1
            .replace("$OAK", "-a 37.72 -o 122.22 -m 120");
        assert_eq!(a.command, theirs, "{study}");
        let rad: Vec<&Vec<f64>> = sensors
            .iter()
            .filter(|(s, _)| s == study)
            .map(|(_, v)| v)
            .collect();
        assert_eq!(rad.len(), a.lux.len());
        let mut worst: f64 = 0.0;
        for (i, r) in rad.iter().enumerate() {
            let (mean, se) = (r[1], r[2]);
            let (ours, ours_se) = mean_se(&desks.iter().map(|d| d.lux[i]).collect::<Vec<_>>());
            let z = (ours - mean) / (se * se + ours_se * ours_se).sqrt().max(1e-3 * mean);
            worst = worst.max(z.abs());
            report.push_str(&format!(
                "{study} sensor {i}: ours {ours:.1} (+-{ours_se:.1}), rtrace {mean:.1} (+-{se:.1}), {:+.2}%\n",
                100.0 * (ours / mean - 1.0)
            ));
            if !((ours / mean - 1.0).abs() < 0.02 || z.abs() < 4.0) {
                failures.push(format!(
                    "{study} sensor {i}: ours {ours}, rtrace {mean} +- {se}"
                ));
            }
        }
        let views: Vec<PointInTimeGrid> = runs.iter().map(|r| of(r, "view")).collect();
        let mut view_line = String::new();
        let mut view_worst: f64 = 0.0;
        for (_, r) in blocks.iter().filter(|(s, _)| s == study) {
            let (bx, by, mean, se) = (r[0] as usize, r[1] as usize, r[2], r[3]);
            let block = |g: &PointInTimeGrid| {
                let mut s = 0.0;
                for y in by * 3..by * 3 + 3 {
                    for x in bx * 4..bx * 4 + 4 {
                        let v = g.rgb[y * 32 + x];
                        s += 0.265 * v[0] + 0.670 * v[1] + 0.065 * v[2];
                    }
                }
                s / 12.0
            };
            let seeds: Vec<f64> = views.iter().map(block).collect();
            let (ours, ours_se) = mean_se(&seeds);
            let z = (ours - mean) / (se * se + ours_se * ours_se).sqrt().max(1e-3 * mean.abs());
            view_worst = view_worst.max(z.abs());
            view_line.push_str(&format!(" {:+5.1}", 100.0 * (ours / mean - 1.0)));
            if bx == 7 {
                view_line.push('\n');
            }
            if !((ours / mean - 1.0).abs() < 0.03 || z.abs() < 4.0) {
                failures.push(format!(
                    "{study} view block {bx} {by}: ours {ours} (+-{ours_se}, seeds {seeds:?}), rtrace {mean} +- {se}"
                ));
            }
        }
        report.push_str(&format!(
            "{study}: worst sensor z {worst:.2}, worst view block z {view_worst:.2}; view blocks, % from rtrace:\n{view_line}"
        ));
    }
    println!("{report}");
    assert!(failures.is_empty(), "{}\n{report}", failures.join("\n"));
}

#[test]
fn point_in_time_bad_tables_name_the_file_and_the_key() {
    let d = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str); 9] = [
        ("sky = \"cie-sunny\"", "", "cie-sunny"),
        ("sky = \"cie-clear\"", "", "needs time or solar_angles"),
        (
            "sky = \"cie-clear\"",
            "time = \"14/2 10\"",
            "point_in_time[0].time = \"14/2 10\"",
        ),
        (
            "sky = \"perez\"",
            "time = \"3/21 10\"",
            "point_in_time[0].direct_normal",
        ),
        (
            "sky = \"perez\"",
            "weather_hour = \"2/30 10\"",
            "point_in_time[0].weather_hour = \"2/30 10\"",
        ),
        (
            "sky = \"cie-overcast\"",
            "grids = [\"nope\"]",
            "point_in_time[0].grids[0] = \"nope\"",
        ),
        (
            "sky = \"cie-overcast\"",
            "zenith_radiance = 3.0\nhorizontal_irradiance = 100.0",
            "point_in_time[0].horizontal_irradiance",
        ),
        (
            "sky = \"cie-overcast\"",
            "ground_reflectance = 1.5",
            "point_in_time[0].ground_reflectance = 1.5",
        ),
        ("sky = \"cie-overcast\"", "sun_size = 1", "sun_size"),
    ];
    for (sky, extra, expect) in cases {
        let cfg = project(
            d.path(),
            PLANE,
            "0 0 0.8 0 0 1\n",
            &format!("[[point_in_time]]\nname = \"x\"\n{sky}\n{extra}\n"),
        );
        let e = match Project::from_config(&cfg).and_then(|p| p.plan()) {
            Ok(_) => panic!("{sky} {extra}: accepted"),
            Err(e) => e.to_string(),
        };
        assert!(
            e.contains(&cfg.display().to_string()) && e.contains(expect),
            "{sky} {extra}: {e}"
        );
    }
}
