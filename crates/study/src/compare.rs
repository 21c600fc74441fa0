//! The errors of one rung's results against the reference's.
//!
//! Definitions (stated once here; the tables print them in percent or
//! percentage points):
//! - `rmse_rel`: the root mean square of `E - E_ref` over every sensor and
//!   every daylight step (a step where some reference sensor is above 0),
//!   divided by the mean of `E_ref` over the same sensor-steps. Night steps
//!   are left out because they are zero in both and would only dilute both
//!   the numerator and the mean.
//! - `max_annual_rel`: the largest relative error of one sensor's annual
//!   sum of illuminance, `|sum E - sum E_ref| / sum E_ref`, over the
//!   sensors whose reference sum is above 0.
//! - `da_pp`, `da_max_pp`, `sda_pp`: absolute differences of the grid's
//!   mean DA (300 lux), of the worst sensor's DA and of sDA, in percentage
//!   points, over the default office schedule (8:00 to 18:00) and the
//!   default thresholds of `daylight_metrics::illuminance`.
//! - `ase_pp`: absolute difference of ASE (1000 lux from the direct sun
//!   alone for more than 250 occupied hours), in percentage points, from
//!   the five-phase direct-sun output (`<grid>.direct.ill.mtx`); `None`
//!   (n/a) for methods without one.
//! - `dgp_rmse`, `dgp_max`: root mean square and largest absolute
//!   difference of DGP over the study's view hours, each picture
//!   evaluated as evalglare does (`daylight_metrics::glare`); `None` when
//!   the scene has no view.
//!
//! Annual illuminance does not depend on the sky subdivision's layout, so
//! rungs at any MF compare with one reference.

use daylight_metrics::illuminance::{grid_metrics, Annual, Thresholds};
use daylight_metrics::schedule::Schedule;

use crate::StudyError;

/// A run's results: annual illuminance per sensor grid and DGP per view.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    /// `(grid name, sensors x steps lux)`, in config order.
    pub grids: Vec<(String, Annual)>,
    /// The direct sun alone per grid (five-phase), in the same order.
    pub direct: Vec<Option<Annual>>,
    /// `(view name, DGP per study hour)`, in config order.
    pub dgp: Vec<(String, Vec<f64>)>,
}

/// The errors of one rung (see the module doc for the definitions).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Errors {
    /// Relative RMSE of hourly illuminance (fraction).
    pub rmse_rel: f64,
    /// Largest relative error of a sensor's annual illuminance (fraction).
    pub max_annual_rel: f64,
    /// Error of the grid's mean DA (percentage points).
    pub da_pp: f64,
    /// Largest error of one sensor's DA (percentage points).
    pub da_max_pp: f64,
    /// Error of sDA (percentage points).
    pub sda_pp: f64,
    /// Error of ASE (percentage points); `None`: no direct-sun output.
    pub ase_pp: Option<f64>,
    /// RMSE of hourly DGP; `None`: no view.
    pub dgp_rmse: Option<f64>,
    /// Largest error of hourly DGP; `None`: no view.
    pub dgp_max: Option<f64>,
}

