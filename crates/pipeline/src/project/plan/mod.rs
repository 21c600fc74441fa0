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
//!
//! [`resolve`] runs the stages in order, each in its own module:
//! [`validate`] (every configuration value in its range), [`settings`] (the preset and its overrides, the method), [`windows`]
//! (window groups, shading states and schedules), [`grids`] (sensors and
//! views), [`suns`] (the five-phase suns that occur and face a window) and
//! [`units`] (cache keys and work units), then [`resources`] (the memory
//! and disk of each stage, and the refusal of what cannot fit).

mod grids;
pub(in crate::project) use grids::GeneratedGrid;
mod hours;
mod resources;
mod settings;
mod suns;
mod units;
mod validate;
mod windows;

use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

use daylight_scene::ParseOptions;
use daylight_sky::weather::{self, Weather};
use daylight_sky::{SkyOptions, SunEntry};
use daylight_trace::{load_scene, Sender, TraceParams, TraceScene, Window};

use super::config::{CachePrecision, CsvOutput, ImageFormat, Method, SunBsdf};
use super::{Project, ProjectError};
use crate::backend::Choice;

pub use resources::{
    default_memory_limit, free_disk, human, physical_memory, Resources, StageEstimate, ViewBlocks,
};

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
    /// The sky seen directly (black room, one bounce, glazing passing
    /// light) from a range of a view-ray grid's rays, per sky patch: the
    /// direct-only coefficients whose patches are the glare sources.
    DirectSky {
        /// Index of the grid.
        grid: usize,
        /// The senders.
        senders: Range<usize>,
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
    /// Estimated seconds to compute it here (0 when cached).
    pub estimate_s: f64,
    /// Estimated seconds to compute it, cached or not: the cost model of
    /// docs/plan-json.md, which shards balance (the same on every machine
    /// whatever its cache holds).
    pub cost_s: f64,
    /// Paths (or shadow rays, for sun coefficients) the unit starts when
    /// computed: senders x samples; 0 for skies and products. The
    /// accuracy study reports it beside each setting's time.
    pub paths: u64,
}

impl Unit {
    /// The cache file of a traced or sky unit.
    pub(crate) fn cache_file(&self, dir: &Path) -> PathBuf {
        let stem = super::shard::kind_name(&self.kind);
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
        /// Weather records computed (images and the hourly table).
        hours: Vec<usize>,
        /// Whether an image is written for each hour (else only the table).
        images: bool,
        /// Image format.
        format: ImageFormat,
        /// The view as rvu options, for the images' VIEW= line.
        view_args: String,
        /// The view, for the glare geometry of the hourly table.
        view: Box<daylight_scene::view::View>,
        /// Pixel jitter (0: pixel centres), as `vwrays -pj`: each pixel
        /// is traced as [`crate::matrices::JITTER_STRATA`] strata whose
        /// rows its row is the mean of.
        jitter: f64,
    },
    /// View rays for imageless annual glare (a sensor facing each view
    /// direction gives the eye's illuminance).
    ViewRays {
        /// Weather records computed.
        hours: Vec<usize>,
        /// The views' up direction.
        up: [f64; 3],
        /// Glare source luminance threshold (cd/m2).
        threshold: f64,
        /// The glare autonomy a ray needs to count in the spatial glare
        /// autonomy.
        autonomy_target: f64,
        /// Whether each weather record is occupied (the hours glare
        /// autonomy counts).
        occupied: Vec<bool>,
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

/// A shading state of a window group: its name and the WINDOW XML that is
/// its T.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadingState {
    /// The state's name, as the schedule names it.
    pub name: String,
    /// The WINDOW XML file of its BSDF.
    pub bsdf: PathBuf,
}

/// A window group of the plan.
pub struct PlanWindow {
    /// Its geometry and Klems frame.
    pub window: Window,
    /// Shading states. One state without a schedule is always used.
    pub states: Vec<ShadingState>,
    /// The state of each weather record (index into `states`).
    pub schedule: Vec<usize>,
}

/// The method that runs, and why it was chosen.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodChoice {
    /// The method.
    pub method: Method,
    /// Why, for people.
    pub reason: String,
}

