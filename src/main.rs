//! The `daylight` command: parses arguments, calls the library, prints.
//!
//! Each subcommand lives in its own module under `commands/` with a clap
//! `Args` struct and a `run` function; this file only dispatches.
//!
//! Commands write to standard output through the `&mut dyn Write` they are
//! given, so that a reader that goes away (`daylight bsdf info X | head -1`)
//! is an error value, not a panic; `main` ends such a run quietly with
//! success, as Radiance's tools do.

use std::io::{self, Write};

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
    Plan(commands::run::PlanArgs),
    /// Which of a config file's units are in the cache, per kind.
    Status(commands::run::StatusArgs),
    /// Submits a run in shards to a batch scheduler (Slurm).
    Submit(commands::submit::Args),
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
    /// A local web page of a results folder: plans, temporal maps, images.
    View(commands::view::Args),
    /// Projects from other tools: `daylight import honeybee FOLDER`.
    Import(commands::import::Args),
}

fn main() {
    let cli = Cli::parse();
    quiet_mesa();
    let mut out = Stdout::default();
    let result = dispatch(cli.command, &mut out).and_then(|()| Ok(out.flush()?));
    if let Err(e) = result {
        if out.closed || is_broken_pipe(&e) {
            // The reader has all it wanted: not an error.
            return;
        }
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

fn dispatch(command: Command, out: &mut dyn Write) -> anyhow::Result<()> {
    match command {
        Command::Run(a) => commands::run::run(a, out),
        Command::Plan(a) => commands::run::plan(a, out),
        Command::Status(a) => commands::run::status(a, out),
        Command::Submit(a) => commands::submit::run(a, out),
        Command::Timestep(a) => commands::timestep::run(a, out),
        Command::Bench(a) => commands::bench::run(a, out),
        Command::Backend(a) => commands::backend::run(a, out),
        Command::Sky(a) => commands::sky::run(a, out),
        Command::Matrix(a) => commands::matrix::run(a),
        Command::Bsdf(a) => commands::bsdf::run(a, out),
        Command::Scene(a) => commands::scene::run(a, out),
        Command::Metrics(a) => commands::metrics::run(a, out),
        Command::Glare(a) => commands::glare::run(a, out),
        Command::Report(a) => commands::report::run(a, out),
        Command::Study(a) => commands::study::run(a, out),
        Command::View(a) => commands::view::run(a, out),
        Command::Import(a) => commands::import::run(a, out),
    }
}

/// Standard output that remembers a closed pipe: once a write fails with
/// `BrokenPipe`, `closed` is set, however a library wraps that error on its
/// way up to `main`.
#[derive(Default)]
struct Stdout {
    closed: bool,
}

impl Stdout {
    fn note<T>(&mut self, r: io::Result<T>) -> io::Result<T> {
        if r.as_ref()
            .is_err_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
        {
            self.closed = true;
        }
        r
    }
}

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = io::stdout().lock().write(buf);
        self.note(r)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        let r = io::stdout().lock().write_all(buf);
        self.note(r)
    }

    fn flush(&mut self) -> io::Result<()> {
        let r = io::stdout().lock().flush();
        self.note(r)
    }
}

/// `true` when `e` is, or was caused by, an I/O error of kind `BrokenPipe`.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<io::Error>()
            .is_some_and(|io| io.kind() == io::ErrorKind::BrokenPipe)
    })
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
