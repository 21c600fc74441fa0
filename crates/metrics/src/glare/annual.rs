//! Annual glare as one call, from files to a year of DGP and its summary:
//! what `daylight glare --annual` does, for any caller.
//!
//! [`run`] reads the operands (a view coefficient matrix, or the
//! three-phase V, T, D, where T may be a WINDOW XML file, whose V.T.D is
//! formed first on the CPU: pixels x sky patches, small next to the sky),
//! the sky matrix and the view; multiplies a chunk of hours at a time on
//! the product backend it is given; evaluates every hour as evalglare
//! would ([`crate::annual`]), first screening the hours with the GPU
//! reduction kernel when it is given a GPU device; and summarises the
//! year over office hours ([`crate::schedule::Schedule::office`]).
//! [`write_outputs`] writes `glare.csv`, `glare_summary.csv` and, for a
//! whole year, the DGP temporal map.
//!
//! The device is the caller's ([`GpuContext`]), so that one device serves
//! a whole run: the products' backend and the screening kernel share it.
//! Built without the `gpu` feature, [`GpuContext`] is a type with no
//! values: callers pass `None` and every hour is evaluated on the host.

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

use daylight_matrix::{io, Backend, CpuBackend, Matrix};
use daylight_scene::view::View;

use super::{Geometry, GlareOptions};
#[cfg(feature = "gpu")]
use crate::annual::annual_glare_screened;
use crate::annual::{annual_glare, AnnualGlare, AnnualOptions, GlareSummary};
use crate::error::{MetricsError, Result};
use crate::plot::{temporal_map, ColorScale};
use crate::schedule::Schedule;

/// The GPU device annual glare may screen hours on.
#[cfg(feature = "gpu")]
pub use daylight_gpu::GpuContext;

/// The GPU device annual glare may screen hours on: without the `gpu`
/// feature there is none (this type has no values).
#[cfg(not(feature = "gpu"))]
#[derive(Debug)]
pub enum GpuContext {}

/// The glare autonomy's limit: occupied hours with DGP below it count.
pub const AUTONOMY_LIMIT: f64 = 0.40;

/// Where the view coefficients come from.
#[derive(Clone, Debug, PartialEq)]
pub enum ViewOperands {
    /// A view matrix (pixels x sky patches), as `daylight matrix view` or
    /// rfluxmtx writes it.
    Direct(PathBuf),
    /// The three-phase operands V (pixels x Klems patches), T (a matrix
    /// file or a WINDOW XML file) and D (Klems patches x sky patches).
    ThreePhase {
        /// The view matrix V.
        v: PathBuf,
        /// The transmission matrix T, or a WINDOW XML file.
        t: PathBuf,
        /// The daylight matrix D.
        d: PathBuf,
    },
}

impl ViewOperands {
    /// The operands of a command line whose last file is the sky: `VIEW.mtx
    /// SKY.smx` or `V.mtx T.mtx|T.xml D.mtx SKY.smx`; the operands and the
    /// sky.
    pub fn from_files(files: &[PathBuf]) -> Result<(ViewOperands, PathBuf)> {
        match files {
            [vm, sky] => Ok((ViewOperands::Direct(vm.clone()), sky.clone())),
            [v, t, d, sky] => Ok((
                ViewOperands::ThreePhase {
                    v: v.clone(),
                    t: t.clone(),
                    d: d.clone(),
                },
                sky.clone(),
            )),
            _ => Err(MetricsError::parameter(
                "annual glare takes VIEW.mtx SKY.smx, or V.mtx T.mtx|T.xml D.mtx SKY.smx",
            )),
        }
    }

    /// The view coefficient matrix: the file read, or V.T.D formed on the
    /// CPU (T first multiplied into D).
    pub fn read(&self) -> Result<Matrix> {
        match self {
            ViewOperands::Direct(p) => Ok(io::read(p)?.0),
            ViewOperands::ThreePhase { v, t, d } => {
                let vm = io::read(v)?.0;
                let t = daylight_bsdf::operand::read_transmission(t).map_err(MetricsError::from)?;
                let d = io::read(d)?.0;
                let cpu = CpuBackend::default();
                Ok(cpu.multiply(&vm, &cpu.multiply(&t, &d)?)?)
            }
        }
    }
}

