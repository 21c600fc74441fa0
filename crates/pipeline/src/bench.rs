//! The benchmark harness behind `daylight bench`: the same inputs through
//! every backend in one run, with a correctness column beside each time.
//!
//! Inputs are synthetic but shaped like real work: a coefficient matrix of
//! values spanning several decades, and a year of sky (8760 hours) whose
//! night hours (before 6:00 and from 18:00) are zero, as in a real sky
//! matrix, so the zero-column skipping counts as it does in practice.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use daylight_matrix::io;
use daylight_matrix::{
    Backend, BandSink, CpuBackend, Format, Header, Matrix, MatrixError, SunColumn, SunSky,
};

/// Hours in the benchmark year.
pub const HOURS: usize = 8760;

/// A deterministic generator (xorshift), so every run multiplies the same numbers.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `rows x cols` coefficients spanning 1e-6 .. 1e-1.
pub fn coefficients(rows: usize, cols: usize, seed: u64) -> Matrix {
    let mut r = Rng(seed | 1);
    Matrix::from_fn(rows, cols, |_, _| {
        let mut v = || 10f64.powf(-6.0 + 5.0 * r.next()) as f32;
        [v(), v(), v()]
    })
}

/// `true` for the benchmark's daylight hours (6:00 to 18:00).
pub fn is_day(hour: usize) -> bool {
    (6..18).contains(&(hour % 24))
}

/// A sky of `patches` rows and 8760 hours, zero at night.
pub fn sky(patches: usize, seed: u64) -> Matrix {
    let mut r = Rng(seed | 1);
    Matrix::from_fn(patches, HOURS, |_, t| {
        if is_day(t) {
            let v = (1.0 + 50.0 * r.next()) as f32;
            [v, v * 1.02, v * 1.1]
        } else {
            [0.0; 3]
        }
    })
}

/// A sun-only sky over `patches` rows: one sun per daylight hour.
pub fn sun_sky(patches: usize, seed: u64) -> SunSky {
    let mut r = Rng(seed | 1);
    let hours = (0..HOURS)
        .map(|t| {
            is_day(t).then(|| {
                let patch = 1 + (r.next() * (patches - 1) as f64) as u32;
                let v = (1e5 + 1e7 * r.next()) as f32;
                SunColumn {
                    patch: patch.min(patches as u32 - 1),
                    value: [v, v, v],
                }
            })
        })
        .collect();
    SunSky::new(patches, hours).expect("patches are in range")
}

/// One timed run.
#[derive(Clone, Debug)]
pub struct Timing {
    /// Who ran it (backend name or external tool).
    pub who: String,
    /// Wall time in seconds.
    pub seconds: f64,
    /// Sum of every output value (f64): equal sums, equal answers.
    pub checksum: f64,
    /// Largest difference from the reference run, relative to the largest
    /// value of its row (`None` for the reference itself).
    pub max_error: Option<f64>,
}

/// A sink that keeps per-row sums of a product and its total: what the
/// benchmark keeps instead of the product (a 256x256 image over a year is
/// 7 GB).
#[derive(Default)]
pub struct RowSums {
    width: usize,
    /// Sum of each row.
    pub rows: Vec<f64>,
}

impl RowSums {
    fn checksum(&self) -> f64 {
        self.rows.iter().sum()
    }

    /// Largest |self - reference| of a row sum, relative to the reference's.
    fn error_against(&self, reference: &RowSums) -> f64 {
        self.rows
            .iter()
            .zip(&reference.rows)
            .map(|(a, b)| {
                if *b == 0.0 {
                    (a - b).abs()
                } else {
                    ((a - b) / b).abs()
                }
            })
            .fold(0.0, f64::max)
    }
}

impl BandSink for RowSums {
    fn begin(&mut self, rows: usize, cols: usize, ncomp: usize) -> Result<(), MatrixError> {
        self.width = cols * ncomp;
        self.rows = vec![0.0; rows];
        Ok(())
    }

