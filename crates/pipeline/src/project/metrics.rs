//! The `[metrics]` of a run: the occupancy, thresholds and cell areas
//! resolved by the plan ([`MetricsPlan`]), the windows' states per hour
//! (their schedules, or LM-83's operated blinds computed from the direct
//! sun before the products: [`States`]), and the metrics of each sensor
//! grid gathered as its product is made ([`Collector`]) and written at
//! the end: `metrics/summary.csv|json`, `metrics/<grid>.csv` (one line
//! per sensor), with LM-83 blinds `metrics/<window>.states.csv` (one
//! state name per weather time step: a `windows[].schedule` file) and
//! `metrics/failing_hours.csv`, with EN 17037 `metrics/daylight_hours.csv`, and `report.html` ([`super::report`]).
//!
//! Per-sensor metrics depend on no other sensor and the area-weighted
//! shares are formed at the end (daylight_metrics::illuminance), so a
//! grid can be gathered a block of sensors at a time; the blinds need
//! every sensor's direct sun of a grid at each hour.

use daylight_matrix::Matrix;
use daylight_metrics::compliance::{
    self, Blinds, BlindsRule, En17037, GroupDirect, Leed, Lm83Blocks,
};
use daylight_metrics::illuminance::{self, Annual, GridMetrics, SensorMetrics, Stats, Thresholds};
use daylight_metrics::schedule::Schedule;
use daylight_sky::weather::Weather;

use super::config::BlindsMode;
use super::plan::{GridKind, Plan};
use super::run::{StateOf, Transmissions};
use super::{Project, ProjectError};
use daylight_trace::WindowSunCoefficients;

/// The `[metrics]` table, resolved.
pub struct MetricsPlan {
    pub(super) thresholds: Thresholds,
    /// Occupied weather time steps.
    pub(super) occupancy: Schedule,
    /// EN 17037's daylight hours, when asked for.
    pub(super) daylight: Option<Schedule>,
    /// Cell areas of each sensor grid (config order; `None`: equal weights).
    pub(super) areas: Vec<Option<Vec<f64>>>,
    pub(super) blinds: bool,
    pub(super) leed: bool,
    pub(super) temporal_sensor: usize,
    /// How the occupancy and the daylight hours were defined, for the report.
    pub(super) notes: Vec<String>,
}

fn bad(p: &Project, key: &str, message: String) -> ProjectError {
    ProjectError::Config {
        path: p.path.clone(),
        message: format!("{key}: {message}"),
    }
}

/// A schedule file of 0/1 values, one per weather time step.
pub(super) fn schedule_file(
    p: &Project,
    key: &str,
    file: &str,
    steps: usize,
) -> Result<Schedule, ProjectError> {
    let path = p.existing(key, file)?;
    let s = Schedule::read_csv(&path).map_err(|e| bad(p, key, e.to_string()))?;
    if s.len() != steps {
        return Err(bad(
            p,
            key,
            format!(
                "{}: {} values for {steps} weather time steps",
                path.display(),
                s.len()
            ),
        ));
    }
    Ok(s)
}

