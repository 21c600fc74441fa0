//! Plan stage: the sensor grids and views, read into senders (one per
//! sensor or pixel), with the bytes that enter their cache keys.

use std::path::Path;

use daylight_scene::sensors::read_pts;
use daylight_scene::view::View;
use daylight_sky::weather::Weather;
use daylight_trace::{Sender, TraceParams};

use super::super::{Project, ProjectError};
use super::{read_bytes, Grid, GridKind};

/// A grid and what identifies its senders in cache keys.
pub(super) struct ReadGrid {
    /// The grid.
    pub grid: Grid,
    /// The sensor file's bytes, or the view file's and the resolution.
    pub key_bytes: Vec<u8>,
}

/// The sensor grids, then the views; at least one of them.
pub(super) fn read_grids(
    p: &Project,
    weather: &Weather,
    params: TraceParams,
) -> Result<Vec<ReadGrid>, ProjectError> {
    let c = &p.config;
    let mut grids = Vec::new();
    for (i, g) in c.sensors.iter().enumerate() {
        let path = p.existing(&format!("sensors[{i}].file"), &g.file)?;
        let sensors = read_pts(&path)?;
        if sensors.is_empty() {
            return Err(ProjectError::Config {
                path: path.clone(),
                message: format!("sensors[{i}].file = {:?}: no sensor in the file", g.file),
            });
        }
        let senders = sensors
            .iter()
            .map(|s| Sender::Sensor {
                origin: s.pos,
                normal: s.dir,
            })
            .collect();
        grids.push(ReadGrid {
            grid: Grid {
                name: g.name.clone(),
                kind: GridKind::Sensors,
                senders,
                params,
            },
            key_bytes: read_bytes(&path)?,
        });
    }
    for (i, v) in c.views.iter().enumerate() {
        let path = p.existing(&format!("views[{i}].file"), &v.file)?;
        let view = View::from_file(&path)?;
        let setup = view.setup()?;
        // Checked in range by the validation stage.
        let [x, y] = v.resolution;
        let mut hours = Vec::new();
        for (j, h) in v.hours.iter().enumerate() {
            hours.push(record_of(weather, h).ok_or_else(|| ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "views[{i}].hours[{j}] = {h:?}: no such time step in {} (expected \"month/day hour\", e.g. \"6/21 12\")",
                    c.site.weather
                ),
            })?);
        }
        let senders = crate::matrices::pixel_senders(&setup, x, y);
        let samples = v.samples.unwrap_or((params.samples / 256).max(4));
        grids.push(ReadGrid {
            grid: Grid {
                name: v.name.clone(),
                kind: GridKind::View {
                    xres: x,
                    yres: y,
                    hours,
                    format: v.format,
                    view_args: view_args(&path)?,
                },
                senders,
                params: TraceParams { samples, ..params },
            },
            key_bytes: format!("{:?} {x}x{y}", read_bytes(&path)?).into_bytes(),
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

/// The weather record of "month/day hour".
fn record_of(weather: &Weather, text: &str) -> Option<usize> {
    let (md, h) = text.trim().split_once(' ')?;
    let (m, d) = md.split_once('/')?;
    let (m, d, h): (u32, u32, f64) = (m.parse().ok()?, d.parse().ok()?, h.trim().parse().ok()?);
    weather
        .records
        .iter()
        .position(|r| r.month == m && r.day == d && r.hour.floor() == h.floor())
}
