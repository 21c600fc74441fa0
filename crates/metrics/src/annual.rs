//! Annual glare straight from a view's coefficient matrix and a sky
//! matrix, without writing one picture per hour.
//!
//! Each hour's luminance picture is a column of `V . S` (V: pixels x sky
//! patches, RGB, in vwrays' pixel order: scanlines from the top; S: sky
//! patches x hours). The product runs on any [`Backend`] (the CPU
//! reference or the GPU) a chunk of hours at a time, so memory stays at
//! `pixels x chunk x 3` floats whatever the year's length; each chunk's
//! hours are then evaluated as evalglare would evaluate the picture
//! ([`crate::glare::evaluate`], the same code as for picture files), in
//! parallel over hours (rayon). The view geometry (directions, solid
//! angles) is computed once.
//!
//! Hours whose sky column is all zero (night) are not multiplied: their
//! picture is black, Ev = 0, no sources, and their DGP is what the DGP
//! formula gives for Ev = 0 (0.159, times the low-light factor when on).
//! The source grouping is the CPU's in both cases: only the products run
//! on the GPU.
//!
//! Later, the three-phase `V . T . D . S` products enter the same way:
//! `V . (T . D)` is a pixels x patches matrix.
//!
//! [`annual_glare_screened`] first runs per-hour reductions ([`HourReducer`]:
//! Ev, the luminance sum, the count of pixels above a fixed threshold, the
//! largest luminance) on the GPU (shaders/glare_reduce.wgsl, through
//! daylight-gpu) or its CPU twin ([`CpuReducer`]); an hour with no pixel
//! above the threshold has no glare source, so its DGP follows from Ev
//! alone, and only the other hours get the full picture and the source
//! grouping.

use daylight_matrix::{Backend, BandSink, Matrix, MatrixError};
use rayon::prelude::*;

use crate::error::{MetricsError, Result};
use crate::glare::{self, Geometry, GlareOptions};
use crate::schedule::Schedule;

/// Options of an annual glare run.
#[derive(Clone, Debug)]
pub struct AnnualOptions {
    /// The per-picture evaluation.
    pub glare: GlareOptions,
    /// Hours per product chunk (bounds memory: pixels x chunk x 12 bytes).
    pub chunk_hours: usize,
}

impl Default for AnnualOptions {
    fn default() -> Self {
        AnnualOptions {
            glare: GlareOptions::default(),
            chunk_hours: 64,
        }
    }
}

/// One hour's glare values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HourGlare {
    /// Daylight glare probability.
    pub dgp: f64,
    /// Vertical eye illuminance (lux).
    pub ev: f64,
    /// Average luminance (cd/m2).
    pub average_luminance: f64,
    /// Number of glare sources.
    pub sources: usize,
    /// Pixels above the threshold.
    pub source_pixels: usize,
}

/// A year (or any run of hours) of glare values.
#[derive(Clone, Debug, PartialEq)]
pub struct AnnualGlare {
    /// One entry per sky column.
    pub hours: Vec<HourGlare>,
    /// Hours that were multiplied and evaluated (not night).
    pub evaluated: usize,
}

/// Collects a chunk's product (pixels x hours x 3) into a flat buffer.
struct ChunkSink {
    cols: usize,
    data: Vec<f32>,
}

impl BandSink for ChunkSink {
    fn begin(&mut self, rows: usize, cols: usize, ncomp: usize) -> Result<(), MatrixError> {
        self.cols = cols;
        self.data.clear();
        self.data.resize(rows * cols * ncomp, 0.0);
        Ok(())
    }

    fn band(&mut self, first_row: usize, values: &[f32]) -> Result<(), MatrixError> {
        let start = first_row * self.cols * 3;
        self.data[start..start + values.len()].copy_from_slice(values);
        Ok(())
    }
}

/// DGP of a black picture (Ev = 0, no sources), with or without the
/// low-light factor as `o` says.
fn dark_dgp(o: &GlareOptions) -> f64 {
    let d = glare::dgp_uncorrected(0.0, []);
    if o.low_light_correction {
        d * glare::low_light_correction(0.0)
    } else {
        d
    }
}

