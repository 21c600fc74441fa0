//! Annual illuminance metrics per sensor and per grid: DA, cDA, UDI, sDA
//! and ASE.
//!
//! Definitions (all over the occupied steps of a [`Schedule`], as
//! fractions 0..1; the CLI prints percent):
//!
//! | metric | per sensor | thresholds |
//! |---|---|---|
//! | DA | fraction of occupied hours with E >= 300 lux | `da` (inclusive) |
//! | cDA | mean over occupied hours of min(E / 300, 1): partial credit below | `da` |
//! | UDI below / within / above | E < 100; 100 <= E <= 3000; E > 3000 | `udi_low`, `udi_high` |
//! | sDA (grid) | fraction of sensors whose DA(300) >= 50% | `da`, `sda_fraction` (inclusive) |
//! | ASE (grid) | fraction of sensors with E_direct >= 1000 lux for more than 250 occupied hours | `ase_lux` (inclusive), `ase_hours` (strict) |
//!
//! The grid values of DA, cDA and UDI are the means over sensors.
//!
//! Differences from other tools, stated so numbers can be compared:
//! - honeybee-radiance-postprocess uses the same comparisons (DA `>=`,
//!   UDI within `>= 100` and `<= 3000`, below `<`, above `>`), counts
//!   occupied hours from a schedule as here, but stores only sun-up hours
//!   and adds the occupied sun-down hours to UDI below; here every step is
//!   kept, so night hours (E = 0) fall in UDI below directly: the same
//!   result.
//! - IES LM-83 sDA uses 8 am to 6 pm local standard time (the default
//!   schedule here, in standard time: the pipeline's steps carry no
//!   daylight saving) and requires ASE from direct sun only with blinds
//!   open; the ASE input here is whatever direct-only illuminance is
//!   given (e.g. a five-phase direct-sun product).
//! - frads computes DA and UDI the same way but reports no cDA; some
//!   tools count UDI "within" as 100 < E < 2000 (the older UDI-a band):
//!   the bands here are configurable.

use std::io::Write;
use std::path::Path;

use daylight_matrix::{io as mtx, Matrix};

use crate::error::{MetricsError, Result};
use crate::schedule::Schedule;

/// Annual illuminance of a grid: `sensors x steps` lux, each sensor's
/// series contiguous.
#[derive(Clone, Debug, PartialEq)]
pub struct Annual {
    sensors: usize,
    steps: usize,
    data: Vec<f32>,
}

/// How a matrix file lays out sensors and time steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// One row per time step, one column per sensor (the pipeline's
    /// `<grid>.ill.mtx`, and its CSV).
    HoursBySensors,
    /// One row per sensor, one column per time step (rcontrib / dctimestep
    /// output).
    SensorsByHours,
    /// Decide from the shape: the side that equals the expected number of
    /// steps (8760 unless told) is the time; with RGB data and no match,
    /// sensors x hours (Radiance's layout); else hours x sensors.
    Auto,
}

impl Annual {
    /// From sensor-major values (`sensors * steps`).
    pub fn from_sensor_major(sensors: usize, steps: usize, data: Vec<f32>) -> Result<Annual> {
        if data.len() != sensors * steps {
            return Err(MetricsError::dimensions(format!(
                "{} values for {sensors} sensors x {steps} steps",
                data.len()
            )));
        }
        Ok(Annual {
            sensors,
            steps,
            data,
        })
    }

    /// From step-major values (`steps * sensors`, one step after another).
    pub fn from_step_major(steps: usize, sensors: usize, data: &[f32]) -> Result<Annual> {
        if data.len() != sensors * steps {
            return Err(MetricsError::dimensions(format!(
                "{} values for {steps} steps x {sensors} sensors",
                data.len()
            )));
        }
        let mut out = vec![0.0; data.len()];
        for t in 0..steps {
            for s in 0..sensors {
                out[s * steps + t] = data[t * sensors + s];
            }
        }
        Annual::from_sensor_major(sensors, steps, out)
    }

