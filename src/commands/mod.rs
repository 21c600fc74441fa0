//! One module per subcommand: an `Args` struct (clap) and a `run` function.

pub mod scene;
pub mod timestep;