/// Glare for every hour of `sky` seen through `view_matrix`, with the view
/// geometry `g` (whose pixel count must equal the matrix's rows).
pub fn annual_glare(
    backend: &dyn Backend,
    view_matrix: &Matrix,
    sky: &Matrix,
    g: &Geometry,
    opts: &AnnualOptions,
) -> Result<AnnualGlare> {
    let pixels = g.width * g.height;
    if view_matrix.rows() != pixels {
        return Err(MetricsError::dimensions(format!(
            "the view matrix has {} rows but the view is {} x {} = {pixels} pixels",
            view_matrix.rows(),
            g.width,
            g.height
        )));
    }
    if view_matrix.ncomp() != 3 || sky.ncomp() != 3 {
        return Err(MetricsError::dimensions(
            "the view and sky matrices must have 3 components (RGB)",
        ));
    }
    if view_matrix.cols() != sky.rows() {
        return Err(MetricsError::dimensions(format!(
            "the view matrix has {} columns (sky patches) but the sky has {} rows",
            view_matrix.cols(),
            sky.rows()
        )));
    }
    if opts.chunk_hours == 0 {
        return Err(MetricsError::parameter("chunk of 0 hours"));
    }
    let dark = dark_dgp(&opts.glare);
    let mut hours = vec![
        HourGlare {
            dgp: dark,
            ..HourGlare::default()
        };
        sky.cols()
    ];
    let day: Vec<usize> = (0..sky.cols())
        .filter(|&t| !sky.column_is_zero(t))
        .collect();
    let mut sink = ChunkSink {
        cols: 0,
        data: Vec::new(),
    };
    for chunk in day.chunks(opts.chunk_hours) {
        let s = sky.select_columns(chunk);
        backend.multiply_into(view_matrix, &s, &mut sink)?;
        let n = chunk.len();
        let data = &sink.data;
        let results: Vec<Result<HourGlare>> = (0..n)
            .into_par_iter()
            .map(|j| {
                let lum: Vec<f64> = (0..pixels)
                    .map(|p| {
                        let k = (p * n + j) * 3;
                        crate::hdr::luminance([data[k], data[k + 1], data[k + 2]])
                    })
                    .collect();
                let r = glare::evaluate(g, &lum, &opts.glare)?;
                Ok(HourGlare {
                    dgp: r.dgp,
                    ev: r.ev,
                    average_luminance: r.average_luminance,
                    sources: r.sources.len(),
                    source_pixels: r.sources.iter().map(|s| s.pixels).sum(),
                })
            })
            .collect();
        for (&t, r) in chunk.iter().zip(results) {
            hours[t] = r?;
        }
    }
    Ok(AnnualGlare {
        hours,
        evaluated: day.len(),
    })
}

/// Summary of a year of DGP over the occupied hours.
#[derive(Clone, Debug, PartialEq)]
pub struct GlareSummary {
    /// Occupied hours counted.
    pub occupied_hours: usize,
    /// Glare autonomy: fraction of occupied hours with DGP below the limit.
    pub autonomy: f64,
    /// The limit of the autonomy (default 0.40).
    pub autonomy_limit: f64,
    /// Occupied hours with DGP above 0.35, 0.40 and 0.45 (EN 17037's
    /// high, medium and minimum levels).
    pub hours_above: [(f64, usize); 3],
}

impl AnnualGlare {
    /// The DGP series.
    pub fn dgp(&self) -> Vec<f64> {
        self.hours.iter().map(|h| h.dgp).collect()
    }

    /// Glare autonomy (DGP < `limit`, strict) and hours above 0.35 / 0.40 /
    /// 0.45 (strict) over the occupied hours of `schedule`.
    pub fn summary(&self, schedule: &Schedule, limit: f64) -> Result<GlareSummary> {
        if schedule.len() != self.hours.len() {
            return Err(MetricsError::dimensions(format!(
                "the schedule has {} steps but the glare series has {}",
                schedule.len(),
                self.hours.len()
            )));
        }
        let occ = schedule.occupied_steps();
        if occ.is_empty() {
            return Err(MetricsError::parameter("the schedule has no occupied hour"));
        }
        let below = occ.iter().filter(|&&t| self.hours[t].dgp < limit).count();
        let above = |x: f64| occ.iter().filter(|&&t| self.hours[t].dgp > x).count();
        Ok(GlareSummary {
            occupied_hours: occ.len(),
            autonomy: below as f64 / occ.len() as f64,
            autonomy_limit: limit,
            hours_above: [
                (0.35, above(0.35)),
                (0.40, above(0.40)),
                (0.45, above(0.45)),
            ],
        })
    }
}

