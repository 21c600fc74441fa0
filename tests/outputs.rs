//! The office project's outputs are byte for byte those of the code before
//! the library was split into a facade and a pipeline crate (issue 15):
//! tests/fixtures/office-outputs.txt holds the blake3 hash of every output
//! file of `scenes/office/daylight.toml` (CPU products and tracer, the
//! temporary folder's path replaced by `<dir>`), written by this same test
//! run on that older commit with `DAYLIGHT_WRITE_OUTPUT_HASHES=1`, and
//! written again (the same way) when issue 22 changed the tracer's numbers
//! on purpose: the scene recentred and ray offsets relative to the hit
//! point's rounding instead of 1e-4 m. Against the outputs before that,
//! desks.ill.mtx moved by 0.16% relative RMSE over the lit sensor-hours
//! (mean +0.009%) and desks.direct.ill.mtx by 0.55% (mean -0.004%; sun
//! rays grazing the window's edges). Written a third time when issue 16
//! streamed the view products: the sensor outputs kept their hashes; the
//! view's images are now encoded as Radiance's setcolr and run-length
//! encoding make them (daylight_metrics::hdr, so that the hourly table is
//! computed from exactly the pixels written) instead of the image crate's
//! encoder (its mantissa scale 256 against Radiance's 255.9999, its own
//! header), and the hourly table (`occupant.glare.*`, the temporal maps)
//! is new.

use std::path::Path;

use daylight::project::{config::BackendName, Observer};
use daylight::Project;

struct Quiet;
impl Observer for Quiet {}

/// A copy of the office's files (not its results) in `dir`; returns its
/// config file.
pub fn copy_office(dir: &Path) -> std::path::PathBuf {
    daylight_testkit::copy_office(dir, daylight_testkit::Weather::Year);
    // Its own config, the weather beside it.
    let config = std::fs::read_to_string(daylight_testkit::office().join("daylight.toml"))
        .unwrap()
        .replace("\"../weather/oakland.epw\"", "\"oakland.epw\"");
    assert!(config.contains("weather = \"oakland.epw\""));
    std::fs::write(dir.join("daylight.toml"), config).unwrap();
    dir.join("daylight.toml")
}

/// `name blake3` per output file of a fresh run of the office in `dir`.
fn office_output_hashes(dir: &Path) -> String {
    let mut project = Project::from_config(copy_office(dir)).unwrap();
    project.simulation_mut().backend = BackendName::Cpu;
    project.simulation_mut().tracer = Some(BackendName::Cpu);
    project.plan().unwrap().run(&mut Quiet).unwrap();
    hashes(dir)
}

/// `name blake3` per file of `dir/results` but the summary, with `dir`'s
/// path replaced by `<dir>`.
pub fn hashes(dir: &Path) -> String {
    let results = dir.join("results");
    let mut names: Vec<String> = std::fs::read_dir(&results)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        // The summary holds timings; dot files are the folder's bookkeeping;
        // the metrics and the report (asked for by the config's [metrics]
        // since issue 17) came after the split and have tests of their own.
        .filter(|n| !n.starts_with("summary.") && !n.starts_with(".") && n != "cache")
        .filter(|n| !["metrics", "report", "report.html"].contains(&n.as_str()))
        .collect();
    names.sort();
    let here = dir.display().to_string();
    let mut out = String::new();
    for n in names {
        let bytes = std::fs::read(results.join(&n)).unwrap();
        // Matrix headers name the config file: its folder is temporary.
        let text_safe = replace(&bytes, here.as_bytes(), b"<dir>");
        out += &format!("{n} {}\n", blake3::hash(&text_safe).to_hex());
    }
    out
}

fn replace(hay: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(hay.len());
    let mut i = 0;
    while i < hay.len() {
        if hay[i..].starts_with(from) {
            out.extend_from_slice(to);
            i += from.len();
        } else {
            out.push(hay[i]);
            i += 1;
        }
    }
    out
}

#[test]
fn the_office_outputs_equal_those_before_the_library_split() {
    let dir = tempfile::tempdir().unwrap();
    let got = office_output_hashes(dir.path());
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/office-outputs.txt");
    if std::env::var_os("DAYLIGHT_WRITE_OUTPUT_HASHES").is_some() {
        std::fs::write(&fixture, &got).unwrap();
        return;
    }
    assert_eq!(got, fixture_hashes(), "the office's outputs changed");
    // The main job ends with a report: every picture it names is there.
    let results = dir.path().join("results");
    let html = std::fs::read_to_string(results.join("report.html")).unwrap();
    let named: Vec<&str> = html
        .split("<img src=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    for want in [
        "desks_da.png",
        "desks_udi.png",
        "desks_mean_lux.png",
        "desks_sensor0_temporal.png",
    ] {
        assert!(
            named.contains(&format!("report/{want}").as_str()),
            "{want}: {named:?}"
        );
    }
    for p in &named {
        let bytes = std::fs::read(results.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
        assert_eq!(&bytes[..4], b"\x89PNG", "{p}");
    }
    assert!(html.contains("EN 17037"), "the office asks for EN 17037");
}

/// The hashes of the office's outputs before the split.
pub fn fixture_hashes() -> String {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/office-outputs.txt");
    std::fs::read_to_string(fixture).unwrap()
}
