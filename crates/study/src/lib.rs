//! The accuracy study (`daylight study accuracy CONFIG`): what accuracy
//! costs in time, measured on a scene.
//!
//! A [`Ladder`] of settings (rungs) is run through the ordinary pipeline
//! (`daylight::Project`, with the simulation settings, the view resolution
//! and the output folder overridden) and each rung's results are compared
//! with those of a converged reference computed once and cached in
//! `OUT/reference` (a later study of the same scene re-reads it). A rung
//! varies one setting at a time around a base of -ab 4 -ad 8192 MF 1
//! (the standard preset before the study moved it; bounces,
//! samples per sender, sky subdivision MF, view resolution), and the
//! presets themselves are rungs. Every rung is traced once and its
//! products run on each product backend ([`Products`]: the CPU's f64
//! accumulation and the GPU's f32), so the f32/f64 difference shows as
//! the difference of two rows with the same tracing.
//!
//! How time is measured: each rung runs in a fresh folder (cold cache), so
//! its tracing and sky times are what a first `daylight run` costs; the
//! second backend re-runs the same plan, reads the traced matrices and the
//! sky from that cache, and only its product time is new. A rung's total
//! is its tracing, sky and product time. Errors: [`compare`].
//!
//! Tracing runs on each of [`Ladder::tracers`] (the CPU by default; the
//! GPU tracer with `--tracers cpu,gpu`, where paths scattered by a BSDF
//! still trace on the CPU), and every rung on each (tracer, products)
//! pair.
//!
//! Klems against tensor-tree BSDFs for the sun is not a rung: it needs the
//! same device as both a Klems and a tensor-tree file, and the example
//! scenes ship one representation only (the office's blinds30.xml is
//! Klems); [`Ladder::notes`] says so in the report.

// StudyError wraps the metrics' errors by value (file, line, cause): a
// large Err variant by design, and errors are rare.
#![allow(clippy::result_large_err)]
#![warn(missing_docs)]

pub mod compare;
pub mod pareto;
pub mod report;

use std::path::{Path, PathBuf};
use std::time::Instant;

use daylight_metrics::glare::{evaluate_image, GlareOptions};
use daylight_metrics::hdr::HdrImage;
use daylight_metrics::illuminance::{Annual, Layout};
use daylight_pipeline::project::{config, Observer, ProjectError, UnitKind};
use daylight_pipeline::Project;

pub use compare::{compare, Errors, Outputs};

/// Errors of the study.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The project (config, plan or run).
    #[error(transparent)]
    Project(#[from] ProjectError),
    /// Reading results or computing metrics.
    #[error(transparent)]
    Metrics(#[from] daylight_metrics::MetricsError),
    /// A folder or file of the study.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Results that cannot be compared (different grids, sensors, steps).
    #[error("results do not match the reference: {0}")]
    Mismatch(String),
    /// Drawing the chart.
    #[error("plot: {0}")]
    Plot(String),
    /// A rung asked for by name that the ladder does not have.
    #[error("no rung {name:?} (this ladder has {})", known.join(", "))]
    UnknownRung {
        /// The name asked for.
        name: String,
        /// The ladder's rungs.
        known: Vec<String>,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |e| StudyError::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// The settings a rung changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Settings {
    /// Diffuse bounces (-ab).
    pub bounces: u32,
    /// Paths per sensor (-ad); views use the pipeline's default of
    /// samples / 256 per pixel (at least 4) unless their config says.
    pub samples: u32,
    /// Reinhart sky subdivision MF.
    pub sky_subdivision: usize,
    /// Every view's resolution; `None` keeps the config's.
    pub view_resolution: Option<[usize; 2]>,
    /// The five-phase sun term through the windows' Klems conversion
    /// instead of their own (tensor-tree) BSDF (`simulation.sun_bsdf`).
    pub sun_klems: bool,
}

/// The product backend of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Products {
    /// The CPU reference (f64 accumulation).
    Cpu,
    /// The GPU (f32, pairwise sums).
    Gpu,
}

impl std::str::FromStr for Products {
    type Err = String;
    /// `cpu` or `gpu`; otherwise `"x": expected cpu or gpu`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "cpu" => Ok(Products::Cpu),
            "gpu" => Ok(Products::Gpu),
            _ => Err(format!("{s:?}: expected cpu or gpu")),
        }
    }
}

