//! Plan stage: the sensor grids and views, read into senders (one per
//! sensor or pixel), with the bytes that enter their cache keys.

use std::path::Path;

use daylight_scene::grid::{self, GridSpec};
use daylight_scene::sensors::{format_pts, read_pts, Sensor};
use daylight_scene::view::View;
use daylight_scene::Scene;
use daylight_sky::weather::Weather;
use daylight_trace::{Sender, TraceParams};

use super::super::config::SensorGrid;
use super::super::{Project, ProjectError};
use super::{read_bytes, Grid, GridKind};

/// A grid and what identifies its senders in cache keys.
pub(super) struct ReadGrid {
    /// The grid.
    pub grid: Grid,
    /// The sensor file's bytes, or the view file's and the resolution.
    pub key_bytes: Vec<u8>,
    /// A grid generated from the scene's floor (`[[sensors]] from`).
    pub generated: Option<GeneratedGrid>,
}

/// A sensor grid generated over floor polygons: what the run writes to
/// the results folder as `<grid>.pts` and `<grid>.areas`, and its cell
/// areas for the metrics.
#[derive(Clone, Debug)]
pub struct GeneratedGrid {
    /// The points as `.pts` text (scene units).
    pub pts: String,
    /// Each point's cell area in m2 (`spacing²` converted from the
    /// scene's units).
    pub areas: Vec<f64>,
}

impl GeneratedGrid {
    /// The areas as the text of a `[[sensors]] areas` file: one m2 value
    /// a line, after a `#` comment naming the unit.
    pub fn areas_text(&self) -> String {
        let mut s = String::from("# cell area of each sensor, m2, in the .pts order\n");
        for a in &self.areas {
            s.push_str(&format!("{a}\n"));
        }
        s
    }
}

/// The grid of `[[sensors]]` number `i`, laid over every polygon that
/// `from` names, in scene order.
fn generate(
    p: &Project,
    scene: &Scene,
    i: usize,
    g: &SensorGrid,
    from: &str,
) -> Result<(Vec<Sensor>, GeneratedGrid), ProjectError> {
    let bad = |message: String| ProjectError::Config {
        path: p.path.clone(),
        message,
    };
    let polygons = grid::matching_polygons(scene, from);
    if polygons.is_empty() {
        let near = grid::nearest_polygon_names(scene, from, 3);
        return Err(bad(format!(
            "sensors[{i}].from = {from:?}: no polygon of the scene has that name or material{}",
            if near.is_empty() {
                " (the scene has no polygon)".to_string()
            } else {
                format!("; the nearest names are {}", near.join(", "))
            }
        )));
    }
    // Checked finite and in range by the validation stage.
    let spec = GridSpec {
        spacing: g.spacing.unwrap_or_default(),
        height: g.height.unwrap_or_default(),
        margin: g.margin,
    };
    let mut sensors = Vec::new();
    for poly in &polygons {
        let v: Vec<[f64; 3]> = poly.vertices().collect();
        let pts = grid::grid_on_polygon(&v, &spec).map_err(|e| {
            bad(format!(
                "sensors[{i}].from = {from:?}: polygon {} ({}): {e}",
                poly.name, poly.location
            ))
        })?;
        sensors.extend(pts);
    }
    let unit = p.config.scene.units;
    if sensors.is_empty() {
        return Err(bad(format!(
            "sensors[{i}].margin = {}: no point of the {} {} grid over {from:?} ({} polygon{}) is \
             that far inside; lower the margin or the spacing",
            g.margin,
            spec.spacing,
            unit.name(),
            polygons.len(),
            if polygons.len() == 1 { "" } else { "s" }
        )));
    }
    let area = spec.cell_area() * unit.square_metres();
    let generated = GeneratedGrid {
        pts: format_pts(&sensors),
        areas: vec![area; sensors.len()],
    };
    Ok((sensors, generated))
}

