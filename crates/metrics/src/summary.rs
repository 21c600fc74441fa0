//! The illuminance metrics of several grids at once, as `daylight metrics`
//! computes and writes them: per grid `<grid>_metrics.csv` (one line per
//! sensor), the DA and UDI maps when the sensors' positions are given, a
//! temporal map of one sensor for a whole year, and one table for all
//! grids, printed ([`GridSummary::table_header`], [`GridSummary::table_row`])
//! and written as `metrics_summary.csv` ([`summary_csv`]).
//!
//! ```no_run
//! use daylight_metrics::summary::{self, Job, Occupancy};
//! let job = Job::new(&["desks.ill.mtx".into()], &[], &[], Occupancy::Daily { start: 8, end: 18 })?;
//! let grids = summary::run(&job, "results/metrics".as_ref(), &mut |g| {
//!     println!("{}", g.table_row());
//!     Ok(())
//! })?;
//! assert_eq!(grids.len(), 1);
//! # Ok::<(), daylight_metrics::MetricsError>(())
//! ```

use std::path::{Path, PathBuf};

use crate::error::{MetricsError, Result};
use crate::illuminance::{grid_metrics, Annual, GridMetrics, Layout, Thresholds};
use crate::plot::{grid_map, temporal_map, ColorScale};
use crate::schedule::Schedule;

/// The files of one grid.
#[derive(Clone, Debug, PartialEq)]
pub struct GridFiles {
    /// Annual illuminance (a Radiance matrix or the pipeline's .ill.csv).
    pub illuminance: PathBuf,
    /// Direct-sun-only illuminance, for ASE.
    pub direct: Option<PathBuf>,
    /// The sensors (.pts), for the DA and UDI maps.
    pub sensors: Option<PathBuf>,
}

/// When the grids are occupied.
#[derive(Clone, Debug, PartialEq)]
pub enum Occupancy {
    /// A CSV file of one 0/1 value per hour.
    File(PathBuf),
    /// Every day from clock hour `start` to `end`.
    Daily {
        /// First occupied hour.
        start: u32,
        /// End of the occupied hours.
        end: u32,
    },
}

/// A metrics job: the grids and how to evaluate them.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// The grids, in order.
    pub grids: Vec<GridFiles>,
    /// The occupancy schedule.
    pub occupancy: Occupancy,
    /// DA, UDI, sDA and ASE thresholds.
    pub thresholds: Thresholds,
    /// How the illuminance files are laid out.
    pub layout: Layout,
    /// The sensor (index in each grid) whose illuminance gets a temporal map.
    pub temporal_sensor: usize,
}

impl Job {
    /// A job over the illuminance files `inputs`, with no direct files or
    /// one per input (same order), and no sensor files or one per input;
    /// default thresholds, layout detected, temporal map of sensor 0.
    pub fn new(
        inputs: &[PathBuf],
        direct: &[PathBuf],
        sensors: &[PathBuf],
        occupancy: Occupancy,
    ) -> Result<Job> {
        if !direct.is_empty() && direct.len() != inputs.len() {
            return Err(MetricsError::parameter(format!(
                "{} inputs but {} --direct files: give one direct file per input",
                inputs.len(),
                direct.len()
            )));
        }
        if !sensors.is_empty() && sensors.len() != inputs.len() {
            return Err(MetricsError::parameter(format!(
                "{} inputs but {} --sensors files: give one .pts file per input",
                inputs.len(),
                sensors.len()
            )));
        }
        let grids = inputs
            .iter()
            .enumerate()
            .map(|(i, p)| GridFiles {
                illuminance: p.clone(),
                direct: direct.get(i).cloned(),
                sensors: sensors.get(i).cloned(),
            })
            .collect();
        Ok(Job {
            grids,
            occupancy,
            thresholds: Thresholds::default(),
            layout: Layout::Auto,
            temporal_sensor: 0,
        })
    }
}

/// One grid's metrics and its name.
#[derive(Clone, Debug, PartialEq)]
pub struct GridSummary {
    /// The grid's name ([`grid_name`] of its illuminance file).
    pub name: String,
    /// Sensors in the grid.
    pub sensors: usize,
    /// The grid's metrics.
    pub metrics: GridMetrics,
}

impl GridSummary {
    /// The header line of the printed table.
    pub fn table_header() -> String {
        format!(
            "{:<16} {:>7} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}",
            "grid", "sensors", "hours", "DA%", "cDA%", "UDI<%", "UDI%", "UDI>%", "sDA%", "ASE%"
        )
    }