impl Products {
    /// The name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Products::Cpu => "cpu",
            Products::Gpu => "gpu",
        }
    }
}

/// The tracing backend of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tracer {
    /// The CPU tracer (rayon).
    Cpu,
    /// The GPU tracer (WGSL); units it cannot trace fall back to the CPU.
    Gpu,
}

impl std::str::FromStr for Tracer {
    type Err = String;
    /// `cpu` or `gpu`; otherwise `"x": expected cpu or gpu`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "cpu" => Ok(Tracer::Cpu),
            "gpu" => Ok(Tracer::Gpu),
            _ => Err(format!("{s:?}: expected cpu or gpu")),
        }
    }
}

impl Tracer {
    /// The name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Tracer::Cpu => "cpu",
            Tracer::Gpu => "gpu",
        }
    }

    /// Sets up `project` to trace with this backend.
    pub fn configure(self, project: &mut Project) {
        project.simulation_mut().tracer = Some(match self {
            Tracer::Cpu => config::BackendName::Cpu,
            Tracer::Gpu => config::BackendName::Gpu,
        });
    }
}

/// One rung of the ladder.
#[derive(Clone, Debug, PartialEq)]
pub struct Rung {
    /// Its name in tables, e.g. "ab2" or "standard".
    pub name: String,
    /// What it varies: preset, bounces, samples, sky or view.
    pub group: String,
    /// Its settings.
    pub settings: Settings,
}

/// The rungs, the reference, and the backends to run them on.
#[derive(Clone, Debug)]
pub struct Ladder {
    /// The rungs, in the order they run.
    pub rungs: Vec<Rung>,
    /// The converged reference.
    pub reference: Settings,
    /// The reference's random seed: not the rungs' (the config's), so its
    /// paths are independent of theirs and a rung is not credited for
    /// sharing its first samples with the reference.
    pub reference_seed: u64,
    /// Tracing backends.
    pub tracers: Vec<Tracer>,
    /// Product backends.
    pub products: Vec<Products>,
    /// View hours ("month/day hour") whose DGP is compared, added to the
    /// config's own.
    pub view_hours: Vec<String>,
    /// What the ladder leaves out, and why.
    pub notes: Vec<String>,
}

/// The study's folder when none is given: `results/study` beside the
/// config file.
pub fn default_out(config: &Path) -> PathBuf {
    config
        .parent()
        .unwrap_or(Path::new("."))
        .join("results/study")
}

impl Ladder {
    /// Keeps only the rungs named in `names` (all of them when `names` is
    /// empty); a name the ladder does not have is an error listing those
    /// it has. The reference is not a rung: it always runs.
    pub fn keep_rungs(&mut self, names: &[String]) -> Result<(), StudyError> {
        if names.is_empty() {
            return Ok(());
        }
        let known: Vec<String> = self.rungs.iter().map(|r| r.name.clone()).collect();
        if let Some(bad) = names.iter().find(|r| !known.contains(r)) {
            return Err(StudyError::UnknownRung {
                name: bad.clone(),
                known,
            });
        }
        self.rungs.retain(|r| names.contains(&r.name));
        Ok(())
    }
}

/// The default [`Ladder::reference_seed`].
pub const REFERENCE_SEED: u64 = 0x005e_ed0f_7e7e;

/// The presets of the pipeline as (name, bounces, samples, MF), as in
/// `daylight::project` (plan.rs); the study's rungs of group "preset".
pub const PRESETS: [(&str, u32, u32, usize); 3] = [
    ("draft", 4, 1024, 1),
    ("standard", 6, 8192, 2),
    ("high", 6, 65536, 4),
];