    /// From a matrix in memory: RGB elements become lux
    /// (179 (0.265 R + 0.670 G + 0.065 B)); one component is taken as lux.
    pub fn from_matrix(m: &Matrix, layout: Layout, expected_steps: usize) -> Result<Annual> {
        let lux = if m.ncomp() == 1 {
            m.clone()
        } else if m.ncomp() == 3 {
            m.to_photometric()?
        } else {
            return Err(MetricsError::dimensions(format!(
                "illuminance matrix with {} components (1 or 3 expected)",
                m.ncomp()
            )));
        };
        let layout = match layout {
            Layout::Auto => {
                let time_in_rows = lux.rows() == expected_steps && lux.cols() != expected_steps;
                let time_in_cols = lux.cols() == expected_steps && lux.rows() != expected_steps;
                if time_in_cols || (!time_in_rows && m.ncomp() == 3) {
                    Layout::SensorsByHours
                } else {
                    Layout::HoursBySensors
                }
            }
            l => l,
        };
        match layout {
            Layout::HoursBySensors => Annual::from_step_major(lux.rows(), lux.cols(), lux.data()),
            _ => Annual::from_sensor_major(lux.rows(), lux.cols(), lux.data().to_vec()),
        }
    }

    /// Reads a Radiance matrix file (`.mtx`, `.ill`) or the pipeline's CSV
    /// (`month,day,hour,s0,s1,...`, one line per step; chosen by the
    /// `.csv` extension).
    pub fn read(path: impl AsRef<Path>, layout: Layout, expected_steps: usize) -> Result<Annual> {
        let path = path.as_ref();
        if path.extension().and_then(|e| e.to_str()) == Some("csv") {
            let text =
                std::fs::read_to_string(path).map_err(|e| MetricsError::from(e).in_file(path))?;
            return Annual::parse_csv(&text).map_err(|e| e.in_file(path));
        }
        let (m, _) = mtx::read(path).map_err(|e| MetricsError::from(e).in_file(path))?;
        Annual::from_matrix(&m, layout, expected_steps).map_err(|e| e.in_file(path))
    }

    /// Parses the pipeline's CSV: a header line, then `month,day,hour`
    /// and one lux value per sensor on each line.
    pub fn parse_csv(text: &str) -> Result<Annual> {
        let mut lines = text.lines().enumerate();
        let (_, head) = lines
            .next()
            .ok_or_else(|| MetricsError::parse("empty illuminance CSV"))?;
        let sensors = head.split(',').count().saturating_sub(3);
        if sensors == 0 || !head.starts_with("month,day,hour") {
            return Err(MetricsError::parse(format!(
                "header \"{head}\": expected month,day,hour,<sensor>,..."
            ))
            .at_line(1));
        }
        let mut data = Vec::new();
        let mut steps = 0;
        for (n, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != sensors + 3 {
                return Err(MetricsError::parse(format!(
                    "{} fields, expected {} (3 + {sensors} sensors)",
                    fields.len(),
                    sensors + 3
                ))
                .at_line(n + 1));
            }
            for f in &fields[3..] {
                let v: f32 = f.trim().parse().map_err(|_| {
                    MetricsError::parse(format!("not a number: \"{f}\"")).at_line(n + 1)
                })?;
                data.push(v);
            }
            steps += 1;
        }
        Annual::from_step_major(steps, sensors, &data)
    }

    /// Number of sensors.
    pub fn sensors(&self) -> usize {
        self.sensors
    }

    /// Number of time steps.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The series of sensor `s` (lux per step).
    pub fn sensor(&self, s: usize) -> &[f32] {
        &self.data[s * self.steps..(s + 1) * self.steps]
    }
}

/// Thresholds of the metrics (defaults: the standard values).
#[derive(Clone, Debug, PartialEq)]
pub struct Thresholds {
    /// DA, cDA and sDA illuminance (lux). Default 300.
    pub da: f64,
    /// UDI lower bound (lux). Default 100.
    pub udi_low: f64,
    /// UDI upper bound (lux). Default 3000.
    pub udi_high: f64,
    /// sDA: the fraction of occupied hours a sensor must reach `da`. Default 0.5.
    pub sda_fraction: f64,
    /// ASE direct illuminance (lux). Default 1000.
    pub ase_lux: f64,
    /// ASE: hours a sensor may exceed `ase_lux` before it counts. Default 250.
    pub ase_hours: usize,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            da: 300.0,
            udi_low: 100.0,
            udi_high: 3000.0,
            sda_fraction: 0.5,
            ase_lux: 1000.0,
            ase_hours: 250,
        }
    }
}