/// The resolved plan of a project. Its parts are read through accessors:
/// a plan is made whole by [`Project::plan`] and run as made.
pub struct Plan {
    pub(super) config_path: PathBuf,
    pub(super) method: MethodChoice,
    pub(super) weather_path: PathBuf,
    pub(super) weather: Weather,
    pub(super) sky: SkyOptions,
    pub(super) scene: TraceScene,
    pub(super) grids: Vec<Grid>,
    pub(super) windows: Vec<PlanWindow>,
    pub(super) suns: Vec<usize>,
    pub(super) sun_hours: Vec<SunEntry>,
    pub(super) params: TraceParams,
    pub(super) backend: Choice,
    pub(super) tracer_choice: Choice,
    pub(super) sun_bsdf: SunBsdf,
    pub(super) daylight_params: TraceParams,
    pub(super) out_dir: PathBuf,
    pub(super) cache_dir: PathBuf,
    pub(super) units: Vec<Unit>,
    pub(super) warnings: Vec<String>,
    pub(super) notes: Vec<String>,
    pub(super) resources: Resources,
    pub(super) csv: CsvOutput,
    pub(super) cache_precision: CachePrecision,
    /// The resolved `[metrics]`, if any.
    pub(in crate::project) metrics: Option<super::metrics::MetricsPlan>,
    /// `output.layout = "honeybee"`.
    pub(in crate::project) honeybee: bool,
    /// The `[[point_in_time]]` studies.
    pub(in crate::project) point_in_time: super::point_in_time::PitPlan,
    /// The sensor grids generated from the scene (`[[sensors]] from`), by
    /// sensor grid (config order; `None`: read from a file).
    pub(in crate::project) generated: Vec<Option<grids::GeneratedGrid>>,
    /// The scene's length unit (`scene.units`).
    pub(in crate::project) length_unit: super::config::LengthUnit,
}

/// Stage zero alone: the configuration's values checked.
pub(super) fn check(p: &Project) -> Result<(), ProjectError> {
    validate::check(p)
}