/// The sensor grids, then the views; at least one of them.
pub(super) fn read_grids(
    p: &Project,
    scene: &Scene,
    weather: &Weather,
    params: TraceParams,
) -> Result<Vec<ReadGrid>, ProjectError> {
    let c = &p.config;
    let mut grids = Vec::new();
    let occupied_flags = occupied_hours(p, weather)?;
    let occupied = |j: usize| occupied_flags.get(j).copied().unwrap_or(false);
    for (i, g) in c.sensors.iter().enumerate() {
        let (sensors, key_bytes, generated) = match (&g.file, &g.from) {
            (Some(file), _) => {
                let path = p.existing(&format!("sensors[{i}].file"), file)?;
                let sensors = read_pts(&path)?;
                if sensors.is_empty() {
                    return Err(ProjectError::Config {
                        path: path.clone(),
                        message: format!("sensors[{i}].file = {file:?}: no sensor in the file"),
                    });
                }
                (sensors, read_bytes(&path)?, None)
            }
            (None, Some(from)) => {
                let (sensors, generated) = generate(p, scene, i, g, from)?;
                let key = format!("from {:?}\n{}", from, generated.pts).into_bytes();
                (sensors, key, Some(generated))
            }
            // The validation stage refuses a grid with neither.
            (None, None) => unreachable!("sensors[{i}] has neither file nor from"),
        };
        let senders = sensors
            .iter()
            .map(|s| Sender::Sensor {
                origin: s.pos,
                normal: s.dir,
            })
            .collect();
        grids.push(ReadGrid {
            grid: Grid {
                name: g.name().to_string(),
                kind: GridKind::Sensors,
                senders,
                params,
            },
            key_bytes,
            generated,
        });
    }
    for (i, v) in c.views.iter().enumerate() {
        let path = p.existing(&format!("views[{i}].file"), &v.file)?;
        let view = View::from_file(&path)?;
        let setup = view.setup()?;
        // Checked in range by the validation stage.
        let [x, y] = v.resolution;
        let specs = v.hours.specs();
        let hours = super::hours::records(weather, &specs, &occupied).map_err(|(j, why)| {
            let at = match &v.hours {
                super::super::config::Hours::Many(_) => format!("views[{i}].hours[{j}]"),
                _ => format!("views[{i}].hours"),
            };
            ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "{at} = {:?}: {why} in {}; expected {}",
                    specs[j],
                    c.site.weather,
                    super::hours::FORMS
                ),
            }
        })?;
        // Pixel centres: with jitter, the tracing units make each pixel's
        // strata from its index (run.rs).
        let senders = crate::matrices::pixel_senders(&setup, x, y);
        let samples = v.samples.unwrap_or((params.samples / 256).max(4));
        grids.push(ReadGrid {
            grid: Grid {
                name: v.name.clone(),
                kind: GridKind::View {
                    xres: x,
                    yres: y,
                    hours,
                    images: v.images,
                    format: v.format,
                    view_args: view_args(&path)?,
                    view: Box::new(view.clone()),
                    jitter: v.jitter,
                },
                senders,
                params: TraceParams { samples, ..params },
            },
            // Jitter makes other rows: its own keys (pixel centres keep
            // the keys they always had).
            key_bytes: if v.jitter > 0.0 {
                format!("{:?} {x}x{y} jitter {}", read_bytes(&path)?, v.jitter)
            } else {
                format!("{:?} {x}x{y}", read_bytes(&path)?)
            }
            .into_bytes(),
            generated: None,
        });
    }
    for (i, r) in c.view_rays.iter().enumerate() {
        let key = format!("view_rays[{i}].file");
        let path = p.existing(&key, &r.file)?;
        let specs = r.hours.specs();
        let hours = super::hours::records(weather, &specs, &occupied).map_err(|(j, why)| {
            ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "view_rays[{i}].hours = {:?}: {why} in {}; expected {}",
                    specs[j],
                    c.site.weather,
                    super::hours::FORMS
                ),
            }
        })?;
        let senders = read_view_rays(&path)?;
        let bad = |what: &str, why: &str| ProjectError::Config {
            path: p.path.clone(),
            message: format!("view_rays[{i}].{what}: {why}"),
        };
        let up = r.up;
        if up.iter().map(|v| v * v).sum::<f64>() == 0.0 || !up.iter().all(|v| v.is_finite()) {
            return Err(bad(
                &format!("up = {up:?}"),
                "expected a non-zero direction",
            ));
        }
        if !(r.threshold.is_finite() && r.threshold > 0.0) {
            return Err(bad(
                &format!("threshold = {}", r.threshold),
                "expected a luminance above 0 cd/m2",
            ));
        }
        if !(0.0..=1.0).contains(&r.autonomy_target) {
            return Err(bad(
                &format!("autonomy_target = {}", r.autonomy_target),
                "expected a fraction from 0 to 1",
            ));
        }
        grids.push(ReadGrid {
            grid: Grid {
                name: r.name.clone(),
                kind: GridKind::ViewRays {
                    hours,
                    up,
                    threshold: r.threshold,
                    autonomy_target: r.autonomy_target,
                    occupied: occupied_flags.clone(),
                },
                senders,
                params,
            },
            key_bytes: read_bytes(&path)?,
            generated: None,
        });
    }
    if grids.is_empty() {
        return Err(ProjectError::Config {
            path: p.path.clone(),
            message: "no [[sensors]] grid and no [[views]]: nothing to compute".into(),
        });
    }
    Ok(grids)
}

