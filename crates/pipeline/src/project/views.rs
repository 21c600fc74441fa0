//! The annual products of a view, streamed: images of its hours and the
//! hourly table (eye illuminance, DGP, luminance statistics, glare
//! sources), in memory bounded by the plan's [`ViewBlocks`] whatever the
//! resolution and the number of hours.
//!
//! The hours go a chunk at a time. A chunk's pictures are held in the
//! output's own precision (RGBE for .hdr, so that the table is computed
//! from exactly the pixels written, as evalglare would read them; RGB
//! floats for .exr; luminance alone when no image is written), filled a
//! band of pixels at a time: the band's V, Vd and Cds read back from the
//! cache and multiplied for the chunk's hours, as a sensor block's are.
//! Then every hour of the chunk is evaluated (and encoded) in parallel,
//! as many at once as the plan allows. A pixel's value depends on its own
//! rows only, so the pictures are the same whatever the band and chunk
//! sizes.

use daylight_matrix::product::Backend;
use daylight_matrix::{Format, Header, Matrix};
use daylight_metrics::glare::{evaluate, Geometry, GlareOptions, GlareResult};
use daylight_metrics::hdr::{color_colr, colr_color, encode_colr, luminance};
use daylight_trace::TraceBackend;
use rayon::prelude::*;

use super::config::ImageFormat;
use super::plan::{GridKind, Plan, ViewBlocks};
use super::run::{finite, write_atomic, Observer, Results, StateOf, Transmissions};
use super::ProjectError;

/// Columns of the hourly table, after month, day and hour.
pub const TABLE_COLUMNS: [&str; 6] = [
    "ev_lux",
    "dgp",
    "mean_luminance",
    "p95_luminance",
    "glare_sources",
    "glare_source_sr",
];

/// The pictures of one chunk of hours, hour-major (`hour * pixels +
/// pixel`), in the precision of what is written.
enum Pictures {
    /// RGBE, as .hdr files hold it.
    Colr(Vec<[u8; 4]>),
    /// RGB floats, for .exr.
    Rgb(Vec<[f32; 3]>),
    /// Luminance alone (cd/m2), when only the table is written.
    Luminance(Vec<f32>),
}

impl Pictures {
    fn new(kind: &GridKind, len: usize) -> Pictures {
        match kind {
            GridKind::View {
                images: true,
                format: ImageFormat::Hdr,
                ..
            } => Pictures::Colr(vec![[0; 4]; len]),
            GridKind::View { images: true, .. } => Pictures::Rgb(vec![[0.0; 3]; len]),
            _ => Pictures::Luminance(vec![0.0; len]),
        }
    }

    fn set(&mut self, i: usize, rgb: [f32; 3]) {
        match self {
            Pictures::Colr(v) => v[i] = color_colr(rgb),
            Pictures::Rgb(v) => v[i] = rgb,
            Pictures::Luminance(v) => v[i] = luminance(rgb) as f32,
        }
    }

    fn luminance(&self, i: usize) -> f64 {
        match self {
            Pictures::Colr(v) => luminance(colr_color(v[i])),
            Pictures::Rgb(v) => luminance(v[i]),
            Pictures::Luminance(v) => v[i] as f64,
        }
    }
}

/// One hour's row of the table.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HourRow {
    /// Vertical eye illuminance (lux).
    pub ev: f64,
    /// Daylight glare probability (evalglare's, with the low-light
    /// correction).
    pub dgp: f64,
    /// Solid-angle weighted mean luminance of the view (cd/m2).
    pub mean_luminance: f64,
    /// Solid-angle weighted 95th percentile of the luminance (cd/m2).
    pub p95_luminance: f64,
    /// Glare sources found.
    pub sources: usize,
    /// Their solid angle (sr).
    pub source_omega: f64,
}

impl HourRow {
    /// The row of a glare evaluation of `lum` (picture order) with `g`.
    pub fn of(g: &Geometry, lum: &[f64], r: &GlareResult) -> HourRow {
        HourRow {
            ev: r.ev,
            dgp: r.dgp,
            mean_luminance: r.average_luminance,
            p95_luminance: weighted_percentile(g, lum, 0.95),
            sources: r.sources.len(),
            source_omega: r.source_omega,
        }
    }

    fn values(&self) -> [f64; 6] {
        [
            self.ev,
            self.dgp,
            self.mean_luminance,
            self.p95_luminance,
            self.sources as f64,
            self.source_omega,
        ]
    }
}