    /// The grid's line of the printed table (percentages, one decimal).
    pub fn table_row(&self) -> String {
        let g = &self.metrics;
        let ase = g
            .ase
            .map_or("-".to_string(), |v| format!("{:.1}", 100.0 * v));
        format!(
            "{:<16} {:>7} {:>6} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6}",
            self.name,
            self.sensors,
            g.occupied_hours,
            100.0 * g.da,
            100.0 * g.cda,
            100.0 * g.udi_below,
            100.0 * g.udi_within,
            100.0 * g.udi_above,
            100.0 * g.sda,
            ase
        )
    }

    /// The grid's line of `metrics_summary.csv` (percentages, two decimals;
    /// ASE empty without direct illuminance).
    pub fn csv_row(&self) -> String {
        let g = &self.metrics;
        format!(
            "{},{},{},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{}\n",
            self.name,
            self.sensors,
            g.occupied_hours,
            100.0 * g.da,
            100.0 * g.cda,
            100.0 * g.udi_below,
            100.0 * g.udi_within,
            100.0 * g.udi_above,
            100.0 * g.sda,
            g.ase.map_or(String::new(), |v| format!("{:.2}", 100.0 * v))
        )
    }
}

/// The header line of `metrics_summary.csv`.
pub const SUMMARY_CSV_HEADER: &str =
    "grid,sensors,occupied_hours,da_pct,cda_pct,udi_below_pct,udi_within_pct,udi_above_pct,sda_pct,ase_pct\n";

/// `metrics_summary.csv`: the header and one line per grid.
pub fn summary_csv(grids: &[GridSummary]) -> String {
    let mut s = String::from(SUMMARY_CSV_HEADER);
    for g in grids {
        s += &g.csv_row();
    }
    s
}

/// A grid's name: its file name up to the first dot (`desks.ill.mtx` ->
/// `desks`), `grid` when that is empty.
pub fn grid_name(p: &Path) -> String {
    let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("grid");
    let name = name.split('.').next().unwrap_or(name);
    if name.is_empty() {
        "grid".into()
    } else {
        name.into()
    }
}

/// Computes one grid of `job` and writes its files into `out`:
/// `<grid>_metrics.csv`, with sensors `<grid>_da.png` and `<grid>_udi.png`,
/// for a year `<grid>_sensor<N>_temporal.png`.
pub fn grid(job: &Job, files: &GridFiles, out: &Path) -> Result<GridSummary> {
    let input = &files.illuminance;
    let total = Annual::read(input, job.layout, 8760)?;
    let schedule = match &job.occupancy {
        Occupancy::File(p) => Schedule::read_csv(p)?,
        Occupancy::Daily { start, end } => Schedule::daily(total.steps(), *start, *end)?,
    };
    let direct = match &files.direct {
        Some(p) => Some(Annual::read(p, job.layout, total.steps())?),
        None => None,
    };
    let t = &job.thresholds;
    let g = grid_metrics(&total, direct.as_ref(), &schedule, t).map_err(|e| e.in_file(input))?;
    let name = grid_name(input);
    g.write_csv(out.join(format!("{name}_metrics.csv")))?;
    if let Some(pts) = &files.sensors {
        let sensors = daylight_scene::sensors::read_pts(pts)?;
        if sensors.len() != total.sensors() {
            return Err(MetricsError::dimensions(format!(
                "{} has {} sensors but {} has {}",
                pts.display(),
                sensors.len(),
                input.display(),
                total.sensors()
            )));
        }
        let xy: Vec<(f64, f64)> = sensors.iter().map(|s| (s.pos[0], s.pos[1])).collect();
        let da: Vec<f64> = g.sensors.iter().map(|s| 100.0 * s.da).collect();
        let udi: Vec<f64> = g.sensors.iter().map(|s| 100.0 * s.udi_within).collect();
        let pct = ColorScale::linear(0.0, 100.0);
        grid_map(
            out.join(format!("{name}_da.png")),
            &xy,
            &da,
            &pct,
            &format!("{name}: DA {} lux (sDA {:.0}%)", t.da, 100.0 * g.sda),
            "DA %",
        )?;
        grid_map(
            out.join(format!("{name}_udi.png")),
            &xy,
            &udi,
            &pct,
            &format!("{name}: UDI {}-{} lux", t.udi_low, t.udi_high),
            "UDI %",
        )?;
    }
    let n = job.temporal_sensor;
    if total.steps() == 8760 && n < total.sensors() {
        let s: Vec<f64> = total.sensor(n).iter().map(|&v| v as f64).collect();
        temporal_map(
            out.join(format!("{name}_sensor{n}_temporal.png")),
            &s,
            &ColorScale::linear(0.0, 3000.0),
            &format!("{name}: sensor {n} illuminance"),
            "lux",
        )?;
    }
    Ok(GridSummary {
        name,
        sensors: total.sensors(),
        metrics: g,
    })
}

