//! Plan stage zero: every configuration value checked before anything is
//! read, traced or written: ranges, finiteness, sizes that would not fit.
//! An error names the key and the value as the file has them.

use super::super::config::{Config, SensorGrid};
use super::super::{Project, ProjectError};

/// The largest Reinhart subdivision accepted (MF:n, 144 n^2 + 1 sky
/// patches); the memory check below refuses most large ones first.
pub(super) const MAX_SUBDIVISION: usize = 100;
/// The largest image side accepted, in pixels.
pub(super) const MAX_IMAGE_SIDE: usize = 16384;
/// The largest image accepted, in pixels (4096 x 4096).
pub(super) const MAX_IMAGE_PIXELS: usize = 4096 * 4096;
/// The most diffuse bounces accepted (-ab).
const MAX_BOUNCES: u32 = 1000;

/// A `[[sensors]]` grid's source: a file, or `from` with its spacing,
/// height and margin (lengths in `unit`, the scene's).
fn check_sensor_source(
    i: usize,
    g: &SensorGrid,
    unit: &str,
    bad: &dyn Fn(String, String) -> ProjectError,
) -> Result<(), ProjectError> {
    let Some(from) = &g.from else {
        if g.file.is_none() {
            return Err(bad(
                format!("sensors[{i}]"),
                "give a sensor file (file = \"x.pts\") or a floor to lay a grid over (from = \"<polygon or material>\", spacing, height)".into(),
            ));
        }
        if g.name.is_none() {
            return Err(bad(
                format!("sensors[{i}]"),
                "a grid from a file needs a name (name = \"...\")".into(),
            ));
        }
        for (key, set) in [
            ("spacing", g.spacing.is_some()),
            ("height", g.height.is_some()),
            ("margin", g.margin != 0.0),
        ] {
            if set {
                return Err(bad(
                    format!("sensors[{i}].{key}"),
                    "only a generated grid (from = ...) has one; a sensor file's points are used as written".into(),
                ));
            }
        }
        return Ok(());
    };
    if g.file.is_some() {
        return Err(bad(
            format!("sensors[{i}].file"),
            format!("give either file or from = {from:?}, not both"),
        ));
    }
    if from.is_empty() {
        return Err(bad(
            format!("sensors[{i}].from = \"\""),
            "expected the name of a polygon or of its material".into(),
        ));
    }
    if g.area.is_some() || g.areas.is_some() {
        return Err(bad(
            format!("sensors[{i}].{}", if g.area.is_some() { "area" } else { "areas" }),
            "a generated grid's cell areas are its spacing squared (written beside its points): give neither area nor areas".into(),
        ));
    }
    match g.spacing {
        None => {
            return Err(bad(
                format!("sensors[{i}].spacing"),
                format!("a grid from {from:?} needs a spacing (in {unit}, scene.units)"),
            ))
        }
        Some(s) if !(s.is_finite() && s > 0.0) => {
            return Err(bad(
                format!("sensors[{i}].spacing = {s}"),
                format!("expected a finite length above 0 (in {unit}, scene.units)"),
            ))
        }
        Some(_) => {}
    }
    match g.height {
        None => {
            return Err(bad(
                format!("sensors[{i}].height"),
                format!(
                    "a grid from {from:?} needs a height above the floor (in {unit}, scene.units)"
                ),
            ))
        }
        Some(h) if !(h.is_finite() && h >= 0.0) => {
            return Err(bad(
                format!("sensors[{i}].height = {h}"),
                format!(
                "expected a finite height of 0 or more above the floor (in {unit}, scene.units)"
            ),
            ))
        }
        Some(_) => {}
    }
    if !(g.margin.is_finite() && g.margin >= 0.0) {
        return Err(bad(
            format!("sensors[{i}].margin = {}", g.margin),
            format!("expected a finite distance of 0 or more from the floor's edges (in {unit}, scene.units)"),
        ));
    }
    Ok(())
}