/// Resolves `[metrics]` and the sensor grids' cell areas (`sensors`: the
/// sensor count of each configured grid; `generated`: the grids laid over
/// the scene's floors, with their areas in m2).
pub(super) fn resolve(
    p: &Project,
    weather: &Weather,
    sensors: &[usize],
    generated: &[Option<super::plan::GeneratedGrid>],
) -> Result<Option<MetricsPlan>, ProjectError> {
    let Some(m) = &p.config.metrics else {
        return Ok(None);
    };
    let steps = weather.records.len();
    let mut notes = Vec::new();
    let occupancy = match &m.occupancy_file {
        Some(f) => {
            notes.push(format!("occupancy: {f} (one 0/1 value per time step)"));
            schedule_file(p, "metrics.occupancy_file", f, steps)?
        }
        None => {
            let [a, b] = m.occupancy;
            notes.push(format!(
                "occupancy: {a}:00 to {b}:00 every day, local standard time (the weather's hours)"
            ));
            Schedule::from_flags(
                weather
                    .records
                    .iter()
                    .map(|r| {
                        let h = r.hour.floor() as u32;
                        a <= h && h < b
                    })
                    .collect(),
            )
        }
    };
    if occupancy.occupied_hours() == 0 {
        return Err(bad(
            p,
            "metrics.occupancy",
            "no occupied time step in the weather's year".into(),
        ));
    }
    let daylight = if p.config.metrics.as_ref().is_some_and(|m| m.en17037) {
        Some(match &m.daylight_hours {
            Some(f) => {
                notes.push(format!("EN 17037 daylight hours: {f}"));
                schedule_file(p, "metrics.daylight_hours", f, steps)?
            }
            None => {
                let d: Vec<f64> = weather.records.iter().map(|r| r.diffuse).collect();
                notes.push(format!(
                    "EN 17037 daylight hours: the {} time steps (half of {steps}) with the highest \
                     diffuse horizontal irradiance in the weather file",
                    steps / 2
                ));
                compliance::daylight_hours(&d)
            }
        })
    } else {
        None
    };
    let mut areas = Vec::new();
    for (i, g) in p.config.sensors.iter().enumerate() {
        let n = sensors[i];
        areas.push(match (&g.area, &g.areas) {
            (Some(a), _) => Some(vec![*a; n]),
            (None, Some(f)) => {
                let key = format!("sensors[{i}].areas");
                let path = p.existing(&key, f)?;
                let text = std::fs::read_to_string(&path).map_err(super::io_err(&path))?;
                let mut v = Vec::new();
                for (ln, line) in text.lines().enumerate() {
                    let t = line.trim();
                    if t.is_empty() || t.starts_with('#') {
                        continue;
                    }
                    match t.parse::<f64>() {
                        Ok(a) if a.is_finite() && a >= 0.0 => v.push(a),
                        _ => {
                            return Err(bad(
                                p,
                                &key,
                                format!(
                                    "{}:{}: {t:?} is not a cell area (m2, >= 0)",
                                    path.display(),
                                    ln + 1
                                ),
                            ))
                        }
                    }
                }
                if v.len() != n {
                    return Err(bad(
                        p,
                        &key,
                        format!("{}: {} areas for {n} sensors", path.display(), v.len()),
                    ));
                }
                Some(v)
            }
            (None, None) => generated
                .get(i)
                .and_then(|g| g.as_ref())
                .map(|g| g.areas.clone()),
        });
    }
    if m.temporal_sensor >= sensors.iter().copied().min().unwrap_or(0) {
        return Err(bad(
            p,
            &format!("metrics.temporal_sensor = {}", m.temporal_sensor),
            format!(
                "a grid has only {} sensors",
                sensors.iter().min().unwrap_or(&0)
            ),
        ));
    }
    Ok(Some(MetricsPlan {
        thresholds: Thresholds {
            da: m.da,
            udi_low: m.udi[0],
            udi_high: m.udi[1],
            sda_fraction: m.sda_fraction,
            ase_lux: m.ase_lux,
            ase_hours: m.ase_hours,
        },
        occupancy,
        daylight,
        areas,
        blinds: m.blinds == BlindsMode::Lm83,
        leed: m.leed,
        temporal_sensor: m.temporal_sensor,
        notes,
    }))
}

/// A matrix of RGB irradiance (sensors x steps) as lux.
pub(super) fn lux(m: &Matrix) -> Result<Annual, ProjectError> {
    let e = m.to_photometric()?;
    Annual::from_sensor_major(e.rows(), e.cols(), e.data().to_vec())
        .map_err(|e| ProjectError::Matrix(daylight_matrix::MatrixError::dimensions(e.to_string())))
}

/// The windows' states at every weather record, and with LM-83 blinds how
/// they were operated.
pub(super) struct States {
    /// `schedule[window][record]`: an index into the window's states.
    pub(super) schedule: Vec<Vec<usize>>,
    /// Per plan grid (sensor grids), the blinds of LM-83.
    pub(super) operated: Vec<Option<Blinds>>,
}

/// The direct sun of a block through each window group alone, open
/// (state 0) and, with `closed`, closed (state 1; `None`: as open, for a
/// group of one state or where only the open light is wanted), lux, and
/// last the sun through no group (other glazing: a group of its own that
/// never closes).
fn group_suns(
    plan: &Plan,
    cds: &WindowSunCoefficients,
    ts: &Transmissions,
    sensors: usize,
    closed: bool,
) -> Result<Vec<(Annual, Option<Annual>)>, ProjectError> {
    let steps: Vec<usize> = (0..plan.weather.records.len()).collect();
    let sun = |state: StateOf| -> Result<Annual, ProjectError> {
        let mut e = Matrix::zeros(sensors, steps.len(), 3);
        plan.add_sun_term(&mut e, cds, ts, &steps, state);
        lux(&e)
    };
    let none = sun(&|_, _| None)?;
    let mut own: Vec<(Annual, Option<Annual>)> = Vec::new();
    for (wi, w) in plan.windows.iter().enumerate() {
        let open = without(&sun(&move |x, _| (x == wi).then_some(0))?, &none);
        let shut = if closed && w.states.len() > 1 {
            Some(without(&sun(&move |x, _| (x == wi).then_some(1))?, &none))
        } else {
            None
        };
        own.push((open, shut));
    }
    own.push((none, None));
    Ok(own)
}

