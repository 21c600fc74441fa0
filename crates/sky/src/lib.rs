//! The sky: weather files, solar position, the Reinhart sky subdivision,
//! the Perez all-weather model and sky matrices (Radiance's gendaymtx).
//!
//! - [`weather`]: EPW, `.wea` and TMY3 CSV readers returning one plain
//!   record type, with located errors and counted warnings.
//! - [`solar`]: Radiance's solar position (exactly) and the Astronomical
//!   Almanac algorithm (Michalsky 1988).
//! - [`patches`]: the MF:n patch layout every crate bins against.
//! - [`perez`]: the all-weather model and its clamps.
//! - [`skymtx`]: sky matrices of every gendaymtx kind, and the compact
//!   sun-only form for the five-phase method.
//! - [`format`]: gendaymtx's header and ascii/float/double output.
//!
//! Conventions are DESIGN.md's: +Z up, +Y north, +X east; row 0 the ground;
//! longitude and meridian positive west; hours at mid-interval.

pub mod error;
pub mod format;
pub mod patches;
pub mod perez;
pub mod skymtx;
pub mod solar;
pub mod weather;

pub use error::{ErrorKind, SkyError};
pub use format::OutputFormat;
pub use patches::{PatchBounds, ReinhartSky};
pub use skymtx::{sky_matrix, sun_compact, Quantity, SkyMatrix, SkyOptions, SunEntry};
pub use solar::{SolarModel, SunPosition};
pub use weather::{Location, Record, Warning, WarningKind, Weather, WeatherFormat};

/// Writes `m` as gendaymtx does (header unless `command` is `None`, then
/// the data in `format`, patch by patch).
///
/// The step-major data is transposed in blocks of patch rows, and the
/// blocks are rendered in parallel and written in order.
pub fn write_matrix<W: std::io::Write>(
    mut w: W,
    m: &SkyMatrix,
    command: Option<&str>,
    format: OutputFormat,
) -> std::io::Result<W> {
    use rayon::prelude::*;
    if let Some(cmd) = command {
        let h = format::header(cmd, m.latlong.0, m.latlong.1, m.patches, m.steps(), format);
        w.write_all(h.as_bytes())?;
    }
    const BLOCK: usize = 16;
    let (np, ns) = (m.patches, m.steps());
    let blocks: Vec<std::ops::Range<usize>> = (0..np)
        .step_by(BLOCK)
        .map(|r| r..(r + BLOCK).min(np))
        .collect();
    let threads = rayon::current_num_threads().max(1);
    for group in blocks.chunks(4 * threads) {
        let bufs: Vec<Vec<u8>> = group
            .par_iter()
            .map(|rows| {
                let k = rows.len();
                let mut vals = vec![0f32; k * ns * 3];
                let data = m.data();
                for s in 0..ns {
                    // only the patches that can be non-zero in this column
                    let nz = m.nonzero_patches(s);
                    let (a, b) = (rows.start.max(nz.start), rows.end.min(nz.end));
                    for p in a..b {
                        let i = (s * np + p) * 3;
                        let j = ((p - rows.start) * ns + s) * 3;
                        vals[j..j + 3].copy_from_slice(&data[i..i + 3]);
                    }
                }
                let mut out = Vec::with_capacity(match format {
                    OutputFormat::Ascii => k * ns * 16,
                    OutputFormat::Float => k * ns * 12,
                    OutputFormat::Double => k * ns * 24,
                });
                format::render_rows(&vals, ns, format, &mut out);
                out
            })
            .collect();
        for b in bufs {
            w.write_all(&b)?;
        }
    }
    Ok(w)
}
