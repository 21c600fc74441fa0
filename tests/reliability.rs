//! Issue 20's regressions at the level of `daylight plan` / `daylight run`:
//! a meaningless or oversized setting is refused before anything is
//! traced or written, and the error names the key and the value.

use std::path::Path;

use crate::harness::{daylight, files_in, stderr};

/// The demo room in `dir` with `site` and `simulation` lines added, and
/// `extra` tables after them.
fn demo(dir: &Path, site: &str, simulation: &str, extra: &str) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo-room");
    for f in ["room.rad", "sensors.pts", "test.wea"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    std::fs::write(
        dir.join("daylight.toml"),
        format!(
            "[site]\nweather = \"test.wea\"\n{site}\n[scene]\nfiles = [\"room.rad\"]\n\
             [[sensors]]\nname = \"desk\"\nfile = \"sensors.pts\"\n{extra}\n\
             [simulation]\nbackend = \"cpu\"\n{simulation}\n"
        ),
    )
    .unwrap();
}

/// Runs `plan` and `run` on the config of `dir`: both must fail with every
/// one of `want` in the message, and leave the folder as it was.
fn refused(dir: &Path, want: &[&str]) {
    let before = files_in(dir);
    for cmd in ["plan", "run"] {
        let o = daylight(dir, &[cmd, "daylight.toml"]);
        let err = stderr(&o);
        assert!(!o.status.success(), "{cmd} accepted it: {err}");
        for w in want {
            assert!(err.contains(w), "{cmd}: expected {w:?} in {err}");
        }
        assert_eq!(files_in(dir), before, "{cmd} wrote something");
    }
}

#[test]
fn meaningless_settings_are_refused_naming_the_key_and_value() {
    for (site, sim, want) in [
        (
            "ground_reflectance = [0.2, 0.2, nan]",
            "",
            "site.ground_reflectance[2] = NaN",
        ),
        (
            "ground_reflectance = [-1, 0.2, 0.2]",
            "",
            "ground_reflectance[0] = -1",
        ),
        (
            "ground_reflectance = [5, 5, 5]",
            "",
            "ground_reflectance[0] = 5",
        ),
        ("rotation = nan", "", "site.rotation = NaN"),
        ("", "samples = 0", "simulation.samples = 0"),
        ("", "bounces = 0", "simulation.bounces = 0"),
        ("", "weight_limit = -1", "simulation.weight_limit = -1"),
        ("", "weight_limit = nan", "simulation.weight_limit = NaN"),
        ("", "sky_subdivision = 0", "simulation.sky_subdivision = 0"),
        (
            "",
            "sky_subdivision = 1000",
            "simulation.sky_subdivision = 1000",
        ),
        ("", "max_memory_gb = -2", "simulation.max_memory_gb = -2"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        demo(dir.path(), site, sim, "");
        refused(dir.path(), &["daylight.toml", want]);
    }
}

#[test]
fn a_view_size_that_overflows_is_refused_before_tracing() {
    let dir = tempfile::tempdir().unwrap();
    let vf = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/office/occupant.vf");
    std::fs::copy(vf, dir.path().join("eye.vf")).unwrap();
    // 2^32 x 2^32 wraps to 0 pixels in 64-bit arithmetic.
    demo(
        dir.path(),
        "",
        "",
        "[[views]]\nname = \"eye\"\nfile = \"eye.vf\"\nresolution = [4294967296, 4294967296]\n",
    );
    refused(
        dir.path(),
        &["views[0].resolution = [4294967296, 4294967296]"],
    );
}

#[test]
fn a_sky_too_large_for_memory_is_refused_naming_the_setting() {
    // MF:100 is 1.44 million patches: a year of them is 151 GB; the 56
    // time steps of the test weather about 1 GB, over a 0.1 GB limit.
    let dir = tempfile::tempdir().unwrap();
    demo(
        dir.path(),
        "",
        "sky_subdivision = 100\nmax_memory_gb = 0.1",
        "",
    );
    refused(dir.path(), &["simulation.max_memory_gb", "GB of memory"]);
}

#[test]
fn an_empty_sensor_file_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    demo(dir.path(), "", "", "");
    std::fs::write(dir.path().join("sensors.pts"), "\n").unwrap();
    refused(dir.path(), &["sensors.pts", "no sensor"]);
}

#[test]
fn the_plan_prints_its_memory_and_disk_estimate() {
    let dir = tempfile::tempdir().unwrap();
    demo(dir.path(), "", "", "");
    let o = daylight(dir.path(), &["plan", "daylight.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("estimated peak memory"), "{out}");
    assert!(out.contains("simulation.max_memory_gb"), "{out}");
}

#[test]
fn a_weather_year_without_sun_runs_five_phase_to_zero_direct_sun() {
    // Every irradiance zero: no sun occurs, so no sun is traced and the
    // five-phase sun term is zero (it panicked on an empty sun list).
    let dir = tempfile::tempdir().unwrap();
    let cfg = crate::run::office(
        dir.path(),
        &format!("{}[output]\ndirect_sun = true\n", crate::run::FAST),
    );
    let wea = dir.path().join("test.wea");
    let dark: String = std::fs::read_to_string(&wea)
        .unwrap()
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            match f.as_slice() {
                [m, d, h, _, _] if m.parse::<u32>().is_ok() => format!("{m} {d} {h} 0 0\n"),
                _ => format!("{l}\n"),
            }
        })
        .collect();
    std::fs::write(&wea, dark).unwrap();
    let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (direct, _) =
        daylight::matrix::io::read(dir.path().join("results/desks.direct.ill.mtx")).unwrap();
    let (total, _) = daylight::matrix::io::read(dir.path().join("results/desks.ill.mtx")).unwrap();
    assert!(direct.data().iter().all(|&v| v == 0.0));
    assert!(total.data().iter().all(|&v| v == 0.0));
}

#[test]
fn a_truncated_window_bsdf_is_refused_by_the_plan_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    crate::run::office(
        dir.path(),
        &format!(
            "[[windows]]\nname = \"south\"\nmaterial = \"blinds30\"\nbsdf = \"cut.xml\"\n{}",
            crate::run::FAST
        ),
    );
    let xml = std::fs::read(dir.path().join("blinds30.xml")).unwrap();
    std::fs::write(dir.path().join("cut.xml"), &xml[..xml.len() / 2]).unwrap();
    refused(dir.path(), &["windows[0].bsdf", "cut.xml"]);
}