/// The direct sun of a block with every group open (LM-83's ASE), lux.
pub(super) fn all_open(
    plan: &Plan,
    cds: &WindowSunCoefficients,
    ts: &Transmissions,
    sensors: usize,
) -> Result<Annual, ProjectError> {
    let own = group_suns(plan, cds, ts, sensors, false)?;
    let mut open = own[0].0.clone();
    for (o, _) in &own[1..] {
        open = sum(&open, o);
    }
    Ok(open)
}

impl States {
    /// The windows' own schedules, or (with `metrics.blinds = "lm83"`) the
    /// blinds operated from each group's direct sun, a group closed at an
    /// hour when any grid closed it. A grid's sun coefficients are read a
    /// block of `block` sensors at a time (`cds_of(grid, sensors)`), twice:
    /// the 2% is of a grid's whole area ([`Lm83Blocks`]).
    pub(super) fn of(
        plan: &Plan,
        ts: &Transmissions,
        block: usize,
        cds_of: &mut dyn FnMut(
            usize,
            std::ops::Range<usize>,
        ) -> Result<WindowSunCoefficients, ProjectError>,
    ) -> Result<States, ProjectError> {
        let mut schedule: Vec<Vec<usize>> =
            plan.windows.iter().map(|w| w.schedule.clone()).collect();
        let mut operated: Vec<Option<Blinds>> = (0..plan.grids.len()).map(|_| None).collect();
        let Some(m) = plan.metrics.as_ref().filter(|m| m.blinds) else {
            return Ok(States { schedule, operated });
        };
        let mut closed_by_grid = Vec::new();
        let mut sensor_grid = 0;
        for (gi, g) in plan.grids.iter().enumerate() {
            if g.kind != GridKind::Sensors {
                continue;
            }
            let n = g.senders.len();
            let areas = m.areas[sensor_grid].as_deref();
            let err = |e: daylight_metrics::MetricsError| ProjectError::Config {
                path: plan.config_path.clone(),
                message: format!("metrics of grid {}: {e}", g.name),
            };
            let mut gather =
                Lm83Blocks::new(plan.windows.len() + 1, &m.occupancy, BlindsRule::default())
                    .map_err(err)?;
            for pass in 0..2 {
                for first in (0..n).step_by(block.max(1)) {
                    let range = first..(first + block.max(1)).min(n);
                    let cds = cds_of(gi, range.clone())?;
                    // The first pass reads only the open light.
                    let own = group_suns(plan, &cds, ts, range.len(), pass == 1)?;
                    let groups: Vec<GroupDirect> = own
                        .iter()
                        .map(|(o, c)| GroupDirect {
                            open: o,
                            closed: c.as_ref().unwrap_or(o),
                        })
                        .collect();
                    let a = areas.map(|a| &a[range]);
                    if pass == 0 {
                        gather.first(&groups, a).map_err(err)?;
                    } else {
                        gather.second(&groups, a).map_err(err)?;
                    }
                }
                if pass == 0 {
                    gather.order();
                }
            }
            let blinds = gather.finish(n).map_err(err)?;
            closed_by_grid.push(blinds.closed[..plan.windows.len()].to_vec());
            operated[gi] = Some(blinds);
            sensor_grid += 1;
        }
        let refs: Vec<&[Vec<bool>]> = closed_by_grid.iter().map(Vec::as_slice).collect();
        let merged = Blinds::merge_closed(&refs);
        for (wi, w) in plan.windows.iter().enumerate() {
            if w.states.len() > 1 {
                schedule[wi] = merged[wi].iter().map(|&c| usize::from(c)).collect();
            }
        }
        Ok(States { schedule, operated })
    }
}

