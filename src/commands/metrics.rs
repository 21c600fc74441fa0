//! `daylight metrics`: DA, cDA, UDI, sDA and ASE of annual illuminance
//! results, printed as a table and written as CSV and pictures.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use daylight_metrics::illuminance::{grid_metrics, Annual, Layout, Thresholds};
use daylight_metrics::plot::{grid_map, temporal_map, ColorScale};
use daylight_metrics::schedule::Schedule;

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

/// The grid's name: the file name without `.ill.mtx`, `.ill.csv`, `.ill`, ...
fn grid_name(p: &Path) -> String {
    let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("grid");
    let name = name.split('.').next().unwrap_or(name);
    if name.is_empty() {
        "grid".into()
    } else {
        name.into()
    }
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<()> {
    if !a.direct.is_empty() && a.direct.len() != a.inputs.len() {
        bail!(
            "{} inputs but {} --direct files: give one direct file per input",
            a.inputs.len(),
            a.direct.len()
        );
    }
    if !a.sensors.is_empty() && a.sensors.len() != a.inputs.len() {
        bail!(
            "{} inputs but {} --sensors files: give one .pts file per input",
            a.inputs.len(),
            a.sensors.len()
        );
    }
    std::fs::create_dir_all(&a.output)
        .with_context(|| format!("creating {}", a.output.display()))?;
    let t = Thresholds {
        da: a.da,
        udi_low: a.udi[0],
        udi_high: a.udi[1],
        ..Thresholds::default()
    };
    let mut summary = String::from(
        "grid,sensors,occupied_hours,da_pct,cda_pct,udi_below_pct,udi_within_pct,udi_above_pct,sda_pct,ase_pct\n",
    );
    println!(
        "{:<16} {:>7} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}",
        "grid", "sensors", "hours", "DA%", "cDA%", "UDI<%", "UDI%", "UDI>%", "sDA%", "ASE%"
    );
    for (i, input) in a.inputs.iter().enumerate() {
        let total = Annual::read(input, a.layout, 8760)?;
        let schedule = match &a.schedule {
            Some(p) => Schedule::read_csv(p)?,
            None => Schedule::daily(total.steps(), a.occupancy[0], a.occupancy[1])?,
        };
        let direct = match a.direct.get(i) {
            Some(p) => Some(Annual::read(p, a.layout, total.steps())?),
            None => None,
        };
        let g = grid_metrics(&total, direct.as_ref(), &schedule, &t)
            .with_context(|| format!("metrics of {}", input.display()))?;
        let name = grid_name(input);
        g.write_csv(a.output.join(format!("{name}_metrics.csv")))?;
        let ase = g
            .ase
            .map_or("-".to_string(), |v| format!("{:.1}", 100.0 * v));
        println!(
            "{:<16} {:>7} {:>6} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6}",
            name,
            total.sensors(),
            g.occupied_hours,
            100.0 * g.da,
            100.0 * g.cda,
            100.0 * g.udi_below,
            100.0 * g.udi_within,
            100.0 * g.udi_above,
            100.0 * g.sda,
            ase
        );
        summary += &format!(
            "{name},{},{},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{}\n",
            total.sensors(),
            g.occupied_hours,
            100.0 * g.da,
            100.0 * g.cda,
            100.0 * g.udi_below,
            100.0 * g.udi_within,
            100.0 * g.udi_above,
            100.0 * g.sda,
            g.ase.map_or(String::new(), |v| format!("{:.2}", 100.0 * v))
        );
        if let Some(pts) = a.sensors.get(i) {
            let sensors = daylight_scene::sensors::read_pts(pts)?;
            if sensors.len() != total.sensors() {
                bail!(
                    "{} has {} sensors but {} has {}",
                    pts.display(),
                    sensors.len(),
                    input.display(),
                    total.sensors()
                );
            }
            let xy: Vec<(f64, f64)> = sensors.iter().map(|s| (s.pos[0], s.pos[1])).collect();
            let da: Vec<f64> = g.sensors.iter().map(|s| 100.0 * s.da).collect();
            let udi: Vec<f64> = g.sensors.iter().map(|s| 100.0 * s.udi_within).collect();
            let pct = ColorScale::linear(0.0, 100.0);
            grid_map(
                a.output.join(format!("{name}_da.png")),
                &xy,
                &da,
                &pct,
                &format!("{name}: DA {} lux (sDA {:.0}%)", a.da, 100.0 * g.sda),
                "DA %",
            )?;
            grid_map(
                a.output.join(format!("{name}_udi.png")),
                &xy,
                &udi,
                &pct,
                &format!("{name}: UDI {}-{} lux", a.udi[0], a.udi[1]),
                "UDI %",
            )?;
        }
        if total.steps() == 8760 && a.temporal_sensor < total.sensors() {
            let s: Vec<f64> = total
                .sensor(a.temporal_sensor)
                .iter()
                .map(|&v| v as f64)
                .collect();
            temporal_map(
                a.output
                    .join(format!("{name}_sensor{}_temporal.png", a.temporal_sensor)),
                &s,
                &ColorScale::linear(0.0, 3000.0),
                &format!("{name}: sensor {} illuminance", a.temporal_sensor),
                "lux",
            )?;
        }
    }
    let p = a.output.join("metrics_summary.csv");
    std::fs::write(&p, summary).with_context(|| format!("writing {}", p.display()))?;
    println!("wrote {}", a.output.display());
    Ok(())
}
