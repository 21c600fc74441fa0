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
    /// Runs a project: annual illuminance from a config file (two-phase today).
    Run(commands::run::Args),
    /// Prints what `daylight run` would compute for a config file, and why.
    Plan(commands::run::Args),
    /// Hourly products of coefficient and sky matrices, as Radiance's dctimestep.
    Timestep(commands::timestep::Args),
    /// Benchmarks: the GPU and CPU paths (and optionally Radiance) on the same inputs.
    Bench(commands::bench::Args),
    /// Shows the product backend `--backend auto` picks on this machine.
    Backend(commands::backend::Args),
    /// Sky matrices from weather files, as Radiance's gendaymtx.
    Sky(commands::sky::Args),
    /// Coefficient matrices by contribution tracing, as rcontrib / rfluxmtx.
    Matrix(commands::matrix::Args),
    /// WINDOW XML BSDFs: info, Klems transmission matrix, evaluation.
    Bsdf(commands::bsdf::Args),
    /// Radiance scenes: check them, summarise them, and make rays.
    Scene(commands::scene::Args),
    /// Annual illuminance metrics (DA, cDA, UDI, sDA, ASE), tables and maps.
    Metrics(commands::metrics::Args),
    /// Glare of pictures as evalglare computes it, or of a year from products.
    Glare(commands::glare::Args),
    /// A one-page HTML report of a results folder.
    Report(commands::report::Args),
    /// Studies: what accuracy costs in time (`daylight study accuracy CONFIG`).
    Study(commands::study::Args),
}

fn main() {
    let cli = Cli::parse();
    quiet_mesa();
    let result = match cli.command {
        Command::Run(a) => commands::run::run(a),
        Command::Plan(a) => commands::run::plan(a),
        Command::Timestep(a) => commands::timestep::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Backend(a) => commands::backend::run(a),
        Command::Sky(a) => commands::sky::run(a),
        Command::Matrix(a) => commands::matrix::run(a),
        Command::Bsdf(a) => commands::bsdf::run(a),
        Command::Scene(a) => commands::scene::run(a),
        Command::Metrics(a) => commands::metrics::run(a),
        Command::Glare(a) => commands::glare::run(a),
        Command::Report(a) => commands::report::run(a),
        Command::Study(a) => commands::study::run(a),
    };
    if let Err(e) = result {
        if matches!(
            e.downcast_ref::<daylight::project::ProjectError>(),
            Some(daylight::project::ProjectError::Cancelled)
        ) {
            eprintln!("daylight: {e}");
            std::process::exit(130);
        }
        eprintln!("daylight: error: {e:#}");
        std::process::exit(1);
    }
}

/// Mesa's Vulkan drivers print "XDG_RUNTIME_DIR is invalid" on every run
/// unless it names a private (0700) folder; give them one when it is unset.
fn quiet_mesa() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // One folder for every run (a folder per process would pile up).
        let dir = std::env::temp_dir().join("daylight-xdg-runtime");
        if std::fs::create_dir_all(&dir).is_ok()
            && std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).is_ok()
        {
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}
