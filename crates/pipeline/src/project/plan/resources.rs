//! Plan stage: the memory and disk a run will need, estimated from the
//! plan before anything is traced; the size of the products' blocks of
//! sensors derived from the memory setting (`simulation.max_memory_gb`);
//! and the refusal of a run that cannot fit in memory or on disk.
//!
//! The estimate follows what the run holds (run.rs):
//! - for the whole run, "what every block shares": the program and the
//!   scene, the senders, the sky matrices, each window's D and D . S, and
//!   the operands of one product (the stacked D . S, its compacted and
//!   planar f64 copies, the output band);
//! - while tracing, one unit at a time (its rows are written to the cache
//!   and dropped);
//! - in the products of a sensor grid, one block of sensors at a time: its
//!   traced rows read back from the cache, and its hourly values (RGB E,
//!   the direct sun, the partial products, their photometric and
//!   transposed copies). The block size is the most sensors whose working
//!   set fits in what the limit leaves over the shared part, so that peak
//!   memory does not grow with the number of sensors;
//! - in the products of a view, a chunk of hours at a time: the chunk's
//!   pictures in the output's own precision (RGBE for .hdr, RGB floats
//!   for .exr, luminance floats for the table alone), filled a band of
//!   pixels at a time (the band's traced rows read back from the cache and
//!   multiplied for the chunk's hours), then each hour's picture
//!   evaluated for the hourly table and encoded, one per thread. The
//!   chunk and band sizes are the largest that fit the limit
//!   ([`ViewBlocks`]), so that peak memory depends on neither the
//!   resolution nor the number of hours beyond one picture per thread.
//!
//! Matrices are RGB f32 (12 bytes a value).

use std::path::Path;

use super::super::config::{CachePrecision, Method};
use super::{GridKind, Plan, UnitKind};
use daylight_trace::FULL_BASIS_PATCHES;

/// Bytes of one RGB f32 value.
const RGB: u64 = 12;
/// The program, the scene and its acceleration structure, the tracer's
/// per-thread state: measured at about 60 MB for the office (peak RSS of a
/// 1-sensor run less its matrices), taken generously.
const BASE: u64 = 256_000_000;
/// Bytes per sensor and hour of a product block, by method: RGB E (12);
/// in three- and five-phase a shading state's partial product or its
/// scatter into E (12); in five-phase the direct sun alone (12); then the
/// lux and their hours x sensors copy (4 + 4).
const BLOCK_PER_HOUR_TWO: u64 = 12 + 8;
const BLOCK_PER_HOUR_THREE: u64 = 12 + 12 + 8;
const BLOCK_PER_HOUR_FIVE: u64 = 12 + 12 + 12 + 8;
/// Bytes per pixel and hour of a band of a view's products: RGB E, the
/// partial products and the direct sun (as a sensor block's).
const VIEW_PER_HOUR: u64 = BLOCK_PER_HOUR_FIVE;
/// Bytes per pixel of a view's glare geometry (direction, solid angle,
/// cosine, validity), held once.
const VIEW_GEOMETRY: u64 = 48;
/// Bytes per pixel of one hour's evaluation on one thread: the
/// luminance picture, the glare evaluation's copy and marks, the encoded
/// image.
const VIEW_EVALUATION: u64 = 8 + 8 + 8 + 16;
/// Pixels per tracing unit (plan/units.rs): bands are whole units.
const VIEW_UNIT: usize = super::units::PIXELS_PER_UNIT;
/// Rows of the five-phase Cds per sensor in a scene with BSDF windows: a
/// sensor's own row and one per window patch its sunlight passed through
/// (up to 145 a window). Measured on the office over the year: 30 a
/// sensor on average over a 2,000-sensor floor grid (0.40 GB of Cds for
/// 557 columns), up to 65 within a metre of the window, 30 for the 140
/// desks; the estimate takes 32.
const CDS_ROWS_PER_SENSOR_BSDF: u64 = 32;
/// Bytes of a CSV value: `,123.4`, night hours `,0.0`; the 20,000-sensor
/// office CSV was 4.9 bytes a value.
const CSV_PER_VALUE: u64 = 6;
/// Senders per tracing unit (plan/units.rs).
const UNIT: usize = super::units::SENSORS_PER_UNIT;

