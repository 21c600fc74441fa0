//! `daylight timestep`: dctimestep's products, streamed to a matrix file.

use std::io::Write;
use std::path::PathBuf;

use daylight::backend::{self, Choice};
use daylight::bsdf::operand::read_chain;
use daylight::matrix::timestep::Timestep;
use daylight::matrix::{Format, Header};

/// Arguments of `daylight timestep`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  daylight timestep dc.mtx sky.smx -o ill.mtx --format float
  daylight timestep view.mtx klems.mtx daylight.mtx sky.smx > res.mtx

The result has one row per sensor (or pixel) and one column per time step,
as dctimestep writes it. All-zero sky columns (night) are skipped and
written as zeros; the chain is associated the cheapest way.")]
pub struct Args {
    /// DC.mtx SKY.smx (two-phase), or V.mtx T.mtx D.mtx SKY.smx (three-phase;
    /// T may be a WINDOW XML BSDF file).
    #[arg(num_args = 2..=4, required = true, value_name = "MATRIX")]
    operands: Vec<PathBuf>,

    /// Write the result to FILE (atomically) instead of standard output.
    #[arg(short = 'o', long, value_name = "FILE")]
    output: Option<PathBuf>,

    /// Output data format.
    #[arg(long, default_value = "ascii", value_parser = parse_format)]
    format: Format,

    /// Use only the first N time steps of the sky (dctimestep's -n).
    #[arg(short = 'n', value_name = "N")]
    steps: Option<usize>,

    /// Skip the first S time steps (with -n: steps S..S+N).
    #[arg(long, default_value_t = 0, value_name = "S")]
    start: usize,

    /// Product backend: auto (GPU if present, else CPU), gpu or cpu.
    #[arg(long, default_value = "auto")]
    backend: Choice,
}

fn parse_format(s: &str) -> Result<Format, String> {
    Format::from_name(s).ok_or_else(|| format!("unknown format {s:?} (ascii, float or double)"))
}

/// Runs the command.
pub fn run(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let operands = read_chain(&args.operands)?;
    let job = Timestep::new(operands, args.start, args.steps)?;
    let (backend, notice) = backend::select(args.backend)?;
    if let Some(n) = notice {
        eprintln!("daylight: {n}");
    }
    let header = Header::with_command(command_line());
    match &args.output {
        Some(path) => job.write_file(backend.as_ref(), path, &header, args.format)?,
        None => {
            job.write_to(backend.as_ref(), out, &header, args.format)?;
        }
    }
    Ok(())
}

/// The command line, recorded in the output header as Radiance does.
pub fn command_line() -> String {
    let mut args = std::env::args();
    let prog = args
        .next()
        .map(|p| {
            std::path::Path::new(&p)
                .file_name()
                .map_or(p.clone(), |f| f.to_string_lossy().into_owned())
        })
        .unwrap_or_else(|| "daylight".into());
    std::iter::once(prog)
        .chain(args)
        .collect::<Vec<_>>()
        .join(" ")
}
