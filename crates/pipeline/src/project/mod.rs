//! `daylight run`: a project read from its configuration file, planned
//! into content-addressed work units, and run.
//!
//! ```no_run
//! struct Quiet;
//! impl daylight_pipeline::project::Observer for Quiet {}
//! let project = daylight_pipeline::Project::from_config("scenes/demo-room/daylight.toml")?;
//! let plan = project.plan()?;
//! println!("{}", plan.describe());
//! let summary = plan.run(&mut Quiet)?;
//! println!("{}", summary.text());
//! # Ok::<(), daylight_pipeline::project::ProjectError>(())
//! ```
//!
//! The configuration is read in two stages: serde structs that only check
//! shape ([`config`]), then a resolved [`Plan`] (paths, method, parameters,
//! cache keys). Only the effects the scene calls for are simulated: the
//! plan says which method and which matrices, and why; night hours are
//! skipped by the product; every matrix is cached under the hash of what
//! it depends on, so changing only the weather re-runs only the sky and
//! the products. The units that depend on no other may run anywhere, in
//! shards that share the cache ([`Plan::run_shard`], [`Plan::run_unit`],
//! [`Plan::plan_json`]; docs/cluster.md).

pub mod config;
mod honeybee;
pub mod import_honeybee;
mod metrics;
mod plan;
mod point_in_time;
mod publish;
mod rays;
mod report;
mod run;
mod shard;
mod sun_probe;
mod views;

use std::path::{Path, PathBuf};

pub use plan::{
    default_memory_limit, free_disk, physical_memory, Grid, GridKind, MethodChoice, Plan,
    PlanWindow, Resources, ShadingState, SkyKind, StageEstimate, Unit, UnitKind, ViewBlocks,
};
pub use point_in_time::PointInTimeGrid;
pub use run::{Observer, SensorBlock, StageReport, Summary};
pub use shard::{
    is_independent, kind_name, KindStatus, PlanJson, Shard, ShardError, ShardSummary, Speedup,
    UnitJson, PLAN_JSON_VERSION,
};

