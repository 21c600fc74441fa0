//! Stage two of the configuration: the resolved plan, a list of
//! independent, content-addressed work units.
//!
//! What is simulated follows from the scene and the outputs
//! (docs/design.md, "The pipeline: simulate only what the scene calls
//! for"):
//! - no window group (no BSDF material, none configured): two-phase, one
//!   daylight-coefficient matrix per grid;
//! - window groups: three-phase, V per grid (all windows at once, 145
//!   columns each) and D per window, T from the window's BSDF (one per
//!   shading state);
//! - an output that needs the direct sun resolved (`output.direct_sun`, or
//!   method = "five-phase"): five-phase, adding Vd and Dd (black room) and
//!   Cds for only the suns that occur in the weather and face a window;
//! - night hours are skipped by the products; every traced matrix is
//!   cached under the hash of what it depends on. T is not traced: a new
//!   BSDF re-runs only the products.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

use daylight_scene::sensors::read_pts;
use daylight_scene::view::View;
use daylight_scene::{ParseOptions, Scene};
use daylight_sky::weather::{self, Weather};
use daylight_sky::{sun_compact, ReinhartSky, SkyOptions, SunEntry};
use daylight_trace::{
    bsdf_windows, load_scene, window_of_material, Sender, TraceParams, TraceScene, Window,
    FULL_BASIS_PATCHES, SUN_DIAMETER_DEG,
};

use super::config::{BackendName, ImageFormat, Method, Preset};
use super::{Project, ProjectError};
use crate::backend::Choice;

/// Sensors per tracing unit: units are independent, so a scheduler may
/// spread them over machines.
const SENSORS_PER_UNIT: usize = 256;
/// Pixels per tracing unit of a view (a tile of scanlines).
const PIXELS_PER_UNIT: usize = 4096;
/// Paths per second on two cores at four bounces, measured on the demo
/// room; only used to print an estimate.
const PATHS_PER_SECOND: f64 = 6e5;
/// Shadow rays per second for sun coefficients (estimate only).
const SUN_RAYS_PER_SECOND: f64 = 4e6;
/// Reinhart subdivision of the five-phase suns (gendaymtx -5 -m 6).
pub(crate) const SUN_SUBDIVISION: usize = 6;

/// Which sky a sky unit makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SkyKind {
    /// Sky, ground and sun (gendaymtx).
    Full,
    /// The sun alone, spread over patches (gendaymtx -d): five-phase Sd.
    Direct,
}

/// What a unit computes.
#[derive(Clone, Debug, PartialEq)]
pub enum UnitKind {
    /// A sky matrix of the weather file.
    Sky(SkyKind),
    /// Daylight coefficients of a range of one grid's senders.
    Dc {
        /// Index of the grid.
        grid: usize,
        /// The senders of the grid this unit traces.
        senders: Range<usize>,
    },
    /// The view matrix V (or Vd, `direct`) of a range of senders to every
    /// window group.
    View {
        /// Index of the grid.
        grid: usize,
        /// The senders.
        senders: Range<usize>,
        /// The direct-only Vd (black room, one bounce).
        direct: bool,
    },
    /// The daylight matrix D (or Dd) of a window group.
    Daylight {
        /// Index of the window group.
        window: usize,
        /// The direct-only Dd (black outside).
        direct: bool,
    },
    /// Sun coefficients Cds of a range of senders, for the plan's suns.
    Sun {
        /// Index of the grid.
        grid: usize,
        /// The senders.
        senders: Range<usize>,
    },
    /// The sky through a window's daylight matrix, D . S (or Dd . Sd):
    /// 145 patches x every time step. It holds neither V nor T, so a
    /// BSDF-only change, a shading state or another grid re-uses it, and
    /// the products multiply V T by it (K = 145) instead of V T D by the
    /// sky (K = the sky's patches), as dctimestep associates.
    DaylightSky {
        /// Index of the window group.
        window: usize,
        /// Dd . Sd (the direct-only terms of five-phase).
        direct: bool,
    },
    /// The hourly values of a grid: illuminance, or a view's images.
    Product {
        /// Index of the grid.
        grid: usize,
    },
}

/// One unit of work, named by the hash of everything it depends on.
#[derive(Clone, Debug)]
pub struct Unit {
    /// What it computes.
    pub kind: UnitKind,
    /// Content hash (hex) of its inputs: its cache key.
    pub key: String,
    /// One line for people.
    pub description: String,
    /// Whether its result is already in the cache.
    pub cached: bool,
    /// Estimated seconds (0 when cached).
    pub estimate_s: f64,
    /// Paths (or shadow rays, for sun coefficients) the unit starts when
    /// computed: senders x samples; 0 for skies and products. The
    /// accuracy study reports it beside each setting's time.
    pub paths: u64,
}