/// The luminance below which a share `q` of the view's solid angle lies
/// (pixels the view does not cover left out).
pub fn weighted_percentile(g: &Geometry, lum: &[f64], q: f64) -> f64 {
    let mut v: Vec<(f64, f64)> = Vec::with_capacity(lum.len());
    for y in 0..g.height {
        for x in 0..g.width {
            let i = g.index(x, y);
            if g.valid[i] {
                let l = lum[g.picture_index(x, y)];
                v.push((if l.is_finite() { l } else { 0.0 }, g.omega[i]));
            }
        }
    }
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = v.iter().map(|p| p.1).sum();
    let mut acc = 0.0;
    for (l, w) in &v {
        acc += w;
        if acc >= q * total {
            return *l;
        }
    }
    v[v.len() - 1].0
}

impl Plan {
    /// The products of view `grid`: its images (where asked) and its
    /// hourly table, streamed in chunks of hours and bands of pixels.
    // The grid, the shared matrices, the engines, the two sinks and the
    // shading state: a struct would only rename them.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn view_products(
        &self,
        grid: usize,
        res: &Results,
        ts: &Transmissions,
        (backend, tracer): (&dyn Backend, &dyn TraceBackend),
        out: &mut super::publish::Results,
        obs: &mut dyn Observer,
        state: StateOf,
    ) -> Result<Vec<String>, ProjectError> {
        let g = &self.grids[grid];
        let GridKind::View {
            xres,
            yres,
            hours,
            images,
            format,
            view_args,
            view,
            ..
        } = &g.kind
        else {
            unreachable!("view products of a view")
        };
        if hours.is_empty() {
            return Ok(Vec::new());
        }
        let n = g.senders.len();
        let vb = self
            .resources
            .views
            .iter()
            .find(|b| b.grid == grid)
            .cloned()
            .unwrap_or(ViewBlocks {
                grid,
                chunk_hours: hours.len(),
                band_pixels: n,
                parallel_hours: 1,
                picture_bytes: 12,
            });
        let (chunk_hours, band) = (vb.chunk_hours.max(1), vb.band_pixels.clamp(1, n.max(1)));
        let geometry = Geometry::new(view, *xres, *yres)?;
        let opts = GlareOptions::default();
        let header_lines = if view_args.is_empty() {
            Vec::new()
        } else {
            vec![format!("VIEW= {view_args}")]
        };
        let mut written = Vec::new();
        let mut table: Vec<HourRow> = Vec::with_capacity(hours.len());
        let chunks = hours.len().div_ceil(chunk_hours);
        let bands = n.div_ceil(band);
        obs.start(
            &format!(
                "{}: {} hours in {chunks} chunk{} of {chunk_hours}, bands of {band} pixels",
                g.name,
                hours.len(),
                if chunks == 1 { "" } else { "s" }
            ),
            (chunks * bands) as u64,
        );
        let mut done = 0u64;
        // Each thread of the pool evaluates one hour at a time; a pool
        // of `parallel_hours` bounds how many pictures are evaluated at
        // once.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(vb.parallel_hours.max(1))
            .build()
            .map_err(|e| ProjectError::Unsupported {
                config: self.config_path.clone(),
                message: format!("no threads for the view products: {e}"),
            })?;
        for chunk in hours.chunks(chunk_hours) {
            let mut pictures = Pictures::new(&g.kind, n * chunk.len());
            for first in (0..n).step_by(band) {
                if obs.cancelled() {
                    return Err(ProjectError::Cancelled);
                }
                let range = first..(first + band).min(n);
                let block = self.load_block(grid, range.clone(), tracer, obs)?;
                let (e, _) = self.hourly(&block, res, ts, chunk, backend, state)?;
                drop(block);
                finite(&format!("products of view {} (pixels)", g.name), &e, first)?;
                for p in 0..range.len() {
                    for j in 0..chunk.len() {
                        let c = e.element(p, j);
                        pictures.set(j * n + first + p, [c[0], c[1], c[2]]);
                    }
                }
                done += 1;
                obs.progress(done);
            }
            // Staged and published paths of the chunk's images, named
            // before the parallel part (the results folder records them).
            let paths: Vec<(std::path::PathBuf, std::path::PathBuf)> = if *images {
                chunk
                    .iter()
                    .map(|&rec| {
                        let name = self.image_name(&g.name, rec, *format);
                        (out.staged(&name), out.published(&name))
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let rows: Vec<Result<HourRow, ProjectError>> = pool.install(|| {
                chunk
                    .par_iter()
                    .enumerate()
                    .map(|(j, _)| {
                        let lum: Vec<f64> = (0..n).map(|p| pictures.luminance(j * n + p)).collect();
                        let r = evaluate(&geometry, &lum, &opts)?;
                        let row = HourRow::of(&geometry, &lum, &r);
                        drop(lum);
                        if let Some((staged, published)) = paths.get(j) {
                            let bytes = match &pictures {
                                Pictures::Colr(v) => {
                                    encode_colr(*xres, *yres, &header_lines, &v[j * n..(j + 1) * n])
                                }
                                Pictures::Rgb(v) => {
                                    let flat: Vec<f32> =
                                        v[j * n..(j + 1) * n].iter().flatten().copied().collect();
                                    crate::images::encode(&flat, *xres, *yres, *format, view_args)
                                        .map_err(|message| ProjectError::Config {
                                        path: published.clone(),
                                        message,
                                    })?
                                }
                                Pictures::Luminance(_) => unreachable!("images keep colour"),
                            };
                            write_atomic(staged, &bytes)?;
                        }
                        Ok(row)
                    })
                    .collect()
            });
            for r in rows {
                table.push(r?);
            }
            written.extend(paths.iter().map(|(_, p)| p.display().to_string()));
        }
        written.extend(self.write_view_table(&g.name, hours, &table, out)?);
        Ok(written)
    }

    /// `<view>_MMDD_HHMM.<ext>` of weather record `rec`.
    fn image_name(&self, view: &str, rec: usize, format: ImageFormat) -> String {
        let r = &self.weather.records[rec];
        let ext = match format {
            ImageFormat::Hdr => "hdr",
            ImageFormat::Exr | ImageFormat::ExrHalf => "exr",
        };
        format!(
            "{view}_{:02}{:02}_{:02}{:02}.{ext}",
            r.month,
            r.day,
            r.hour.floor() as u32,
            ((r.hour.fract()) * 60.0).round() as u32
        )
    }

    /// The hourly table of a view: `<view>.glare.csv` (its hours), the
    /// same values as `<view>.glare.mtx` (every weather time step x the
    /// six columns, zero where the hour was not computed), and temporal
    /// maps of DGP and Ev for a year of hourly weather.
    fn write_view_table(
        &self,
        view: &str,
        hours: &[usize],
        table: &[HourRow],
        out: &mut super::publish::Results,
    ) -> Result<Vec<String>, ProjectError> {
        use std::fmt::Write as _;
        let mut written = Vec::new();
        let mut csv = format!("month,day,hour,{}\n", TABLE_COLUMNS.join(","));
        for (&rec, row) in hours.iter().zip(table) {
            let r = &self.weather.records[rec];
            let _ = writeln!(
                csv,
                "{},{},{},{:.2},{:.4},{:.3},{:.3},{},{:.6}",
                r.month,
                r.day,
                r.hour,
                row.ev,
                row.dgp,
                row.mean_luminance,
                row.p95_luminance,
                row.sources,
                row.source_omega
            );
        }
        let name = format!("{view}.glare.csv");
        write_atomic(&out.staged(&name), csv.as_bytes())?;
        written.push(out.published(&name).display().to_string());

        let steps = self.weather.records.len();
        let mut m = Matrix::zeros(steps, TABLE_COLUMNS.len(), 1);
        for (&rec, row) in hours.iter().zip(table) {
            m.row_mut(rec)
                .iter_mut()
                .zip(row.values())
                .for_each(|(o, v)| *o = v as f32);
        }
        let name = format!("{view}.glare.mtx");
        let header = Header::with_command(format!(
            "daylight run {} (view {view}: per weather time step {}; zero where not computed)",
            self.config_path.display(),
            TABLE_COLUMNS.join(" ")
        ));
        let mut bytes = Vec::new();
        daylight_matrix::io::write_to(&mut bytes, &m, &header, Format::Ascii)?;
        write_atomic(&out.staged(&name), &bytes)?;
        written.push(out.published(&name).display().to_string());

        if steps == 8760 {
            use daylight_metrics::plot::{temporal_map, ColorScale};
            let series = |f: fn(&HourRow) -> f64| -> Vec<f64> {
                let mut v = vec![0.0; steps];
                for (&rec, row) in hours.iter().zip(table) {
                    v[rec] = f(row);
                }
                v
            };
            let maps = [
                (
                    format!("{view}.dgp.png"),
                    series(|r| r.dgp),
                    ColorScale::linear(0.0, 0.6),
                    format!("{view}: DGP per hour"),
                    "DGP",
                ),
                (
                    format!("{view}.ev.png"),
                    series(|r| r.ev),
                    ColorScale::linear(0.0, 10000.0),
                    format!("{view}: eye illuminance per hour"),
                    "lux",
                ),
            ];
            for (name, values, scale, title, unit) in maps {
                let staged = out.staged(&name);
                temporal_map(&staged, &values, &scale, &title, unit)?;
                written.push(out.published(&name).display().to_string());
            }
        }
        Ok(written)
    }
}