    fn band(&mut self, first: usize, values: &[f32]) -> Result<(), MatrixError> {
        for (i, row) in values.chunks(self.width.max(1)).enumerate() {
            self.rows[first + i] = row.iter().map(|&v| v as f64).sum();
        }
        Ok(())
    }
}

/// Times `a . b` on each backend (the first is the reference), reducing the
/// product to row sums so any size fits in memory.
pub fn time_products(
    backends: &[&dyn Backend],
    a: &Matrix,
    b: &Matrix,
) -> Result<Vec<Timing>, MatrixError> {
    let mut out = Vec::new();
    let mut reference: Option<RowSums> = None;
    for be in backends {
        let start = Instant::now();
        let mut sums = RowSums::default();
        be.multiply_into(a, b, &mut sums)?;
        let seconds = start.elapsed().as_secs_f64();
        let max_error = reference.as_ref().map(|r| sums.error_against(r));
        out.push(Timing {
            who: be.name(),
            seconds,
            checksum: sums.checksum(),
            max_error,
        });
        reference.get_or_insert(sums);
    }
    Ok(out)
}

/// Times the sun product as a gather, and (when `dense` is given) the same
/// product as a dense multiply on that backend, for comparison.
pub fn time_sun(
    cds: &Matrix,
    sun: &SunSky,
    dense: Option<&dyn Backend>,
) -> Result<Vec<Timing>, MatrixError> {
    let start = Instant::now();
    let mut gathered = RowSums::default();
    sun.product_into(cds, 32 << 20, &mut gathered)?;
    let mut out = vec![Timing {
        who: "cpu gather (one sun per hour)".into(),
        seconds: start.elapsed().as_secs_f64(),
        checksum: gathered.checksum(),
        max_error: None,
    }];
    if let Some(be) = dense {
        let s = sun.to_dense();
        let start = Instant::now();
        let mut sums = RowSums::default();
        be.multiply_into(cds, &s, &mut sums)?;
        out.push(Timing {
            who: format!("{} dense", be.name()),
            seconds: start.elapsed().as_secs_f64(),
            checksum: sums.checksum(),
            max_error: Some(sums.error_against(&gathered)),
        });
    }
    Ok(out)
}

/// Multiply-adds of `a . b` after skipping zero rows, columns and inner indices.
pub fn work(a: &Matrix, b: &Matrix) -> f64 {
    let p = daylight_matrix::ProductPlan::new(a, b);
    (p.rows.len() * p.inner.len() * p.cols.len() * a.ncomp()) as f64
}