impl Unit {
    /// The cache file of a traced or sky unit.
    pub(crate) fn cache_file(&self, dir: &Path) -> PathBuf {
        let stem = match &self.kind {
            UnitKind::Sky(SkyKind::Full) => "sky",
            UnitKind::Sky(SkyKind::Direct) => "skyd",
            UnitKind::Dc { .. } => "dc",
            UnitKind::View { direct: false, .. } => "v",
            UnitKind::View { direct: true, .. } => "vd",
            UnitKind::Daylight { direct: false, .. } => "d",
            UnitKind::Daylight { direct: true, .. } => "dd",
            UnitKind::Sun { .. } => "cds",
            UnitKind::DaylightSky { direct: false, .. } => "ds",
            UnitKind::DaylightSky { direct: true, .. } => "dsd",
            UnitKind::Product { .. } => "product",
        };
        dir.join(format!("{stem}-{}.mtx", self.key))
    }
}

/// What a grid's senders are.
#[derive(Clone, Debug, PartialEq)]
pub enum GridKind {
    /// Illuminance sensors.
    Sensors,
    /// View pixels, scanlines from the top.
    View {
        /// Width in pixels.
        xres: usize,
        /// Height in pixels.
        yres: usize,
        /// Weather records written as images.
        hours: Vec<usize>,
        /// Image format.
        format: ImageFormat,
        /// The view as rvu options, for the images' VIEW= line.
        view_args: String,
    },
}

/// A sensor grid or a view, read.
pub struct Grid {
    /// Its name (output files are named after it).
    pub name: String,
    /// Sensors or pixels.
    pub kind: GridKind,
    /// One sender per sensor or pixel.
    pub senders: Vec<Sender>,
    /// Tracing parameters for this grid.
    pub params: TraceParams,
}

/// A window group of the plan.
pub struct PlanWindow {
    /// Its geometry and Klems frame.
    pub window: Window,
    /// Shading states: name and WINDOW XML for T. One state without a
    /// schedule is always used.
    pub states: Vec<(String, PathBuf)>,
    /// The state of each weather record (index into `states`).
    pub schedule: Vec<usize>,
}

/// The resolved plan of a project.
pub struct Plan {
    pub(crate) config_path: PathBuf,
    /// The method that will run, and why.
    pub method: (Method, String),
    pub(crate) weather_path: PathBuf,
    pub(crate) weather: Weather,
    pub(crate) sky: SkyOptions,
    pub(crate) tracer: TraceScene,
    /// The sensor grids and views.
    pub grids: Vec<Grid>,
    /// The window groups (none for two-phase).
    pub windows: Vec<PlanWindow>,
    /// The five-phase suns traced: MF:6 patch of each.
    pub suns: Vec<usize>,
    /// Each hour's sun (five-phase only).
    pub(crate) sun_hours: Vec<SunEntry>,
    /// Tracing parameters of the sensor grids.
    pub params: TraceParams,
    pub(crate) backend: Choice,
    pub(crate) tracer_choice: Choice,
    /// How the sun term sees the windows' BSDFs.
    pub(crate) sun_bsdf: super::config::SunBsdf,
    /// Tracing parameters of the daylight matrices D (and Dd).
    pub(crate) daylight_params: TraceParams,
    /// Results folder.
    pub out_dir: PathBuf,
    /// Cache folder.
    pub cache_dir: PathBuf,
    /// The work, in an order that respects dependencies.
    pub units: Vec<Unit>,
    /// Warnings (suspicious weather data, culling).
    pub warnings: Vec<String>,
    /// Notes on what was left out and why.
    pub notes: Vec<String>,
}