impl Ladder {
    /// The default ladder for a project: the presets; the base; bounces 2, 3, 6 and
    /// samples 1024, 2048, 4096, 16384 around the base (-ab 4 -ad 8192 MF
    /// 1); MF 2, 4
    /// and 6; for a scene with views, view resolutions of a quarter and
    /// half the config's. The reference: 8 bounces, 131072 samples, MF 6
    /// (the finest sky of the ladder, so that no rung is finer than the
    /// reference).
    pub fn default_for(project: &Project) -> Ladder {
        // The base the one-at-a-time rungs vary around.
        let std = Settings {
            bounces: 4,
            samples: 8192,
            sky_subdivision: 1,
            view_resolution: None,
            sun_klems: false,
        };
        let mut rungs: Vec<Rung> = PRESETS
            .iter()
            .map(|&(n, ab, ad, mf)| Rung {
                name: n.into(),
                group: "preset".into(),
                settings: Settings {
                    bounces: ab,
                    samples: ad,
                    sky_subdivision: mf,
                    ..std
                },
            })
            .collect();
        // The base itself, which every one-at-a-time rung differs from.
        rungs.push(Rung {
            name: "base".into(),
            group: "base".into(),
            settings: std,
        });
        for ab in [2, 3, 6] {
            rungs.push(Rung {
                name: format!("ab{ab}"),
                group: "bounces".into(),
                settings: Settings { bounces: ab, ..std },
            });
        }
        for ad in [1024, 2048, 4096, 16384] {
            rungs.push(Rung {
                name: format!("ad{ad}"),
                group: "samples".into(),
                settings: Settings { samples: ad, ..std },
            });
        }
        for mf in [2, 4, 6] {
            rungs.push(Rung {
                name: format!("mf{mf}"),
                group: "sky".into(),
                settings: Settings {
                    sky_subdivision: mf,
                    ..std
                },
            });
        }
        let views = &project.config().views;
        if let Some(v) = views.first() {
            let [x, y] = v.resolution;
            for d in [4, 2] {
                if x / d >= 8 && y / d >= 8 {
                    rungs.push(Rung {
                        name: format!("view{}", x / d),
                        group: "view".into(),
                        settings: Settings {
                            view_resolution: Some([x / d, y / d]),
                            ..std
                        },
                    });
                }
            }
        }
        let trees = tensor_tree_windows(project);
        if !trees.is_empty() {
            rungs.push(Rung {
                name: "sun-klems".into(),
                group: "bsdf".into(),
                settings: Settings {
                    sun_klems: true,
                    ..std
                },
            });
        }
        let view_hours = if views.is_empty() {
            Vec::new()
        } else {
            (1..=12)
                .flat_map(|m| [9, 12, 15].map(|h| format!("{m}/21 {h}")))
                .collect()
        };
        let bsdf_note = if trees.is_empty() {
            "Klems against tensor-tree BSDFs for the sun: not run; no window's BSDF is a tensor tree (a Klems file's conversion is itself, so the rung would repeat the base).".to_string()
        } else {
            format!(
                "Klems against tensor-tree BSDFs for the sun: rung sun-klems is the base with the five-phase sun term through the Klems conversion of {} (simulation.sun_bsdf = \"klems\"); the sky terms use Klems T either way.",
                trees.join(", ")
            )
        };
        let mut notes = vec![
            bsdf_note,
            "ASE: from the five-phase direct-sun output; n/a for two- and three-phase scenes, which have none.".to_string(),
            "Rays: paths started by the traced units (senders x samples, window D paths, sun shadow rays), as the plan counts them.".to_string(),
        ];
        if views.is_empty() {
            notes.push("DGP: n/a; the config has no view.".into());
        }
        Ladder {
            rungs,
            reference: Settings {
                bounces: 8,
                samples: 131072,
                sky_subdivision: 6,
                view_resolution: None,
                sun_klems: false,
            },
            reference_seed: REFERENCE_SEED,
            tracers: vec![Tracer::Cpu],
            products: vec![Products::Cpu, Products::Gpu],
            view_hours,
            notes,
        }
    }
}

/// The BSDF files of the project's window states that hold a tensor tree
/// (their file names); none when the project cannot be planned.
fn tensor_tree_windows(project: &Project) -> Vec<String> {
    let Ok(plan) = project.plan() else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for w in plan.windows() {
        for st in &w.states {
            let xml = &st.bsdf;
            let tree = daylight_bsdf::Bsdf::load(xml).is_ok_and(|b| {
                b.components
                    .iter()
                    .any(|c| matches!(c.dist, daylight_bsdf::Distribution::Tree(_)))
            });
            let name = xml
                .file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned());
            if tree && !out.contains(&name) {
                out.push(name);
            }
        }
    }
    out
}