/// Per-pixel weights `(cos theta omega, omega)` in picture order (top
/// scanline first, as the view matrix's rows), 0 for pixels not evaluated.
pub fn pixel_weights(g: &Geometry) -> Vec<[f32; 2]> {
    let mut w = vec![[0.0f32; 2]; g.width * g.height];
    for y in 0..g.height {
        for x in 0..g.width {
            let i = g.index(x, y);
            if g.valid[i] {
                w[g.picture_index(x, y)] = [(g.cos[i] * g.omega[i]) as f32, g.omega[i] as f32];
            }
        }
    }
    w
}

/// Per-hour reductions of the pictures `view . sky`: for each hour
/// `[Ev, sum omega L, pixels with L > threshold, max L]`.
pub trait HourReducer {
    /// What runs the reduction (for messages).
    fn name(&self) -> String;

    /// The reductions of every column of `sky`.
    fn reduce(
        &self,
        view: &Matrix,
        sky: &Matrix,
        weights: &[[f32; 2]],
        threshold: f64,
    ) -> Result<Vec<[f64; 4]>>;
}

/// The CPU twin of the GPU reduction kernel (f64 sums, rayon over hours).
pub struct CpuReducer;

impl HourReducer for CpuReducer {
    fn name(&self) -> String {
        "cpu".into()
    }

    fn reduce(
        &self,
        view: &Matrix,
        sky: &Matrix,
        weights: &[[f32; 2]],
        threshold: f64,
    ) -> Result<Vec<[f64; 4]>> {
        if view.cols() != sky.rows() || weights.len() != view.rows() {
            return Err(MetricsError::dimensions(format!(
                "view {} with {} weights and sky {}",
                view.shape(),
                weights.len(),
                sky.shape()
            )));
        }
        Ok((0..sky.cols())
            .into_par_iter()
            .map(|t| {
                let mut acc = [0.0f64; 4];
                for (p, w) in weights.iter().enumerate() {
                    if w[1] <= 0.0 {
                        continue;
                    }
                    let mut rgb = [0f64; 3];
                    for k in 0..view.cols() {
                        let (v, s) = (view.element(p, k), sky.element(k, t));
                        for c in 0..3 {
                            rgb[c] += v[c] as f64 * s[c] as f64;
                        }
                    }
                    let l = crate::hdr::luminance(rgb.map(|v| v as f32));
                    acc[0] += w[0] as f64 * l;
                    acc[1] += w[1] as f64 * l;
                    if l > threshold {
                        acc[2] += 1.0;
                    }
                    acc[3] = acc[3].max(l);
                }
                acc
            })
            .collect())
    }
}

#[cfg(feature = "gpu")]
impl HourReducer for daylight_gpu::glare::GlareReduce {
    fn name(&self) -> String {
        "gpu (glare_reduce.wgsl)".into()
    }

    fn reduce(
        &self,
        view: &Matrix,
        sky: &Matrix,
        weights: &[[f32; 2]],
        threshold: f64,
    ) -> Result<Vec<[f64; 4]>> {
        let r = self
            .run(view, sky, weights, threshold as f32)
            .map_err(|e| MetricsError::parameter(format!("GPU reduction: {e}")))?;
        Ok(r.into_iter().map(|h| h.map(|v| v as f64)).collect())
    }
}