fn hash(parts: &[&[u8]]) -> String {
    let mut h = blake3::Hasher::new();
    for p in parts {
        h.update(&(p.len() as u64).to_le_bytes());
        h.update(p);
    }
    h.finalize().to_hex()[..24].to_string()
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, ProjectError> {
    std::fs::read(path).map_err(|e| ProjectError::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

/// The window groups: the configured ones, or one per BSDF material.
fn plan_windows(
    p: &Project,
    scene: &Scene,
    weather: &Weather,
) -> Result<Vec<PlanWindow>, ProjectError> {
    let c = &p.config;
    let werr = |e: daylight_trace::WindowError| ProjectError::Config {
        path: p.path.clone(),
        message: e.to_string(),
    };
    if c.windows.is_empty() {
        let mut out = Vec::new();
        for w in bsdf_windows(scene).map_err(werr)? {
            let file = bsdf_file_of(scene, w.name()).ok_or_else(|| ProjectError::Config {
                path: p.path.clone(),
                message: format!("BSDF material {:?} names no file", w.name()),
            })?;
            out.push(PlanWindow {
                window: w,
                states: vec![("default".into(), file)],
                schedule: vec![0; weather.records.len()],
            });
        }
        return Ok(out);
    }
    let mut out = Vec::new();
    for (i, g) in c.windows.iter().enumerate() {
        let key = |k: &str| format!("windows[{i}].{k}");
        let up =
            g.up.or_else(|| bsdf_up_of(scene, &g.material))
                .unwrap_or([0.0, 0.0, 1.0]);
        let w = window_of_material(scene, &g.material, up)
            .map_err(werr)?
            .ok_or_else(|| ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "{} = {:?}: no polygon of that material in the scene",
                    key("material"),
                    g.material
                ),
            })?;
        let mut states = Vec::new();
        if g.states.is_empty() {
            let file = match &g.bsdf {
                Some(f) => p.existing(&key("bsdf"), f)?,
                None => bsdf_file_of(scene, &g.material).ok_or_else(|| ProjectError::Config {
                    path: p.path.clone(),
                    message: format!(
                        "{}: material {:?} is not a BSDF; give the window's bsdf = \"FILE.xml\"",
                        key("bsdf"),
                        g.material
                    ),
                })?,
            };
            states.push(("default".to_string(), file));
        } else {
            for (j, s) in g.states.iter().enumerate() {
                states.push((
                    s.name.clone(),
                    p.existing(&key(&format!("states[{j}].bsdf")), &s.bsdf)?,
                ));
            }
        }
        let n = weather.records.len();
        let schedule = match &g.schedule {
            None if states.len() > 1 => {
                return Err(ProjectError::Config {
                    path: p.path.clone(),
                    message: format!(
                        "{}: {} shading states need a schedule (one state name per time step)",
                        key("schedule"),
                        states.len()
                    ),
                })
            }
            None => vec![0; n],
            Some(f) => {
                let path = p.existing(&key("schedule"), f)?;
                read_schedule(&path, &states, n)?
            }
        };
        out.push(PlanWindow {
            window: w.renamed(&g.name),
            states,
            schedule,
        });
    }
    Ok(out)
}

/// One state name per non-empty line (a CSV's first field), one line per
/// weather time step.
fn read_schedule(
    path: &Path,
    states: &[(String, PathBuf)],
    steps: usize,
) -> Result<Vec<usize>, ProjectError> {
    let text = std::fs::read_to_string(path).map_err(|e| ProjectError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut out = Vec::with_capacity(steps);
    for (i, line) in text.lines().enumerate() {
        let name = line.split(',').next().unwrap_or("").trim();
        if name.is_empty() || name.starts_with('#') {
            continue;
        }
        let Some(k) = states.iter().position(|(s, _)| s == name) else {
            return Err(ProjectError::Config {
                path: path.to_path_buf(),
                message: format!(
                    "line {}: unknown shading state {name:?} (states: {})",
                    i + 1,
                    states
                        .iter()
                        .map(|s| s.0.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        };
        out.push(k);
    }
    if out.len() != steps {
        return Err(ProjectError::Config {
            path: path.to_path_buf(),
            message: format!(
                "{} states for {steps} weather time steps (one per line)",
                out.len()
            ),
        });
    }
    Ok(out)
}

fn bsdf_material<'a>(scene: &'a Scene, name: &str) -> Option<&'a daylight_scene::Primitive> {
    scene
        .primitives
        .iter()
        .rev()
        .find(|m| m.name == name && matches!(m.kind.as_str(), "BSDF" | "aBSDF"))
}

fn bsdf_file_of(scene: &Scene, name: &str) -> Option<PathBuf> {
    let m = bsdf_material(scene, name)?;
    let f = m.strings.get(1)?;
    Some(
        m.location
            .file
            .parent()
            .map(|d| d.join(f))
            .unwrap_or_else(|| PathBuf::from(f)),
    )
}

fn bsdf_up_of(scene: &Scene, name: &str) -> Option<[f64; 3]> {
    let m = bsdf_material(scene, name)?;
    let v: Vec<f64> = m
        .strings
        .get(2..5)?
        .iter()
        .filter_map(|x| x.parse().ok())
        .collect();
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

/// The view options of a .vf file, for an image header's VIEW= line.
fn view_args(path: &Path) -> Result<String, ProjectError> {
    Ok(crate::images::view_args(&String::from_utf8_lossy(
        &read_bytes(path)?,
    )))
}

/// The weather record of "month/day hour".
fn record_of(weather: &Weather, text: &str) -> Option<usize> {
    let (md, h) = text.trim().split_once(' ')?;
    let (m, d) = md.split_once('/')?;
    let (m, d, h): (u32, u32, f64) = (m.parse().ok()?, d.parse().ok()?, h.trim().parse().ok()?);
    weather
        .records
        .iter()
        .position(|r| r.month == m && r.day == d && r.hour.floor() == h.floor())
}

pub(super) fn resolve(p: &Project) -> Result<Plan, ProjectError> {
    let c = &p.config;
    let sim = &c.simulation;
    // Presets from the accuracy study's Pareto fronts (benches/results/
    // accuracy-office.md, accuracy-demo-room.md): draft is the point
    // ad1024 (-ab 4 costs what -ab 2 does at 1024 samples, with a fraction
    // of its error); standard and high take the two moves the office's
    // front rewards most, more bounces (-ab 6) and a finer sky (MF 2, 4).
    let (ab, ad, mf) = match sim.preset {
        Preset::Draft => (4, 1024, 1),
        Preset::Standard => (6, 8192, 2),
        Preset::High => (6, 65536, 4),
    };
    let params = TraceParams {
        bounces: sim.bounces.unwrap_or(ab),
        samples: sim.samples.unwrap_or(ad),
        weight_limit: sim.weight_limit.unwrap_or(1e-4),
        seed: sim.seed.unwrap_or(1),
        black: false,
    };
    let mf = sim.sky_subdivision.unwrap_or(mf);

    let weather_path = p.existing("site.weather", &c.site.weather)?;
    let weather = weather::read(&weather_path)?;
    let mut warnings: Vec<String> = weather
        .warnings
        .iter()
        .map(|w| {
            format!(
                "{}: {} time steps from line {}: {}",
                c.site.weather, w.count, w.first_line, w.message
            )
        })
        .collect();
    let mut notes = Vec::new();
    let sky = SkyOptions {
        subdivision: mf,
        rotation_deg: c.site.rotation,
        ground_reflectance: c.site.ground_reflectance,
        ..SkyOptions::default()
    };

    let mut scene_paths = Vec::new();
    for (i, f) in c.scene.files.iter().enumerate() {
        scene_paths.push(p.existing(&format!("scene.files[{i}]"), f)?);
    }
    let (scene, tracer) = load_scene(&scene_paths, &ParseOptions::default())?;
    let windows = plan_windows(p, &scene, &weather)?;

    let method = match (sim.method, windows.is_empty(), c.output.direct_sun) {
        (Method::Auto, true, sun) | (Method::TwoPhase, true, sun) => {
            if sun {
                notes.push(
                    "output.direct_sun: without window groups the daylight coefficients \
                     already hold the sun (spread over its four nearest patches)"
                        .into(),
                );
            }
            (
                Method::TwoPhase,
                "no window has a BSDF material: daylight coefficients (DC . S)".to_string(),
            )
        }
        (Method::TwoPhase, false, _) => (
            Method::TwoPhase,
            "method = \"two-phase\": daylight coefficients traced through the BSDF materials"
                .to_string(),
        ),
        (Method::Auto, false, false) | (Method::ThreePhase, false, _) => (
            Method::ThreePhase,
            format!(
                "{} window group(s) with BSDF data and no output needing the direct sun: V . T . D . S",
                windows.len()
            ),
        ),
        (Method::Auto, false, true) | (Method::FivePhase, false, _) => (
            Method::FivePhase,
            "window groups with BSDF data and the direct sun resolved: \
             V T D S - Vd T Dd Sd + Cds Ssun"
                .to_string(),
        ),
        (m, true, _) => {
            return Err(ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "method = \"{}\" needs window groups (a BSDF material on window polygons, or [[windows]]); the scene has none",
                    m.name()
                ),
            })
        }
    };
    // The tracer is part of every traced matrix's key: the CPU and GPU
    // tracers agree in expectation, not bit for bit.
    let tracer_choice = choice(sim.tracer.unwrap_or(BackendName::Cpu));
    let two_phase = method.0 == Method::TwoPhase;
    let five = method.0 == Method::FivePhase;
    let windows = if two_phase { Vec::new() } else { windows };
    if five {
        // Cds bins the light of BSDF window polygons by patch and applies
        // each state's BSDF in the products; a window of another material
        // (glass) passes the sun as that material, not as its T.
        for g in &c.windows {
            if bsdf_material(&scene, &g.material).is_none() {
                warnings.push(format!(
                    "window {}: material {:?} is not a BSDF material, so the five-phase sun \
                     term passes the sun through it as the scene defines it, not through its \
                     states' BSDFs (give the polygons a BSDF material to use them)",
                    g.name, g.material
                ));
            }
        }
    }

    // Grids: sensors, then views.
    let mut grids = Vec::new();
    for (i, g) in c.sensors.iter().enumerate() {
        let path = p.existing(&format!("sensors[{i}].file"), &g.file)?;
        let senders = read_pts(&path)?
            .iter()
            .map(|s| Sender::Sensor {
                origin: s.pos,
                normal: s.dir,
            })
            .collect();
        grids.push((
            Grid {
                name: g.name.clone(),
                kind: GridKind::Sensors,
                senders,
                params,
            },
            read_bytes(&path)?,
        ));
    }
    for (i, v) in c.views.iter().enumerate() {
        let path = p.existing(&format!("views[{i}].file"), &v.file)?;
        let view = View::from_file(&path)?;
        let setup = view.setup()?;
        let [x, y] = v.resolution;
        if x == 0 || y == 0 || x * y > 4096 * 4096 {
            return Err(ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "views[{i}].resolution = [{x}, {y}]: expected 1..4096 pixels each way"
                ),
            });
        }
        let mut hours = Vec::new();
        for (j, h) in v.hours.iter().enumerate() {
            hours.push(record_of(&weather, h).ok_or_else(|| ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "views[{i}].hours[{j}] = {h:?}: no such time step in {} (expected \"month/day hour\", e.g. \"6/21 12\")",
                    c.site.weather
                ),
            })?);
        }
        let senders = setup
            .pixel_rays(x, y)
            .into_iter()
            .map(|r| match r {
                Some(r) => Sender::Ray {
                    origin: r.origin,
                    dir: r.dir,
                },
                None => Sender::Ray {
                    origin: [0.0; 3],
                    dir: [0.0; 3],
                },
            })
            .collect();
        let samples = v.samples.unwrap_or((params.samples / 256).max(4));
        grids.push((
            Grid {
                name: v.name.clone(),
                kind: GridKind::View {
                    xres: x,
                    yres: y,
                    hours,
                    format: v.format,
                    view_args: view_args(&path)?,
                },
                senders,
                params: TraceParams { samples, ..params },
            },
            format!("{:?} {x}x{y}", read_bytes(&path)?).into_bytes(),
        ));
    }
    if grids.is_empty() {
        return Err(ProjectError::Config {
            path: p.path.clone(),
            message: "no [[sensors]] grid and no [[views]]: nothing to compute".into(),
        });
    }

    let out_dir = p.dir.join(&c.output.dir);
    let cache_dir = out_dir.join("cache");
    let mut units = Vec::new();
    let steps = weather.records.len();
    let patches = 144 * mf * mf + 2;

    // Skies depend on the weather file and the sky options only.
    let weather_bytes = read_bytes(&weather_path)?;
    let sky_unit = |kind: SkyKind, opts: &SkyOptions, what: String| {
        let key = hash(&[
            format!("sky v1 {kind:?}").as_bytes(),
            &weather_bytes,
            format!("{opts:?}").as_bytes(),
        ]);
        let mut u = Unit {
            kind: UnitKind::Sky(kind),
            key,
            description: what,
            cached: false,
            estimate_s: 1.0,
            paths: 0,
        };
        u.cached = u.cache_file(&cache_dir).exists();
        u
    };
    units.push(sky_unit(
        SkyKind::Full,
        &sky,
        format!(
            "sky matrix: {} ({steps} time steps), Reinhart MF:{mf}, {patches} patches",
            c.site.weather
        ),
    ));

    // The five-phase suns: those that occur, then those that face a window.
    let mut suns = Vec::new();
    let mut sun_hours = Vec::new();
    if five {
        units.push(sky_unit(
            SkyKind::Direct,
            &sky.clone().sun_only(),
            "direct-only sky Sd (the sun spread over its patches)".into(),
        ));
        let sun_opts = SkyOptions {
            subdivision: SUN_SUBDIVISION,
            ..sky.clone()
        }
        .five_phase(SUN_DIAMETER_DEG)?;
        sun_hours = sun_compact(&weather, &sun_opts)?;
        let occurring: BTreeSet<usize> = sun_hours
            .iter()
            .filter(|e| e.rgb.iter().any(|&v| v > 0.0))
            .map(|e| e.patch)
            .collect();
        let layout = ReinhartSky::new(SUN_SUBDIVISION)?;
        let facing: Vec<usize> = occurring
            .iter()
            .copied()
            .filter(|&pt| {
                let d = layout.direction(pt);
                windows.iter().any(|w| {
                    let z = w.window.frame()[2];
                    // Light from the sun travels into the room: -d . z > 0.
                    -(d[0] * z[0] + d[1] * z[1] + d[2] * z[2]) > 0.0
                })
            })
            .collect();
        notes.push(format!(
            "suns: {} of {} MF:{SUN_SUBDIVISION} positions occur in the weather ({} sun hours); {} face a window, {} culled as behind every window",
            occurring.len(),
            layout.len() - 1,
            sun_hours.len(),
            facing.len(),
            occurring.len() - facing.len()
        ));
        suns = facing;
    }

    // Traced matrices depend on every scene file read (includes too), the
    // senders and the tracing parameters; not on the weather nor on the T
    // of the products. Sun coefficients also see the BSDF files of the
    // scene's other BSDF materials (the sun is traced through them) and
    // the windows (their patches are Cds's bins).
    // Paths enter the keys relative to the config's folder, so that the
    // cache is found whichever folder `daylight run` starts in.
    let mut scene_bytes = Vec::new();
    for f in &scene.files {
        let named = f.strip_prefix(&p.dir).unwrap_or(f);
        scene_bytes.extend_from_slice(named.display().to_string().as_bytes());
        scene_bytes.extend_from_slice(&read_bytes(f)?);
    }
    // The windows' own BSDF materials are not traced through (Cds keeps
    // their light per patch; T comes from the config), so only the other
    // BSDF materials' files enter the keys.
    let window_prims: std::collections::HashSet<u32> = windows
        .iter()
        .flat_map(|w| w.window.primitives().iter().copied())
        .collect();
    let mut material_bytes = Vec::new();
    for (mi, m) in scene.primitives.iter().enumerate() {
        let of_window = scene
            .primitives
            .iter()
            .enumerate()
            .any(|(i, q)| q.modifier_ref == Some(mi) && window_prims.contains(&(i as u32)));
        if m.kind != "BSDF" || of_window {
            continue;
        }
        if let Some(f) = bsdf_file_of(&scene, &m.name) {
            material_bytes.extend_from_slice(&read_bytes(&f)?);
        }
    }
    let window_text: String = windows
        .iter()
        .map(|w| format!("{:?} {:?};", w.window.primitives(), w.window.frame()))
        .collect();
    let sun_text = format!("{suns:?}");
    let has_bsdf = scene.primitives.iter().any(|m| m.kind == "BSDF");
    let mut push_traced =
        |kind: UnitKind, key_parts: &[&[u8]], description: String, cost: f64, paths: u64| {
            let key = hash(key_parts);
            let mut u = Unit {
                kind,
                key,
                description,
                cached: false,
                estimate_s: cost,
                paths,
            };
            u.cached = u.cache_file(&cache_dir).exists();
            if u.cached {
                u.estimate_s = 0.0;
            }
            units.push(u);
        };
    for (gi, (g, bytes)) in grids.iter().enumerate() {
        let per_unit = match g.kind {
            GridKind::Sensors => SENSORS_PER_UNIT,
            GridKind::View { .. } => PIXELS_PER_UNIT,
        };
        let gp = g.params;
        let param_text = format!("{gp:?} mf {mf} tracer {tracer_choice:?}");
        for start in (0..g.senders.len()).step_by(per_unit) {
            let end = (start + per_unit).min(g.senders.len());
            let range = format!("{start}..{end}");
            let paths = (end - start) as f64 * gp.samples as f64;
            let what = |m: &str| {
                format!(
                    "{m} {} {start}..{end}: {} paths each, -ab {} -lw {}",
                    g.name, gp.samples, gp.bounces, gp.weight_limit
                )
            };
            if two_phase {
                push_traced(
                    UnitKind::Dc {
                        grid: gi,
                        senders: start..end,
                    },
                    &[
                        b"dc v1",
                        &scene_bytes,
                        bytes,
                        range.as_bytes(),
                        param_text.as_bytes(),
                    ],
                    what("DC"),
                    paths / PATHS_PER_SECOND,
                    paths as u64,
                );
                continue;
            }
            push_traced(
                UnitKind::View {
                    grid: gi,
                    senders: start..end,
                    direct: false,
                },
                &[
                    b"v v1",
                    &scene_bytes,
                    bytes,
                    range.as_bytes(),
                    param_text.as_bytes(),
                    window_text.as_bytes(),
                ],
                what("V"),
                paths / PATHS_PER_SECOND,
                paths as u64,
            );
            if five {
                push_traced(
                    UnitKind::View {
                        grid: gi,
                        senders: start..end,
                        direct: true,
                    },
                    &[
                        b"vd v1",
                        &scene_bytes,
                        bytes,
                        range.as_bytes(),
                        param_text.as_bytes(),
                        window_text.as_bytes(),
                    ],
                    format!("Vd {} {start}..{end}: black room, one bounce", g.name),
                    paths / PATHS_PER_SECOND / 4.0,
                    paths as u64,
                );
                push_traced(
                    UnitKind::Sun {
                        grid: gi,
                        senders: start..end,
                    },
                    &[
                        b"cds v2 per window patch",
                        &scene_bytes,
                        &material_bytes,
                        bytes,
                        range.as_bytes(),
                        param_text.as_bytes(),
                        sun_text.as_bytes(),
                        window_text.as_bytes(),
                    ],
                    format!("Cds {} {start}..{end}: {} suns", g.name, suns.len()),
                    (end - start) as f64 * suns.len() as f64 / SUN_RAYS_PER_SECOND,
                    // A shadow ray per sender and sun, and through BSDF
                    // materials up to 1024 paths per sender (trace's sun.rs).
                    ((end - start) * suns.len()) as u64
                        + if has_bsdf {
                            ((end - start) as u64) * u64::from(gp.samples.clamp(1, 1024))
                        } else {
                            0
                        },
                );
            }
        }
    }
    let dparams = TraceParams {
        bounces: params.bounces.min(2),
        samples: (params.samples / 8).clamp(256, 4000),
        ..params
    };
    for (wi, w) in windows.iter().enumerate() {
        let text = format!("{dparams:?} mf {mf} {wi} {window_text} tracer {tracer_choice:?}");
        push_traced(
            UnitKind::Daylight {
                window: wi,
                direct: false,
            },
            &[b"d v1", &scene_bytes, text.as_bytes()],
            format!(
                "D {}: {FULL_BASIS_PATCHES} patches x {} paths, -ab {}",
                w.window.name(),
                dparams.samples,
                dparams.bounces
            ),
            FULL_BASIS_PATCHES as f64 * dparams.samples as f64 / PATHS_PER_SECOND,
            FULL_BASIS_PATCHES as u64 * u64::from(dparams.samples),
        );
        if five {
            push_traced(
                UnitKind::Daylight {
                    window: wi,
                    direct: true,
                },
                &[b"dd v1", &scene_bytes, text.as_bytes()],
                format!("Dd {}: black outside", w.window.name()),
                FULL_BASIS_PATCHES as f64 * dparams.samples as f64 / PATHS_PER_SECOND / 4.0,
                FULL_BASIS_PATCHES as u64 * u64::from(dparams.samples),
            );
        }
    }
    // D . S and Dd . Sd of each window: keyed by their two factors' keys.
    let key_of = |units: &[Unit], k: &UnitKind| {
        units
            .iter()
            .find(|u| u.kind == *k)
            .map(|u| u.key.clone())
            .unwrap_or_default()
    };
    for (wi, w) in windows.iter().enumerate() {
        for direct in [false, true] {
            if direct && !five {
                continue;
            }
            let d = key_of(&units, &UnitKind::Daylight { window: wi, direct });
            let sky_kind = if direct {
                SkyKind::Direct
            } else {
                SkyKind::Full
            };
            let s = key_of(&units, &UnitKind::Sky(sky_kind));
            let key = hash(&[b"ds v1", d.as_bytes(), s.as_bytes()]);
            let mut u = Unit {
                kind: UnitKind::DaylightSky { window: wi, direct },
                key,
                description: format!(
                    "{} {}: the sky through the daylight matrix, {FULL_BASIS_PATCHES} x {steps}",
                    if direct { "Dd . Sd" } else { "D . S" },
                    w.window.name()
                ),
                cached: false,
                estimate_s: (FULL_BASIS_PATCHES * patches * steps) as f64 * 3.0 * 2.0 / 5e9,
                paths: 0,
            };
            u.cached = u.cache_file(&cache_dir).exists();
            if u.cached {
                u.estimate_s = 0.0;
            }
            units.push(u);
        }
    }
    for (gi, (g, _)) in grids.iter().enumerate() {
        let what = match &g.kind {
            GridKind::Sensors => format!("annual illuminance {}", g.name),
            GridKind::View { hours, .. } => format!("{} images of view {}", hours.len(), g.name),
        };
        let formula = match method.0 {
            Method::TwoPhase => format!(
                "DC({} x {patches}) . S({patches} x {steps})",
                g.senders.len()
            ),
            Method::ThreePhase => format!("V T D S over {} window(s)", windows.len()),
            _ => "V T D S - Vd T Dd Sd + Cds Ssun".to_string(),
        };
        units.push(Unit {
            kind: UnitKind::Product { grid: gi },
            key: hash(&[b"product v1", g.name.as_bytes()]),
            description: format!("{what}: {formula}, night hours skipped"),
            cached: false,
            estimate_s: 0.1,
            paths: 0,
        });
    }
    for w in &windows {
        if w.states.len() > 1 {
            notes.push(format!(
                "window {}: {} shading states, chosen per hour by its schedule",
                w.window.name(),
                w.states.len()
            ));
        }
    }
    if suns.is_empty() && five {
        warnings.push("no sun faces a window: the five-phase sun term is zero".into());
    }
    let backend = choice(sim.backend);
    Ok(Plan {
        config_path: p.path.clone(),
        method,
        weather_path,
        weather,
        sky,
        tracer,
        grids: grids.into_iter().map(|(g, _)| g).collect(),
        windows,
        suns,
        sun_hours,
        params,
        backend,
        tracer_choice,
        sun_bsdf: sim.sun_bsdf,
        daylight_params: dparams,
        out_dir,
        cache_dir,
        units,
        warnings,
        notes,
    })
}