/// Options of a study run.
#[derive(Clone, Debug)]
pub struct Options {
    /// The study's folder (see [`default_out`]): `reference/` (cached),
    /// `runs/` and the reports.
    pub out: PathBuf,
    /// Rungs whose plan estimate exceeds what is left of this are skipped
    /// (and listed as skipped); `None`: no limit.
    pub budget_s: Option<f64>,
}

/// One row of the results: a rung on one (tracer, products) pair.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    /// The rung's name ("reference" for the reference).
    pub rung: String,
    /// Its group.
    pub group: String,
    /// Its settings.
    pub settings: Settings,
    /// Tracing backend.
    pub tracer: String,
    /// Product backend.
    pub products: String,
    /// Seconds tracing (cold cache).
    pub trace_s: f64,
    /// Seconds making the sky matrices (cold cache).
    pub sky_s: f64,
    /// Seconds of the products on this backend, images and files included.
    pub product_s: f64,
    /// trace + sky + products.
    pub total_s: f64,
    /// Paths started by the traced units.
    pub paths: u64,
    /// Errors against the reference.
    pub errors: Errors,
    /// A remark (e.g. the reference read from its cache).
    pub note: String,
}

/// The study's results.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Study {
    /// The configuration studied.
    pub config: String,
    /// One row per rung and backend pair, the reference first.
    pub rows: Vec<Row>,
    /// Indices of `rows` on the Pareto front of (total_s, rmse_rel),
    /// the reference left out (its error is zero by definition).
    pub front: Vec<usize>,
    /// Rungs not run, with the reason.
    pub skipped: Vec<String>,
    /// The ladder's notes.
    pub notes: Vec<String>,
    /// Seconds the whole study took.
    pub seconds: f64,
}

struct Quiet;
impl Observer for Quiet {}

/// Stage times of one run, by kind of unit.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
struct Timing {
    trace_s: f64,
    sky_s: f64,
    product_s: f64,
    paths: u64,
    cached: bool,
}

fn configured(
    config: &Path,
    s: &Settings,
    seed: Option<u64>,
    tracer: Tracer,
    products: Products,
    view_hours: &[String],
    out: &Path,
) -> Result<Project, StudyError> {
    let mut p = Project::from_config(config)?;
    tracer.configure(&mut p);
    let sim = p.simulation_mut();
    sim.bounces = Some(s.bounces);
    sim.samples = Some(s.samples);
    sim.sky_subdivision = Some(s.sky_subdivision);
    sim.sun_bsdf = if s.sun_klems {
        config::SunBsdf::Klems
    } else {
        config::SunBsdf::Exact
    };
    if seed.is_some() {
        sim.seed = seed;
    }
    sim.backend = match products {
        Products::Cpu => config::BackendName::Cpu,
        Products::Gpu => config::BackendName::Gpu,
    };
    for v in p.views_mut() {
        if let Some(r) = s.view_resolution {
            v.resolution = r;
        }
        let mut specs = v.hours.specs();
        for h in view_hours {
            if !specs.contains(h) {
                specs.push(h.clone());
            }
        }
        v.hours = config::Hours::Many(specs);
        v.format = config::ImageFormat::Hdr;
    }
    p.set_output_dir(out);
    Ok(p)
}