/// `a - b` (the light of one group without the light through no group).
fn without(a: &Annual, b: &Annual) -> Annual {
    let mut d = Vec::with_capacity(a.sensors() * a.steps());
    for s in 0..a.sensors() {
        d.extend(
            a.sensor(s)
                .iter()
                .zip(b.sensor(s))
                .map(|(x, y)| if *y == 0.0 { *x } else { x - y }),
        );
    }
    Annual::from_sensor_major(a.sensors(), a.steps(), d).expect("same shape")
}

fn sum(a: &Annual, b: &Annual) -> Annual {
    let mut d = Vec::with_capacity(a.sensors() * a.steps());
    for s in 0..a.sensors() {
        d.extend(a.sensor(s).iter().zip(b.sensor(s)).map(|(x, y)| x + y));
    }
    Annual::from_sensor_major(a.sensors(), a.steps(), d).expect("same shape")
}

/// One sensor grid's results.
pub(super) struct GridResult {
    pub(super) name: String,
    pub(super) grid: usize,
    /// Its number of sensors.
    pub(super) sensors: usize,
    /// The illuminance of `metrics.temporal_sensor` at every step.
    pub(super) temporal: Option<Vec<f32>>,
    pub(super) metrics: GridMetrics,
    pub(super) areas: Option<Vec<f64>>,
    pub(super) en17037: Option<En17037>,
    pub(super) failing: Vec<usize>,
    /// Mean illuminance over the occupied hours, per sensor.
    pub(super) mean_lux: Vec<f64>,
}

/// What a grid's blocks leave for its metrics: per sensor, a few numbers.
struct Gathered {
    grid: usize,
    sensors: Vec<SensorMetrics>,
    en17037: Vec<[(bool, bool); 3]>,
    mean_lux: Vec<f64>,
    temporal: Option<Vec<f32>>,
}

/// Gathers each sensor grid's per-sensor metrics as its products are
/// made, a block of sensors at a time: nothing of size sensors x hours
/// is kept, so the metrics of a grid of any size fit in the memory of a
/// block.
pub(super) struct Collector {
    grids: Vec<Gathered>,
    /// The occupied and the daylight steps (with `[metrics]`).
    steps: Option<(Vec<usize>, Vec<usize>)>,
}

impl Collector {
    /// A collector for `plan` (it keeps nothing without `[metrics]`).
    pub(super) fn new(plan: &Plan) -> Collector {
        Collector {
            grids: Vec::new(),
            steps: plan.metrics.as_ref().map(|m| {
                (
                    m.occupancy.occupied_steps(),
                    m.daylight
                        .as_ref()
                        .map_or_else(Vec::new, Schedule::occupied_steps),
                )
            }),
        }
    }

    /// Takes the block of `grid` from sensor `first` on: its hourly
    /// irradiance (RGB, sensors x steps) and the direct sun alone that
    /// ASE counts (lux; LM-83's every group open, else the direct sun).
    /// Blocks come in sensor order.
    pub(super) fn add(
        &mut self,
        plan: &Plan,
        grid: usize,
        first: usize,
        e: &Matrix,
        direct: Option<&Annual>,
    ) -> Result<(), ProjectError> {
        let (Some(m), Some((occ, daylight))) = (plan.metrics.as_ref(), self.steps.as_ref()) else {
            return Ok(());
        };
        let total = lux(e)?;
        if self.grids.last().is_none_or(|g| g.grid != grid) {
            self.grids.push(Gathered {
                grid,
                sensors: Vec::new(),
                en17037: Vec::new(),
                mean_lux: Vec::new(),
                temporal: None,
            });
        }
        let g = self.grids.last_mut().expect("pushed above");
        for s in 0..total.sensors() {
            let e = total.sensor(s);
            g.sensors.push(illuminance::sensor_metrics(
                e,
                direct.map(|d| d.sensor(s)),
                occ,
                &m.thresholds,
            ));
            if m.daylight.is_some() {
                g.en17037.push(compliance::en17037_sensor(e, daylight));
            }
            g.mean_lux
                .push(occ.iter().map(|&i| e[i] as f64).sum::<f64>() / occ.len() as f64);
            if first + s == m.temporal_sensor {
                g.temporal = Some(e.to_vec());
            }
        }
        Ok(())
    }

