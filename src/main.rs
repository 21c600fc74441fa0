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
    /// Sky matrices from weather files, as Radiance's gendaymtx.
    Sky(commands::sky::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Timestep(a) => commands::timestep::run(a),
        Command::Sky(a) => commands::sky::run(a),
    };
    if let Err(e) = result {
        eprintln!("daylight: error: {e:#}");
        std::process::exit(1);
    }
}