/// Runs the same job as a file-to-file command twice: our `daylight
/// timestep` (the executable `ours`) and Radiance's `dctimestep`, both
/// writing `format`, in `dir`, each `repeat` times (interleaved; the median
/// is reported). Compares their outputs element by element.
pub fn time_against_dctimestep(
    ours: &Path,
    dir: &Path,
    operands: &[(&str, &Matrix)],
    format: Format,
    backend: &str,
    repeat: usize,
) -> Result<Vec<Timing>, String> {
    let mut names = Vec::new();
    for (name, m) in operands {
        let p = dir.join(format!("{name}.mtx"));
        io::write(
            &p,
            m,
            &Header::with_command("daylight bench"),
            Format::Float,
        )
        .map_err(|e| e.to_string())?;
        names.push(p);
    }
    let flag = match format {
        Format::Ascii => "-oa",
        Format::Float => "-of",
        Format::Double => "-od",
        Format::BFloat16 => return Err("dctimestep writes no bfloat16".into()),
    };
    let ours_out = dir.join("ours.mtx");
    let theirs_out = dir.join("dctimestep.mtx");

    // Each tool runs `repeat` times, interleaved, and the median counts:
    // the first run after the inputs were written pays for the page cache.
    let repeat = repeat.max(1);
    let run_ours = || -> Result<f64, String> {
        let start = Instant::now();
        let st = Command::new(ours)
            .arg("timestep")
            .args(&names)
            .args([
                "-o",
                ours_out.to_str().unwrap(),
                "--format",
                format.header_name(),
                "--backend",
                backend,
            ])
            .status()
            .map_err(|e| format!("cannot run {}: {e}", ours.display()))?;
        if !st.success() {
            return Err("daylight timestep failed".into());
        }
        Ok(start.elapsed().as_secs_f64())
    };
    let run_theirs = || -> Result<f64, String> {
        let start = Instant::now();
        let out = std::fs::File::create(&theirs_out).map_err(|e| e.to_string())?;
        let st = Command::new("dctimestep")
            .arg(flag)
            .args(&names)
            .stdout(out)
            .status()
            .map_err(|e| format!("cannot run dctimestep (is Radiance on PATH?): {e}"))?;
        if !st.success() {
            return Err("dctimestep failed".into());
        }
        Ok(start.elapsed().as_secs_f64())
    };
    let (mut t_ours, mut t_theirs) = (Vec::new(), Vec::new());
    for _ in 0..repeat {
        t_ours.push(run_ours()?);
        t_theirs.push(run_theirs()?);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (t_ours, t_theirs) = (median(&mut t_ours), median(&mut t_theirs));

    let (a, _) = io::read(&ours_out).map_err(|e| e.to_string())?;
    let (b, _) = io::read(&theirs_out).map_err(|e| e.to_string())?;
    let sum = |m: &Matrix| m.data().iter().map(|&v| v as f64).sum::<f64>();
    let mut err = 0f64;
    for r in 0..a.rows() {
        let scale = b.row(r).iter().fold(0f64, |m, &v| m.max(v.abs() as f64));
        for (x, y) in a.row(r).iter().zip(b.row(r)) {
            if scale > 0.0 {
                err = err.max((*x as f64 - *y as f64).abs() / scale);
            }
        }
    }
    for p in names.iter().chain([&ours_out, &theirs_out]) {
        let _ = std::fs::remove_file(p);
    }
    Ok(vec![
        Timing {
            who: format!(
                "daylight timestep --backend {backend} (file to file, median of {repeat})"
            ),
            seconds: t_ours,
            checksum: sum(&a),
            max_error: Some(err),
        },
        Timing {
            who: format!("dctimestep (Radiance, file to file, median of {repeat})"),
            seconds: t_theirs,
            checksum: sum(&b),
            max_error: None,
        },
    ])
}

/// Why a benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A product failed, or its inputs did not fit.
    #[error(transparent)]
    Matrix(#[from] MatrixError),
    /// The GPU device or its kernels.
    #[cfg(feature = "gpu")]
    #[error(transparent)]
    Gpu(#[from] daylight_gpu::GpuError),
    /// The GPU was asked for (`gpu`) and there is none.
    #[error("no GPU adapter found")]
    NoAdapter,
    /// A case name that is not `sensors`, `image` or `sun`.
    #[error("unknown case {0:?} (sensors, image or sun)")]
    UnknownCase(String),
    /// The temporary folder of the comparison with dctimestep.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The comparison with dctimestep (running either tool, reading its output).
    #[error("{0}")]
    Dctimestep(String),
}

/// The backends a benchmark times: the CPU reference first, then the GPU.
pub struct Backends {
    cpu: CpuBackend,
    /// The GPU's product backend and its adapter's name.
    gpu: Option<(Box<dyn Backend>, String)>,
    time_cpu: bool,
}

impl Backends {
    /// The backends of `which`: `cpu`, `gpu` or `both` (the CPU is the
    /// reference). Without an adapter, `gpu` is an error and `both` times
    /// the CPU alone, with a one-line notice (the caller prints it).
    pub fn open(which: &str) -> Result<(Backends, Option<String>), BenchError> {
        let mut notice = None;
        let gpu = if which == "cpu" {
            None
        } else {
            #[cfg(feature = "gpu")]
            let found = match daylight_gpu::GpuContext::request()? {
                Some(ctx) => {
                    let name = ctx.adapter_name();
                    let b: Box<dyn Backend> = Box::new(daylight_gpu::GpuBackend::new(ctx)?);
                    Some((b, name))
                }
                None => None,
            };
            // Built without the `gpu` feature: no adapter to find.
            #[cfg(not(feature = "gpu"))]
            let found: Option<(Box<dyn Backend>, String)> = None;
            match found {
                Some(g) => Some(g),
                None if which == "gpu" => return Err(BenchError::NoAdapter),
                None => {
                    notice = Some("no GPU adapter found; timing the CPU only".to_string());
                    None
                }
            }
        };
        let b = Backends {
            cpu: CpuBackend::new(),
            gpu,
            time_cpu: which != "gpu",
        };
        Ok((b, notice))
    }

    /// The backends timed, the reference first.
    pub fn timed(&self) -> Vec<&dyn Backend> {
        let mut v: Vec<&dyn Backend> = Vec::new();
        if self.time_cpu {
            v.push(&self.cpu);
        }
        if let Some((g, _)) = &self.gpu {
            v.push(g.as_ref());
        }
        v
    }

    /// `machine: N logical CPUs; adapter: NAME` (`none` without a GPU).
    pub fn machine(&self) -> String {
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let adapter = self
            .gpu
            .as_ref()
            .map_or("none".into(), |(_, name)| name.clone());
        format!("machine: {cpus} logical CPUs; adapter: {adapter}")
    }
}

/// The settings of `daylight bench timestep`.
#[derive(Clone, Debug)]
pub struct TimestepBench {
    /// Sensors (rows) of the sensors and sun cases.
    pub sensors: usize,
    /// Pixels of the image case.
    pub pixels: usize,
    /// Also time Radiance's dctimestep (on PATH) against `daylight
    /// timestep`, file to file.
    pub radiance: bool,
    /// The output format of that comparison.
    pub format: Format,
    /// Runs of each tool in that comparison (the median counts).
    pub repeat: usize,
    /// Also time the sun product densely on the CPU (slow by nature).
    pub dense_sun: bool,
    /// The `daylight` executable the comparison runs.
    pub exe: std::path::PathBuf,
}

/// A table of timings, as the benchmark prints it (Markdown).
#[derive(Clone, Debug)]
pub struct TimingTable {
    /// The line above the table, if any.
    pub caption: Option<String>,
    /// The runs, the reference first.
    pub timings: Vec<Timing>,
    /// Floating-point operations and bytes moved, for the GFLOP/s and
    /// GB/s columns (and the first / second ratio).
    pub flops_bytes: Option<(f64, f64)>,
    /// A comparison with dctimestep: the speed-up line below.
    pub against_dctimestep: bool,
}

/// One case's results: its heading and its tables.
#[derive(Clone, Debug)]
pub struct CaseReport {
    /// What was multiplied, e.g. `sensors: DC(1000 x 146) . S(146 x 8760), ...`.
    pub heading: String,
    /// The tables, in order.
    pub tables: Vec<TimingTable>,
}

impl std::fmt::Display for TimingTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = &self.timings;
        if let Some(c) = &self.caption {
            writeln!(f, "\n{c}:")?;
        }
        writeln!(
            f,
            "| who | time (s) | GFLOP/s | GB/s | checksum | max error vs first |"
        )?;
        writeln!(f, "|---|---|---|---|---|---|")?;
        for x in t {
            let (gf, gb) = self
                .flops_bytes
                .map_or(("-".into(), "-".into()), |(fl, b)| {
                    (
                        format!("{:.2}", fl / x.seconds / 1e9),
                        format!("{:.2}", b / x.seconds / 1e9),
                    )
                });
            let err = x
                .max_error
                .map_or("reference".into(), |e| format!("{e:.1e}"));
            writeln!(
                f,
                "| {} | {:.3} | {gf} | {gb} | {:.9e} | {err} |",
                x.who, x.seconds, x.checksum
            )?;
        }
        if t.len() > 1 && self.flops_bytes.is_some() {
            writeln!(
                f,
                "ratio (first / second): {:.2}",
                t[0].seconds / t[1].seconds
            )?;
        }
        if self.against_dctimestep {
            writeln!(
                f,
                "speed-up over dctimestep: {:.1}x",
                t[1].seconds / t[0].seconds
            )?;
        }
        Ok(())
    }
}

