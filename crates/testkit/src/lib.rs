//! Test support of the daylight workspace, used only as a dev-dependency:
//! one place for what the integration tests of every crate need.
//!
//! - [`fixture`]: the path of a fixture file in one of the fixture folders
//!   ([`Fixtures`]); [`read_text`] and [`unpacked`] read fixtures that are
//!   kept gzip-compressed (`NAME.gz` next to where `NAME` would be).
//! - [`office`], [`demo_room`]: the example projects under `scenes/`;
//!   [`copy_office`] and [`copy_demo_room`] copy their scene files into a
//!   folder (a test that writes results works in a temporary copy);
//!   `office_scene`, `demo_room_scene` load them for tracing.
//! - `scene_from_text`: a scene written as Radiance text, loaded as a
//!   file would be.
//! - `gpu_or_skip`: a GPU device, or `None` with a skip message; a
//!   failure under `DAYLIGHT_REQUIRE_GPU=1` (as on CI).
//! - `Quiet`: a project observer that prints nothing.
//!
//! The parts that need the engine sit behind features, so that a crate
//! low in the workspace (the scene parser, the sky) tests without building
//! the GPU stack: `trace` (scenes loaded for tracing), `gpu`
//! (`gpu_or_skip`), `project` (`Quiet`). Paths, fixtures and project
//! copies need none.

use std::io::Read;
use std::path::{Path, PathBuf};

#[cfg(feature = "trace")]
use daylight_scene::{ParseOptions, Scene};
#[cfg(feature = "trace")]
use daylight_trace::{load_scene, Sender, TraceScene};

/// The workspace's root folder.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the workspace root exists")
}

/// A folder of fixture files: the workspace's `tests/fixtures` (Radiance's
/// golden matrices, the glare renderings) or a crate's `tests/fixtures`.
/// Each folder says in its README or scripts how its files were made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fixtures {
    /// `tests/fixtures` of the workspace: `radiance/`, `glare/`.
    Workspace,
    /// `crates/accel/tests/fixtures`: rtrace's first hits.
    Accel,
    /// `crates/bsdf/tests/fixtures`: BSDF files and pyradiance's values.
    Bsdf,
    /// `crates/scene/tests/fixtures`: xform's golden outputs, malformed
    /// scenes, the rfluxmtx regression scene.
    Scene,
    /// `crates/sky/tests/fixtures`: weather files and gendaymtx outputs.
    Sky,
}

impl Fixtures {
    /// The folder itself.
    pub fn dir(self) -> PathBuf {
        let rel = match self {
            Fixtures::Workspace => "tests/fixtures",
            Fixtures::Accel => "crates/accel/tests/fixtures",
            Fixtures::Bsdf => "crates/bsdf/tests/fixtures",
            Fixtures::Scene => "crates/scene/tests/fixtures",
            Fixtures::Sky => "crates/sky/tests/fixtures",
        };
        root().join(rel)
    }
}

/// The fixture `name` (a file name or a path below the folder) of `set`,
/// e.g. `fixture(Fixtures::Workspace, "radiance/sky.smx")`.
pub fn fixture(set: Fixtures, name: &str) -> PathBuf {
    set.dir().join(name)
}

/// `path` with `.gz` appended: where a compressed fixture is kept.
fn gz_of(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".gz");
    PathBuf::from(s)
}