/// Runs `project` and reads its results.
fn run_once(project: &Project) -> Result<(Timing, Outputs), StudyError> {
    let plan = project.plan()?;
    let summary = plan.run(&mut Quiet)?;
    let mut t = Timing {
        cached: true,
        ..Timing::default()
    };
    for (u, st) in plan.units().iter().zip(&summary.stages) {
        match u.kind {
            UnitKind::Sky(_) => t.sky_s += st.seconds,
            UnitKind::Product { .. } | UnitKind::DaylightSky { .. } => t.product_s += st.seconds,
            _ => {
                t.trace_s += st.seconds;
                t.paths += u.paths;
                t.cached &= st.cached;
            }
        }
    }
    let mut out = Outputs {
        grids: Vec::new(),
        direct: Vec::new(),
        dgp: Vec::new(),
    };
    for g in plan.grids() {
        match g.kind {
            daylight_pipeline::project::GridKind::Sensors => {
                let path = plan.out_dir().join(format!("{}.ill.mtx", g.name));
                let (m, _) = daylight_matrix::io::read(&path).map_err(ProjectError::from)?;
                let a = Annual::from_matrix(&m, Layout::HoursBySensors, m.rows())?;
                out.grids.push((g.name.clone(), a));
                // Five-phase runs write the direct sun alone (for ASE).
                let path = plan.out_dir().join(format!("{}.direct.ill.mtx", g.name));
                let direct = if path.exists() {
                    let (m, _) = daylight_matrix::io::read(&path).map_err(ProjectError::from)?;
                    Some(Annual::from_matrix(&m, Layout::HoursBySensors, m.rows())?)
                } else {
                    None
                };
                out.direct.push(direct);
            }
            // The accuracy study compares grids and images only.
            daylight_pipeline::project::GridKind::ViewRays { .. } => {}
            daylight_pipeline::project::GridKind::View { .. } => {
                let prefix = format!("{}_", g.name);
                let mut dgp = Vec::new();
                for o in &summary.outputs {
                    let p = Path::new(o);
                    let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
                    if name.is_some_and(|n| n.starts_with(&prefix) && n.ends_with(".hdr")) {
                        let img = HdrImage::read(p)?;
                        dgp.push(evaluate_image(&img, None, &GlareOptions::default())?.dgp);
                    }
                }
                out.dgp.push((g.name.clone(), dgp));
            }
        }
    }
    Ok((t, out))
}

fn estimate(project: &Project) -> Result<f64, StudyError> {
    Ok(project.plan()?.units().iter().map(|u| u.estimate_s).sum())
}

