//! One module per subcommand: an `Args` struct (clap) and a `run` function.

pub mod backend;
pub mod bench;
pub mod bsdf;
pub mod glare;
pub mod import;
pub mod matrix;
pub mod metrics;
pub mod report;
pub mod run;
pub mod scene;
pub mod sky;
pub mod study;
pub mod submit;
pub mod timestep;
pub mod view;

use daylight::scene::SearchPath;
use daylight::Project;
use std::path::{Path, PathBuf};

/// The directories of the `RAYPATH` environment variable (none if unset),
/// read here once and passed down.
pub fn raypath() -> Vec<PathBuf> {
    std::env::var("RAYPATH")
        .map(|v| SearchPath::parse_raypath(&v))
        .unwrap_or_default()
}

/// Where files named inside scene files given on the command line are
/// looked for: `RAYPATH`, the current directory, the naming file's folder.
pub fn search_path() -> SearchPath {
    SearchPath::new(raypath(), Some(PathBuf::from(".")))
}

/// The project of the configuration file `config`, with `RAYPATH` applied.
pub fn project(config: &Path) -> anyhow::Result<Project> {
    Ok(Project::from_config(config)?.with_raypath(raypath()))
}