/// Resolves a project's configuration into a plan, stage by stage (reads
/// the scene, sensors and weather; computes nothing heavy).
pub(super) fn resolve(p: &Project) -> Result<Plan, ProjectError> {
    validate::check(p)?;
    let c = &p.config;
    let sim = &c.simulation;
    let settings = settings::Settings::of(sim);

    let weather_path = p.existing("site.weather", &c.site.weather)?;
    let weather = weather::read(&weather_path)?;
    // An EPW declares its period: records that do not fill it are a
    // truncated file unless the user says the part is wanted. A .wea or
    // TMY3 file declares none, so a short one is taken, with a warning.
    if weather.format == weather::WeatherFormat::Epw
        && !weather.coverage.is_complete()
        && !c.site.partial_weather
    {
        let cov = &weather.coverage;
        return Err(ProjectError::Config {
            path: p.path.clone(),
            message: format!(
                "site.weather = {:?}: {} time steps, but its period {} holds {}: a truncated \
                 file gives no annual result; set site.partial_weather = true to run on the \
                 records it has",
                c.site.weather, cov.found, cov.period, cov.expected
            ),
        });
    }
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
    let sky = settings.sky(&c.site);

    let mut scene_paths = Vec::new();
    for (i, f) in c.scene.files.iter().enumerate() {
        scene_paths.push(p.existing(&format!("scene.files[{i}]"), f)?);
    }
    let opts = ParseOptions {
        search: p.search_path(),
        ..ParseOptions::default()
    };
    let (scene, tracer) = load_scene(&scene_paths, &opts)?;
    // The scene's warnings (a degenerate polygon, a reflectance above 1)
    // are the user's to see before a run, with their file and line.
    warnings.extend(scene.warnings.iter().map(|w| w.to_string()));
    let windows = windows::plan_windows(p, &scene, &weather, &mut warnings)?;

    let method = settings::choose_method(p, windows.len(), &mut notes)?;
    // The tracer is part of every traced matrix's key: the CPU and GPU
    // tracers agree in expectation, not bit for bit.
    let tracer_choice = settings::choice(sim.tracer.unwrap_or(super::config::BackendName::Cpu));
    let five = method.method == Method::FivePhase;
    let windows = if method.method == Method::TwoPhase {
        Vec::new()
    } else {
        windows
    };
    if five {
        warnings.extend(windows::non_bsdf_warnings(p, &scene));
    }

    let grids = grids::read_grids(p, &scene, &weather, settings.params)?;
    for g in &grids {
        let n = g.grid.senders.len();
        if g.grid.kind == GridKind::Sensors
            && c.output.csv == CsvOutput::Auto
            && !c.output.csv.writes(n)
        {
            notes.push(format!(
                "grid {}: {n} sensors, more than output.csv = \"auto\" writes as CSV ({}): \
                 {}.ill.mtx only (set output.csv = \"always\" for the CSV)",
                g.grid.name,
                super::config::CSV_AUTO_MAX_SENSORS,
                g.grid.name
            ));
        }
    }
    let counts: Vec<usize> = grids
        .iter()
        .take(c.sensors.len())
        .map(|g| g.grid.senders.len())
        .collect();
    let generated: Vec<Option<grids::GeneratedGrid>> = grids
        .iter()
        .take(c.sensors.len())
        .map(|g| g.generated.clone())
        .collect();
    for (g, gen) in c.sensors.iter().zip(&generated) {
        if let Some(gen) = gen {
            notes.push(format!(
                "grid {}: {} points generated over {:?} ({:.2} m2 of cells), written as {1}.pts and {1}.areas",
                g.name(),
                gen.areas.len(),
                g.from.as_deref().unwrap_or_default(),
                gen.areas.iter().sum::<f64>()
            ));
        }
    }
    let metrics = super::metrics::resolve(p, &weather, &counts, &generated)?;
    if metrics.as_ref().is_some_and(|m| m.blinds)
        && !scene
            .primitives
            .iter()
            .any(|m| matches!(m.kind.as_str(), "BSDF" | "aBSDF"))
    {
        return Err(ProjectError::Config {
            path: p.path.clone(),
            message: "metrics.blinds = \"lm83\": the window groups must be BSDF materials, so that each group's direct sun is known apart".into(),
        });
    }

    let names: Vec<(String, bool)> = grids
        .iter()
        .map(|g| {
            (
                g.grid.name.clone(),
                matches!(g.grid.kind, GridKind::View { .. }),
            )
        })
        .collect();
    let point_in_time =
        super::point_in_time::resolve(p, &weather, &scene, tracer.origin(), &names)?;

    let out_dir = p.dir.join(&c.output.dir);
    let cache_dir = out_dir.join("cache");

    let (suns, sun_hours) = if five {
        let s = suns::facing_suns(&weather, &sky, &windows)?;
        notes.push(s.note);
        (s.suns, s.hours)
    } else {
        (Vec::new(), Vec::new())
    };

    let units::Units { units, dparams } = units::Builder {
        project: p,
        scene: &scene,
        weather_path: &weather_path,
        weather: &weather,
        sky: &sky,
        mf: settings.mf,
        params: settings.params,
        method: method.method,
        tracer_choice,
        windows: &windows,
        grids: &grids,
        suns: &suns,
        cache_dir: &cache_dir,
    }
    .build()?;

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
    let mut plan = Plan {
        config_path: p.path.clone(),
        method,
        weather_path,
        weather,
        sky,
        scene: tracer,
        grids: grids.into_iter().map(|g| g.grid).collect(),
        windows,
        suns,
        sun_hours,
        params: settings.params,
        backend: settings::choice(sim.backend),
        tracer_choice,
        sun_bsdf: sim.sun_bsdf,
        daylight_params: dparams,
        out_dir,
        cache_dir,
        units,
        warnings,
        notes,
        // Estimated below, from the plan itself.
        resources: Resources::default(),
        csv: c.output.csv,
        cache_precision: sim.cache_precision,
        metrics,
        honeybee: c.output.layout == super::config::OutputLayout::Honeybee,
        point_in_time,
        generated,
        length_unit: c.scene.units,
    };
    let limit = match sim.max_memory_gb {
        Some(gb) => (gb * 1e9) as u64,
        None => resources::default_memory_limit(),
    };
    let r = resources::estimate(
        &plan,
        limit,
        sim.block_sensors,
        (sim.view_chunk_hours, sim.view_band_pixels),
    );
    let limit_text = format!(
        "{}{}",
        human(r.memory_limit),
        if sim.max_memory_gb.is_none() {
            format!(", a third of this machine's {}", human(physical_memory()))
        } else {
            String::new()
        }
    );
    let totals = format!(
        "estimated cache {}, results {}",
        human(r.cache),
        human(r.results)
    );
    let has_sensors = plan
        .grids
        .iter()
        .any(|g| matches!(g.kind, GridKind::Sensors | GridKind::ViewRays { .. }));
    if has_sensors && r.block_sensors == 0 {
        let shared = r
            .stages
            .iter()
            .find(|s| s.name.starts_with("products of"))
            .map_or(0, |s| s.memory);
        return Err(ProjectError::Config {
            path: p.path.clone(),
            message: format!(
                "the run needs an estimated {} of memory for what every block of sensors \
                 shares (the skies, D . S, the scene): not even one sensor's annual products \
                 fit in simulation.max_memory_gb ({limit_text}); make the sky smaller or raise \
                 simulation.max_memory_gb ({totals})",
                human(shared),
            ),
        });
    }
    for vb in &r.views {
        let g = &plan.grids[vb.grid];
        let has_hours = matches!(&g.kind, GridKind::View { hours, .. } if !hours.is_empty());
        if has_hours && (vb.chunk_hours == 0 || vb.band_pixels == 0) {
            return Err(ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "view {}: one hour's picture of {} pixels ({} a pixel) and a band of its \
                     coefficients do not fit in simulation.max_memory_gb ({limit_text}) beside \
                     what the run shares; lower views.resolution or raise \
                     simulation.max_memory_gb ({totals})",
                    g.name,
                    g.senders.len(),
                    human(vb.picture_bytes),
                ),
            });
        }
    }
    if r.peak_memory > r.memory_limit {
        let stage = r
            .stages
            .iter()
            .max_by_key(|s| s.memory)
            .map_or("", |s| s.name.as_str());
        return Err(ProjectError::Config {
            path: p.path.clone(),
            message: format!(
                "the run needs an estimated {} of memory at its peak ({stage}), more than \
                 simulation.max_memory_gb allows ({limit_text}); make the sky, the views or \
                 simulation.block_sensors smaller, or raise simulation.max_memory_gb ({totals})",
                human(r.peak_memory),
            ),
        });
    }
    if let Some(free) = r.disk_free {
        if r.disk_needed > free {
            return Err(ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "the run needs an estimated {} of disk ({totals}), more than the {} free \
                     for {}; set output.dir to a larger disk, output.csv = \"never\", or use \
                     smaller grids",
                    human(r.disk_needed),
                    human(free),
                    plan.out_dir.display(),
                ),
            });
        }
    }
    plan.resources = r;
    Ok(plan)
}