/// As [`annual_glare`], but hours without a pixel above the threshold are
/// settled from the reductions of `reducer` (no picture, no source
/// search). Needs a fixed threshold (`threshold > 100` cd/m2, no task
/// zone); otherwise it is [`annual_glare`].
pub fn annual_glare_screened(
    backend: &dyn Backend,
    reducer: &dyn HourReducer,
    view_matrix: &Matrix,
    sky: &Matrix,
    g: &Geometry,
    opts: &AnnualOptions,
) -> Result<AnnualGlare> {
    if opts.glare.threshold <= 100.0 || opts.glare.task.is_some() {
        return annual_glare(backend, view_matrix, sky, g, opts);
    }
    let pixels = g.width * g.height;
    if view_matrix.rows() != pixels || view_matrix.cols() != sky.rows() {
        // The full path checks and names the shapes.
        return annual_glare(backend, view_matrix, sky, g, opts);
    }
    let weights = pixel_weights(g);
    let sang: f64 = weights.iter().map(|w| w[1] as f64).sum();
    let day: Vec<usize> = (0..sky.cols())
        .filter(|&t| !sky.column_is_zero(t))
        .collect();
    let mut full = AnnualGlare {
        hours: vec![
            HourGlare {
                dgp: dark_dgp(&opts.glare),
                ..HourGlare::default()
            };
            sky.cols()
        ],
        evaluated: day.len(),
    };
    let mut glare_hours = Vec::new();
    for chunk in day.chunks(opts.chunk_hours.max(1) * 4) {
        let sums = reducer.reduce(
            view_matrix,
            &sky.select_columns(chunk),
            &weights,
            opts.glare.threshold,
        )?;
        for (&t, s) in chunk.iter().zip(sums) {
            if s[2] > 0.0 {
                glare_hours.push(t);
            } else {
                let ev = s[0];
                let mut d = glare::dgp_uncorrected(ev, []);
                if opts.glare.low_light_correction {
                    d *= glare::low_light_correction(ev);
                }
                full.hours[t] = HourGlare {
                    dgp: d,
                    ev,
                    average_luminance: if sang > 0.0 { s[1] / sang } else { 0.0 },
                    sources: 0,
                    source_pixels: 0,
                };
            }
        }
    }
    if !glare_hours.is_empty() {
        let sub = annual_glare(
            backend,
            view_matrix,
            &sky.select_columns(&glare_hours),
            g,
            opts,
        )?;
        for (&t, h) in glare_hours.iter().zip(sub.hours) {
            full.hours[t] = h;
        }
    }
    Ok(full)
}

#[cfg(test)]
mod tests {
    use super::*;
    use daylight_matrix::CpuBackend;
    use daylight_scene::view::View;

    #[test]
    fn summary_by_hand() {
        let dgps = [0.2, 0.36, 0.41, 0.46, 0.5, 0.3];
        let a = AnnualGlare {
            hours: dgps
                .iter()
                .map(|&d| HourGlare {
                    dgp: d,
                    ..Default::default()
                })
                .collect(),
            evaluated: 6,
        };
        let s = a
            .summary(
                &Schedule::from_flags(vec![true, true, true, true, false, true]),
                0.40,
            )
            .unwrap();
        assert_eq!(s.occupied_hours, 5);
        // Below 0.40: 0.2, 0.36, 0.3.
        assert_eq!(s.autonomy, 0.6);
        assert_eq!(s.hours_above, [(0.35, 3), (0.40, 2), (0.45, 1)]);
        assert!(a.summary(&Schedule::always(3), 0.4).is_err());
    }

    #[test]
    fn shape_errors_name_the_sizes() {
        let v = View::from_args("-vta -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180").unwrap();
        let g = Geometry::new(&v, 4, 4).unwrap();
        let vm = Matrix::zeros(15, 3, 3);
        let sky = Matrix::zeros(3, 2, 3);
        let e =
            annual_glare(&CpuBackend::new(), &vm, &sky, &g, &AnnualOptions::default()).unwrap_err();
        assert!(e.to_string().contains("4 x 4 = 16"), "{e}");
        let vm = Matrix::zeros(16, 4, 3);
        let e =
            annual_glare(&CpuBackend::new(), &vm, &sky, &g, &AnnualOptions::default()).unwrap_err();
        assert!(e.to_string().contains("4 columns"), "{e}");
    }
}