impl std::fmt::Display for CaseReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "\n## {}", self.heading)?;
        for t in &self.tables {
            write!(f, "{t}")?;
        }
        Ok(())
    }
}

impl TimestepBench {
    /// Runs case `case` (`sensors`, `image` or `sun`) on `backends`.
    ///
    /// - sensors, image: `DC(N x 146) . S(146 x 8760)`, N the sensors or
    ///   the pixels, reduced to row sums.
    /// - sun: `Cds(N x 5186) . Ssun(5186 x 8760)`, one sun per daylight
    ///   hour: a gather, and with `dense_sun` the dense CPU product.
    pub fn run_case(&self, case: &str, backends: &Backends) -> Result<CaseReport, BenchError> {
        match case {
            "sensors" | "image" => {
                let n = if case == "sensors" {
                    self.sensors
                } else {
                    self.pixels
                };
                let dc = coefficients(n, 146, 1);
                let sky = sky(146, 2);
                let work = work(&dc, &sky);
                let bytes = ((n * 146 + 146 * HOURS + n * HOURS) * 3 * 4) as f64;
                let mut tables = vec![TimingTable {
                    caption: None,
                    timings: time_products(&backends.timed(), &dc, &sky)?,
                    flops_bytes: Some((2.0 * work, bytes)),
                    against_dctimestep: false,
                }];
                if self.radiance && case == "sensors" {
                    let caption = format!("file to file, FORMAT={}", self.format.header_name());
                    tables.push(self.against_dctimestep(&[("dc", &dc), ("sky", &sky)], caption)?);
                }
                Ok(CaseReport {
                    heading: format!("{case}: DC({n} x 146) . S(146 x {HOURS}), {work} multiply-adds after skipping night"),
                    tables,
                })
            }
            "sun" => {
                let cds = coefficients(self.sensors, 5186, 3);
                let sun = sun_sky(5186, 4);
                let dense = self.dense_sun.then_some(&backends.cpu as &dyn Backend);
                let mut tables = vec![TimingTable {
                    caption: None,
                    timings: time_sun(&cds, &sun, dense)?,
                    flops_bytes: None,
                    against_dctimestep: false,
                }];
                if self.radiance {
                    let caption = format!(
                        "file to file (dctimestep multiplies densely), FORMAT={}",
                        self.format.header_name()
                    );
                    let dense = sun.to_dense();
                    tables
                        .push(self.against_dctimestep(&[("cds", &cds), ("sun", &dense)], caption)?);
                }
                Ok(CaseReport {
                    heading: format!(
                        "sun: Cds({} x 5186) . Ssun(5186 x {HOURS}), one sun per daylight hour",
                        self.sensors
                    ),
                    tables,
                })
            }
            other => Err(BenchError::UnknownCase(other.to_string())),
        }
    }

    fn against_dctimestep(
        &self,
        operands: &[(&str, &Matrix)],
        caption: String,
    ) -> Result<TimingTable, BenchError> {
        let dir = tempfile::tempdir()?;
        let timings = time_against_dctimestep(
            &self.exe,
            dir.path(),
            operands,
            self.format,
            "cpu",
            self.repeat,
        )
        .map_err(BenchError::Dctimestep)?;
        Ok(TimingTable {
            caption: Some(caption),
            timings,
            flops_bytes: None,
            against_dctimestep: true,
        })
    }
}
