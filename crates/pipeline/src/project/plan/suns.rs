//! Plan stage (five-phase): the suns traced, those MF:6 positions that
//! occur in the weather and face at least one window; a sun behind every
//! window is culled.

use std::collections::BTreeSet;

use daylight_sky::weather::Weather;
use daylight_sky::{sun_compact, ReinhartSky, SkyOptions, SunEntry};
use daylight_trace::SUN_DIAMETER_DEG;

use super::super::ProjectError;
use super::{PlanWindow, SUN_SUBDIVISION};

/// The suns of a five-phase run.
pub(super) struct Suns {
    /// The MF:6 patch of each sun traced.
    pub suns: Vec<usize>,
    /// Each hour's sun.
    pub hours: Vec<SunEntry>,
    /// How many occur, face a window, and were culled, for people.
    pub note: String,
}

/// The suns that occur in `weather` and face one of `windows`.
pub(super) fn facing_suns(
    weather: &Weather,
    sky: &SkyOptions,
    windows: &[PlanWindow],
) -> Result<Suns, ProjectError> {
    let sun_opts = SkyOptions {
        subdivision: SUN_SUBDIVISION,
        ..sky.clone()
    }
    .five_phase(SUN_DIAMETER_DEG)?;
    let hours = sun_compact(weather, &sun_opts)?;
    let occurring: BTreeSet<usize> = hours
        .iter()
        .filter(|e| e.rgb.iter().any(|&v| v > 0.0))
        .map(|e| e.patch)
        .collect();
    let layout = ReinhartSky::new(SUN_SUBDIVISION)?;
    let facing: Vec<usize> = occurring
        .iter()
        .copied()
        .filter(|&pt| {
            let d = layout.direction(pt);
            windows.iter().any(|w| {
                let z = w.window.frame()[2];
                // Light from the sun travels into the room: -d . z > 0.
                -(d[0] * z[0] + d[1] * z[1] + d[2] * z[2]) > 0.0
            })
        })
        .collect();
    let note = format!(
        "suns: {} of {} MF:{SUN_SUBDIVISION} positions occur in the weather ({} sun hours); {} face a window, {} culled as behind every window",
        occurring.len(),
        layout.len() - 1,
        hours.len(),
        facing.len(),
        occurring.len() - facing.len()
    );
    Ok(Suns {
        suns: facing,
        hours,
        note,
    })
}
