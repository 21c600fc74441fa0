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
//! - [`gensky`], [`gendaylit`]: one moment's sky as Radiance's gensky (CIE
//!   clear, overcast, uniform, intermediate) and gendaylit (Perez, from
//!   direct normal and diffuse horizontal irradiance) make it, and
//!   [`skyfunc`]: such a sky as a function of direction, averaged over
//!   the patches (the point-in-time and daylight-factor sky vectors).
//!
//! Conventions are those of docs/conventions.md: +Z up, +Y north, +X east;
//! row 0 the ground; longitude and meridian positive west; hours at
//! mid-interval.
//!
//! ```
//! use daylight_sky::{sky_matrix, sun_compact, weather, ReinhartSky, SkyOptions};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/test.wea");
//! let w = weather::read(path)?;
//! for warning in &w.warnings {
//!     // counted, located, never printed by the library
//!     assert!(warning.count > 0 && warning.first_line > 0);
//! }
//! // gendaymtx -m 1 test.wea
//! let m = sky_matrix(&w, &SkyOptions::default())?;
//! assert_eq!((m.patches(), m.steps()), (146, 56));
//! let dense = m.matrix(); // daylight_matrix::Matrix, patches x steps x 3
//! assert_eq!(dense.rows(), 146);
//!
//! // the five-phase sun (gendaymtx -5 0.533 -d -m 6), compact: hour -> (patch, rgb)
//! let o = SkyOptions { subdivision: 6, ..SkyOptions::default() }.sun_only().five_phase(0.533)?;
//! let suns = sun_compact(&w, &o)?;
//! assert!(suns.iter().all(|s| s.patch > 0 && s.rgb[1] > 0.));
//!
//! // the patch layout everyone bins against
//! let sky = ReinhartSky::new(6)?;
//! assert_eq!(sky.len(), 5186);
//! assert_eq!(sky.patch_of([0., 0., 1.]), 5185); // zenith
//! assert_eq!(sky.patch_of([0., 1., -0.1]), 0); // ground
//! # Ok::<(), daylight_sky::SkyError>(())
//! ```

pub mod error;
pub mod format;
pub mod gendaylit;
pub mod gensky;
pub mod patches;
pub mod perez;
pub mod skyfunc;
pub mod skymtx;
pub mod solar;
pub mod weather;

pub use error::{ErrorKind, SkyError};
pub use format::OutputFormat;
pub use gendaylit::{Gendaylit, GendaylitOptions};
pub use gensky::{Brightness, CieSky, Gensky, GenskyOptions, SunPlace};
pub use patches::{PatchBounds, ReinhartSky};
pub use skyfunc::{patch_radiances, sun_spread, SkyFunction, SkySun};
pub use skymtx::{
    sky_matrix, sky_matrix_within, sun_compact, Quantity, SkyMatrix, SkyOptions, SunEntry,
};
pub use solar::{SolarModel, SunPosition};
pub use weather::{Coverage, Location, Record, Warning, WarningKind, Weather, WeatherFormat};

/// Writes `m` as gendaymtx does (header unless `command` is `None`, then
/// the data in `format`, patch by patch).
///
/// Blocks of patch rows are rendered in parallel and written in order.
pub fn write_matrix<W: std::io::Write>(
    mut w: W,
    m: &SkyMatrix,
    command: Option<&str>,
    format: OutputFormat,
) -> std::io::Result<W> {
    use rayon::prelude::*;
    if let Some(cmd) = command {
        let h = format::header(
            cmd,
            m.latlong.0,
            m.latlong.1,
            m.patches(),
            m.steps(),
            format,
        );
        w.write_all(h.as_bytes())?;
    }
    let (np, ns) = (m.patches(), m.steps());
    let data = m.data();
    if format == OutputFormat::Float {
        // rows are contiguous: the native-endian bytes are the data itself
        w.write_all(bytemuck::cast_slice(data))?;
        return Ok(w);
    }
    const BLOCK: usize = 16;
    let blocks: Vec<std::ops::Range<usize>> = (0..np)
        .step_by(BLOCK)
        .map(|r| r..(r + BLOCK).min(np))
        .collect();
    let group = 4 * rayon::current_num_threads().max(1);
    // output buffers reused across groups (no page faults for fresh memory)
    let mut bufs: Vec<Vec<u8>> = vec![Vec::new(); group];
    for blocks in blocks.chunks(group) {
        bufs.par_iter_mut()
            .zip(blocks.par_iter())
            .for_each(|(out, rows)| {
                out.clear();
                let vals = &data[rows.start * ns * 3..rows.end * ns * 3];
                format::render_rows(vals, ns, format, out);
            });
        for b in &bufs[..blocks.len()] {
            w.write_all(b)?;
        }
    }
    Ok(w)
}

/// Writes the five-phase sun in compact form: one line per time step with
/// a sun, `column month day hour patch r g b`, where `column` is the step's
/// column in the matrix [`sky_matrix`] would make with the same options,
/// `hour` the record's hour as written in the weather file and `patch` the
/// 1-based sky patch holding the sun (see [`sun_compact`]).
pub fn write_compact<W: std::io::Write>(
    mut w: W,
    weather: &Weather,
    opts: &SkyOptions,
) -> Result<W, SkyError> {
    let sun = sun_compact(weather, opts)?;
    let cols = skymtx::step_records(weather, opts);
    let mut col = 0;
    for e in sun {
        while cols[col] != e.record {
            col += 1;
        }
        let r = &weather.records[e.record];
        writeln!(
            w,
            "{col} {} {} {} {} {:e} {:e} {:e}",
            r.month, r.day, r.hour, e.patch, e.rgb[0], e.rgb[1], e.rgb[2]
        )?;
    }
    Ok(w)
}