/// Errors of a project: each names the file (and key or line) involved.
#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    /// The configuration file could not be read or has the wrong shape.
    #[error("{path}: {message}")]
    Config {
        /// The configuration file.
        path: PathBuf,
        /// What is wrong, with toml's line and column.
        message: String,
    },
    /// A file named in the configuration does not exist.
    #[error("{config}: {key} = {file:?}: no such file ({resolved})")]
    MissingFile {
        /// The configuration file.
        config: PathBuf,
        /// The key that names the file.
        key: String,
        /// The value as written.
        file: String,
        /// The path it resolved to.
        resolved: String,
    },
    /// What the configuration asks for is not available yet.
    #[error("{config}: {message}")]
    Unsupported {
        /// The configuration file.
        config: PathBuf,
        /// What and why.
        message: String,
    },
    /// The scene could not be loaded for tracing.
    #[error(transparent)]
    Scene(#[from] daylight_trace::LoadError),
    /// Sensors could not be read.
    #[error(transparent)]
    Sensors(#[from] daylight_scene::SceneError),
    /// The weather file or the sky.
    #[error(transparent)]
    Sky(#[from] daylight_sky::SkyError),
    /// Glare evaluation or plots of the results.
    #[error(transparent)]
    Metrics(#[from] daylight_metrics::MetricsError),
    /// Matrix I/O or products.
    #[error(transparent)]
    Matrix(#[from] daylight_matrix::MatrixError),
    /// The backend.
    #[error(transparent)]
    Backend(#[from] crate::backend::BackendError),
    /// The tracer.
    #[error(transparent)]
    Trace(#[from] daylight_trace::TraceError),
    /// A cached matrix does not have the shape its kind needs (a cache
    /// written by another version); delete it to recompute.
    #[error("{path}: {message}")]
    Cache {
        /// The cache file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A value that is not finite arose in a stage: nothing is written.
    #[error("{stage}: row {row} (the sender, or the matrix row), column {col} is {value}: a value that is not a finite number arose; nothing was written (report it with the inputs)")]
    NotFinite {
        /// The stage, as the plan names it.
        stage: String,
        /// The row: the sender of a grid, or the matrix row.
        row: usize,
        /// The column: the hour of a product, the patch of a matrix.
        col: usize,
        /// The value.
        value: f32,
    },
    /// Another run holds the results folder.
    #[error("{path}: another daylight run (process {pid} on {host}) is writing this results folder; wait for it, or remove the lock file if that process is gone")]
    Busy {
        /// The lock file.
        path: PathBuf,
        /// The process holding it.
        pid: u32,
        /// The host it runs on.
        host: String,
    },
    /// The observer asked the run to stop (Ctrl-C): the unit in flight
    /// was finished or dropped, nothing was published.
    #[error("interrupted: the finished units are cached, no results were published")]
    Cancelled,
    /// A shard, a unit key or a shard's cache folder.
    #[error(transparent)]
    Shard(#[from] ShardError),
    /// Writing results.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl From<crate::files::FileError> for ProjectError {
    fn from(e: crate::files::FileError) -> Self {
        ProjectError::Io {
            path: e.path,
            source: e.error,
        }
    }
}

/// The error of an I/O failure on `path`.
fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ProjectError + '_ {
    move |e| ProjectError::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// A project: its configuration, read and checked for shape.
pub struct Project {
    path: PathBuf,
    dir: PathBuf,
    config: config::Config,
    /// The RAYPATH directories files named inside scene files are looked
    /// for in first (see [`Project::set_raypath`]).
    raypath: Vec<PathBuf>,
}

impl Project {
    /// Reads `path` (TOML). Unknown keys and wrong types are errors that
    /// name the line.
    pub fn from_config(path: impl AsRef<Path>) -> Result<Project, ProjectError> {
        let path = path.as_ref().to_path_buf();
        let text = std::fs::read_to_string(&path).map_err(|e| ProjectError::Config {
            path: path.clone(),
            message: e.to_string(),
        })?;
        Project::from_toml(&text, path)
    }

    /// A project from the TOML `text` of a configuration file at `path`
    /// (its relative paths are relative to `path`'s folder; nothing is
    /// read until [`Project::plan`]).
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Project, ProjectError> {
        let path = path.as_ref().to_path_buf();
        let config: config::Config = toml::from_str(text).map_err(|e| ProjectError::Config {
            path: path.clone(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(Project {
            path,
            dir,
            config,
            raypath: Vec::new(),
        })
    }

    /// Checks every configuration value that has a range (finite, within
    /// bounds, sizes that fit), reading no file: the first stage of
    /// [`Project::plan`].
    pub fn check(&self) -> Result<(), ProjectError> {
        plan::check(self)
    }

    /// The configuration as read (after any overrides below).
    pub fn config(&self) -> &config::Config {
        &self.config
    }

    /// The `[simulation]` table, to override settings before [`Project::plan`]
    /// (the accuracy study runs one project at many settings this way). The
    /// values are not checked until `plan`.
    pub fn simulation_mut(&mut self) -> &mut config::Simulation {
        &mut self.config.simulation
    }

    /// The `[[views]]`, to override their resolution, samples or hours
    /// before [`Project::plan`].
    pub fn views_mut(&mut self) -> &mut [config::ViewSpec] {
        &mut self.config.views
    }

    /// Sets the directories (Radiance's `RAYPATH`, read by the caller) in
    /// which a file named inside a scene file (a BSDF's XML, an `!xform`
    /// include) is looked for first; then come the project root (the
    /// configuration file's folder: the current directory of a Radiance
    /// project) and the naming file's own folder
    /// ([`daylight_scene::SearchPath`]). A relative directory is relative
    /// to the project root. None by default.
    pub fn set_raypath(&mut self, dirs: Vec<PathBuf>) {
        self.raypath = dirs;
    }

    /// The project with [`Project::set_raypath`] applied.
    pub fn with_raypath(mut self, dirs: Vec<PathBuf>) -> Self {
        self.set_raypath(dirs);
        self
    }

    /// Where files named inside the project's scene files are looked for.
    fn search_path(&self) -> daylight_scene::SearchPath {
        daylight_scene::SearchPath::new(self.raypath.clone(), Some(self.dir.clone()))
    }

    /// Sets the results folder (its `cache/` included); a relative path is
    /// relative to the configuration file's folder, as `output.dir` is.
    pub fn set_output_dir(&mut self, dir: impl AsRef<Path>) {
        self.config.output.dir = dir.as_ref().display().to_string();
    }

    /// Resolves the configuration into a plan (reads the scene, sensors
    /// and weather; computes nothing heavy).
    pub fn plan(&self) -> Result<Plan, ProjectError> {
        plan::resolve(self)
    }

    /// A path named in the configuration under `key`, relative to its folder;
    /// it must exist.
    fn existing(&self, key: &str, file: &str) -> Result<PathBuf, ProjectError> {
        let p = self.dir.join(file);
        if p.exists() {
            Ok(p)
        } else {
            Err(ProjectError::MissingFile {
                config: self.path.clone(),
                key: key.to_string(),
                file: file.to_string(),
                resolved: p.display().to_string(),
            })
        }
    }
}