    /// Computes and writes the metrics, the honeybee folder's files and the
    /// report; returns the files written.
    pub(super) fn finish(
        self,
        plan: &Plan,
        states: &States,
        out: &mut super::publish::Results,
    ) -> Result<Vec<String>, ProjectError> {
        let mut written = Vec::new();
        if plan.honeybee {
            written.extend(super::honeybee::folder(plan, states, out)?);
        }
        let Some(m) = &plan.metrics else {
            return Ok(written);
        };
        let err = |g: &str, e: daylight_metrics::MetricsError| ProjectError::Config {
            path: plan.config_path.clone(),
            message: format!("metrics of grid {g}: {e}"),
        };
        let (occ, daylight) = self.steps.as_ref().expect("with [metrics]");
        let mut results = Vec::new();
        for (k, g) in self.grids.into_iter().enumerate() {
            let name = plan.grids[g.grid].name.clone();
            let areas = m.areas.get(k).cloned().flatten();
            let failing = match &states.operated[g.grid] {
                Some(b) => b.failing.clone(),
                None => Vec::new(),
            };
            if occ.is_empty() {
                return Err(err(
                    &name,
                    daylight_metrics::MetricsError::parameter("the schedule has no occupied hour"),
                ));
            }
            let n = g.sensors.len();
            let metrics =
                GridMetrics::from_sensors(g.sensors, occ.len(), areas.as_deref(), &m.thresholds)
                    .map_err(|e| err(&name, e))?;
            let en17037 = match &m.daylight {
                Some(_) if daylight.is_empty() => {
                    return Err(err(
                        &name,
                        daylight_metrics::MetricsError::parameter("no daylight hour"),
                    ))
                }
                Some(_) => Some(En17037::from_sensors(
                    &g.en17037,
                    areas.as_deref(),
                    daylight.len(),
                )),
                None => None,
            };
            results.push(GridResult {
                name,
                grid: g.grid,
                sensors: n,
                temporal: g.temporal,
                metrics,
                areas,
                en17037,
                failing,
                mean_lux: g.mean_lux,
            });
        }
        let leed = m.leed.then(|| {
            compliance::leed_option1(
                &results
                    .iter()
                    .map(|r| compliance::LeedGrid {
                        name: r.name.clone(),
                        area: r
                            .areas
                            .as_ref()
                            .map_or(r.sensors as f64, |a| a.iter().sum()),
                        sda: r.metrics.sda,
                        ase: r.metrics.ase,
                        failing_hours: r.failing.len(),
                    })
                    .collect::<Vec<_>>(),
            )
        });
        written.extend(write(plan, m, states, &results, leed.as_ref(), out)?);
        written.extend(super::report::write(
            plan,
            m,
            states,
            &results,
            leed.as_ref(),
            out,
        )?);
        Ok(written)
    }
}

/// Percent with two decimals.
fn pct(v: f64) -> String {
    format!("{:.2}", 100.0 * v)
}

/// The header of `metrics/summary.csv`.
const SUMMARY_HEADER: &str = "grid,sensors,area_m2,occupied_hours,da_pct,cda_pct,udi_below_pct,udi_within_pct,udi_above_pct,sda_pct,ase_pct,da_min_pct,da_max_pct,da_uniformity,lux_mean,lux_min,lux_max,lux_uniformity,failing_hours,en17037_level\n";