/// Everything an annual glare run reads, and how it evaluates.
#[derive(Clone, Debug)]
pub struct AnnualGlareInputs {
    /// The view coefficients.
    pub operands: ViewOperands,
    /// The sky matrix (sky patches x hours).
    pub sky: PathBuf,
    /// The view file (.vf) the view matrix was traced for.
    pub view: PathBuf,
    /// The view matrix's picture size (vwrays' -x -y).
    pub width: usize,
    /// See `width`.
    pub height: usize,
    /// The per-hour evaluation and the product chunk.
    pub options: AnnualOptions,
    /// With a GPU device, screen hours with the reduction kernel first
    /// (hours without a pixel above the threshold need no picture on the
    /// host); `false` sends every hour's picture through the host.
    pub screen: bool,
}

impl AnnualGlareInputs {
    /// Inputs with the default evaluation, screening on.
    pub fn new(
        operands: ViewOperands,
        sky: impl Into<PathBuf>,
        view: impl Into<PathBuf>,
        width: usize,
        height: usize,
    ) -> Self {
        AnnualGlareInputs {
            operands,
            sky: sky.into(),
            view: view.into(),
            width,
            height,
            options: AnnualOptions::default(),
            screen: true,
        }
    }

    /// The same inputs evaluated with `glare` in chunks of `chunk_hours`.
    pub fn with_options(mut self, glare: GlareOptions, chunk_hours: usize) -> Self {
        self.options = AnnualOptions { glare, chunk_hours };
        self
    }
}

/// The outcome of [`run`]: every hour's glare, the summary over office
/// hours, and how long the evaluation took (reading not included).
#[derive(Clone, Debug)]
pub struct AnnualGlareRun {
    /// Every hour of the sky.
    pub glare: AnnualGlare,
    /// Glare autonomy and hours above the EN 17037 levels, office hours.
    pub summary: GlareSummary,
    /// Seconds of products and evaluation.
    pub seconds: f64,
    /// The product backend's name.
    pub backend: String,
    /// The view file, as the outputs name it.
    pub view: PathBuf,
}

/// Annual glare of `inputs`, the products on `backend`; with `gpu` (the
/// device `backend` runs on, or any other) and `inputs.screen`, hours are
/// screened by the GPU reduction kernel first.
pub fn run(
    inputs: &AnnualGlareInputs,
    backend: &dyn Backend,
    gpu: Option<&GpuContext>,
) -> Result<AnnualGlareRun> {
    let view = View::from_file(&inputs.view)?;
    let g = Geometry::new(&view, inputs.width, inputs.height)?;
    let vm = inputs.operands.read()?;
    let sky = io::read(&inputs.sky)?.0;
    let t0 = Instant::now();
    let glare = match gpu {
        #[cfg(feature = "gpu")]
        Some(ctx) if inputs.screen => {
            let reduce = daylight_gpu::glare::GlareReduce::new(ctx)?;
            annual_glare_screened(backend, &reduce, &vm, &sky, &g, &inputs.options)?
        }
        _ => annual_glare(backend, &vm, &sky, &g, &inputs.options)?,
    };
    let seconds = t0.elapsed().as_secs_f64();
    let schedule = Schedule::office(glare.hours.len());
    let summary = glare.summary(&schedule, AUTONOMY_LIMIT)?;
    Ok(AnnualGlareRun {
        glare,
        summary,
        seconds,
        backend: backend.name(),
        view: inputs.view.clone(),
    })
}

impl fmt::Display for AnnualGlareRun {
    /// Two lines: hours, time and backend; the summary.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.summary;
        writeln!(
            f,
            "{} hours ({} evaluated) in {:.2} s on {}",
            self.glare.hours.len(),
            self.glare.evaluated,
            self.seconds,
            self.backend
        )?;
        writeln!(
            f,
            "occupied hours {}: glare autonomy (DGP < 0.40) {:.1}%, hours above 0.35: {}, 0.40: {}, 0.45: {}",
            s.occupied_hours,
            100.0 * s.autonomy,
            s.hours_above[0].1,
            s.hours_above[1].1,
            s.hours_above[2].1
        )
    }
}

impl AnnualGlareRun {
    /// `glare.csv`: one line per hour (`hour,dgp,ev,av_lum,sources`).
    pub fn hours_csv(&self) -> String {
        let mut csv = String::from("hour,dgp,ev,av_lum,sources\n");
        for (t, hg) in self.glare.hours.iter().enumerate() {
            csv += &format!(
                "{t},{:.4},{:.2},{:.2},{}\n",
                hg.dgp, hg.ev, hg.average_luminance, hg.sources
            );
        }
        csv
    }