/// The view options of a .vf file, for an image header's VIEW= line.
fn view_args(path: &Path) -> Result<String, ProjectError> {
    Ok(crate::images::view_args(&String::from_utf8_lossy(
        &read_bytes(path)?,
    )))
}

/// Whether each weather record is occupied, for `hours = "occupied"`:
/// `[metrics]`' occupancy (its file, or its clock hours), else 8:00 to
/// 18:00.
fn occupied_hours(p: &Project, weather: &Weather) -> Result<Vec<bool>, ProjectError> {
    let m = p.config.metrics.as_ref();
    if let Some(f) = m.and_then(|m| m.occupancy_file.as_ref()) {
        let s = super::super::metrics::schedule_file(
            p,
            "metrics.occupancy_file",
            f,
            weather.records.len(),
        )?;
        return Ok((0..weather.records.len())
            .map(|j| s.is_occupied(j))
            .collect());
    }
    let [a, b] = m.map_or([8, 18], |m| m.occupancy);
    Ok(weather
        .records
        .iter()
        .map(|r| {
            let h = r.hour.floor() as u32;
            a <= h && h < b
        })
        .collect())
}

/// The positions and view directions of a view-ray file: `x y z dx dy
/// dz` a line (blank lines and `#` comments skipped), each direction of
/// unit length (within 1e-3: a file written with a few digits), as a
/// sensor facing the view direction (its illuminance is the eye's).
fn read_view_rays(path: &Path) -> Result<Vec<Sender>, ProjectError> {
    let text = String::from_utf8_lossy(&read_bytes(path)?).into_owned();
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let t = line.split('#').next().unwrap_or("").trim();
        if t.is_empty() {
            continue;
        }
        let bad = |why: String| ProjectError::Config {
            path: path.to_path_buf(),
            message: format!("line {}: {t:?}: {why}", n + 1),
        };
        let v: Vec<f64> = t
            .split_whitespace()
            .map(|w| w.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad("expected six numbers, x y z dx dy dz".into()))?;
        if v.len() != 6 || !v.iter().all(|x| x.is_finite()) {
            return Err(bad("expected six finite numbers, x y z dx dy dz".into()));
        }
        let len = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5]).sqrt();
        if len == 0.0 {
            return Err(bad("the view direction is zero".into()));
        }
        if (len - 1.0).abs() > 1e-3 {
            return Err(bad(format!(
                "the view direction has length {len:.6}, expected a unit vector"
            )));
        }
        out.push(Sender::Sensor {
            origin: [v[0], v[1], v[2]],
            normal: [v[3] / len, v[4] / len, v[5] / len],
        });
    }
    if out.is_empty() {
        return Err(ProjectError::Config {
            path: path.to_path_buf(),
            message: "no view ray in the file".into(),
        });
    }
    Ok(out)
}