impl Plan {
    /// The configuration file the plan was made from.
    pub fn config_path(&self) -> &Path {
        &self.config_path
    }

    /// The method that will run, and why.
    pub fn method(&self) -> &MethodChoice {
        &self.method
    }

    /// The weather file.
    pub fn weather_path(&self) -> &Path {
        &self.weather_path
    }

    /// The weather, read.
    pub fn weather(&self) -> &Weather {
        &self.weather
    }

    /// The sky options of the sky matrices (subdivision, rotation, ground).
    pub fn sky(&self) -> &SkyOptions {
        &self.sky
    }

    /// The scene, ready to trace.
    pub fn scene(&self) -> &TraceScene {
        &self.scene
    }

    /// The sensor grids and views.
    pub fn grids(&self) -> &[Grid] {
        &self.grids
    }

    /// The window groups (none for two-phase).
    pub fn windows(&self) -> &[PlanWindow] {
        &self.windows
    }

    /// The five-phase suns traced: the MF:6 patch of each.
    pub fn suns(&self) -> &[usize] {
        &self.suns
    }

    /// Each hour's sun (five-phase only).
    pub fn sun_hours(&self) -> &[SunEntry] {
        &self.sun_hours
    }

    /// Tracing parameters of the sensor grids.
    pub fn params(&self) -> &TraceParams {
        &self.params
    }

