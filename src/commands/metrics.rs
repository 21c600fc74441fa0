//! `daylight metrics`: DA, cDA, UDI, sDA and ASE of annual illuminance
//! results, printed as a table and written as CSV and pictures.

use std::io::Write;
use std::path::PathBuf;

use daylight::metrics::illuminance::{Layout, Thresholds};
use daylight::metrics::summary::{self, GridSummary, Job, Occupancy};

/// Arguments of `daylight metrics`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  daylight metrics results/desks.ill.mtx --sensors desks.pts -o results/metrics
  daylight metrics total.ill --direct direct.ill --schedule occupancy.csv -o out

Each input is one grid of sensors: a Radiance matrix (hours x sensors, as
`daylight run` writes <grid>.ill.mtx, or sensors x hours RGB as rcontrib and
dctimestep write it; see --layout) or the pipeline's <grid>.ill.csv.
Thresholds are inclusive: DA counts E >= 300 lux, UDI within is
100 <= E <= 3000, sDA needs DA >= 50%, ASE counts E_direct >= 1000 lux for
more than 250 occupied hours.")]
pub struct Args {
    /// Annual illuminance files, one per grid.
    #[arg(required = true, value_name = "ILL")]
    inputs: Vec<PathBuf>,

    /// Direct-sun-only illuminance files for ASE, one per input, same order.
    #[arg(long, value_name = "ILL", num_args = 1..)]
    direct: Vec<PathBuf>,

    /// Sensor files (.pts), one per input, for the false-colour maps.
    #[arg(long, value_name = "PTS", num_args = 1..)]
    sensors: Vec<PathBuf>,

    /// Occupancy: a CSV of one 0/1 value per hour (default 8:00-18:00 daily).
    #[arg(long, value_name = "CSV")]
    schedule: Option<PathBuf>,

    /// Occupied clock hours START END (every day) when no --schedule is given.
    #[arg(long, num_args = 2, value_names = ["START", "END"], default_values_t = [8, 18])]
    occupancy: Vec<u32>,

    /// DA / cDA / sDA threshold (lux).
    #[arg(long, default_value_t = 300.0)]
    da: f64,

    /// UDI bands LOW HIGH (lux).
    #[arg(long, num_args = 2, value_names = ["LOW", "HIGH"], default_values_t = [100.0, 3000.0])]
    udi: Vec<f64>,

    /// Input layout: auto, hours-sensors or sensors-hours.
    #[arg(long, default_value = "auto", value_parser = parse_layout)]
    layout: Layout,

    /// Sensor whose illuminance gets a temporal map (index in each grid).
    #[arg(long, default_value_t = 0)]
    temporal_sensor: usize,

    /// Output folder for CSV files and pictures.
    #[arg(short = 'o', long, value_name = "DIR")]
    output: PathBuf,
}

fn parse_layout(s: &str) -> Result<Layout, String> {
    match s {
        "auto" => Ok(Layout::Auto),
        "hours-sensors" => Ok(Layout::HoursBySensors),
        "sensors-hours" => Ok(Layout::SensorsByHours),
        _ => Err(format!(
            "unknown layout {s:?} (auto, hours-sensors or sensors-hours)"
        )),
    }
}

/// Runs the command.
pub fn run(a: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let occupancy = match &a.schedule {
        Some(p) => Occupancy::File(p.clone()),
        None => Occupancy::Daily {
            start: a.occupancy[0],
            end: a.occupancy[1],
        },
    };
    let mut job = Job::new(&a.inputs, &a.direct, &a.sensors, occupancy)?;
    job.thresholds = Thresholds {
        da: a.da,
        udi_low: a.udi[0],
        udi_high: a.udi[1],
        ..Thresholds::default()
    };
    job.layout = a.layout;
    job.temporal_sensor = a.temporal_sensor;
    writeln!(out, "{}", GridSummary::table_header())?;
    summary::run(&job, &a.output, &mut |g| writeln!(out, "{}", g.table_row()))?;
    writeln!(out, "wrote {}", a.output.display())?;
    Ok(())
}