/// The text of `path`; where only `path.gz` exists, its decompressed text.
/// Large ASCII fixtures are kept compressed, and their readers go through
/// here. Panics (naming the file) when neither can be read.
pub fn read_text(path: impl AsRef<Path>) -> String {
    let path = path.as_ref();
    if path.exists() {
        return std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    let gz = gz_of(path);
    let file = std::fs::File::open(&gz)
        .unwrap_or_else(|e| panic!("{} (nor {}): {e}", path.display(), gz.display()));
    let mut text = String::new();
    flate2::read::GzDecoder::new(file)
        .read_to_string(&mut text)
        .unwrap_or_else(|e| panic!("{}: {e}", gz.display()));
    text
}

/// A file to hand to a reader that wants a path: the file itself, or a
/// decompressed copy of a `.gz` fixture in a temporary folder that lives as
/// long as this value.
#[derive(Debug)]
pub struct Unpacked {
    path: PathBuf,
    _dir: Option<tempfile::TempDir>,
}

impl Unpacked {
    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl std::ops::Deref for Unpacked {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for Unpacked {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

/// `path` as a plain file: itself if it exists, else `path.gz`
/// decompressed into a temporary folder under the same file name.
pub fn unpacked(path: impl AsRef<Path>) -> Unpacked {
    let path = path.as_ref();
    if path.exists() {
        return Unpacked {
            path: path.to_path_buf(),
            _dir: None,
        };
    }
    let text = read_text(path);
    let dir = tempfile::tempdir().expect("a temporary folder");
    let name = path.file_name().expect("a file name");
    let copy = dir.path().join(name);
    std::fs::write(&copy, text).expect("the unpacked fixture is written");
    Unpacked {
        path: copy,
        _dir: Some(dir),
    }
}

/// `scenes/office`: a 6 x 8 x 3 m office with a south window of venetian
/// blinds (as geometry or as the Klems BSDF blinds30.xml), desks, the
/// building across the street, 140 desk sensors and the occupant's view.
pub fn office() -> PathBuf {
    root().join("scenes/office")
}

/// `scenes/demo-room`: a small room with one glazed window and its desk
/// sensors, Radiance's two-phase result for the test weather beside it.
pub fn demo_room() -> PathBuf {
    root().join("scenes/demo-room")
}

/// The office's scene files a copy needs: geometry and materials, the
/// window as a BSDF with its XML, the desk sensors and the occupant's view.
pub const OFFICE_FILES: [&str; 9] = [
    "office.rad",
    "materials.mat",
    "room.rad",
    "desks.rad",
    "exterior.rad",
    "window_blinds_bsdf.rad",
    "blinds30.xml",
    "sensors.pts",
    "occupant.vf",
];

/// The demo room's scene files a copy needs.
pub const DEMO_ROOM_FILES: [&str; 2] = ["room.rad", "sensors.pts"];

/// Which weather file a copied project gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Weather {
    /// None.
    None,
    /// Radiance's three-day test weather, as `test.wea`.
    Test,
    /// The Oakland TMY3 year of the example projects, as `oakland.epw`.
    Year,
}

impl Weather {
    /// The weather file's name in a copy and where it is kept.
    fn source(self) -> Option<(&'static str, PathBuf)> {
        match self {
            Weather::None => None,
            Weather::Test => Some(("test.wea", test_weather())),
            Weather::Year => Some(("oakland.epw", weather_year())),
        }
    }
}

/// The Oakland TMY3 year (EPW) the example projects use:
/// scenes/weather/oakland.epw.
pub fn weather_year() -> PathBuf {
    root().join("scenes/weather/oakland.epw")
}

/// Radiance's three-day test weather (21 March, 21 June, 21 December in
/// Mountain View; NREL/Radiance test/gen), kept with the sky crate's
/// fixtures: the weather of the short project runs.
pub fn test_weather() -> PathBuf {
    fixture(Fixtures::Sky, "test.wea")
}

/// Copies `files` from `from` into `dir`, then the `weather`.
fn copy_project(from: &Path, files: &[&str], dir: &Path, weather: Weather) {
    for f in files {
        std::fs::copy(from.join(f), dir.join(f))
            .unwrap_or_else(|e| panic!("copying {}: {e}", from.join(f).display()));
    }
    if let Some((name, src)) = weather.source() {
        std::fs::copy(&src, dir.join(name))
            .unwrap_or_else(|e| panic!("copying {}: {e}", src.display()));
    }
}

/// Copies the office's [`OFFICE_FILES`] and the `weather` into `dir`; the
/// caller writes its own `daylight.toml` there.
pub fn copy_office(dir: &Path, weather: Weather) {
    copy_project(&office(), &OFFICE_FILES, dir, weather);
}

/// Copies the demo room's [`DEMO_ROOM_FILES`] and the `weather` into `dir`.
pub fn copy_demo_room(dir: &Path, weather: Weather) {
    copy_project(&demo_room(), &DEMO_ROOM_FILES, dir, weather);
}

#[cfg(feature = "trace")]
/// The office's scene `files` (names in scenes/office, e.g. `office.rad`
/// and `window_blinds_bsdf.rad`) loaded for tracing, default options.
pub fn office_scene(files: &[&str]) -> (Scene, TraceScene) {
    let dir = office();
    let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(f)).collect();
    load_scene(&paths, &ParseOptions::default()).expect("the office loads")
}

#[cfg(feature = "trace")]
/// The demo room (room.rad) loaded for tracing, and its desk sensors.
pub fn demo_room_scene() -> (Scene, TraceScene, Vec<Sender>) {
    let dir = demo_room();
    let (s, t) =
        load_scene(&[dir.join("room.rad")], &ParseOptions::default()).expect("the room loads");
    (s, t, sensors(&dir.join("sensors.pts")))
}

#[cfg(feature = "trace")]
/// The sensors of a points file, as irradiance senders.
pub fn sensors(path: &Path) -> Vec<Sender> {
    daylight_scene::sensors::read_pts(path)
        .expect("the sensors file reads")
        .iter()
        .map(|s| Sender::Sensor {
            origin: s.pos,
            normal: s.dir,
        })
        .collect()
}

#[cfg(feature = "trace")]
/// A scene given as Radiance text: written as `scene.rad` into a temporary
/// folder and loaded from there as `daylight run` loads a file (parsed,
/// meshed with the default tessellation, a medium-quality BVH). Paths in
/// the text (BSDF files) are best absolute.
pub fn scene_from_text(text: &str) -> (Scene, TraceScene) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("scene.rad");
    std::fs::write(&path, text).expect("the scene is written");
    load_scene(&[path], &ParseOptions::default()).expect("the scene loads")
}

#[cfg(feature = "gpu")]
/// A GPU device for a test, or `None`: then the caller returns early and
/// the test passes, with a message on standard error naming it. With
/// `DAYLIGHT_REQUIRE_GPU=1` (CI, on lavapipe) a missing adapter panics
/// instead, so no GPU test passes unrun.
pub fn gpu_or_skip() -> Option<daylight_gpu::GpuContext> {
    let ctx = daylight_gpu::GpuContext::for_tests();
    if ctx.is_none() {
        let thread = std::thread::current();
        eprintln!("skipped: {}", thread.name().unwrap_or("a GPU test"));
    }
    ctx
}

/// A project observer that prints nothing.
#[cfg(feature = "project")]
#[derive(Clone, Copy, Debug, Default)]
pub struct Quiet;

#[cfg(feature = "project")]
impl daylight::project::Observer for Quiet {}

/// The WINDOW XML `text` with the values of the first `<ScatteringData>`
/// after `direction` (e.g. "Transmission Back") scaled by `factor`: a
/// BSDF made non-reciprocal by a known amount.
pub fn scale_scattering(text: &str, direction: &str, factor: f64) -> String {
    let at = text.find(direction).expect("the direction is in the file");
    let start = at + text[at..].find("<ScatteringData>").unwrap() + "<ScatteringData>".len();
    let end = start + text[start..].find("</ScatteringData>").unwrap();
    let values: Vec<String> = text[start..end]
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|v| format!("{}", v.parse::<f64>().unwrap() * factor))
        .collect();
    format!("{}{}{}", &text[..start], values.join(" "), &text[end..])
}