/// Metrics of one sensor (fractions of occupied hours).
#[derive(Clone, Debug, PartialEq)]
pub struct SensorMetrics {
    /// Daylight autonomy.
    pub da: f64,
    /// Continuous daylight autonomy.
    pub cda: f64,
    /// UDI below the lower bound.
    pub udi_below: f64,
    /// UDI within the bounds.
    pub udi_within: f64,
    /// UDI above the upper bound.
    pub udi_above: f64,
    /// Whether DA reaches the sDA fraction.
    pub sda_pass: bool,
    /// Occupied hours of direct illuminance at or above the ASE level (with a direct input).
    pub ase_hours: Option<usize>,
}

/// Metrics of a grid.
#[derive(Clone, Debug, PartialEq)]
pub struct GridMetrics {
    /// Per sensor.
    pub sensors: Vec<SensorMetrics>,
    /// Occupied hours counted.
    pub occupied_hours: usize,
    /// Mean DA over sensors.
    pub da: f64,
    /// Mean cDA.
    pub cda: f64,
    /// Mean UDI below.
    pub udi_below: f64,
    /// Mean UDI within.
    pub udi_within: f64,
    /// Mean UDI above.
    pub udi_above: f64,
    /// Spatial daylight autonomy: fraction of sensors passing.
    pub sda: f64,
    /// Annual sunlight exposure: fraction of sensors over the hours (with a direct input).
    pub ase: Option<f64>,
}

/// The metrics of one sensor from its series `e` (lux per step) and, for
/// ASE, its direct-sun-only series, over the occupied steps `occ`: a
/// sensor's metrics depend on no other sensor, so a grid can be evaluated
/// a block of sensors at a time and summarised at the end
/// ([`GridMetrics::from_sensors`]).
pub fn sensor_metrics(
    e: &[f32],
    direct: Option<&[f32]>,
    occ: &[usize],
    t: &Thresholds,
) -> SensorMetrics {
    let n = occ.len().max(1) as f64;
    let (mut da, mut cda, mut lo, mut mid, mut hi) = (0usize, 0.0f64, 0, 0, 0);
    for &i in occ {
        let v = e[i] as f64;
        if v >= t.da {
            da += 1;
        }
        cda += (v / t.da).clamp(0.0, 1.0);
        if v < t.udi_low {
            lo += 1;
        } else if v <= t.udi_high {
            mid += 1;
        } else {
            hi += 1;
        }
    }
    let ase_hours = direct.map(|d| occ.iter().filter(|&&i| d[i] as f64 >= t.ase_lux).count());
    let da = da as f64 / n;
    SensorMetrics {
        da,
        cda: cda / n,
        udi_below: lo as f64 / n,
        udi_within: mid as f64 / n,
        udi_above: hi as f64 / n,
        sda_pass: da >= t.sda_fraction,
        ase_hours,
    }
}

/// Mean, minimum, maximum and uniformity (minimum over mean) of values.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
    /// Minimum over mean (0 when the mean is 0).
    pub uniformity: f64,
}

impl Stats {
    /// The statistics of `values` (all zero for none).
    pub fn of(values: impl IntoIterator<Item = f64>) -> Stats {
        let (mut n, mut sum, mut min, mut max) = (0usize, 0.0, f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            n += 1;
            sum += v;
            min = min.min(v);
            max = max.max(v);
        }
        if n == 0 {
            return Stats {
                mean: 0.0,
                min: 0.0,
                max: 0.0,
                uniformity: 0.0,
            };
        }
        let mean = sum / n as f64;
        Stats {
            mean,
            min,
            max,
            uniformity: if mean > 0.0 { min / mean } else { 0.0 },
        }
    }
}

