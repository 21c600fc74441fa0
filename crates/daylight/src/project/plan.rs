//! Stage two of the configuration: the resolved plan, a list of
//! independent, content-addressed work units.

use std::fmt::Write as _;
use std::ops::Range;
use std::path::PathBuf;

use daylight_scene::sensors::{read_pts, Sensor};
use daylight_scene::ParseOptions;
use daylight_sky::weather::{self, Weather};
use daylight_sky::SkyOptions;
use daylight_trace::{load_scene, Sender, TraceParams, TraceScene};

use super::config::{BackendName, Method, Preset};
use super::{Project, ProjectError};
use crate::backend::Choice;

/// Sensors per tracing unit: units are independent, so a scheduler may
/// spread them over machines.
const SENSORS_PER_UNIT: usize = 256;
/// Paths per second on two cores at four bounces, measured on the demo
/// room; only used to print an estimate.
const PATHS_PER_SECOND: f64 = 6e5;

/// What a unit computes.
#[derive(Clone, Debug, PartialEq)]
pub enum UnitKind {
    /// The sky matrix of the weather file.
    Sky,
    /// Daylight coefficients of a range of one grid's sensors.
    Dc {
        /// Index of the grid.
        grid: usize,
        /// The sensors of the grid this unit traces.
        sensors: Range<usize>,
    },
    /// Annual illuminance of a grid: DC . S.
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
}

/// A sensor grid, read.
pub struct Grid {
    /// Its name (output files are named after it).
    pub name: String,
    /// Its sensors.
    pub sensors: Vec<Sensor>,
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
    /// The sensor grids.
    pub grids: Vec<Grid>,
    /// Tracing parameters.
    pub params: TraceParams,
    pub(crate) backend: Choice,
    /// Results folder.
    pub out_dir: PathBuf,
    /// Cache folder.
    pub cache_dir: PathBuf,
    /// The work, in an order that respects dependencies.
    pub units: Vec<Unit>,
    /// Weather-file warnings (suspicious data).
    pub warnings: Vec<String>,
}

fn hash(parts: &[&[u8]]) -> String {
    let mut h = blake3::Hasher::new();
    for p in parts {
        h.update(&(p.len() as u64).to_le_bytes());
        h.update(p);
    }
    h.finalize().to_hex()[..24].to_string()
}

