//! `daylight bsdf`: inspect, convert and evaluate WINDOW XML BSDF files.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use daylight::bsdf::info::Summary;
use daylight::bsdf::{direction_from_degrees, Bsdf};
use daylight::matrix::{io, Format, Header};

/// Arguments of `daylight bsdf`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Basis, components, hemispherical totals at normal incidence and their
    /// range over incident Klems patches (warns where R + T exceeds 1).
    Info {
        /// The XML file.
        file: PathBuf,
    },
    /// Write the three-phase transmission matrix T, as `rmtxop -ff FILE.xml`.
    Klems {
        /// The XML file.
        file: PathBuf,
        /// Output matrix file.
        #[arg(short, long)]
        output: PathBuf,
        /// Data format: ascii, float or double.
        #[arg(long, default_value = "float")]
        format: String,
    },
    /// Evaluate the BSDF (1/sr) for one pair of directions (degrees; theta
    /// from +Z, the room side; phi from +X toward +Y; both pointing away
    /// from the surface, so straight through is theta 180 - t, phi + 180).
    Eval {
        /// The XML file.
        file: PathBuf,
        /// Incident theta and phi.
        #[arg(long = "in", num_args = 2, value_names = ["THETA", "PHI"], allow_negative_numbers = true)]
        inc: Vec<f64>,
        /// Outgoing theta and phi.
        #[arg(long = "out", num_args = 2, value_names = ["THETA", "PHI"], allow_negative_numbers = true)]
        out: Vec<f64>,
    },
}

/// Runs the command.
pub fn run(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    match args.command {
        Command::Info { file } => write!(out, "{}", Summary::load(&file)?)?,
        Command::Klems {
            file,
            output,
            format,
        } => {
            let fmt = Format::from_name(&format)
                .with_context(|| format!("unknown format {format:?} (ascii, float, double)"))?;
            let t = daylight::bsdf::klems_transmission_matrix(&file)?;
            let header = Header::with_command(format!("daylight bsdf klems {}", file.display()));
            io::write(&output, &t, &header, fmt)
                .with_context(|| format!("writing {}", output.display()))?;
        }
        Command::Eval {
            file,
            inc,
            out: dir,
        } => {
            let b = Bsdf::load(&file)?;
            let v = b.eval(
                direction_from_degrees(inc[0], inc[1]),
                direction_from_degrees(dir[0], dir[1]),
            );
            writeln!(out, "{v:.7e}")?;
        }
    }
    Ok(())
}