/// Runs the study of `config` on `ladder`; `progress` hears one line per
/// run.
pub fn run(
    config: &Path,
    ladder: &Ladder,
    opts: &Options,
    progress: &mut dyn FnMut(&str),
) -> Result<Study, StudyError> {
    let t0 = Instant::now();
    std::fs::create_dir_all(&opts.out).map_err(io_err(&opts.out))?;
    let out = std::path::absolute(&opts.out).map_err(io_err(&opts.out))?;
    // The reference is the CPU's: the CPU tracer and f64 products.
    let tracer = Tracer::Cpu;

    // The reference: CPU products (f64), cached in OUT/reference; its cold
    // timing is kept beside it, since later runs read it from the cache.
    let ref_dir = out.join("reference");
    progress(&format!(
        "reference: -ab {} -ad {} MF {} (cached in {})",
        ladder.reference.bounces,
        ladder.reference.samples,
        ladder.reference.sky_subdivision,
        ref_dir.display()
    ));
    let rp = configured(
        config,
        &ladder.reference,
        Some(ladder.reference_seed),
        tracer,
        Products::Cpu,
        &ladder.view_hours,
        &ref_dir,
    )?;
    let (mut rt, reference) = run_once(&rp)?;
    let timing_file = ref_dir.join("reference-timing.json");
    let mut ref_note = String::from("computed now");
    if rt.cached {
        if let Ok(text) = std::fs::read_to_string(&timing_file) {
            if let Ok(t) = serde_json::from_str::<Timing>(&text) {
                rt = Timing { cached: true, ..t };
                ref_note = "read from its cache; times as first computed".into();
            }
        } else {
            ref_note = "read from its cache; no timing kept".into();
        }
    } else {
        let text = serde_json::to_string(&rt).expect("plain data");
        std::fs::write(&timing_file, text).map_err(io_err(&timing_file))?;
    }
    let mut rows = vec![Row {
        rung: "reference".into(),
        group: "reference".into(),
        settings: ladder.reference,
        tracer: tracer.name().into(),
        products: Products::Cpu.name().into(),
        trace_s: rt.trace_s,
        sky_s: rt.sky_s,
        product_s: rt.product_s,
        total_s: rt.trace_s + rt.sky_s + rt.product_s,
        paths: rt.paths,
        errors: compare(&reference, &reference)?,
        note: ref_note,
    }];
    let mut skipped = Vec::new();
    for &tracer in &ladder.tracers {
        for rung in &ladder.rungs {
            let dir = out
                .join("runs")
                .join(format!("{}-{}", tracer.name(), rung.name));
            if dir.exists() {
                std::fs::remove_dir_all(&dir).map_err(io_err(&dir))?;
            }
            let mut cold: Option<Timing> = None;
            for &products in &ladder.products {
                let p = configured(
                    config,
                    &rung.settings,
                    None,
                    tracer,
                    products,
                    &ladder.view_hours,
                    &dir,
                )?;
                if cold.is_none() {
                    if let Some(budget) = opts.budget_s {
                        let left = budget - t0.elapsed().as_secs_f64();
                        let est = estimate(&p)?;
                        if est > left {
                            skipped.push(format!(
                                "{}: estimated {est:.0} s, {left:.0} s of the budget left",
                                rung.name
                            ));
                            break;
                        }
                    }
                }
                let (t, o) = match run_once(&p) {
                    Ok(x) => x,
                    // No GPU adapter: the GPU rows are skipped, not failed.
                    Err(StudyError::Project(ProjectError::Backend(e)))
                        if products == Products::Gpu =>
                    {
                        skipped.push(format!("{} on gpu products: {e}", rung.name));
                        continue;
                    }
                    Err(e) => return Err(e),
                };
                let c = *cold.get_or_insert(t);
                let errors = compare(&o, &reference)?;
                progress(&format!(
                    "{:<10} {} tracer, {} products: {:>7.1} s, rel RMSE {:.2}%",
                    rung.name,
                    tracer.name(),
                    products.name(),
                    c.trace_s + c.sky_s + t.product_s,
                    100.0 * errors.rmse_rel
                ));
                rows.push(Row {
                    rung: rung.name.clone(),
                    group: rung.group.clone(),
                    settings: rung.settings,
                    tracer: tracer.name().into(),
                    products: products.name().into(),
                    trace_s: c.trace_s,
                    sky_s: c.sky_s,
                    product_s: t.product_s,
                    total_s: c.trace_s + c.sky_s + t.product_s,
                    paths: c.paths,
                    errors,
                    note: String::new(),
                });
            }
        }
    }
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| {
            if r.rung == "reference" {
                (f64::NAN, f64::NAN)
            } else {
                (r.total_s, r.errors.rmse_rel)
            }
        })
        .collect();
    Ok(Study {
        config: config.display().to_string(),
        rows,
        front: pareto::front(&points),
        skipped,
        notes: ladder.notes.clone(),
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The files [`write`] makes.
#[derive(Clone, Debug)]
pub struct Written {
    /// accuracy.csv
    pub csv: PathBuf,
    /// accuracy.md
    pub markdown: PathBuf,
    /// accuracy.png
    pub png: PathBuf,
    /// accuracy.svg
    pub svg: PathBuf,
}

/// Writes `accuracy.csv`, `accuracy.md` (the table, the skipped rungs and
/// the notes), `accuracy.png` and `accuracy.svg` into `dir`.
pub fn write(study: &Study, dir: &Path, title: &str) -> Result<Written, StudyError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let w = Written {
        csv: dir.join("accuracy.csv"),
        markdown: dir.join("accuracy.md"),
        png: dir.join("accuracy.png"),
        svg: dir.join("accuracy.svg"),
    };
    std::fs::write(&w.csv, report::csv(study)).map_err(io_err(&w.csv))?;
    let mut md = format!("# {title}\n\n{}", report::markdown(study));
    md += "\nColumns: compare.rs of crates/study (rel RMSE over sensor-hours of daylight, max annual: the worst sensor's annual sum, pp: percentage points); front: on the Pareto front of total time and rel RMSE.\n";
    for s in &study.skipped {
        md += &format!("\n- skipped: {s}");
    }
    for n in &study.notes {
        md += &format!("\n- {n}");
    }
    md += &format!("\n\nThe study took {:.0} s.\n", study.seconds);
    std::fs::write(&w.markdown, md).map_err(io_err(&w.markdown))?;
    report::plot(study, title, &w.png, &w.svg)?;
    Ok(w)
}