    /// Tracing parameters of the daylight matrices D (and Dd).
    pub fn daylight_params(&self) -> &TraceParams {
        &self.daylight_params
    }

    /// The product backend asked for.
    pub fn backend(&self) -> Choice {
        self.backend
    }

    /// The tracer asked for.
    pub fn tracer_choice(&self) -> Choice {
        self.tracer_choice
    }

    /// How the sun term sees the windows' BSDFs.
    pub fn sun_bsdf(&self) -> SunBsdf {
        self.sun_bsdf
    }

    /// The results folder.
    pub fn out_dir(&self) -> &Path {
        &self.out_dir
    }

    /// The cache folder.
    pub fn cache_dir(&self) -> &Path {
        &self.cache_dir
    }

    /// The work, in an order that respects dependencies.
    pub fn units(&self) -> &[Unit] {
        &self.units
    }

    /// Warnings (suspicious weather data, culling).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Notes on what was left out and why.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The estimated memory and disk of the run.
    pub fn resources(&self) -> &Resources {
        &self.resources
    }

    /// What will be computed and why, for people.
    pub fn describe(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "plan for {}", self.config_path.display());
        let _ = writeln!(
            s,
            "method: {} ({})",
            self.method.method.name(),
            self.method.reason
        );
        if self.length_unit != super::config::LengthUnit::M {
            let _ = writeln!(
                s,
                "scene units: {} (areas printed in m2)",
                self.length_unit.name()
            );
        }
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
                w.window.area() * self.length_unit.square_metres(),
                w.states
                    .iter()
                    .map(|st| format!("{} = {}", st.name, st.bsdf.display()))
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
        // A large grid's traced units are one line per grid and kind.
        let many = self.units.len() > 64;
        let group = |k: &UnitKind| match k {
            UnitKind::Dc { grid, .. } => Some((*grid, "DC")),
            UnitKind::View {
                grid,
                direct: false,
                ..
            } => Some((*grid, "V")),
            UnitKind::View {
                grid, direct: true, ..
            } => Some((*grid, "Vd")),
            UnitKind::Sun { grid, .. } => Some((*grid, "Cds")),
            _ => None,
        };
        let mut listed = std::collections::HashSet::new();
        for u in &self.units {
            if let Some(g) = group(&u.kind).filter(|_| many) {
                if !listed.insert(g) {
                    continue;
                }
                let mine: Vec<&Unit> = self
                    .units
                    .iter()
                    .filter(|x| group(&x.kind) == Some(g))
                    .collect();
                let cached = mine.iter().filter(|x| x.cached).count();
                let _ = writeln!(
                    s,
                    "  [{cached} cached, {} to run] {} {}: {} units, the first {}",
                    mine.len() - cached,
                    g.1,
                    self.grids[g.0].name,
                    mine.len(),
                    u.description
                );
                continue;
            }
            let _ = writeln!(
                s,
                "  [{}] {} ({})",
                if u.cached { "cached" } else { "to run" },
                u.description,
                &u.key[..12]
            );
        }
        let r = self.resources();
        let _ = writeln!(
            s,
            "estimates per stage (memory at its peak, cache, results):"
        );
        for st in &r.stages {
            let _ = writeln!(
                s,
                "  {:>8} {:>8} {:>8}  {}",
                human(st.memory),
                human(st.cache),
                human(st.results),
                st.name
            );
        }
        let _ = writeln!(
            s,
            "estimated peak memory {} (limit {}, simulation.max_memory_gb), cache {}, results {}",
            human(r.peak_memory),
            human(r.memory_limit),
            human(r.cache),
            human(r.results)
        );
        let _ = writeln!(
            s,
            "disk: the run writes an estimated {}{}",
            human(r.disk_needed),
            r.disk_free
                .map(|f| format!(" ({} free for {})", human(f), self.out_dir.display()))
                .unwrap_or_default()
        );
        let _ = writeln!(s, "outputs in {}:", self.out_dir.display());
        for g in &self.grids {
            match &g.kind {
                GridKind::Sensors => {
                    let _ = writeln!(
                        s,
                        "  {0}{1}.ill.mtx (hours x sensors, lux){2}",
                        if self.csv.writes(g.senders.len()) {
                            format!("{}.ill.csv, ", g.name)
                        } else {
                            String::new()
                        },
                        g.name,
                        if self.method.method == Method::FivePhase {
                            format!(
                                ", {}.direct.ill.mtx (the direct sun alone, for ASE)",
                                g.name
                            )
                        } else {
                            String::new()
                        }
                    );
                }
                GridKind::ViewRays { .. } => {
                    let _ = writeln!(
                        s,
                        "  {0}.dgp.mtx, {0}.ev.mtx (hours x rays), {0}.glare_autonomy.csv (per ray), {0}.glare.json (spatial glare autonomy), {0}.glare.png (temporal map)",
                        g.name
                    );
                }
                GridKind::View {
                    hours,
                    format,
                    images,
                    ..
                } => {
                    if *images {
                        let _ = writeln!(
                            s,
                            "  {} {} images of {}",
                            hours.len(),
                            match format {
                                ImageFormat::Hdr => ".hdr",
                                ImageFormat::Exr | ImageFormat::ExrHalf => ".exr",
                            },
                            g.name
                        );
                    }
                    if !hours.is_empty() {
                        let _ = writeln!(
                            s,
                            "  {0}.glare.csv, {0}.glare.mtx (per hour: Ev, DGP, mean and 95th-percentile luminance, glare sources and their solid angle), {0}.dgp.png, {0}.ev.png (temporal maps)",
                            g.name
                        );
                    }
                }
            }
        }
        let _ = writeln!(s, "  summary.json, summary.txt");
        s
    }
}

/// The content hash of `parts` (length-prefixed), as a cache key.
fn hash(parts: &[&[u8]]) -> String {
    hash_from(&blake3::Hasher::new(), parts)
}

/// A hasher that has taken the leading `parts` of keys (length-prefixed).
fn hasher(parts: &[&[u8]]) -> blake3::Hasher {
    let mut h = blake3::Hasher::new();
    for p in parts {
        h.update(&(p.len() as u64).to_le_bytes());
        h.update(p);
    }
    h
}

/// The key of `prefix`'s parts followed by `rest`: `hash(prefix ++ rest)`.
fn hash_from(prefix: &blake3::Hasher, rest: &[&[u8]]) -> String {
    let mut h = prefix.clone();
    for p in rest {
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
