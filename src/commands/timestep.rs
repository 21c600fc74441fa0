//! `daylight timestep`: dctimestep's products, streamed to a matrix file.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Context};
use daylight::backend::{self, Choice};
use daylight::matrix::io::{self, MatrixWriter, RowWriter};
use daylight::matrix::{check_chain, multiply_chain_into, BandSink, Format, Header, Matrix};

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
pub fn run(args: Args) -> anyhow::Result<()> {
    let names: &[&str] = match args.operands.len() {
        2 => &["DC", "SKY"],
        4 => &["V", "T", "D", "SKY"],
        n => bail!("timestep takes 2 operands (DC SKY) or 4 (V T D SKY), not {n}"),
    };
    let mut mats: Vec<Matrix> = Vec::new();
    for (i, p) in args.operands.iter().enumerate() {
        // As dctimestep: T may be a WINDOW XML file; its Klems
        // transmission matrix is built as `rmtxop -ff FILE.xml` does.
        let is_xml = p.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml"));
        let m = if names[i] == "T" && is_xml {
            daylight_bsdf::klems_transmission_matrix(p)?
        } else {
            io::read(p)?.0
        };
        mats.push(m);
    }
    let sky = mats.pop().expect("at least two operands");
    let sky = select_hours(sky, args.start, args.steps)
        .with_context(|| format!("{}", args.operands.last().unwrap().display()))?;
    mats.push(sky);
    let labels: Vec<String> = names
        .iter()
        .zip(&args.operands)
        .map(|(n, p)| format!("{n} ({})", p.display()))
        .collect();
    let ops: Vec<(&str, &Matrix)> = labels.iter().map(|s| s.as_str()).zip(&mats).collect();

    check_chain(&ops)?;
    let (backend, notice) = backend::select(args.backend)?;
    if let Some(n) = notice {
        eprintln!("daylight: {n}");
    }
    let header = Header::with_command(command_line());
    let (rows, cols, nc) = (mats[0].rows(), mats[mats.len() - 1].cols(), mats[0].ncomp());
    match &args.output {
        Some(path) => {
            let mut w = MatrixWriter::create(path, rows, cols, nc, &header, args.format)?;
            multiply_chain_into(backend.as_ref(), &ops, &mut w)?;
            w.finish()?;
        }
        None => {
            let stdout = std::io::stdout().lock();
            let mut w = RowWriter::new(stdout, rows, cols, nc, &header, args.format)?;
            multiply_chain_into(backend.as_ref(), &ops, &mut w as &mut dyn BandSink)?;
            w.finish()?.flush()?;
        }
    }
    Ok(())
}

/// Columns `start .. start + steps` of the sky.
fn select_hours(sky: Matrix, start: usize, steps: Option<usize>) -> anyhow::Result<Matrix> {
    if start == 0 && steps.is_none_or(|n| n == sky.cols()) {
        return Ok(sky);
    }
    let end = steps.map_or(sky.cols(), |n| start + n);
    if end > sky.cols() || start >= end {
        bail!(
            "time steps {start}..{end} requested but the sky has {} columns",
            sky.cols()
        );
    }
    Ok(sky.select_columns(&(start..end).collect::<Vec<_>>()))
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