/// Checks every value of `p`'s configuration that has a range.
pub(super) fn check(p: &Project) -> Result<(), ProjectError> {
    let c: &Config = &p.config;
    let bad = |key: String, message: String| ProjectError::Config {
        path: p.path.clone(),
        message: format!("{key}: {message}"),
    };
    for (i, &g) in c.site.ground_reflectance.iter().enumerate() {
        if !g.is_finite() || !(0.0..=1.0).contains(&g) {
            return Err(bad(
                format!("site.ground_reflectance[{i}] = {g}"),
                "expected a reflectance from 0 to 1".into(),
            ));
        }
    }
    let r = c.site.rotation;
    if !r.is_finite() || r.abs() > 360.0 {
        return Err(bad(
            format!("site.rotation = {r}"),
            "expected degrees from -360 to 360".into(),
        ));
    }
    let sim = &c.simulation;
    if let Some(b) = sim.bounces {
        if b == 0 || b > MAX_BOUNCES {
            return Err(bad(
                format!("simulation.bounces = {b}"),
                format!("expected 1 to {MAX_BOUNCES} diffuse bounces (-ab)"),
            ));
        }
    }
    if sim.samples == Some(0) {
        return Err(bad(
            "simulation.samples = 0".into(),
            "expected at least 1 path per sensor (-ad)".into(),
        ));
    }
    if let Some(w) = sim.weight_limit {
        if !w.is_finite() || !(0.0..1.0).contains(&w) {
            return Err(bad(
                format!("simulation.weight_limit = {w}"),
                "expected a weight from 0 (no roulette) to below 1 (-lw)".into(),
            ));
        }
    }
    if let Some(m) = sim.sky_subdivision {
        if m == 0 || m > MAX_SUBDIVISION {
            return Err(bad(
                format!("simulation.sky_subdivision = {m}"),
                format!("expected a Reinhart subdivision MF:1 to MF:{MAX_SUBDIVISION}"),
            ));
        }
    }
    if let Some(gb) = sim.max_memory_gb {
        if !gb.is_finite() || gb <= 0.0 {
            return Err(bad(
                format!("simulation.max_memory_gb = {gb}"),
                "expected a positive number of GB".into(),
            ));
        }
    }
    if sim.view_chunk_hours == Some(0) || sim.view_band_pixels == Some(0) {
        return Err(bad(
            format!(
                "simulation.{} = 0",
                if sim.view_chunk_hours == Some(0) {
                    "view_chunk_hours"
                } else {
                    "view_band_pixels"
                }
            ),
            "expected at least 1".into(),
        ));
    }
    if sim.block_sensors == Some(0) {
        return Err(bad(
            "simulation.block_sensors = 0".into(),
            "expected at least 1 sensor per block".into(),
        ));
    }
    for (i, v) in c.views.iter().enumerate() {
        let [x, y] = v.resolution;
        let pixels = x.checked_mul(y);
        if x == 0
            || y == 0
            || x > MAX_IMAGE_SIDE
            || y > MAX_IMAGE_SIDE
            || pixels.is_none_or(|n| n > MAX_IMAGE_PIXELS)
        {
            return Err(bad(
                format!("views[{i}].resolution = [{x}, {y}]"),
                format!(
                    "expected 1 to {MAX_IMAGE_SIDE} pixels each way and at most {MAX_IMAGE_PIXELS} in all"
                ),
            ));
        }
        if v.samples == Some(0) {
            return Err(bad(
                format!("views[{i}].samples = 0"),
                "expected at least 1 path per pixel".into(),
            ));
        }
    }
    for (i, g) in c.sensors.iter().enumerate() {
        check_sensor_source(i, g, c.scene.units.name(), &bad)?;
        if let Some(a) = g.area {
            if !a.is_finite() || a <= 0.0 {
                return Err(bad(
                    format!("sensors[{i}].area = {a}"),
                    "expected a cell area above 0 (m2)".into(),
                ));
            }
        }
        if g.area.is_some() && g.areas.is_some() {
            return Err(bad(
                format!("sensors[{i}].areas"),
                "give either area (one for all) or areas (a file), not both".into(),
            ));
        }
    }
    if let Some(m) = &c.metrics {
        check_metrics(m, c, &bad)?;
    }
    Ok(())
}

/// The `[metrics]` table's ranges, and what it needs from the rest.
fn check_metrics(
    m: &super::super::config::Metrics,
    c: &Config,
    bad: &dyn Fn(String, String) -> ProjectError,
) -> Result<(), ProjectError> {
    let [start, end] = m.occupancy;
    if start >= end || end > 24 {
        return Err(bad(
            format!("metrics.occupancy = [{start}, {end}]"),
            "expected clock hours [start, end) with 0 <= start < end <= 24".into(),
        ));
    }
    let lux = |key: &str, v: f64| -> Result<(), ProjectError> {
        if v.is_finite() && v > 0.0 && v < 1e6 {
            Ok(())
        } else {
            Err(bad(
                format!("metrics.{key} = {v}"),
                "expected an illuminance above 0 and below 1e6 lux".into(),
            ))
        }
    };
    lux("da", m.da)?;
    lux("ase_lux", m.ase_lux)?;
    let [lo, hi] = m.udi;
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo < hi) {
        return Err(bad(
            format!("metrics.udi = [{lo}, {hi}]"),
            "expected lux bounds with 0 <= lower < upper".into(),
        ));
    }
    let f = m.sda_fraction;
    if !(f > 0.0 && f <= 1.0) {
        return Err(bad(
            format!("metrics.sda_fraction = {f}"),
            "expected a fraction of the occupied hours above 0, at most 1".into(),
        ));
    }
    if m.ase_hours >= 8784 {
        return Err(bad(
            format!("metrics.ase_hours = {}", m.ase_hours),
            "expected fewer hours than a year has".into(),
        ));
    }
    if m.blinds == super::super::config::BlindsMode::Lm83 {
        if !c.output.direct_sun {
            return Err(bad(
                "metrics.blinds = \"lm83\"".into(),
                "LM-83's blinds are operated from the direct sun alone: set output.direct_sun = true (five-phase)".into(),
            ));
        }
        if c.windows.iter().all(|w| w.states.len() < 2) {
            return Err(bad(
                "metrics.blinds = \"lm83\"".into(),
                "no window group has two states to operate: give one states = [{ name = \"open\", bsdf = ... }, { name = \"closed\", bsdf = ... }]".into(),
            ));
        }
        if let Some(i) = c.windows.iter().position(|w| w.schedule.is_some()) {
            return Err(bad(
                format!("windows[{i}].schedule"),
                "metrics.blinds = \"lm83\" computes the windows' schedule: remove it".into(),
            ));
        }
    }
    if m.leed && !c.output.direct_sun {
        return Err(bad(
            "metrics.leed = true".into(),
            "LEED Option 1 reports ASE from the direct sun alone: set output.direct_sun = true (five-phase)".into(),
        ));
    }
    if c.sensors.is_empty() {
        return Err(bad(
            "metrics".into(),
            "the metrics are computed on sensor grids: add a [[sensors]] grid".into(),
        ));
    }
    Ok(())
}