fn choice(b: BackendName) -> Choice {
    match b {
        BackendName::Auto => Choice::Auto,
        BackendName::Gpu => Choice::Gpu,
        BackendName::Cpu => Choice::Cpu,
    }
}

impl Plan {
    /// What will be computed and why, for people.
    pub fn describe(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "plan for {}", self.config_path.display());
        let _ = writeln!(s, "method: {} ({})", self.method.0.name(), self.method.1);
        let lit = self
            .weather
            .records
            .iter()
            .filter(|r| r.direct + r.diffuse > 0.0)
            .count();
        let _ = writeln!(
            s,
            "weather: {} ({} records; {lit} with daylight, the products skip the other {})",
            self.weather_path.display(),
            self.weather.records.len(),
            self.weather.records.len() - lit
        );
        for w in &self.windows {
            let _ = writeln!(
                s,
                "window {}: {:.2} m2, T from {}",
                w.window.name(),
                w.window.area(),
                w.states
                    .iter()
                    .map(|(n, f)| format!("{n} = {}", f.display()))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        for n in &self.notes {
            let _ = writeln!(s, "  {n}");
        }
        for w in &self.warnings {
            let _ = writeln!(s, "  warning: {w}");
        }
        let total: f64 = self.units.iter().map(|u| u.estimate_s).sum();
        let _ = writeln!(
            s,
            "work units ({}, estimated {:.0} s on 2 cores):",
            self.units.len(),
            total.max(1.0)
        );
        for u in &self.units {
            let _ = writeln!(
                s,
                "  [{}] {} ({})",
                if u.cached { "cached" } else { "to run" },
                u.description,
                &u.key[..12]
            );
        }
        let _ = writeln!(s, "outputs in {}:", self.out_dir.display());
        for g in &self.grids {
            match &g.kind {
                GridKind::Sensors => {
                    let _ = writeln!(
                        s,
                        "  {0}.ill.csv, {0}.ill.mtx (hours x sensors, lux){1}",
                        g.name,
                        if self.method.0 == Method::FivePhase {
                            format!(
                                ", {}.direct.ill.mtx (the direct sun alone, for ASE)",
                                g.name
                            )
                        } else {
                            String::new()
                        }
                    );
                }
                GridKind::View { hours, format, .. } => {
                    let _ = writeln!(
                        s,
                        "  {} {} images of {}",
                        hours.len(),
                        match format {
                            ImageFormat::Hdr => ".hdr",
                            ImageFormat::Exr => ".exr",
                        },
                        g.name
                    );
                }
            }
        }
        let _ = writeln!(s, "  summary.json, summary.txt");
        s
    }
}