/// Checks the thresholds' ranges.
pub fn check_thresholds(t: &Thresholds) -> Result<()> {
    let bands = t.da > 0.0 && t.da.is_finite() && t.udi_low >= 0.0 && t.udi_low < t.udi_high;
    if !(bands && t.udi_high.is_finite()) {
        return Err(MetricsError::parameter(format!(
            "thresholds: DA {} lux must be > 0 and UDI {} < {} lux",
            t.da, t.udi_low, t.udi_high
        )));
    }
    let shares = t.sda_fraction > 0.0 && t.sda_fraction <= 1.0;
    if !(shares && t.ase_lux > 0.0 && t.ase_lux.is_finite()) {
        return Err(MetricsError::parameter(format!(
            "thresholds: the sDA fraction {} must be in (0, 1] and the ASE level {} lux > 0",
            t.sda_fraction, t.ase_lux
        )));
    }
    Ok(())
}

/// The area share of the sensors for which `pass` holds: the sum of their
/// areas over the sum of all areas (every sensor weighs 1 without areas).
pub fn area_share(areas: Option<&[f64]>, n: usize, pass: impl Fn(usize) -> bool) -> f64 {
    let (mut yes, mut all) = (0.0, 0.0);
    for s in 0..n {
        let a = areas.map_or(1.0, |a| a[s]);
        all += a;
        if pass(s) {
            yes += a;
        }
    }
    if all > 0.0 {
        yes / all
    } else {
        0.0
    }
}

/// Computes every metric of a grid from its total illuminance and, for
/// ASE, its direct-sun-only illuminance (same shape); every sensor weighs
/// the same (see [`grid_metrics_weighted`] for cell areas).
pub fn grid_metrics(
    total: &Annual,
    direct: Option<&Annual>,
    schedule: &Schedule,
    t: &Thresholds,
) -> Result<GridMetrics> {
    grid_metrics_weighted(total, direct, schedule, t, None)
}

/// [`grid_metrics`] with each sensor's cell area (m2) as its weight in the
/// metrics that are shares of area (sDA, ASE); DA, cDA and UDI stay
/// means over sensors, as honeybee and frads report them.
pub fn grid_metrics_weighted(
    total: &Annual,
    direct: Option<&Annual>,
    schedule: &Schedule,
    t: &Thresholds,
    areas: Option<&[f64]>,
) -> Result<GridMetrics> {
    if schedule.len() != total.steps() {
        return Err(MetricsError::dimensions(format!(
            "the schedule has {} steps but the illuminance has {}",
            schedule.len(),
            total.steps()
        )));
    }
    if let Some(d) = direct {
        if d.sensors() != total.sensors() || d.steps() != total.steps() {
            return Err(MetricsError::dimensions(format!(
                "direct illuminance is {} sensors x {} steps, total is {} x {}",
                d.sensors(),
                d.steps(),
                total.sensors(),
                total.steps()
            )));
        }
    }
    check_thresholds(t)?;
    let occ = schedule.occupied_steps();
    if occ.is_empty() {
        return Err(MetricsError::parameter("the schedule has no occupied hour"));
    }
    let sensors: Vec<SensorMetrics> = (0..total.sensors())
        .map(|s| sensor_metrics(total.sensor(s), direct.map(|d| d.sensor(s)), &occ, t))
        .collect();
    GridMetrics::from_sensors(sensors, occ.len(), areas, t)
}

impl GridMetrics {
    /// The grid's values from its sensors' metrics (computed block by
    /// block with [`sensor_metrics`] if need be), `areas` weighting sDA and
    /// ASE (one per sensor, m2; equal weights without).
    pub fn from_sensors(
        sensors: Vec<SensorMetrics>,
        occupied_hours: usize,
        areas: Option<&[f64]>,
        t: &Thresholds,
    ) -> Result<GridMetrics> {
        if let Some(a) = areas {
            if a.len() != sensors.len() {
                return Err(MetricsError::dimensions(format!(
                    "{} cell areas for {} sensors",
                    a.len(),
                    sensors.len()
                )));
            }
            if let Some((i, v)) = a
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
            {
                return Err(MetricsError::parameter(format!(
                    "cell area of sensor {i} is {v}: expected a finite area >= 0"
                )));
            }
        }
        let m = sensors.len().max(1) as f64;
        let mean = |f: fn(&SensorMetrics) -> f64| sensors.iter().map(f).sum::<f64>() / m;
        let n = sensors.len();
        let sda = area_share(areas, n, |s| sensors[s].sda_pass);
        let ase = sensors.first().and_then(|s| s.ase_hours).map(|_| {
            area_share(areas, n, |s| {
                sensors[s].ase_hours.unwrap_or(0) > t.ase_hours
            })
        });
        Ok(GridMetrics {
            occupied_hours,
            da: mean(|s| s.da),
            cda: mean(|s| s.cda),
            udi_below: mean(|s| s.udi_below),
            udi_within: mean(|s| s.udi_within),
            udi_above: mean(|s| s.udi_above),
            sda,
            ase,
            sensors,
        })
    }

