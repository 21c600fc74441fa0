//! The `daylight` command: parses arguments, calls the library, prints.
//!
//! Each subcommand lives in its own module under `commands/` with a clap
//! `Args` struct and a `run` function; this file only dispatches.

use clap::{Parser, Subcommand};

mod commands;

/// Annual, climate-based daylight simulation.
#[derive(Parser)]
#[command(name = "daylight", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Hourly products of coefficient and sky matrices, as Radiance's dctimestep.
    Timestep(commands::timestep::Args),
    /// Radiance scenes: check them, summarise them, and make rays.
    Scene(commands::scene::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Timestep(a) => commands::timestep::run(a),
        Command::Scene(a) => commands::scene::run(a),
    };
    if let Err(e) = result {
        eprintln!("daylight: error: {e:#}");
        std::process::exit(1);
    }
}