/// One stage's estimate.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct StageEstimate {
    /// The stage, for people.
    pub name: String,
    /// Peak memory while it runs, in bytes.
    pub memory: u64,
    /// Bytes it adds to the cache (all of its units, cached or not).
    pub cache: u64,
    /// Bytes of results it writes.
    pub results: u64,
}

/// Estimated resources of a plan.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Resources {
    /// Every stage, in order.
    pub stages: Vec<StageEstimate>,
    /// The largest stage's memory.
    pub peak_memory: u64,
    /// Bytes the cache will hold when every unit is written.
    pub cache: u64,
    /// Bytes of the results.
    pub results: u64,
    /// Bytes this run still writes: the units not in the cache and the
    /// results.
    pub disk_needed: u64,
    /// Free bytes on the results folder's disk, where known.
    pub disk_free: Option<u64>,
    /// The memory setting, in bytes.
    pub memory_limit: u64,
    /// Sensors per block of the products (`simulation.block_sensors`, or
    /// derived from the memory setting); 0 when no block fits.
    pub block_sensors: usize,
    /// How each view's products are streamed.
    pub views: Vec<ViewBlocks>,
}

/// How a view's products are streamed: chunks of hours, each filled a
/// band of pixels at a time.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ViewBlocks {
    /// The view's grid index in the plan.
    pub grid: usize,
    /// Hours per chunk (0 when not one hour's pictures fit).
    pub chunk_hours: usize,
    /// Pixels per band (0 when not one band fits).
    pub band_pixels: usize,
    /// Hours evaluated at once (one per thread, as memory allows).
    pub parallel_hours: usize,
    /// Bytes per pixel of a stored picture.
    pub picture_bytes: u64,
}

