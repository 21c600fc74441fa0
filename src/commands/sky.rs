//! `daylight sky`: sky matrices from weather files, as Radiance's gendaymtx.

use std::io::{BufWriter, Write};
use std::path::PathBuf;

use daylight::sky::{sky_matrix_within, weather, OutputFormat, Quantity, SkyOptions, SolarModel};

/// Arguments of `daylight sky` (gendaymtx's option letters).
#[derive(clap::Args)]
#[command(disable_help_flag = true)]
pub struct Args {
    /// Weather file: EnergyPlus .epw, Radiance .wea or TMY3 .csv.
    weather: PathBuf,
    /// Reinhart sky subdivision MF:N (1 = Tregenza, 146 rows).
    #[arg(short = 'm', default_value_t = 1, value_name = "N")]
    subdivision: usize,
    /// Rotate the site by DEG degrees (the sky turns by -DEG).
    #[arg(
        short = 'r',
        default_value_t = 0.0,
        value_name = "DEG",
        allow_negative_numbers = true
    )]
    rotation: f64,
    /// Ground reflectance R G B.
    #[arg(short = 'g', num_args = 3, value_names = ["R", "G", "B"])]
    ground: Option<Vec<f32>>,
    /// Sky colour R G B.
    #[arg(short = 'c', num_args = 3, value_names = ["R", "G", "B"])]
    color: Option<Vec<f32>>,
    /// Sky only: no direct sun.
    #[arg(short = 's')]
    sky_only: bool,
    /// Sun only: no sky, no ground.
    #[arg(short = 'd')]
    sun_only: bool,
    /// Five-phase sun: one nearest patch, radiance over a disk of DIAM degrees (0.533).
    #[arg(short = '5', value_name = "DIAM")]
    five_phase: Option<f64>,
    /// Only time steps with the sun up.
    #[arg(short = 'u')]
    sun_hours: bool,
    /// Output quantity: 0 visible radiance (default), 1 solar radiance (-O0, -O1).
    #[arg(short = 'O', default_value = "0", value_parser = ["0", "1"])]
    quantity: String,
    /// Output format: a ascii (default), f float, d double (-oa, -of, -od).
    #[arg(short = 'o', default_value = "a", value_parser = ["a", "f", "d"])]
    format: String,
    /// Leave out the header.
    #[arg(short = 'h')]
    no_header: bool,
    /// Take the sine in the sky's normalisation from Radiance's old
    /// 1024-entry table, as the build that made test/gen/ref/test.smx did.
    #[arg(long)]
    sine_table: bool,
    /// Solar position: radiance (as gendaymtx) or michalsky (Astronomical Almanac).
    #[arg(long, default_value = "radiance", value_parser = ["radiance", "michalsky"])]
    solar: String,
    /// Write to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// With -5: write the compact sun form instead (one line per sun hour:
    /// column month day hour patch r g b).
    #[arg(long)]
    compact: bool,
    /// Refuse a matrix larger than this many GB in memory, before
    /// computing it [default: a third of the physical memory, as `simulation.max_memory_gb`].
    #[arg(long, value_name = "GB")]
    max_memory_gb: Option<f64>,
    /// Print help.
    #[arg(long, action = clap::ArgAction::Help)]
    help: Option<bool>,
}

/// Runs the command.
pub fn run(args: Args, stdout: &mut dyn Write) -> anyhow::Result<()> {
    let w = weather::read(&args.weather)?;
    for warn in &w.warnings {
        eprintln!(
            "daylight sky: warning: {}:{}: {}",
            args.weather.display(),
            warn.first_line,
            warn.message
        );
    }
    let mut o = SkyOptions {
        subdivision: args.subdivision,
        rotation_deg: args.rotation,
        sun_hours_only: args.sun_hours,
        sine_table: args.sine_table,
        quantity: if args.quantity == "1" {
            Quantity::Solar
        } else {
            Quantity::Visible
        },
        solar_model: if args.solar == "michalsky" {
            SolarModel::Michalsky
        } else {
            SolarModel::Radiance
        },
        ..SkyOptions::default()
    };
    if let Some(g) = &args.ground {
        o.ground_reflectance = [g[0], g[1], g[2]];
    }
    if let Some(c) = &args.color {
        o.sky_color = [c[0], c[1], c[2]];
    }
    if args.sky_only {
        o = o.sky_only();
    }
    if args.sun_only {
        o = o.sun_only();
    }
    if let Some(d) = args.five_phase {
        o = o.five_phase(d)?;
    }
    let format = match args.format.as_str() {
        "f" => OutputFormat::Float,
        "d" => OutputFormat::Double,
        _ => OutputFormat::Ascii,
    };
    let limit = match args.max_memory_gb {
        Some(gb) if gb.is_finite() && gb > 0.0 => (gb * 1e9) as u64,
        Some(gb) => anyhow::bail!("--max-memory-gb {gb}: give a positive number of GB"),
        None => daylight::project::default_memory_limit(),
    };
    anyhow::ensure!(
        !args.compact || args.five_phase.is_some(),
        "--compact needs -5"
    );
    // The matrix is computed (or refused) before the output file exists.
    let m = if args.compact {
        None
    } else {
        Some(sky_matrix_within(&w, &o, limit)?)
    };
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let cmd = (!args.no_header).then_some(command.as_str());
    let write = |out: &mut dyn Write| -> anyhow::Result<()> {
        let out = BufWriter::with_capacity(1 << 20, out);
        let mut out = match &m {
            None => daylight::sky::write_compact(out, &w, &o)?,
            Some(m) => daylight::sky::write_matrix(out, m, cmd, format)?,
        };
        out.flush()?;
        Ok(())
    };
    match &args.output {
        // A temporary file beside FILE, renamed over it when complete: a
        // failure leaves no partial matrix.
        Some(p) => daylight::files::write_atomic(p, |f| write(f)),
        None => write(stdout),
    }
}
