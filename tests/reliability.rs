//! Issue 20's regressions at the level of `daylight plan` / `daylight run`:
//! a meaningless or oversized setting is refused before anything is
//! traced or written, and the error names the key and the value.

use std::path::Path;

use crate::harness::{daylight, files_in, stderr};

/// The demo room in `dir` with `site` and `simulation` lines added, and
/// `extra` tables after them.
fn demo(dir: &Path, site: &str, simulation: &str, extra: &str) {
    daylight_testkit::copy_demo_room(dir, daylight_testkit::Weather::Test);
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
fn a_bad_sensor_line_is_refused_naming_the_file_and_line() {
    // Checked when the plan reads the grid: before anything is traced.
    for (line, want) in [
        (
            "1 2 0.8 0 0",
            "expected 6 numbers (x y z dx dy dz), found 5",
        ),
        (
            "1 2 0.8 0 0 1 7",
            "expected 6 numbers (x y z dx dy dz), found 7",
        ),
        ("1 2 nan 0 0 1", "not a finite number: \"nan\""),
        ("1 2 0.8 0 0 inf", "not a finite number: \"inf\""),
        ("1 two 0.8 0 0 1", "not a finite number: \"two\""),
        ("1 2 0.8 0 0 0", "zero direction"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        demo(dir.path(), "", "", "");
        std::fs::write(
            dir.path().join("sensors.pts"),
            format!("# desks\n1 1 0.8 0 0 1\n\n{line}\n2 2 0.8 0 0 1\n"),
        )
        .unwrap();
        refused(dir.path(), &["sensors.pts:4", want]);
    }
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
    assert!(out.contains("estimates per stage"), "{out}");
    assert!(out.contains("products of desk (1 block of"), "{out}");
    assert!(out.contains("disk: the run writes an estimated"), "{out}");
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

/// Files whose names mark a temporary or staging file, under `dir`.
fn leftovers(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for sub in [dir.to_path_buf(), dir.join("cache")] {
        if let Ok(rd) = std::fs::read_dir(&sub) {
            for e in rd.flatten() {
                let n = e.file_name().to_string_lossy().into_owned();
                if n.ends_with(".tmp")
                    || n.starts_with(".daylight-staging")
                    || n == ".daylight.lock"
                {
                    out.push(n);
                }
            }
        }
    }
    out
}

/// The office at enough paths that a run takes a few seconds.
fn slow_office(dir: &Path) -> std::path::PathBuf {
    crate::run::office(
        dir,
        "[simulation]\nbackend = \"cpu\"\npreset = \"draft\"\nsamples = 4096\n[output]\ndirect_sun = true\n",
    )
}

/// Starts `daylight run` on `cfg`, waits until its first traced unit is
/// cached, then sends `signal` and waits for it to end.
fn interrupted(cfg: &Path, signal: &str) -> std::process::ExitStatus {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_daylight"))
        .args(["run", "-q", cfg.to_str().unwrap()])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let cache = cfg.parent().unwrap().join("results/cache");
    let t0 = std::time::Instant::now();
    while t0.elapsed().as_secs() < 60 {
        let units = std::fs::read_dir(&cache)
            .map(|rd| {
                rd.flatten()
                    .filter(|e| e.file_name().to_string_lossy().ends_with(".mtx"))
                    .count()
            })
            .unwrap_or(0);
        if units >= 2 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let pid = child.id().to_string();
    std::process::Command::new("kill")
        .args([signal, &pid])
        .status()
        .unwrap();
    child.wait().unwrap()
}

#[test]
fn an_interrupted_run_leaves_no_temporary_file_and_resumes_to_the_same_results() {
    let reference = tempfile::tempdir().unwrap();
    let cfg = slow_office(reference.path());
    let o = daylight(reference.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let want = std::fs::read(reference.path().join("results/desks.ill.mtx")).unwrap();
    for signal in ["-INT", "-KILL"] {
        let dir = tempfile::tempdir().unwrap();
        let cfg = slow_office(dir.path());
        let status = interrupted(&cfg, signal);
        assert!(!status.success(), "{signal}: the run finished first");
        let results = dir.path().join("results");
        if signal == "-INT" {
            assert_eq!(status.code(), Some(130), "{signal}");
            assert_eq!(leftovers(&results), Vec::<String>::new(), "{signal}");
        }
        assert!(
            !results.join("desks.ill.mtx").exists(),
            "{signal}: nothing is published by an interrupted run"
        );
        let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
        assert!(o.status.success(), "{signal}: {}", stderr(&o));
        assert_eq!(leftovers(&results), Vec::<String>::new(), "{signal}");
        let got = std::fs::read(results.join("desks.ill.mtx")).unwrap();
        // The header names the config's folder: compare the data.
        let data = |b: &[u8]| b[b.windows(2).position(|w| w == b"\n\n").unwrap()..].to_vec();
        assert!(
            data(&got) == data(&want),
            "{signal}: resumed results differ"
        );
    }
}

#[test]
fn a_results_folder_holds_the_outputs_of_one_run_only() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = crate::run::office(dir.path(), crate::run::FAST);
    let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let results = dir.path().join("results");
    assert!(results.join("desks.ill.csv").exists());
    // The same folder, the grid renamed: the first run's files go.
    let text = std::fs::read_to_string(&cfg).unwrap();
    std::fs::write(&cfg, text.replace("name = \"desks\"", "name = \"tables\"")).unwrap();
    let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(results.join("tables.ill.csv").exists());
    assert!(!results.join("desks.ill.csv").exists());
    assert!(!results.join("desks.ill.mtx").exists());
}

#[test]
fn a_second_run_into_a_locked_results_folder_fails_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = crate::run::office(dir.path(), crate::run::FAST);
    let results = dir.path().join("results");
    std::fs::create_dir_all(&results).unwrap();
    // Held by a live process (this test's): refused, naming the lock.
    std::fs::write(
        results.join(".daylight.lock"),
        std::process::id().to_string(),
    )
    .unwrap();
    let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("another daylight run"),
        "{}",
        stderr(&o)
    );
    assert!(!results.join("desks.ill.csv").exists());
    // Left by a process that is gone: taken over.
    std::fs::write(results.join(".daylight.lock"), "4194303999").unwrap();
    let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!results.join(".daylight.lock").exists());
}

#[cfg(unix)]
#[test]
fn results_are_created_with_the_umask_mode_of_a_plain_file() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let cfg = crate::run::office(dir.path(), crate::run::FAST);
    let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let probe = dir.path().join("probe");
    std::fs::File::create(&probe).unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    let want = mode(&probe);
    for f in ["desks.ill.csv", "desks.ill.mtx", "summary.json"] {
        assert_eq!(mode(&dir.path().join("results").join(f)), want, "{f}");
    }
}

