//! Coefficient matrices traced one at a time, as `daylight matrix
//! dc|view|daylight|sun` makes them (the job of rcontrib and rfluxmtx),
//! so that a Radiance user can compare step by step and an embedding tool
//! can make any of them: [`trace`] does the whole job from files; the
//! pieces ([`load`], [`senders`], [`windows`]) are here for callers that
//! hold their own scene.
//!
//! Senders are sensors (`x y z dx dy dz` per line) or the pixels of a view
//! (scanlines from the top, as vwrays; a pixel outside a fisheye's circle
//! is a zero row). Windows are every polygon of one material (a window
//! group), with the Klems frame of that material.

use std::path::{Path, PathBuf};
use std::time::Instant;

use daylight_matrix::Matrix;
use daylight_scene::sensors::read_pts;
use daylight_scene::view::{View, ViewSetup};
use daylight_scene::{ParseOptions, Scene, SceneError};
use daylight_sky::{ReinhartSky, SkyError};
use daylight_trace::{
    bsdf_windows, load_scene, window_of_material, LoadError, Receivers, Sender, TraceBackend,
    TraceError, TraceParams, TraceScene, Window, WindowError,
};

use crate::backend::{BackendError, Choice, Engines};
use crate::images::{self, ImageFormat};

/// Why a matrix could not be made; each names the file or the value.
#[derive(Debug, thiserror::Error)]
pub enum CoefficientError {
    /// The scene did not load.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// Sensors or the view file.
    #[error(transparent)]
    Senders(#[from] SceneError),
    /// The sky subdivision.
    #[error(transparent)]
    Sky(#[from] SkyError),
    /// A window group's geometry.
    #[error(transparent)]
    Window(#[from] WindowError),
    /// No window polygon was found.
    #[error("{0}")]
    NoWindow(String),
    /// The engine could not be made.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The tracer failed, or does not trace what was asked.
    #[error(transparent)]
    Trace(#[from] TraceError),
    /// Stacking the blocks.
    #[error(transparent)]
    Matrix(#[from] daylight_matrix::MatrixError),
    /// An image of a column could not be written.
    #[error("{path}: {message}")]
    Image {
        /// The image file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// The scene files of a matrix job.
#[derive(Clone, Debug, Default)]
pub struct SceneInput {
    /// Radiance scene and material files, in order.
    pub files: Vec<PathBuf>,
    /// Unsupported primitive types are warnings, not errors.
    pub allow_unsupported: bool,
    /// Where files named inside the scene files are looked for.
    pub search: daylight_scene::SearchPath,
}

/// Whose rows a matrix has.
#[derive(Clone, Debug)]
pub enum Senders {
    /// One row per sensor of a points file.
    Sensors(PathBuf),
    /// One row per pixel of a view file at a resolution.
    View {
        /// The view file (.vf, rvu options).
        file: PathBuf,
        /// Width in pixels.
        xres: usize,
        /// Height in pixels.
        yres: usize,
    },
}

/// Which polygons are the window groups.
#[derive(Clone, Debug, Default)]
pub enum WindowSelect {
    /// Every BSDF material's polygons, one group each (its own frame).
    #[default]
    EveryBsdf,
    /// The polygons of one material; `up` is the Klems frame's up vector
    /// when the material is not a BSDF with one of its own.
    Material {
        /// The material's name.
        name: String,
        /// The up vector.
        up: [f64; 3],
    },
}

/// Which matrix to trace.
#[derive(Clone, Debug)]
pub enum MatrixKind {
    /// Daylight coefficients of sensors to the Reinhart MF:`mf` sky.
    Dc {
        /// The sensor file.
        sensors: PathBuf,
        /// Reinhart subdivision.
        mf: usize,
    },
    /// The view matrix V: senders to the 145 Klems patches of each window
    /// group (rfluxmtx with an `h=kf` receiver facing the room).
    View {
        /// The rows.
        senders: Senders,
        /// The window groups.
        windows: WindowSelect,
    },
    /// The daylight matrix D: each window group's incident Klems patches
    /// to the sky, one block of 145 rows per group.
    Daylight {
        /// The window groups.
        windows: WindowSelect,
        /// Reinhart subdivision.
        mf: usize,
    },
    /// Sun coefficients Cds: the direct light of each MF:`mf` patch-centre
    /// sun (column 0, the ground, is zero).
    Sun {
        /// The rows.
        senders: Senders,
        /// Reinhart subdivision of the sun positions.
        mf: usize,
        /// Shadow rays per sun: 1 to its centre, more to sample its disk.
        disk: u32,
    },
}

/// A matrix job: the scene, what to trace, how, and on which engine.
#[derive(Clone, Debug)]
pub struct MatrixJob {
    /// The scene.
    pub scene: SceneInput,
    /// The matrix.
    pub kind: MatrixKind,
    /// Bounces, samples per sender (or per Klems patch for D), weight
    /// limit, seed, black room.
    pub params: TraceParams,
    /// The tracer engine.
    pub backend: Choice,
}

/// A traced matrix and how it was made.
#[derive(Debug)]
pub struct Traced {
    /// The matrix.
    pub matrix: Matrix,
    /// The engine that traced it (after any `auto` fallback).
    pub engine: String,
    /// Paths started (or shadow rays, for Cds).
    pub paths: u64,
    /// Wall time of the tracing alone, in seconds.
    pub seconds: f64,
    /// The scene's warnings.
    pub warnings: Vec<String>,
    /// One-line notices of the choices `auto` made.
    pub notices: Vec<String>,
}

/// Loads the scene for tracing, with its parse warnings as text.
pub fn load(input: &SceneInput) -> Result<(Scene, TraceScene, Vec<String>), CoefficientError> {
    let opts = ParseOptions {
        allow_unsupported: input.allow_unsupported,
        search: input.search.clone(),
        ..ParseOptions::default()
    };
    let (scene, tracer) = load_scene(&input.files, &opts)?;
    let warnings = scene.warnings.iter().map(|w| w.to_string()).collect();
    Ok((scene, tracer, warnings))
}

/// One sender per pixel of `setup` at `xres x yres`, scanlines from the
/// top; a pixel outside a fisheye's circle is a zero ray (a zero row, as
/// vwrays).
pub fn pixel_senders(setup: &ViewSetup, xres: usize, yres: usize) -> Vec<Sender> {
    setup
        .pixel_rays(xres, yres)
        .into_iter()
        .map(|r| match r {
            Some(r) => Sender::Ray {
                origin: r.origin,
                dir: r.dir,
            },
            None => Sender::Ray {
                origin: [0.0; 3],
                dir: [0.0; 3],
            },
        })
        .collect()
}

/// Strata per pixel with jitter: 2 x 2.
pub const JITTER_STRATA: usize = 4;

/// The senders of pixels `pixels` (scanlines from the top, as
/// [`pixel_senders`]) with jitter `jitter` (0 to 1, as `vwrays -pj`):
/// [`JITTER_STRATA`] per pixel, pixel by pixel, each at its 2 x 2
/// stratum's centre moved by up to `jitter` of the stratum each way. The
/// moves come from a hash of the pixel and stratum, so a pixel's senders
/// do not depend on which range asked for them.
pub fn jittered_pixel_senders(
    setup: &ViewSetup,
    xres: usize,
    yres: usize,
    jitter: f64,
    pixels: std::ops::Range<usize>,
) -> Vec<Sender> {
    let side = 2usize;
    let mut out = Vec::with_capacity(pixels.len() * JITTER_STRATA);
    for p in pixels {
        // Scanline `row` from the top is image y from the bottom.
        let (row, x) = (p / xres, p % xres);
        let y = yres - 1 - row;
        for k in 0..JITTER_STRATA {
            let (sx, sy) = (k % side, k / side);
            let h = splitmix(((p as u64) << 8) | k as u64);
            let u = (h >> 40) as f64 / (1u64 << 24) as f64 - 0.5;
            let v = ((h >> 16) & 0xff_ffff) as f64 / (1u64 << 24) as f64 - 0.5;
            let fx = (sx as f64 + 0.5 + jitter * u) / side as f64;
            let fy = (sy as f64 + 0.5 + jitter * v) / side as f64;
            out.push(
                match setup.ray((x as f64 + fx) / xres as f64, (y as f64 + fy) / yres as f64) {
                    Some(r) => Sender::Ray {
                        origin: r.origin,
                        dir: r.dir,
                    },
                    None => Sender::Ray {
                        origin: [0.0; 3],
                        dir: [0.0; 3],
                    },
                },
            );
        }
    }
    out
}

/// SplitMix64: a well-mixed 64-bit hash of `x`.
fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The mean of each run of `k` rows of `m` (a pixel's strata).
pub fn mean_of_strata(m: &Matrix, k: usize) -> Matrix {
    let n = m.rows() / k;
    let mut out = Matrix::zeros(n, m.cols(), m.ncomp());
    for p in 0..n {
        let row = out.row_mut(p);
        for s in 0..k {
            for (o, v) in row.iter_mut().zip(m.row(p * k + s)) {
                *o += v;
            }
        }
        row.iter_mut().for_each(|o| *o /= k as f32);
    }
    out
}

/// Per-patch sun coefficients of strata senders merged into their
/// pixels': the rows of one (pixel, window, patch) summed over the `k`
/// strata and divided by `k`, each pixel's no-window row first.
pub fn merge_sun_strata(
    c: &daylight_trace::WindowSunCoefficients,
    k: usize,
) -> daylight_trace::WindowSunCoefficients {
    use std::collections::BTreeMap;
    let suns = c.values.cols();
    let ncomp = c.values.ncomp();
    // (pixel, window as sorted key with NO_WINDOW first, patch) -> row.
    let mut rows: BTreeMap<(u32, u64, u32), Vec<f32>> = BTreeMap::new();
    for (r, id) in c.rows.iter().enumerate() {
        let w = if id[1] == daylight_trace::NO_WINDOW {
            0
        } else {
            id[1] as u64 + 1
        };
        let acc = rows
            .entry((id[0] / k as u32, w, id[2]))
            .or_insert_with(|| vec![0.0; suns * ncomp]);
        for (a, v) in acc.iter_mut().zip(c.values.row(r)) {
            *a += v;
        }
    }
    let mut values = Matrix::zeros(rows.len(), suns, ncomp);
    let mut ids = Vec::with_capacity(rows.len());
    for (i, ((p, w, patch), acc)) in rows.into_iter().enumerate() {
        let w = if w == 0 {
            daylight_trace::NO_WINDOW
        } else {
            (w - 1) as u32
        };
        ids.push([p, w, patch]);
        for (o, a) in values.row_mut(i).iter_mut().zip(acc) {
            *o = a / k as f32;
        }
    }
    daylight_trace::WindowSunCoefficients { rows: ids, values }
}

/// The senders of `s`, read.
pub fn senders(s: &Senders) -> Result<Vec<Sender>, CoefficientError> {
    Ok(match s {
        Senders::Sensors(p) => read_pts(p)?
            .iter()
            .map(|s| Sender::Sensor {
                origin: s.pos,
                normal: s.dir,
            })
            .collect(),
        Senders::View { file, xres, yres } => {
            pixel_senders(&View::from_file(file)?.setup()?, *xres, *yres)
        }
    })
}

/// The window groups `select` names in `scene`; at least one.
pub fn windows(scene: &Scene, select: &WindowSelect) -> Result<Vec<Window>, CoefficientError> {
    let found: Vec<Window> = match select {
        WindowSelect::Material { name, up } => {
            window_of_material(scene, name, *up)?.into_iter().collect()
        }
        WindowSelect::EveryBsdf => bsdf_windows(scene)?,
    };
    if found.is_empty() {
        return Err(CoefficientError::NoWindow(match select {
            WindowSelect::Material { name, .. } => {
                format!("no polygon of material {name:?} in the scene")
            }
            WindowSelect::EveryBsdf => "the scene has no polygon with a BSDF material; name the window's material with --window".into(),
        }));
    }
    Ok(found)
}

/// Traces the matrix of `job`: loads the scene and the senders, opens
/// the engine (`auto` falls back to the CPU with a notice for what the
/// GPU does not trace; `gpu` never does) and traces.
pub fn trace(job: &MatrixJob) -> Result<Traced, CoefficientError> {
    let (scene, tracer_scene, warnings) = load(&job.scene)?;
    let mut engines = Engines::open(Choice::Cpu, job.backend)?;
    let mut notices = engines.take_notices();
    let tracer = engines.tracer();
    let p = &job.params;
    let samples = u64::from(p.samples);
    let start = Instant::now();
    let (matrix, paths, disk) = match &job.kind {
        MatrixKind::Dc { sensors, mf } => {
            let senders = senders(&Senders::Sensors(sensors.clone()))?;
            let rec = Receivers::sky(ReinhartSky::new(*mf)?);
            let m = tracer.trace(&tracer_scene, &senders, &rec, p)?;
            (m, senders.len() as u64 * samples, 1)
        }
        MatrixKind::View {
            senders: s,
            windows: w,
        } => {
            let senders = senders(s)?;
            let mut rec = Receivers::none();
            for w in windows(&scene, w)? {
                rec = rec.with_window(w).0;
            }
            let m = tracer.trace(&tracer_scene, &senders, &rec, p)?;
            (m, senders.len() as u64 * samples, 1)
        }
        MatrixKind::Daylight { windows: w, mf } => {
            let groups = windows(&scene, w)?;
            let rec = Receivers::sky(ReinhartSky::new(*mf)?);
            // One block of 145 rows per window group, stacked.
            let mut blocks = Vec::new();
            for g in &groups {
                blocks.push(tracer.trace_window(&tracer_scene, g, &rec, p)?);
            }
            let m = Matrix::stack_rows(&blocks)?;
            let paths = m.rows() as u64 * samples;
            (m, paths, 1)
        }
        MatrixKind::Sun {
            senders: s,
            mf,
            disk,
        } => {
            let senders = senders(s)?;
            let suns = sun_directions(*mf)?;
            let m = if *disk > 1 {
                tracer.sun_coefficients_disk(&tracer_scene, &senders, &suns, *disk)?
            } else {
                tracer.sun_coefficients(&tracer_scene, &senders, &suns)?
            };
            let pairs = (senders.len() * suns.len()) as u64 * u64::from(*disk);
            (m, pairs, *disk)
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let fell_back = tracer.take_notices();
    let mut engine = if fell_back.is_empty() {
        tracer.name()
    } else {
        "cpu".to_string()
    };
    if disk > 1 {
        engine = format!("{engine}, {disk} rays per sun disk");
    }
    notices.extend(fell_back);
    Ok(Traced {
        matrix,
        engine,
        paths,
        seconds,
        warnings,
        notices,
    })
}

/// The directions of the MF:`mf` patch-centre suns, one per sky-matrix
/// row: a zero direction for the ground (row 0), so its column is zero.
pub fn sun_directions(mf: usize) -> Result<Vec<[f64; 3]>, CoefficientError> {
    let sky = ReinhartSky::new(mf)?;
    Ok((0..sky.len())
        .map(|p| if p == 0 { [0.0; 3] } else { sky.direction(p) })
        .collect())
}

/// Writes one .hdr image per column of a view matrix into `dir`
/// (`view_000.hdr`, ..., as rfluxmtx -o view_%03d.hdr), each atomically,
/// with the view of `view_file` in its header. Returns the number written.
pub fn column_images(
    m: &Matrix,
    view_file: &Path,
    xres: usize,
    yres: usize,
    dir: &Path,
) -> Result<usize, CoefficientError> {
    let io = |path: &Path, e: &dyn std::fmt::Display| CoefficientError::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let text = std::fs::read_to_string(view_file).map_err(|e| io(view_file, &e))?;
    let args = images::view_args(&text);
    std::fs::create_dir_all(dir).map_err(|e| io(dir, &e))?;
    for c in 0..m.cols() {
        let pixels: Vec<f32> = (0..m.rows())
            .flat_map(|r| m.element(r, c).to_vec())
            .collect();
        let path = dir.join(format!("view_{c:03}.hdr"));
        let bytes = images::encode(&pixels, xres, yres, ImageFormat::Hdr, &args)
            .map_err(|e| io(&path, &e))?;
        let mut tmp = crate::files::temp_in(dir).map_err(|e| io(&path, &e))?;
        std::io::Write::write_all(&mut tmp, &bytes).map_err(|e| io(&path, &e))?;
        tmp.persist(&path).map_err(|e| io(&path, &e.error))?;
    }
    Ok(m.cols())
}