/// Replays the fuzz corpus `fuzz/corpus/<name>` through `check`: every
/// file as it is, and for the hand-written seeds (inputs libFuzzer found
/// are named by their 40-digit hash and replayed as they are) up to 200
/// truncations and 200 deterministic one-byte mutations each, so that
/// stable `cargo test` keeps what the fuzzer proved. Returns the number
/// of inputs checked.
pub fn replay_corpus(name: &str, mut check: impl FnMut(&[u8])) -> usize {
    let dir = root().join("fuzz/corpus").join(name);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let mut cases = 0;
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        check(&bytes);
        cases += 1;
        let fname = f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if fname.len() == 40 && fname.bytes().all(|b| b.is_ascii_hexdigit()) {
            continue;
        }
        let step = (bytes.len() / 200).max(1);
        for end in (0..bytes.len()).step_by(step) {
            check(&bytes[..end]);
            cases += 1;
        }
        let mut x: u64 = 0x2545_F491_4F6C_DD1D ^ bytes.len() as u64;
        for _ in 0..200 {
            if bytes.is_empty() {
                break;
            }
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let mut b = bytes.clone();
            let pos = (x as usize) % b.len();
            b[pos] = match (x >> 32) % 6 {
                0 => b'\n',
                1 => b' ',
                2 => b'9',
                3 => b'-',
                4 => b'e',
                _ => (x >> 40) as u8,
            };
            check(&b);
            cases += 1;
        }
    }
    cases
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixture_folders_exist() {
        for set in [
            Fixtures::Workspace,
            Fixtures::Accel,
            Fixtures::Bsdf,
            Fixtures::Scene,
            Fixtures::Sky,
        ] {
            assert!(set.dir().is_dir(), "{set:?}: {}", set.dir().display());
        }
        assert!(office().join("daylight.toml").is_file());
        assert!(demo_room().join("daylight.toml").is_file());
        assert!(weather_year().is_file());
        assert!(test_weather().is_file());
    }

    #[test]
    fn compressed_fixtures_read_as_their_text() {
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("a.txt");
        let mut gz = flate2::write::GzEncoder::new(
            std::fs::File::create(gz_of(&plain)).unwrap(),
            flate2::Compression::default(),
        );
        std::io::Write::write_all(&mut gz, b"1 2 3\n").unwrap();
        gz.finish().unwrap();
        assert_eq!(read_text(&plain), "1 2 3\n");
        let u = unpacked(&plain);
        assert_eq!(u.file_name(), plain.file_name());
        assert_eq!(std::fs::read_to_string(&u).unwrap(), "1 2 3\n");
        std::fs::write(&plain, "plain").unwrap();
        assert_eq!(read_text(&plain), "plain");
        assert_eq!(unpacked(&plain).path(), plain);
    }
}