fn read_bytes(path: &std::path::Path) -> Result<Vec<u8>, ProjectError> {
    std::fs::read(path).map_err(|e| ProjectError::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

pub(super) fn resolve(p: &Project) -> Result<Plan, ProjectError> {
    let c = &p.config;
    let sim = &c.simulation;
    // Presets: until the accuracy study picks them from its Pareto front,
    // they follow common Radiance practice for annual daylight.
    let (ab, ad, mf) = match sim.preset {
        Preset::Draft => (2, 1024, 1),
        Preset::Standard => (4, 8192, 1),
        Preset::High => (6, 65536, 1),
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
    let warnings = weather
        .warnings
        .iter()
        .map(|w| {
            format!(
                "{}: {} time steps from line {}: {}",
                c.site.weather, w.count, w.first_line, w.message
            )
        })
        .collect();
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
    let bsdf = scene
        .primitives
        .iter()
        .find(|q| matches!(q.kind.as_str(), "BSDF" | "aBSDF"));
    let method = match (sim.method, bsdf) {
        (Method::Auto, None) | (Method::TwoPhase, None) => {
            (Method::TwoPhase, "no window has a BSDF material: daylight coefficients (DC . S)".to_string())
        }
        (m, Some(b)) => {
            return Err(ProjectError::Unsupported {
                config: p.path.clone(),
                message: format!(
                    "{}: BSDF material {:?} needs the three-phase method, which `daylight run` does not do yet (method = {m:?})",
                    b.location, b.name
                ),
            })
        }
        (m, None) => {
            return Err(ProjectError::Unsupported {
                config: p.path.clone(),
                message: format!("method = {m:?} needs window groups with BSDF data, which `daylight run` does not do yet; use \"auto\" or \"two-phase\""),
            })
        }
    };

    let mut grids = Vec::new();
    for (i, g) in c.sensors.iter().enumerate() {
        let path = p.existing(&format!("sensors[{i}].file"), &g.file)?;
        grids.push((
            Grid {
                name: g.name.clone(),
                sensors: read_pts(&path)?,
            },
            read_bytes(&path)?,
        ));
    }
    if grids.is_empty() {
        return Err(ProjectError::Config {
            path: p.path.clone(),
            message: "no [[sensors]] grid: nothing to compute".into(),
        });
    }

    let out_dir = p.dir.join(&c.output.dir);
    let cache_dir = out_dir.join("cache");
    let mut units = Vec::new();

    // The sky depends on the weather file and the sky options only.
    let sky_key = hash(&[
        b"sky v1",
        &read_bytes(&weather_path)?,
        format!("{sky:?}").as_bytes(),
    ]);
    let steps = weather.records.len();
    units.push(Unit {
        kind: UnitKind::Sky,
        cached: cache_dir.join(format!("sky-{sky_key}.mtx")).exists(),
        description: format!(
            "sky matrix: {} ({} time steps), Reinhart MF:{mf}, {} patches",
            c.site.weather,
            steps,
            144 * mf * mf + 2
        ),
        estimate_s: 1.0,
        key: sky_key.clone(),
    });

    // Daylight coefficients depend on every scene file read (includes too),
    // the sensors and the tracing parameters; not on the weather.
    let mut scene_bytes = Vec::new();
    for f in &scene.files {
        scene_bytes.extend_from_slice(f.display().to_string().as_bytes());
        scene_bytes.extend_from_slice(&read_bytes(f)?);
    }
    let param_text = format!("{params:?} mf {mf}");
    let mut grid_keys = Vec::new();
    for (gi, (g, pts)) in grids.iter().enumerate() {
        let mut keys = Vec::new();
        for start in (0..g.sensors.len()).step_by(SENSORS_PER_UNIT) {
            let end = (start + SENSORS_PER_UNIT).min(g.sensors.len());
            let key = hash(&[
                b"dc v1",
                &scene_bytes,
                pts,
                format!("{start}..{end}").as_bytes(),
                param_text.as_bytes(),
            ]);
            let cached = cache_dir.join(format!("dc-{key}.mtx")).exists();
            let paths = (end - start) as f64 * params.samples as f64;
            units.push(Unit {
                kind: UnitKind::Dc {
                    grid: gi,
                    sensors: start..end,
                },
                description: format!(
                    "DC {} sensors {start}..{end}: {} paths each, -ab {} -lw {}",
                    g.name, params.samples, params.bounces, params.weight_limit
                ),
                cached,
                estimate_s: if cached {
                    0.0
                } else {
                    paths / PATHS_PER_SECOND
                },
                key: key.clone(),
            });
            keys.push(key);
        }
        grid_keys.push(keys);
    }
    for (gi, (g, _)) in grids.iter().enumerate() {
        units.push(Unit {
            kind: UnitKind::Product { grid: gi },
            key: hash(&[
                b"product v1",
                sky_key.as_bytes(),
                grid_keys[gi].join(",").as_bytes(),
            ]),
            description: format!(
                "annual illuminance {}: DC({} x {}) . S({} x {}), night hours skipped",
                g.name,
                g.sensors.len(),
                144 * mf * mf + 2,
                144 * mf * mf + 2,
                steps
            ),
            cached: false,
            estimate_s: 0.1,
        });
    }
    let backend = match sim.backend {
        BackendName::Auto => Choice::Auto,
        BackendName::Gpu => Choice::Gpu,
        BackendName::Cpu => Choice::Cpu,
    };
    Ok(Plan {
        config_path: p.path.clone(),
        method,
        weather_path,
        weather,
        sky,
        tracer,
        grids: grids.into_iter().map(|(g, _)| g).collect(),
        params,
        backend,
        out_dir,
        cache_dir,
        units,
        warnings,
    })
}

impl Plan {
    /// What will be computed and why, for people.
    pub fn describe(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "plan for {}", self.config_path.display());
        let _ = writeln!(s, "method: {} ({})", self.method.0.name(), self.method.1);
        let _ = writeln!(
            s,
            "weather: {} ({} records)",
            self.weather_path.display(),
            self.weather.records.len()
        );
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
            let _ = writeln!(
                s,
                "  {0}.ill.csv, {0}.ill.mtx (hours x sensors, lux)",
                g.name
            );
        }
        let _ = writeln!(s, "  summary.json, summary.txt");
        s
    }

    pub(crate) fn senders(&self, grid: usize, range: Range<usize>) -> Vec<Sender> {
        self.grids[grid].sensors[range]
            .iter()
            .map(|s| Sender::Sensor {
                origin: s.pos,
                normal: s.dir,
            })
            .collect()
    }
}