/// The errors of `run` against `reference` (same grids, sensors, steps
/// and views).
pub fn compare(run: &Outputs, reference: &Outputs) -> Result<Errors, StudyError> {
    if run.grids.len() != reference.grids.len() || run.dgp.len() != reference.dgp.len() {
        return Err(StudyError::Mismatch(format!(
            "{} grids and {} views against the reference's {} and {}",
            run.grids.len(),
            run.dgp.len(),
            reference.grids.len(),
            reference.dgp.len()
        )));
    }
    let (mut sq, mut sum_ref, mut n) = (0.0f64, 0.0f64, 0usize);
    let mut max_annual = 0.0f64;
    let (mut da_pp, mut da_max_pp, mut sda_pp) = (0.0f64, 0.0f64, 0.0f64);
    let mut ase_pp: Option<f64> = None;
    for (gi, ((name, e), (_, r))) in run.grids.iter().zip(&reference.grids).enumerate() {
        if e.sensors() != r.sensors() || e.steps() != r.steps() {
            return Err(StudyError::Mismatch(format!(
                "grid {name}: {} sensors x {} steps against the reference's {} x {}",
                e.sensors(),
                e.steps(),
                r.sensors(),
                r.steps()
            )));
        }
        let day: Vec<bool> = (0..r.steps())
            .map(|t| (0..r.sensors()).any(|s| r.sensor(s)[t] > 0.0))
            .collect();
        for s in 0..r.sensors() {
            let (es, rs) = (e.sensor(s), r.sensor(s));
            let (mut ae, mut ar) = (0.0f64, 0.0f64);
            for t in 0..r.steps() {
                ae += f64::from(es[t]);
                ar += f64::from(rs[t]);
                if day[t] {
                    let d = f64::from(es[t]) - f64::from(rs[t]);
                    sq += d * d;
                    sum_ref += f64::from(rs[t]);
                    n += 1;
                }
            }
            if ar > 0.0 {
                max_annual = max_annual.max((ae - ar).abs() / ar);
            }
        }
        let schedule = Schedule::office(r.steps());
        let t = Thresholds::default();
        let (de, dr) = (
            run.direct.get(gi).and_then(Option::as_ref),
            reference.direct.get(gi).and_then(Option::as_ref),
        );
        let both = de.is_some() && dr.is_some();
        let me = grid_metrics(e, de.filter(|_| both), &schedule, &t)?;
        let mr = grid_metrics(r, dr.filter(|_| both), &schedule, &t)?;
        if let (Some(a), Some(b)) = (me.ase, mr.ase) {
            let d = 100.0 * (a - b).abs();
            ase_pp = Some(ase_pp.map_or(d, |x: f64| x.max(d)));
        }
        da_pp = da_pp.max(100.0 * (me.da - mr.da).abs());
        sda_pp = sda_pp.max(100.0 * (me.sda - mr.sda).abs());
        for (a, b) in me.sensors.iter().zip(&mr.sensors) {
            da_max_pp = da_max_pp.max(100.0 * (a.da - b.da).abs());
        }
    }
    let rmse_rel = if n > 0 && sum_ref > 0.0 {
        (sq / n as f64).sqrt() / (sum_ref / n as f64)
    } else {
        0.0
    };
    let (mut dsq, mut dn, mut dmax) = (0.0f64, 0usize, 0.0f64);
    for ((name, a), (_, b)) in run.dgp.iter().zip(&reference.dgp) {
        if a.len() != b.len() {
            return Err(StudyError::Mismatch(format!(
                "view {name}: {} hours against the reference's {}",
                a.len(),
                b.len()
            )));
        }
        for (x, y) in a.iter().zip(b) {
            dsq += (x - y) * (x - y);
            dmax = dmax.max((x - y).abs());
            dn += 1;
        }
    }
    let views = !run.dgp.is_empty();
    Ok(Errors {
        rmse_rel,
        max_annual_rel: max_annual,
        da_pp,
        da_max_pp,
        sda_pp,
        ase_pp,
        dgp_rmse: views.then(|| (dsq / dn.max(1) as f64).sqrt()),
        dgp_max: views.then_some(dmax),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two sensors over 12 hourly steps (8:00 onwards occupied), light at
    /// steps 9 and 10 only.
    fn outputs(s0: [f32; 2], s1: [f32; 2], dgp: Vec<f64>) -> Outputs {
        let mut v = vec![0.0f32; 24];
        v[9] = s0[0];
        v[10] = s0[1];
        v[12 + 9] = s1[0];
        v[12 + 10] = s1[1];
        Outputs {
            grids: vec![("g".into(), Annual::from_sensor_major(2, 12, v).unwrap())],
            direct: vec![None],
            dgp: vec![("v".into(), dgp)],
        }
    }

    #[test]
    fn identical_outputs_have_zero_error() {
        let a = outputs([100.0, 500.0], [200.0, 50.0], vec![0.2, 0.3]);
        let e = compare(&a, &a).unwrap();
        assert_eq!(e.rmse_rel, 0.0);
        assert_eq!(e.max_annual_rel, 0.0);
        assert_eq!((e.da_pp, e.da_max_pp, e.sda_pp), (0.0, 0.0, 0.0));
        assert_eq!(e.dgp_rmse, Some(0.0));
        assert_eq!(e.ase_pp, None);
    }

    #[test]
    fn errors_by_hand() {
        let r = outputs([100.0, 300.0], [100.0, 300.0], vec![0.2, 0.3]);
        let e = outputs([110.0, 300.0], [90.0, 290.0], vec![0.25, 0.3]);
        let err = compare(&e, &r).unwrap();
        // Daylight steps 9 and 10: RMSE = sqrt((100 + 0 + 100 + 100) / 4),
        // mean 200.
        assert!((err.rmse_rel - 75f64.sqrt() / 200.0).abs() < 1e-12);
        // Sensor 0: 410 against 400; sensor 1: 380 against 400.
        assert!((err.max_annual_rel - 0.05).abs() < 1e-12);
        // Of 4 occupied steps (8 to 11), sensor 1 reaches 300 lux in one
        // for the reference and in none here: 25 points for it, 12.5 for
        // the mean.
        assert!((err.da_max_pp - 25.0).abs() < 1e-9);
        assert!((err.da_pp - 12.5).abs() < 1e-9);
        assert_eq!(err.sda_pp, 0.0);
        assert!((err.dgp_max.unwrap() - 0.05).abs() < 1e-12);
        assert!((err.dgp_rmse.unwrap() - (0.05f64 * 0.05 / 2.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn different_shapes_are_refused() {
        let a = outputs([1.0, 1.0], [1.0, 1.0], vec![0.2]);
        let b = outputs([1.0, 1.0], [1.0, 1.0], vec![0.2, 0.3]);
        assert!(compare(&a, &b).is_err());
    }
}
