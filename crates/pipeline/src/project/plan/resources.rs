//! Plan stage: the memory and disk a run will need, estimated from the
//! plan before anything is traced, and the refusal of a run that cannot
//! fit the memory setting (`simulation.max_memory_gb`).
//!
//! The estimate follows what the run holds: the sky matrices and each
//! window's D . S for the whole run, every traced matrix of every grid
//! (the products read them whole), and the largest product's working set
//! (the hourly RGB values, the direct sun alone, their photometric and
//! transposed copies, and the CSV text). Matrices are RGB f32 (12 bytes a
//! value); a CSV value takes about 9 characters.

use super::super::config::Method;
use super::{GridKind, Plan, UnitKind};
use daylight_trace::FULL_BASIS_PATCHES;

/// Bytes of one RGB f32 value.
const RGB: u64 = 12;
/// Bytes of the hourly working set per sensor-hour of a product: E and the
/// direct sun (RGB), their photometric and transposed copies (f32 each),
/// and the CSV text (about 9 bytes a value).
const PRODUCT_PER_VALUE: u64 = 2 * RGB + 4 * 4 + 9;

/// Estimated resources of a plan.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Resources {
    /// Peak memory of each stage, in bytes, with its name.
    pub stages: Vec<(String, u64)>,
    /// The largest of them.
    pub peak_memory: u64,
    /// Bytes the cache will hold when every unit is written.
    pub cache: u64,
    /// Bytes of the results.
    pub results: u64,
    /// The memory setting, in bytes.
    pub memory_limit: u64,
}

/// Physical memory of this machine in bytes (Linux: /proc/meminfo;
/// elsewhere 16 GB is assumed).
pub fn physical_memory() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("MemTotal:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .map_or(16_000_000_000, |kb| kb * 1024)
}

/// The default memory setting: half of the physical memory.
pub fn default_memory_limit() -> u64 {
    physical_memory() / 2
}

/// Estimates the resources of `plan` under a limit of `limit` bytes.
pub(super) fn estimate(plan: &Plan, limit: u64) -> Resources {
    let steps = plan.weather.records.len() as u64;
    let patches = 144 * (plan.sky.subdivision as u64).pow(2) + 2;
    let five = plan.method.method == Method::FivePhase;
    let windows = plan.windows.len() as u64;
    let k = FULL_BASIS_PATCHES as u64;
    let skies = patches * steps * RGB * if five { 2 } else { 1 };
    let ds = windows * k * steps * RGB * if five { 2 } else { 1 };
    let mut traced = 0u64;
    let mut cache = skies + ds;
    for u in &plan.units {
        let bytes = match &u.kind {
            UnitKind::Dc { senders, .. } => senders.len() as u64 * patches * RGB,
            UnitKind::View { senders, .. } => senders.len() as u64 * windows * k * RGB,
            UnitKind::Daylight { .. } => k * patches * RGB,
            // Per-patch rows: the senders, and in a BSDF scene up to one
            // row per window patch a sender's sunlight passed.
            UnitKind::Sun { senders, .. } => {
                senders.len() as u64 * (plan.suns.len() as u64 + 1) * RGB * (1 + windows.min(1))
            }
            _ => 0,
        };
        traced += bytes;
        cache += bytes;
    }
    let mut stages = vec![("sky matrices and D . S".to_string(), skies + ds)];
    stages.push(("traced matrices".to_string(), skies + ds + traced));
    let mut results = 0u64;
    for g in &plan.grids {
        let n = g.senders.len() as u64;
        let (values, written) = match &g.kind {
            GridKind::Sensors => {
                let v = n * steps;
                // .ill.mtx (and .direct.ill.mtx) f32, and the CSV.
                (v, v * 4 * if five { 2 } else { 1 } + v * 9)
            }
            GridKind::View { hours, .. } => {
                let v = n * hours.len() as u64;
                (v, v * 4)
            }
        };
        results += written;
        stages.push((
            format!("products of {}", g.name),
            skies + ds + traced + values * PRODUCT_PER_VALUE,
        ));
    }
    let peak_memory = stages.iter().map(|s| s.1).max().unwrap_or(0);
    Resources {
        stages,
        peak_memory,
        cache,
        results,
        memory_limit: limit,
    }
}

/// `bytes` for people: "1.5 GB", "12 MB".
pub fn human(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.0} MB", b / 1e6)
    } else {
        format!("{:.0} kB", (b / 1e3).max(1.0))
    }
}