#[test]
fn a_window_bsdf_far_from_reciprocal_is_warned_of_by_plan() {
    // Issue 20, item 16: the file's two transmissions disagree by half
    // (the back one halved); the plan says so and which order it uses.
    let dir = tempfile::tempdir().unwrap();
    crate::run::office(
        dir.path(),
        &format!(
            "[[windows]]\nname = \"south\"\nmaterial = \"blinds30\"\nbsdf = \"half.xml\"\n{}",
            crate::run::FAST
        ),
    );
    let src = daylight_testkit::fixture(
        daylight_testkit::Fixtures::Bsdf,
        "simple_klems_through_trans.xml",
    );
    let text = std::fs::read_to_string(src).unwrap();
    let half = daylight_testkit::scale_scattering(&text, "Transmission Back", 0.5);
    std::fs::write(dir.path().join("half.xml"), half).unwrap();
    let o = daylight(dir.path(), &["plan", "daylight.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert!(
        all.contains("windows[0].bsdf = ") && all.contains("far from reciprocal (mean 50.0%"),
        "{all}"
    );
    assert!(all.contains("evaluated forward"), "{all}");
    // The office's own blinds (one transmission given) draw no warning.
    let plain = tempfile::tempdir().unwrap();
    crate::run::office(plain.path(), crate::run::FAST);
    let o = daylight(plain.path(), &["plan", "daylight.toml"]);
    let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert!(!all.contains("reciprocal"), "{all}");
}

#[test]
fn material_reflectances_below_0_are_refused_and_above_1_warned_of() {
    // Issue 20, item 6: a reflectance of -1 is refused naming the file
    // and line; 5 (Radiance accepts it) runs with a warning.
    let dir = tempfile::tempdir().unwrap();
    crate::run::office(dir.path(), crate::run::FAST);
    let mat = dir.path().join("materials.mat");
    let text = std::fs::read_to_string(&mat).unwrap();
    let line = text.lines().count() + 2;
    std::fs::write(
        &mat,
        format!("{text}\nvoid plastic odd\n0\n0\n5 -1 0.5 0.5 0 0\n"),
    )
    .unwrap();
    refused(
        dir.path(),
        &[
            &format!("materials.mat:{line}"),
            "plastic \"odd\": red reflectance -1 is negative",
        ],
    );
    std::fs::write(
        &mat,
        format!("{text}\nvoid plastic odd\n0\n0\n5 5 0.5 0.5 0 0\n"),
    )
    .unwrap();
    let o = daylight(dir.path(), &["plan", "daylight.toml"]);
    let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert!(o.status.success(), "{all}");
    assert!(all.contains("red reflectance 5 is above 1"), "{all}");
}

#[test]
fn a_sky_matrix_too_large_for_memory_is_refused_before_computing_and_writes_nothing() {
    // Issue 20, item 4: `daylight sky -m 100` over a year asked for 151 GB
    // and aborted, leaving an empty output file.
    let dir = tempfile::tempdir().unwrap();
    let epw = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/weather/oakland.epw");
    let epw = epw.to_str().unwrap();
    let o = daylight(
        dir.path(),
        &["sky", "-m", "100", epw, "--output", "sky.mtx"],
    );
    let err = stderr(&o);
    assert!(!o.status.success(), "{err}");
    // 144 * 100^2 + 1 patches + the ground, 8760 hours, 12 bytes each.
    assert!(
        err.contains("1440002 patches x 8760 time steps needs 141.0 GiB"),
        "{err}"
    );
    assert!(
        files_in(dir.path()).is_empty(),
        "{:?}",
        files_in(dir.path())
    );
    // The limit is a setting: a tiny one refuses even MF:1.
    let o = daylight(
        dir.path(),
        &[
            "sky",
            epw,
            "--max-memory-gb",
            "0.001",
            "--output",
            "sky.mtx",
        ],
    );
    assert!(
        stderr(&o).contains("more than the 0.0 GiB allowed"),
        "{}",
        stderr(&o)
    );
    assert!(files_in(dir.path()).is_empty());
    let o = daylight(dir.path(), &["sky", epw, "--output", "sky.mtx"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files_in(dir.path()).len(), 1);
    // Issue 20, item 14: a missing folder is named, the OS error said once.
    let o = daylight(dir.path(), &["sky", epw, "--output", "/nonexistent/s.smx"]);
    let err = stderr(&o);
    assert!(err.contains("/nonexistent/s.smx: "), "{err}");
    assert_eq!(err.matches("os error").count(), 1, "{err}");
    assert!(!err.contains(".tmp"), "{err}");
}

#[test]
fn a_truncated_epw_is_refused_unless_partial_weather_is_asked_for() {
    // Issue 20, item 13: 4,000 of 8,760 records under a 1/1-12/31 header
    // ran as an annual result.
    let dir = tempfile::tempdir().unwrap();
    let epw = std::fs::read_to_string(daylight_testkit::weather_year()).unwrap();
    let cut: Vec<&str> = epw.lines().take(8 + 4000).collect();
    std::fs::write(dir.path().join("cut.epw"), cut.join("\n") + "\n").unwrap();
    demo(dir.path(), "", "", "");
    let toml = dir.path().join("daylight.toml");
    let text = std::fs::read_to_string(&toml)
        .unwrap()
        .replace("test.wea", "cut.epw");
    std::fs::write(&toml, &text).unwrap();
    refused(
        dir.path(),
        &[
            "site.weather = \"cut.epw\": 4000 time steps",
            "holds 8760",
            "site.partial_weather = true",
        ],
    );
    std::fs::write(
        &toml,
        text.replace("[site]\n", "[site]\npartial_weather = true\n"),
    )
    .unwrap();
    let o = daylight(dir.path(), &["plan", "daylight.toml"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.contains("partial weather, not an annual result"),
        "{out}"
    );
}

/// The published outputs of `results` (not the cache, not hidden files),
/// by name, with the run's folder replaced so that two folders compare.
fn published(results: &Path, folder: &Path) -> Vec<(String, Vec<u8>)> {
    let Ok(rd) = std::fs::read_dir(results) else {
        return Vec::new();
    };
    let from = folder.display().to_string();
    let mut out: Vec<(String, Vec<u8>)> = rd
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .map(|n| {
            // The summaries report the run (its times, its cache hits),
            // not results: compared by name only.
            if n.starts_with("summary.") {
                return (n, Vec::new());
            }
            let bytes = std::fs::read(results.join(&n)).unwrap();
            // Headers and summaries name the config: the one path that
            // differs between two copies of a project.
            let text = String::from_utf8_lossy(&bytes);
            let bytes = if text.contains(&from) {
                text.replace(&from, "FOLDER").into_bytes()
            } else {
                bytes
            };
            (n, bytes)
        })
        .collect();
    out.sort();
    out
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 8,
        failure_persistence: None,
        ..Default::default()
    })]

    /// Issue 20: for random valid configs of the office, a run killed at
    /// a random moment (SIGINT or SIGKILL) and run again gives results
    /// identical to an uninterrupted run, leaves no temporary file, and
    /// the results folder is never mixed: after the kill it holds either
    /// nothing published or exactly the complete outputs.
    #[test]
    fn a_run_killed_at_any_moment_reruns_to_the_same_results(
        samples in proptest::sample::select(vec![128u32, 512, 2048]),
        seed in 1u64..1000,
        direct_sun: bool,
        kill: bool,
        moment in 0.0f64..1.2,
    ) {
        let extra = format!(
            "[simulation]\nbackend = \"cpu\"\npreset = \"draft\"\nsamples = {samples}\n\
             seed = {seed}\n[output]\ndirect_sun = {direct_sun}\n"
        );
        let reference = tempfile::tempdir().unwrap();
        let cfg = crate::run::office(reference.path(), &extra);
        let t0 = std::time::Instant::now();
        let o = daylight(reference.path(), &["run", "-q", cfg.to_str().unwrap()]);
        let took = t0.elapsed();
        proptest::prop_assert!(o.status.success(), "{}", stderr(&o));
        let want = published(&reference.path().join("results"), reference.path());
        proptest::prop_assert!(!want.is_empty());

        let dir = tempfile::tempdir().unwrap();
        let cfg = crate::run::office(dir.path(), &extra);
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_daylight"))
            .args(["run", "-q", cfg.to_str().unwrap()])
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(took.mul_f64(moment));
        let signal = if kill { "-KILL" } else { "-INT" };
        let _ = std::process::Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status();
        let status = child.wait().unwrap();
        let results = dir.path().join("results");
        let after = published(&results, dir.path());
        proptest::prop_assert!(
            after.is_empty() || after == want,
            "{signal} at {moment:.2} of {took:?} ({status}): a mixed results folder: {:?}",
            after.iter().map(|(n, _)| n).collect::<Vec<_>>()
        );
        if !kill && !status.success() {
            // Handled: exit 130 and nothing left over. A signal that lands
            // before the handler is installed (the first milliseconds)
            // ends the process by default, before it wrote anything.
            use std::os::unix::process::ExitStatusExt;
            match status.code() {
                Some(code) => {
                    proptest::prop_assert_eq!(code, 130);
                    proptest::prop_assert_eq!(leftovers(&results), Vec::<String>::new());
                }
                None => proptest::prop_assert_eq!(status.signal(), Some(2)),
            }
        }
        let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
        proptest::prop_assert!(o.status.success(), "{}", stderr(&o));
        proptest::prop_assert_eq!(leftovers(&results), Vec::<String>::new());
        let got = published(&results, dir.path());
        proptest::prop_assert!(
            got == want,
            "{signal} at {moment:.2} of {took:?}: the rerun's outputs differ: {:?}",
            got.iter().zip(&want).filter(|(a, b)| a != b).map(|(a, _)| &a.0).collect::<Vec<_>>()
        );
    }
}
