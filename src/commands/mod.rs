//! One module per subcommand: an `Args` struct (clap) and a `run` function.

pub mod backend;
pub mod bench;
pub mod bsdf;
pub mod glare;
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