/// Runs `job`: creates `out`, computes and writes every grid ([`grid`]),
/// calling `each` with each grid's summary as it is done (to print its
/// line), then writes `out/metrics_summary.csv`. Returns every grid's
/// summary.
pub fn run(
    job: &Job,
    out: &Path,
    each: &mut dyn FnMut(&GridSummary) -> std::io::Result<()>,
) -> Result<Vec<GridSummary>> {
    std::fs::create_dir_all(out).map_err(|e| MetricsError::from(e).in_file(out))?;
    let mut grids = Vec::new();
    for files in &job.grids {
        let g = grid(job, files, out)?;
        each(&g)?;
        grids.push(g);
    }
    let p = out.join("metrics_summary.csv");
    std::fs::write(&p, summary_csv(&grids)).map_err(|e| MetricsError::from(e).in_file(&p))?;
    Ok(grids)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_names_stop_at_the_first_dot() {
        assert_eq!(grid_name(Path::new("results/desks.ill.mtx")), "desks");
        assert_eq!(grid_name(Path::new("a.ill")), "a");
        assert_eq!(grid_name(Path::new(".ill")), "grid");
    }

    #[test]
    fn the_table_header_lines_up_with_the_rows() {
        assert_eq!(
            GridSummary::table_header(),
            "grid             sensors  hours    DA%   cDA%  UDI<%   UDI%  UDI>%   sDA%   ASE%"
        );
    }

    #[test]
    fn direct_and_sensor_files_come_one_per_input_or_not_at_all() {
        let p = |s: &str| PathBuf::from(s);
        let daily = Occupancy::Daily { start: 8, end: 18 };
        let j = Job::new(
            &[p("a.ill"), p("b.ill")],
            &[],
            &[p("a.pts"), p("b.pts")],
            daily.clone(),
        )
        .unwrap();
        assert_eq!(j.grids[1].sensors, Some(p("b.pts")));
        assert_eq!(j.grids[1].direct, None);
        let e = Job::new(&[p("a.ill"), p("b.ill")], &[p("d.ill")], &[], daily).unwrap_err();
        assert!(
            e.to_string().contains("2 inputs but 1 --direct files"),
            "{e}"
        );
    }

    /// A grid of two sensors, lit 500 lux from 8:00 to 12:00: the table row
    /// and the CSV row of the summary, and the files written.
    #[test]
    fn one_grid_end_to_end() {
        let dir = tempfile::tempdir().unwrap();
        let ill = dir.path().join("desk.ill.csv");
        let mut text = String::from("month,day,hour,s0,s1\n");
        for h in 0..24 {
            let e = if (8..12).contains(&h) { 500.0 } else { 0.0 };
            text += &format!("1,1,{h}.5,{e},{e}\n");
        }
        std::fs::write(&ill, text).unwrap();
        let job = Job::new(&[ill], &[], &[], Occupancy::Daily { start: 8, end: 18 }).unwrap();
        let out = dir.path().join("out");
        let mut rows = Vec::new();
        let grids = run(&job, &out, &mut |g| {
            rows.push(g.table_row());
            Ok(())
        })
        .unwrap();
        assert_eq!(rows.len(), 1);
        assert!(
            rows[0].starts_with("desk                   2     10   40.0"),
            "{}",
            rows[0]
        );
        let csv = std::fs::read_to_string(out.join("metrics_summary.csv")).unwrap();
        assert_eq!(csv, summary_csv(&grids));
        assert!(
            csv.lines().nth(1).unwrap().starts_with("desk,2,10,40.00,"),
            "{csv}"
        );
        assert!(
            csv.ends_with(",\n"),
            "no ASE without direct illuminance: {csv}"
        );
        assert!(out.join("desk_metrics.csv").exists());
    }
}
