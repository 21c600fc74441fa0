//! One module per subcommand: an `Args` struct (clap) and a `run` function.

pub mod backend;
pub mod bench;
pub mod matrix;
pub mod run;
pub mod sky;
pub mod bsdf;
pub mod timestep;