    /// `glare_summary.csv`: the view, occupied hours, glare autonomy (%)
    /// and hours above 0.35, 0.40 and 0.45.
    pub fn summary_csv(&self) -> String {
        let s = &self.summary;
        format!(
            "view,occupied_hours,glare_autonomy_pct,hours_above_0.35,hours_above_0.40,hours_above_0.45\n{},{},{:.2},{},{},{}\n",
            self.view.display(),
            s.occupied_hours,
            100.0 * s.autonomy,
            s.hours_above[0].1,
            s.hours_above[1].1,
            s.hours_above[2].1
        )
    }
}

/// Writes `glare.csv`, `glare_summary.csv` and, when the run has 8760
/// hours, `dgp_temporal.png` into `dir` (created).
pub fn write_outputs(dir: &Path, r: &AnnualGlareRun) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| MetricsError::from(e).in_file(dir))?;
    let write = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| MetricsError::from(e).in_file(p))
    };
    write("glare.csv", r.hours_csv())?;
    write("glare_summary.csv", r.summary_csv())?;
    if r.glare.hours.len() == 8760 {
        temporal_map(
            dir.join("dgp_temporal.png"),
            &r.glare.dgp(),
            &ColorScale::linear(0.15, 0.55),
            &format!("DGP, {}", r.view.display()),
            "DGP",
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use daylight_matrix::{Format, Header};

    /// A day of a 3-patch sky seen by an 8 x 8 fisheye: `run` evaluates the
    /// hours with sky and `write_outputs` writes both tables.
    #[test]
    fn a_day_from_files_to_tables() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path();
        std::fs::write(
            p.join("v.vf"),
            "rview -vta -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180\n",
        )
        .unwrap();
        let h = Header::with_command("test");
        let vm = Matrix::from_fn(64, 3, |px, c| [0.001 * (1 + px % 7 + c) as f32; 3]);
        io::write(p.join("v.mtx"), &vm, &h, Format::Float).unwrap();
        let sky = Matrix::from_fn(3, 24, |r, t| {
            let day = (8..18).contains(&t);
            [if day { (1 + r) as f32 } else { 0.0 }; 3]
        });
        io::write(p.join("sky.smx"), &sky, &h, Format::Float).unwrap();

        let files = [p.join("v.mtx"), p.join("sky.smx")];
        let (ops, sky_path) = ViewOperands::from_files(&files).unwrap();
        let inputs = AnnualGlareInputs::new(ops, sky_path, p.join("v.vf"), 8, 8);
        let r = run(&inputs, &CpuBackend::new(), None).unwrap();
        assert_eq!((r.glare.hours.len(), r.glare.evaluated), (24, 10));
        assert_eq!(r.summary.occupied_hours, 10);
        assert!(r.to_string().starts_with("24 hours (10 evaluated) in "));

        write_outputs(&p.join("out"), &r).unwrap();
        let csv = std::fs::read_to_string(p.join("out/glare.csv")).unwrap();
        assert_eq!(csv.lines().count(), 25);
        assert!(csv.starts_with("hour,dgp,ev,av_lum,sources\n0,"));
        let sum = std::fs::read_to_string(p.join("out/glare_summary.csv")).unwrap();
        assert!(
            sum.lines().nth(1).unwrap().ends_with(",10,100.00,0,0,0"),
            "{sum}"
        );
        assert!(!p.join("out/dgp_temporal.png").exists(), "a day is no year");
    }

    #[test]
    fn two_or_four_operands() {
        let f = |n: usize| {
            (0..n)
                .map(|i| PathBuf::from(format!("{i}.mtx")))
                .collect::<Vec<_>>()
        };
        assert!(matches!(
            ViewOperands::from_files(&f(2)).unwrap().0,
            ViewOperands::Direct(_)
        ));
        let (ops, sky) = ViewOperands::from_files(&f(4)).unwrap();
        assert!(matches!(ops, ViewOperands::ThreePhase { .. }));
        assert_eq!(sky, PathBuf::from("3.mtx"));
        assert!(ViewOperands::from_files(&f(3)).is_err());
    }
}