fn write(
    plan: &Plan,
    m: &MetricsPlan,
    states: &States,
    results: &[GridResult],
    leed: Option<&Leed>,
    out: &mut super::publish::Results,
) -> Result<Vec<String>, ProjectError> {
    let mut written = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), ProjectError> {
        super::run::write_atomic(&out.staged(name), bytes)?;
        written.push(out.published(name).display().to_string());
        Ok(())
    };
    let mut summary = String::from(SUMMARY_HEADER);
    let mut json_grids = Vec::new();
    for r in results {
        let g = &r.metrics;
        let n = r.sensors;
        // Without cell areas every sensor weighs the same and no area is
        // known: the column is left empty (null in JSON), not a count.
        let area: Option<f64> = r.areas.as_ref().map(|a| a.iter().sum());
        let area_text = area.map_or(String::new(), |a| format!("{a:.3}"));
        let da = Stats::of(g.sensors.iter().map(|s| s.da));
        let lx = Stats::of(r.mean_lux.iter().copied());
        let level = r
            .en17037
            .as_ref()
            .map_or(String::new(), |e| e.level.unwrap_or("none").to_string());
        summary += &format!(
            "{},{n},{area_text},{},{},{},{},{},{},{},{},{},{},{:.3},{:.1},{:.1},{:.1},{:.3},{},{level}\n",
            r.name,
            g.occupied_hours,
            pct(g.da),
            pct(g.cda),
            pct(g.udi_below),
            pct(g.udi_within),
            pct(g.udi_above),
            pct(g.sda),
            g.ase.map_or(String::new(), pct),
            pct(da.min),
            pct(da.max),
            da.uniformity,
            lx.mean,
            lx.min,
            lx.max,
            lx.uniformity,
            r.failing.len(),
        );
        // One line per sensor.
        // The area column only where cell areas are known (without, every
        // sensor weighs the same and has no area to print).
        let mut csv = format!(
            "sensor,x,y,z,{}da_pct,cda_pct,udi_below_pct,udi_within_pct,udi_above_pct,sda_pass,ase_hours,mean_lux\n",
            if r.areas.is_some() { "area_m2," } else { "" }
        );
        for (i, s) in g.sensors.iter().enumerate() {
            let o = match plan.grids[r.grid].senders[i] {
                daylight_trace::Sender::Sensor { origin, .. } => origin,
                _ => [0.0; 3],
            };
            csv += &format!(
                "{i},{},{},{},{}{},{},{},{},{},{},{},{:.1}\n",
                o[0],
                o[1],
                o[2],
                r.areas
                    .as_ref()
                    .map_or(String::new(), |a| format!("{},", a[i])),
                pct(s.da),
                pct(s.cda),
                pct(s.udi_below),
                pct(s.udi_within),
                pct(s.udi_above),
                u8::from(s.sda_pass),
                s.ase_hours.map_or(String::new(), |h| h.to_string()),
                r.mean_lux[i]
            );
        }
        put(&format!("metrics/{}.csv", r.name), csv.as_bytes())?;
        json_grids.push(serde_json::json!({
            "grid": r.name,
            "sensors": n,
            "area_m2": area,
            "occupied_hours": g.occupied_hours,
            "da": g.da, "cda": g.cda,
            "udi_below": g.udi_below, "udi_within": g.udi_within, "udi_above": g.udi_above,
            "sda": g.sda, "ase": g.ase,
            "da_stats": da, "lux_stats": lx,
            "failing_hours": r.failing.len(),
            "en17037": r.en17037,
        }));
    }
    put("metrics/summary.csv", summary.as_bytes())?;
    if let Some(d) = &m.daylight {
        // EN 17037's daylight hours as used: one 0/1 per time step.
        let t: String = (0..d.len())
            .map(|i| if d.is_occupied(i) { "1\n" } else { "0\n" })
            .collect();
        put("metrics/daylight_hours.csv", t.as_bytes())?;
    }
    let recs = &plan.weather.records;
    if m.blinds {
        let mut fail =
            String::from("grid,month,day,hour,sunlit_share_open_pct,sunlit_share_closed_pct\n");
        for r in results {
            if let Some(b) = &states.operated[r.grid] {
                for &h in &b.failing {
                    let w = &recs[h];
                    fail += &format!(
                        "{},{},{},{},{},{}\n",
                        r.name,
                        w.month,
                        w.day,
                        w.hour,
                        pct(b.share_open[h]),
                        pct(b.share_operated[h])
                    );
                }
            }
        }
        put("metrics/failing_hours.csv", fail.as_bytes())?;
        for (wi, w) in plan.windows.iter().enumerate() {
            let mut t = String::new();
            for &s in &states.schedule[wi] {
                t += &w.states[s].name;
                t.push('\n');
            }
            put(
                &format!("metrics/{}.states.csv", w.window.name()),
                t.as_bytes(),
            )?;
        }
    }
    let json = serde_json::json!({
        "thresholds": {
            "da_lux": m.thresholds.da, "udi_lux": [m.thresholds.udi_low, m.thresholds.udi_high],
            "sda_fraction": m.thresholds.sda_fraction, "ase_lux": m.thresholds.ase_lux,
            "ase_hours": m.thresholds.ase_hours,
        },
        "occupied_hours": m.occupancy.occupied_hours(),
        "blinds": if m.blinds { "lm83" } else { "scheduled" },
        "notes": m.notes,
        "grids": json_grids,
        "leed_option1": leed,
    });
    let text = serde_json::to_string_pretty(&json).expect("plain data serialises");
    put("metrics/summary.json", text.as_bytes())?;
    Ok(written)
}