/// Bytes per pixel of a view's stored picture: RGBE for .hdr images, RGB
/// floats for .exr, a luminance float for the table alone.
pub(in crate::project) fn picture_bytes(kind: &GridKind) -> u64 {
    match kind {
        GridKind::View {
            images: true,
            format:
                super::super::config::ImageFormat::Exr | super::super::config::ImageFormat::ExrHalf,
            ..
        } => 12,
        _ => 4,
    }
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

/// The default memory setting: a third of the physical memory.
pub fn default_memory_limit() -> u64 {
    physical_memory() / 3
}

/// Free bytes for an unprivileged user on the disk that holds `dir` (or
/// its nearest existing ancestor); `None` where it cannot be asked.
pub fn free_disk(dir: &Path) -> Option<u64> {
    let mut d = Some(dir);
    while let Some(p) = d {
        if p.exists() {
            #[cfg(unix)]
            {
                let s = rustix::fs::statvfs(p).ok()?;
                return Some(s.f_bavail.saturating_mul(s.f_frsize));
            }
            #[cfg(not(unix))]
            {
                return None;
            }
        }
        d = p.parent().filter(|q| !q.as_os_str().is_empty());
    }
    #[cfg(unix)]
    {
        let s = rustix::fs::statvfs(".").ok()?;
        Some(s.f_bavail.saturating_mul(s.f_frsize))
    }
    #[cfg(not(unix))]
    {
        None
    }
}

/// Estimates the resources of `plan` under a limit of `limit` bytes, with
/// `block` sensors per product block if given (else the most that fit),
/// and the views' hours per chunk and pixels per band if given.
pub(super) fn estimate(
    plan: &Plan,
    limit: u64,
    block: Option<usize>,
    (chunk_hours, band_pixels): (Option<usize>, Option<usize>),
) -> Resources {
    let steps = plan.weather.records.len() as u64;
    let patches = 144 * (plan.sky.subdivision as u64).pow(2) + 2;
    let method = plan.method.method;
    let five = method == Method::FivePhase;
    let terms = if five { 2 } else { 1 };
    let windows = plan.windows.len() as u64;
    let k = FULL_BASIS_PATCHES as u64;
    let suns = plan.suns.len() as u64;
    let cds_rows = if plan.scene.has_bsdf() {
        CDS_ROWS_PER_SENSOR_BSDF.min(1 + windows * k)
    } else {
        1
    };

    // What every stage holds: program and scene, senders, skies, D, D . S.
    let senders: u64 = plan.grids.iter().map(|g| g.senders.len() as u64).sum();
    let skies = patches * steps * RGB * terms;
    let d = windows * k * patches * RGB * terms;
    let ds = windows * k * steps * RGB * terms;
    let core = BASE + senders * 64 + plan.units.len() as u64 * 256 + skies + d + ds;
    // One product's operands: the inner dimension K (the sky's patches, or
    // 145 per term), the right operand stacked, compacted and in planar
    // f64 (12 + 12 + 24 bytes a value), the output band (32 MB).
    let inner = if method == Method::TwoPhase {
        patches
    } else {
        k * terms
    };
    let shared = core + inner * steps * 48 + 32_000_000;

    // Traced bytes per sender, by grid kind.
    let traced_per_sender = |kind: &GridKind| -> u64 {
        match method {
            Method::TwoPhase => patches * RGB,
            _ => {
                let v = windows * k * RGB * terms;
                let cds = if five && !matches!(kind, GridKind::View { .. }) {
                    cds_rows * (suns + 1) * RGB
                } else if five {
                    // Views' Cds: a pixel sees a window patch or not; the
                    // office's 1000 x 1000 fisheye had 6.6 GB of float Cds
                    // for 557 columns, 1.0 rows a pixel: 1.25 is taken.
                    5 * (suns + 1) * RGB / 4
                } else {
                    0
                };
                v + cds
            }
        }
    };
    let mut per_hour = match method {
        Method::TwoPhase => BLOCK_PER_HOUR_TWO,
        Method::ThreePhase => BLOCK_PER_HOUR_THREE,
        _ => BLOCK_PER_HOUR_FIVE,
    };
    // The honeybee layout's arrays of a block keep the sun through no
    // group (RGB) beside each group's product; `[metrics]` the lux of the
    // total and of the direct sun ASE counts.
    if plan.honeybee {
        per_hour += RGB;
    }
    if let Some(m) = &plan.metrics {
        per_hour += 8;
        // LM-83's passes over the blocks (before the products): each
        // group's direct sun open and closed and the sun through no
        // group (lux), and the RGB sum they come from.
        if m.blinds {
            per_hour = per_hour.max(2 * (windows + 1) * 4 + 2 * RGB);
        }
    }

    // Sensors per block: the setting, or the most that fit, in whole
    // tracing units when more than one fits.
    let sensor_grids = plan
        .grids
        .iter()
        .filter(|g| matches!(g.kind, GridKind::Sensors | GridKind::ViewRays { .. }))
        .map(|g| g.senders.len())
        .max()
        .unwrap_or(0);
    // A block's traced rows are held twice while read: the units' rows
    // and the block's stacked copy.
    let per_sensor = 2 * traced_per_sender(&GridKind::Sensors) + steps * per_hour;
    let block_sensors = match block {
        Some(b) => b.min(sensor_grids.max(1)),
        None => {
            let fit = (limit.saturating_sub(shared) / per_sensor.max(1)) as usize;
            let fit = if fit >= UNIT { fit / UNIT * UNIT } else { fit };
            fit.min(sensor_grids.max(1))
        }
    };

    let mut stages = vec![StageEstimate {
        name: "skies and daylight matrices (S, D, D . S)".into(),
        memory: core,
        cache: skies + d + ds,
        results: 0,
    }];
    // Half-precision cache files: 6 bytes an RGB value instead of 12.
    let cache_shrink = if plan.cache_precision == CachePrecision::Half {
        2
    } else {
        1
    };
    let mut uncached = 0u64;
    for (gi, g) in plan.grids.iter().enumerate() {
        let per = traced_per_sender(&g.kind);
        let (mut cache, mut units) = (0u64, 0usize);
        for u in &plan.units {
            let (grid, senders) = match &u.kind {
                UnitKind::Dc { grid, senders }
                | UnitKind::View { grid, senders, .. }
                | UnitKind::Sun { grid, senders }
                | UnitKind::DirectSky { grid, senders } => (*grid, senders),
                _ => continue,
            };
            if grid != gi {
                continue;
            }
            // Sun units of more than 256 senders stay in floats (their
            // row ids would not be exact in bfloat16: run.rs).
            let shrink = match &u.kind {
                UnitKind::Sun { senders, .. } if senders.len() > 256 => 1,
                _ => cache_shrink,
            };
            let bytes = senders.len() as u64
                * match &u.kind {
                    UnitKind::Dc { .. } | UnitKind::DirectSky { .. } => patches * RGB,
                    UnitKind::View { .. } => windows * k * RGB,
                    _ => per - windows * k * RGB * terms,
                }
                / shrink;
            cache += bytes;
            units += 1;
            if !u.cached {
                uncached += bytes;
            }
        }
        let n = g.senders.len() as u64;
        let what = match g.kind {
            GridKind::Sensors => "sensors",
            GridKind::View { .. } => "pixels",
            GridKind::ViewRays { .. } => "view rays",
        };
        stages.push(StageEstimate {
            name: format!("tracing {} ({units} units, {n} {what})", g.name),
            // One unit's rows at a time, and the tracer's copy of them.
            memory: core + 2 * (UNIT as u64).min(n) * per,
            cache,
            results: 0,
        });
    }
    let mut views = Vec::new();
    for (gi, g) in plan.grids.iter().enumerate() {
        let n = g.senders.len() as u64;
        let (memory, results, name) = match &g.kind {
            GridKind::Sensors => {
                let b = (block_sensors as u64).clamp(1, n.max(1));
                let blocks = n.div_ceil(b);
                let mtx = n * steps * 4 + 256;
                let csv = if plan.csv.writes(g.senders.len()) {
                    n * steps * CSV_PER_VALUE + n * 8 + steps * 16
                } else {
                    0
                };
                // The honeybee layout: each group alone in each of its
                // states (and the sun through no group), total and direct,
                // sensors x sun-up hours of float32.
                let arrays = if plan.honeybee {
                    let up = plan
                        .weather
                        .records
                        .iter()
                        .filter(|r| r.direct > 0.0 || r.diffuse > 0.0)
                        .count() as u64;
                    let paths: u64 = 1 + plan
                        .windows
                        .iter()
                        .map(|w| w.states.len() as u64)
                        .sum::<u64>();
                    paths * 2 * (n * up * 4 + 128)
                } else {
                    0
                };
                (
                    shared + b * per_sensor,
                    mtx * terms + csv + arrays,
                    format!(
                        "products of {} ({blocks} block{} of {b} sensors)",
                        g.name,
                        if blocks == 1 { "" } else { "s" }
                    ),
                )
            }
            GridKind::ViewRays { hours, .. } => {
                // Blocks of rays as of sensors, and each block's direct
                // sky rows; the results are hours x rays of DGP and Ev.
                let b = (block_sensors as u64).clamp(1, n.max(1));
                let h = hours.len() as u64;
                (
                    shared + b * (per_sensor + 2 * patches * RGB) + 2 * n * steps * 4,
                    2 * n * steps * 4 + n * 64,
                    format!(
                        "imageless glare of {} ({n} view rays x {h} hours, blocks of {b})",
                        g.name
                    ),
                )
            }
            GridKind::View { hours, images, .. } => {
                let h = hours.len() as u64;
                let mut vb = view_blocks(
                    gi,
                    &g.kind,
                    n,
                    h,
                    limit.saturating_sub(shared),
                    traced_per_sender(&g.kind),
                );
                if let Some(c) = chunk_hours {
                    vb.chunk_hours = c.min(h as usize);
                }
                if let Some(b) = band_pixels {
                    vb.band_pixels = b.min(n as usize);
                }
                let (c, b, par) = (
                    vb.chunk_hours as u64,
                    vb.band_pixels as u64,
                    vb.parallel_hours as u64,
                );
                let chunk_memory = n * (VIEW_GEOMETRY + par.max(1) * VIEW_EVALUATION)
                    + n * c.max(1) * vb.picture_bytes
                    + b.max(1) * (2 * traced_per_sender(&g.kind) + c.max(1) * VIEW_PER_HOUR);
                let name = if vb.chunk_hours == 0 || vb.band_pixels == 0 {
                    format!(
                        "products of view {} ({n} pixels x {h} hours: not one hour's pictures fit)",
                        g.name
                    )
                } else {
                    format!(
                        "products of view {} ({n} pixels x {h} hours: {} chunk{} of {c} hours, bands of {b} pixels)",
                        g.name,
                        h.div_ceil(c),
                        if h.div_ceil(c) == 1 { "" } else { "s" }
                    )
                };
                views.push(vb);
                // Images (RLE RGBE at most 4 bytes a pixel, EXR floats
                // 12) and the hourly table.
                let images = if *images {
                    n * h * picture_bytes(&g.kind)
                } else {
                    0
                };
                (shared + chunk_memory, images + steps * 80, name)
            }
        };
        stages.push(StageEstimate {
            name,
            memory,
            cache: 0,
            results,
        });
    }
    let peak_memory = stages.iter().map(|s| s.memory).max().unwrap_or(0);
    let cache = stages.iter().map(|s| s.cache).sum();
    let results: u64 = stages.iter().map(|s| s.results).sum();
    let skies_cached = plan
        .units
        .iter()
        .filter(|u| {
            matches!(
                u.kind,
                UnitKind::Sky(_) | UnitKind::Daylight { .. } | UnitKind::DaylightSky { .. }
            )
        })
        .all(|u| u.cached);
    let disk_needed = uncached + results + if skies_cached { 0 } else { skies + d + ds };
    Resources {
        stages,
        peak_memory,
        cache,
        results,
        disk_needed,
        disk_free: free_disk(&plan.out_dir),
        memory_limit: limit,
        block_sensors,
        views,
    }
}

/// The chunk, band and parallelism of a view of `n` pixels and `h`
/// hours in `avail` bytes (what the limit leaves over the shared part),
/// with `traced` bytes of coefficients a pixel: the pictures of a chunk
/// take up to half of what is left after the geometry and one
/// evaluation per thread, the band the rest.
fn view_blocks(
    grid: usize,
    kind: &GridKind,
    n: u64,
    h: u64,
    avail: u64,
    traced: u64,
) -> ViewBlocks {
    let picture = picture_bytes(kind);
    let threads = rayon::current_num_threads().max(1) as u64;
    let geometry = n * VIEW_GEOMETRY;
    // As many hours at once as threads, while they take at most a
    // quarter of what is left.
    let par = (avail.saturating_sub(geometry) / 4 / (n * VIEW_EVALUATION).max(1)).clamp(1, threads);
    let left = avail.saturating_sub(geometry + par * n * VIEW_EVALUATION);
    let chunk = (left / 2 / (n * picture).max(1)).min(h);
    let after = left.saturating_sub(chunk * n * picture);
    let band = after / (2 * traced + chunk.max(1) * VIEW_PER_HOUR).max(1);
    let band = if band >= VIEW_UNIT as u64 {
        band / VIEW_UNIT as u64 * VIEW_UNIT as u64
    } else {
        band
    }
    .min(n);
    ViewBlocks {
        grid,
        chunk_hours: chunk as usize,
        band_pixels: band as usize,
        parallel_hours: par as usize,
        picture_bytes: picture,
    }
}

/// `bytes` for people: "1.5 GB", "12 MB", "0".
pub fn human(bytes: u64) -> String {
    let b = bytes as f64;
    if bytes == 0 {
        "0".into()
    } else if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.0} MB", b / 1e6)
    } else {
        format!("{:.0} kB", (b / 1e3).max(1.0))
    }
}