    /// Writes one line per sensor: `sensor,da,cda,udi_below,udi_within,udi_above,sda_pass,ase_hours`
    /// (percent, as the CLI prints).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let mut s = String::from(
            "sensor,da_pct,cda_pct,udi_below_pct,udi_within_pct,udi_above_pct,sda_pass,ase_hours\n",
        );
        for (i, m) in self.sensors.iter().enumerate() {
            s += &format!(
                "{i},{:.2},{:.2},{:.2},{:.2},{:.2},{},{}\n",
                100.0 * m.da,
                100.0 * m.cda,
                100.0 * m.udi_below,
                100.0 * m.udi_within,
                100.0 * m.udi_above,
                u8::from(m.sda_pass),
                m.ase_hours.map_or(String::new(), |h| h.to_string())
            );
        }
        let mut f = std::fs::File::create(path).map_err(|e| MetricsError::from(e).in_file(path))?;
        f.write_all(s.as_bytes())
            .map_err(|e| MetricsError::from(e).in_file(path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two sensors, six steps, steps 1..=4 occupied (4 hours).
    fn small() -> (Annual, Annual, Schedule) {
        let total = Annual::from_sensor_major(
            2,
            6,
            vec![
                // sensor 0: occupied values 50, 300, 3000, 3001
                999.0, 50.0, 300.0, 3000.0, 3001.0, 999.0, //
                // sensor 1: occupied values 0, 100, 150, 299.9
                0.0, 0.0, 100.0, 150.0, 299.9, 0.0,
            ],
        )
        .unwrap();
        let direct = Annual::from_sensor_major(
            2,
            6,
            vec![
                5000.0, 1000.0, 1000.0, 999.0, 2000.0, 5000.0, //
                0.0, 1000.0, 0.0, 0.0, 0.0, 0.0,
            ],
        )
        .unwrap();
        let sched = Schedule::from_flags(vec![false, true, true, true, true, false]);
        (total, direct, sched)
    }

    #[test]
    fn hand_computed_small_case() {
        let (total, direct, sched) = small();
        let t = Thresholds {
            ase_hours: 2,
            ..Default::default()
        };
        let g = grid_metrics(&total, Some(&direct), &sched, &t).unwrap();
        assert_eq!(g.occupied_hours, 4);
        let s0 = &g.sensors[0];
        // DA: 300, 3000, 3001 reach 300 (inclusive): 3/4.
        assert_eq!(s0.da, 0.75);
        // cDA: 50/300 + 1 + 1 + 1 over 4.
        assert!((s0.cda - (50.0 / 300.0 + 3.0) / 4.0).abs() < 1e-12);
        // UDI: 50 below; 300 and 3000 within (inclusive); 3001 above.
        assert_eq!(
            (s0.udi_below, s0.udi_within, s0.udi_above),
            (0.25, 0.5, 0.25)
        );
        assert!(s0.sda_pass);
        // Direct >= 1000 at occupied steps: 1000, 1000, 2000 -> 3 hours (> 2).
        assert_eq!(s0.ase_hours, Some(3));
        let s1 = &g.sensors[1];
        assert_eq!(s1.da, 0.0);
        assert!((s1.cda - (0.0 + 100.0 + 150.0 + 299.9) / 300.0 / 4.0).abs() < 1e-6);
        // 0 below; 100 (inclusive), 150, 299.9 within.
        assert_eq!(
            (s1.udi_below, s1.udi_within, s1.udi_above),
            (0.25, 0.75, 0.0)
        );
        assert!(!s1.sda_pass);
        assert_eq!(s1.ase_hours, Some(1));
        // Grid: means, sDA 1 of 2, ASE 1 of 2 (3 > 2, 1 is not).
        assert_eq!(g.da, 0.375);
        assert_eq!(g.sda, 0.5);
        assert_eq!(g.ase, Some(0.5));
        assert_eq!(g.udi_within, 0.625);
        // ASE counts "more than" the hours: with 3 allowed, nobody fails.
        let t3 = Thresholds {
            ase_hours: 3,
            ..Default::default()
        };
        let g3 = grid_metrics(&total, Some(&direct), &sched, &t3).unwrap();
        assert_eq!(g3.ase, Some(0.0));
        // A different DA threshold.
        let t2 = Thresholds {
            da: 100.0,
            ..Default::default()
        };
        let g2 = grid_metrics(&total, None, &sched, &t2).unwrap();
        assert_eq!(g2.sensors[1].da, 0.75);
        assert_eq!(g2.ase, None);
        // Cell areas weigh sDA and ASE (sensor 0 passes both, 3 m2 of 4),
        // not the means.
        let w =
            grid_metrics_weighted(&total, Some(&direct), &sched, &t, Some(&[3.0, 1.0])).unwrap();
        assert_eq!((w.sda, w.ase, w.da), (0.75, Some(0.75), 0.375));
        let e = grid_metrics_weighted(&total, None, &sched, &t, Some(&[1.0])).unwrap_err();
        assert!(e.to_string().contains("1 cell areas for 2 sensors"), "{e}");
        let s = Stats::of([2.0, 4.0, 6.0]);
        assert_eq!((s.mean, s.min, s.max, s.uniformity), (4.0, 2.0, 6.0, 0.5));
    }

    #[test]
    fn layouts_and_mismatches() {
        let (total, direct, sched) = small();
        // Step-major (hours x sensors) gives the same as sensor-major.
        let mut step_major = Vec::new();
        for t in 0..6 {
            for s in 0..2 {
                step_major.push(total.sensor(s)[t]);
            }
        }
        let m = Matrix::from_vec(6, 2, 1, step_major).unwrap();
        assert_eq!(Annual::from_matrix(&m, Layout::Auto, 6).unwrap(), total);
        assert_eq!(
            Annual::from_matrix(&m.transpose(), Layout::Auto, 6).unwrap(),
            total
        );
        assert_eq!(
            Annual::from_matrix(&m, Layout::HoursBySensors, 0).unwrap(),
            total
        );
        // RGB: grey irradiance v/179 in every channel is v lux.
        let rgb = Matrix::from_fn(2, 6, |s, t| [total.sensor(s)[t] / 179.0; 3]);
        let back = Annual::from_matrix(&rgb, Layout::Auto, 6).unwrap();
        for s in 0..2 {
            for t in 0..6 {
                assert!((back.sensor(s)[t] - total.sensor(s)[t]).abs() < 0.01);
            }
        }
        let short = Schedule::office(5);
        assert!(grid_metrics(&total, None, &short, &Thresholds::default()).is_err());
        let other = Annual::from_sensor_major(1, 6, vec![0.0; 6]).unwrap();
        let e = grid_metrics(&total, Some(&other), &sched, &Thresholds::default()).unwrap_err();
        assert!(e.to_string().contains("direct"), "{e}");
        let _ = direct;
    }

    #[test]
    fn pipeline_csv_is_read() {
        let text = "month,day,hour,s0,s1\n1,1,0.5,0.0,1.5\n1,1,1.5,300.0,2.0\n";
        let a = Annual::parse_csv(text).unwrap();
        assert_eq!((a.sensors(), a.steps()), (2, 2));
        assert_eq!(a.sensor(0), &[0.0, 300.0]);
        let e = Annual::parse_csv("month,day,hour,s0\n1,1,0.5\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        let e = Annual::parse_csv("month,day,hour,s0\n1,1,0.5,x\n").unwrap_err();
        assert!(e.to_string().contains("\"x\""), "{e}");
    }
}
