//! Running a plan: each unit from the cache or computed, then the outputs,
//! written atomically, and a summary of what ran.
//!
//! Memory does not grow with the number of sensors: a traced unit's rows go
//! to the cache and are dropped, and the products of a sensor grid run a
//! block of sensors at a time ([`Plan::resources`]' `block_sensors`,
//! derived from `simulation.max_memory_gb`): the block's rows are read back
//! from the cache, multiplied, and its columns of the hours x sensors
//! results written in place ([`daylight_matrix::io::BlockWriter`]); the
//! per-hour CSV is written from the finished matrix a row at a time. Each
//! output value depends on its own sensor's rows only, summed in the same
//! order, so the files are the same bit for bit whatever the block size.
//! Views go in chunks of hours, each filled a band of pixels at a time
//! (views.rs), the bands blocks of senders the same way
//! ([`Plan::load_block`]).

use std::io::Write as _;
use std::path::Path;
use std::time::Instant;

use daylight_matrix::io;
use daylight_matrix::product::Backend;
use daylight_matrix::{Format, Header, Matrix};
use daylight_sky::{sky_matrix, ReinhartSky};
use daylight_trace::{CpuTracer, Receivers, TraceBackend, TraceParams, WindowSunCoefficients};

use super::config::Method;
use super::plan::{GridKind, Plan, SkyKind, Unit, UnitKind, SUN_SUBDIVISION};
use super::{io_err, ProjectError};
use daylight_trace::FULL_BASIS_PATCHES;

/// Progress reports of a run; every method has a default that ignores it.
pub trait Observer {
    /// A stage begins; `total` units of progress will follow.
    fn start(&mut self, stage: &str, total: u64) {
        let _ = (stage, total);
    }
    /// `done` of the stage's units are finished.
    fn progress(&mut self, done: u64) {
        let _ = done;
    }
    /// The stage ended.
    fn finish(&mut self, report: &StageReport) {
        let _ = report;
    }
    /// Whether the run should stop (e.g. after Ctrl-C): asked between
    /// units and between pieces of a unit; a stopped run publishes
    /// nothing and returns [`ProjectError::Cancelled`].
    fn cancelled(&self) -> bool {
        false
    }
    /// A block of a sensor grid's annual results is done, in the same
    /// pass that writes it: where per-sensor metrics accumulate.
    fn sensor_block(&mut self, block: &SensorBlock<'_>) {
        let _ = block;
    }
}

/// One block of a sensor grid's annual results, as the products made it:
/// sensors `first .. first + sensors`, each sensor's hours contiguous
/// (sensor-major lux, the layout of
/// `daylight_metrics::illuminance::Annual::from_sensor_major`), so that
/// per-sensor metrics are computed block by block.
pub struct SensorBlock<'a> {
    /// The grid's name.
    pub grid: &'a str,
    /// Its first sensor.
    pub first: usize,
    /// Sensors in the block.
    pub sensors: usize,
    /// Time steps per sensor (every weather record).
    pub steps: usize,
    /// Illuminance in lux, `sensors x steps`.
    pub illuminance: &'a [f32],
    /// Five-phase: the direct sun alone (Cds . Ssun), `sensors x steps`.
    pub direct: Option<&'a [f32]>,
}

/// What one stage did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StageReport {
    /// The unit's description.
    pub stage: String,
    /// Its cache key.
    pub key: String,
    /// Read from the cache instead of computed.
    pub cached: bool,
    /// Wall time in seconds.
    pub seconds: f64,
}

/// What a run did and wrote.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Summary {
    /// The configuration file.
    pub config: String,
    /// The method.
    pub method: String,
    /// The backend of the products.
    pub backend: String,
    /// Every stage, in order.
    pub stages: Vec<StageReport>,
    /// Files written.
    pub outputs: Vec<String>,
    /// Total wall time in seconds.
    pub seconds: f64,
}

impl Summary {
    /// The summary as text for people.
    pub fn text(&self) -> String {
        let mut s = format!("{}: {} on {}\n", self.config, self.method, self.backend);
        for st in &self.stages {
            s += &format!(
                "  {:>8.2} s  {}{}\n",
                st.seconds,
                if st.cached { "[cache] " } else { "" },
                st.stage
            );
        }
        let hits = self.stages.iter().filter(|s| s.cached).count();
        s += &format!("  {:>8.2} s  total; {hits} cache hits\n", self.seconds);
        for o in &self.outputs {
            s += &format!("  wrote {o}\n");
        }
        s
    }
}

/// Writes `m` to the cache file `path` whole or not at all, as other
/// processes (the shards of a run, on other hosts) may read and write the
/// same file at once ([`crate::files::write_shared`]).
fn write_cache_file(
    path: &Path,
    m: &Matrix,
    header: &Header,
    format: Format,
) -> Result<(), ProjectError> {
    crate::files::write_shared(path, |f| {
        io::write_to(f, m, header, format).map_err(|e| ProjectError::from(e.in_file(path)))
    })
}

/// Writes `bytes` to `path` whole or not at all ([`crate::files::write_atomic`]).
pub(super) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ProjectError> {
    crate::files::write_atomic(path, |f| f.write_all(bytes).map_err(io_err(path)))
}

/// The shading state of window group `w` at weather record `rec`; `None`
/// leaves the group's light out (the products of one group alone).
pub(super) type StateOf<'a> = &'a (dyn Fn(usize, usize) -> Option<usize> + Sync);

/// The matrices every block shares: skies, D and D . S. (The traced
/// rows of the grids stay in the cache, read a block at a time.)
#[derive(Default)]
pub(super) struct Results {
    sky: Option<Matrix>,
    sky_direct: Option<Matrix>,
    /// Per window: D and Dd.
    d: Vec<Option<Matrix>>,
    dd: Vec<Option<Matrix>>,
    /// Per window: D . S and Dd . Sd.
    ds: Vec<Option<Matrix>>,
    dsd: Vec<Option<Matrix>>,
}

/// The Klems T of every window's shading states (`t[window][state]`),
/// and for five-phase their BSDF factors for the plan's suns
/// (`sun[window][state]`, [`daylight_trace::patch_factors`]).
#[derive(Default)]
pub(super) struct Transmissions {
    t: Vec<Vec<Matrix>>,
    sun: Vec<Vec<Vec<f64>>>,
}

/// The traced coefficients of a block of a grid's senders: the rows of
/// the units that cover them, by kind (those of the plan's method).
pub(super) struct Block {
    /// The block's first sender.
    first: usize,
    /// Its senders.
    len: usize,
    dc: Option<Matrix>,
    v: Option<Matrix>,
    vd: Option<Matrix>,
    /// Sun coefficients, senders numbered from the block's first.
    pub(super) cds: Option<WindowSunCoefficients>,
    /// The sky seen directly, per patch (view rays).
    pub(super) direct_sky: Option<Matrix>,
}

impl Block {
    /// The number of senders (sensors) in the block.
    pub(super) fn sensors(&self) -> usize {
        self.len
    }
}

/// An error naming `stage` and the row (`first` + the row of `m`: the
/// sender) and column of the first value of `m` that is not finite, so
/// that no NaN or infinity becomes a number in the results.
pub(super) fn finite(stage: &str, m: &Matrix, first: usize) -> Result<(), ProjectError> {
    let per_row = (m.cols() * m.ncomp()).max(1);
    match m.data().iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(ProjectError::NotFinite {
            stage: stage.to_string(),
            row: first + i / per_row,
            col: i % per_row / m.ncomp().max(1),
            value: m.data()[i],
        }),
    }
}

/// Rows `rows` of `m`.
fn row_range(m: &Matrix, rows: std::ops::Range<usize>) -> Result<Matrix, ProjectError> {
    if rows.start == 0 && rows.end == m.rows() {
        return Ok(m.clone());
    }
    let w = m.cols() * m.ncomp();
    Ok(Matrix::from_vec(
        rows.len(),
        m.cols(),
        m.ncomp(),
        m.data()[rows.start * w..rows.end * w].to_vec(),
    )?)
}

/// The rows of senders `senders` of `c` (local sender numbers), renumbered
/// from 0.
fn sun_rows(c: WindowSunCoefficients, senders: std::ops::Range<usize>) -> WindowSunCoefficients {
    if senders.start == 0 && senders.end == c.senders() {
        return c;
    }
    let keep: Vec<usize> = (0..c.rows.len())
        .filter(|&r| senders.contains(&(c.rows[r][0] as usize)))
        .collect();
    let suns = c.values.cols();
    let mut values = Matrix::zeros(keep.len(), suns, 3);
    let mut rows = Vec::with_capacity(keep.len());
    for (i, &r) in keep.iter().enumerate() {
        let [sender, w, p] = c.rows[r];
        rows.push([sender - senders.start as u32, w, p]);
        values.row_mut(i).copy_from_slice(c.values.row(r));
    }
    WindowSunCoefficients { rows, values }
}

/// Per-patch sun coefficients one after the other, senders renumbered.
fn stack_sun_rows(
    parts: Vec<WindowSunCoefficients>,
) -> Result<WindowSunCoefficients, ProjectError> {
    if parts.len() == 1 {
        return Ok(parts.into_iter().next().expect("one part"));
    }
    let mut rows = Vec::new();
    let mut first = 0u32;
    let mut values = Vec::with_capacity(parts.len());
    for p in parts {
        let n = p.senders() as u32;
        rows.extend(p.rows.iter().map(|&[s, w, q]| [s + first, w, q]));
        first += n;
        values.push(p.values);
    }
    Ok(WindowSunCoefficients {
        rows,
        values: Matrix::stack_rows(&values)?,
    })
}

/// `dst[:, cols[j]] += sign * src[:, j]`.
fn scatter_add(dst: &mut Matrix, src: &Matrix, cols: &[usize], sign: f32) {
    debug_assert_eq!(dst.ncomp(), src.ncomp());
    for r in 0..dst.rows() {
        for (j, &c) in cols.iter().enumerate() {
            let s = src.element(r, j);
            for (d, v) in dst.element_mut(r, c).iter_mut().zip(s) {
                *d += sign * v;
            }
        }
    }
}

/// Blocks with the same rows side by side: `[A | B | ...]`.
fn side_by_side(blocks: &[Matrix]) -> Result<Matrix, ProjectError> {
    if let [only] = blocks {
        return Ok(only.clone());
    }
    let rows = blocks.first().map_or(0, Matrix::rows);
    let cols: usize = blocks.iter().map(Matrix::cols).sum();
    let mut m = Matrix::zeros(rows, cols, 3);
    for r in 0..rows {
        let mut at = 0;
        for b in blocks {
            if b.rows() != rows || b.ncomp() != 3 {
                return Err(daylight_matrix::MatrixError::dimensions(format!(
                    "side by side: {} next to {rows} rows",
                    b.shape()
                ))
                .into());
            }
            let row = b.row(r);
            m.row_mut(r)[at..at + row.len()].copy_from_slice(row);
            at += row.len();
        }
    }
    Ok(m)
}

impl Results {
    /// The full sky matrix, when the run has read it.
    pub(super) fn sky(&self) -> Option<&Matrix> {
        self.sky.as_ref()
    }
}

impl Plan {
    /// Runs every unit (from the cache where it can) and writes the outputs.
    pub fn run(&self, obs: &mut dyn Observer) -> Result<Summary, ProjectError> {
        let t0 = Instant::now();
        std::fs::create_dir_all(&self.cache_dir).map_err(io_err(&self.cache_dir))?;
        let mut results = super::publish::Results::open(&self.out_dir, &self.cache_dir)?;
        let mut stages = Vec::new();
        let mut res = Results {
            d: vec![None; self.windows.len()],
            dd: vec![None; self.windows.len()],
            ds: vec![None; self.windows.len()],
            dsd: vec![None; self.windows.len()],
            ..Results::default()
        };
        let mut outputs = Vec::new();
        let mut engines = crate::backend::Engines::open(self.backend, self.tracer_choice)?;
        for n in engines.take_notices() {
            obs.start(&n, 0);
        }
        let (backend, tracer) = (engines.products(), engines.tracer());
        // T of every shading state, read once for all the products.
        let mut ts: Option<Transmissions> = None;
        // The windows' states per record: their schedules, or the blinds
        // the metrics operate (computed once, before the first product).
        let mut states: Option<super::metrics::States> = None;
        let mut metrics = super::metrics::Collector::new(self);
        let skip_factors = self.daylight_skies_cached();
        for u in &self.units {
            if obs.cancelled() {
                return Err(ProjectError::Cancelled);
            }
            let start = Instant::now();
            obs.start(&u.description, 1);
            let cached = match &u.kind {
                UnitKind::Product { grid } => {
                    if ts.is_none() {
                        ts = Some(self.transmissions()?);
                    }
                    let ts = ts.as_ref().expect("read above");
                    let engines: (&dyn Backend, &dyn TraceBackend) = (backend, tracer);
                    if states.is_none() {
                        // The LM-83 blinds read each grid's sun
                        // coefficients a block at a time (their 2% is of
                        // a grid's area: two passes over its blocks).
                        let mut cds_of = |gi: usize,
                                          range: std::ops::Range<usize>|
                         -> Result<WindowSunCoefficients, ProjectError> {
                            let n = range.len();
                            Ok(self.load_block(gi, range, tracer, &mut *obs)?.cds.unwrap_or_else(
                                || WindowSunCoefficients::direct(Matrix::zeros(n, 0, 3)),
                            ))
                        };
                        states = Some(super::metrics::States::of(
                            self,
                            ts,
                            self.resources.block_sensors,
                            &mut cds_of,
                        )?);
                    }
                    let st = states.as_ref().expect("made above");
                    outputs.extend(self.product(
                        *grid,
                        &res,
                        ts,
                        engines,
                        &mut results,
                        obs,
                        st,
                        &mut metrics,
                    )?);
                    false
                }
                // A grid's traced rows go to the cache and are dropped: the
                // products read them back a block at a time.
                UnitKind::Dc { .. }
                | UnitKind::View { .. }
                | UnitKind::Sun { .. }
                | UnitKind::DirectSky { .. } => self.trace_unit(u, tracer, obs)?,
                // With every D . S in the cache, the products need neither
                // the skies nor D: they are not read (a D . S found unusable
                // reads its own factors).
                UnitKind::Sky(_) | UnitKind::Daylight { .. } if skip_factors => true,
                UnitKind::DaylightSky { window, direct } => {
                    let (m, cached) =
                        self.daylight_sky(u, &res, *window, *direct, backend, tracer, obs)?;
                    if *direct {
                        res.dsd[*window] = Some(m);
                    } else {
                        res.ds[*window] = Some(m);
                    }
                    cached
                }
                _ => {
                    let (m, cached) = self.matrix_unit(u, tracer, obs)?;
                    match u.kind {
                        UnitKind::Sky(SkyKind::Full) => res.sky = Some(m),
                        UnitKind::Sky(SkyKind::Direct) => res.sky_direct = Some(m),
                        UnitKind::Daylight {
                            window,
                            direct: false,
                        } => res.d[window] = Some(m),
                        UnitKind::Daylight {
                            window,
                            direct: true,
                        } => res.dd[window] = Some(m),
                        UnitKind::Product { .. }
                        | UnitKind::DaylightSky { .. }
                        | UnitKind::Dc { .. }
                        | UnitKind::View { .. }
                        | UnitKind::Sun { .. }
                        | UnitKind::DirectSky { .. } => {
                            unreachable!("handled above")
                        }
                    }
                    cached
                }
            };
            let skipped =
                matches!(u.kind, UnitKind::Sky(_) | UnitKind::Daylight { .. }) && skip_factors;
            let report = StageReport {
                stage: if skipped {
                    format!(
                        "{} (not read: the products use the cached D . S)",
                        u.description
                    )
                } else {
                    u.description.clone()
                },
                key: u.key.clone(),
                cached,
                seconds: start.elapsed().as_secs_f64(),
            };
            // What `auto` sent to the CPU, said once per unit.
            for n in tracer.take_notices() {
                obs.start(&n, 0);
            }
            obs.finish(&report);
            stages.push(report);
        }
        if let Some(st) = &states {
            outputs.extend(metrics.finish(self, st, &mut results)?);
        }
        let moments = self.point_in_time_with(tracer, obs)?;
        outputs.extend(self.write_point_in_time(&moments, &mut results)?);
        let mut summary = Summary {
            config: self.config_path.display().to_string(),
            method: self.method.method.name().into(),
            backend: backend.name(),
            stages,
            outputs,
            seconds: t0.elapsed().as_secs_f64(),
        };
        for name in ["summary.json", "summary.txt"] {
            summary
                .outputs
                .push(results.published(name).display().to_string());
        }
        let json = serde_json::to_string_pretty(&summary).expect("plain data serialises");
        write_atomic(&results.staged("summary.json"), json.as_bytes())?;
        write_atomic(&results.staged("summary.txt"), summary.text().as_bytes())?;
        if obs.cancelled() {
            return Err(ProjectError::Cancelled);
        }
        results.publish()?;
        Ok(summary)
    }

    fn header(&self, what: &str) -> Header {
        Header::with_command(format!(
            "daylight run {} ({what})",
            self.config_path.display()
        ))
    }

    /// A sky or traced unit: read from the cache if it is there and has
    /// the expected shape, else computed and cached (atomically, so an
    /// interrupted run resumes from the units it finished).
    /// Whether the products can do without the skies and D: a window
    /// method whose every D . S unit was in the cache when planned.
    fn daylight_skies_cached(&self) -> bool {
        let mut ds = self
            .units
            .iter()
            .filter(|u| matches!(u.kind, UnitKind::DaylightSky { .. }))
            .peekable();
        self.method.method != Method::TwoPhase && ds.peek().is_some() && ds.all(|u| u.cached)
    }

    /// D . S (or Dd . Sd) of a window, from the cache or multiplied on the
    /// product backend and cached. Its factors come from `res`, or, when
    /// the run skipped them (every D . S was cached, yet this one is not
    /// usable), from their own units.
    #[allow(clippy::too_many_arguments)]
    fn daylight_sky(
        &self,
        u: &Unit,
        res: &Results,
        window: usize,
        direct: bool,
        backend: &dyn Backend,
        tracer: &dyn TraceBackend,
        obs: &mut dyn Observer,
    ) -> Result<(Matrix, bool), ProjectError> {
        if let Some(m) = self.cached(u) {
            return Ok((m, true));
        }
        let path = u.cache_file(&self.cache_dir);
        let (d, sky) = if direct {
            (&res.dd[window], &res.sky_direct)
        } else {
            (&res.d[window], &res.sky)
        };
        let mut own = |kind: UnitKind| -> Result<Matrix, ProjectError> {
            let unit = self
                .units
                .iter()
                .find(|x| x.kind == kind)
                .expect("D . S has its factors' units");
            Ok(self.matrix_unit(unit, tracer, obs)?.0)
        };
        let d = match d {
            Some(m) => m.clone(),
            None => own(UnitKind::Daylight { window, direct })?,
        };
        let sky = match sky {
            Some(m) => m.clone(),
            None => own(UnitKind::Sky(if direct {
                SkyKind::Direct
            } else {
                SkyKind::Full
            }))?,
        };
        let m = backend.multiply(&d, &sky)?;
        write_cache_file(&path, &m, &self.header(&u.description), Format::Float)?;
        Ok((m, false))
    }

    /// A traced unit of a grid: left in the cache if its file is there
    /// and whole (its header's shape and length; the products read it in
    /// full and recompute it if it is not usable after all), else traced
    /// and written to the cache. Returns whether it was cached.
    fn trace_unit(
        &self,
        u: &Unit,
        tracer: &dyn TraceBackend,
        obs: &mut dyn Observer,
    ) -> Result<bool, ProjectError> {
        let path = u.cache_file(&self.cache_dir);
        if u.cached || path.exists() {
            if let Ok(h) = io::read_header_of(&path) {
                let (rows, cols) = self.expected_shape(&u.kind);
                let fits = match &u.kind {
                    UnitKind::Sun { .. } => h.cols == Some(cols) && h.rows >= Some(rows),
                    _ => h.rows == Some(rows) && h.cols == Some(cols),
                };
                if fits && h.ncomp == Some(3) {
                    return Ok(true);
                }
            }
        }
        self.recompute(u, tracer, obs)?;
        Ok(false)
    }

    /// Writes a computed unit to the cache: a grid's traced rows as
    /// bfloat16 where `simulation.cache_precision = "half"` asks for it (and
    /// every value fits), `m` then rounded the same way, so that a run's
    /// products see the same values whether they read the cache or not;
    /// everything else as floats.
    fn write_cache(&self, u: &Unit, m: &mut Matrix) -> Result<(), ProjectError> {
        let grid_rows = matches!(
            u.kind,
            UnitKind::Dc { .. }
                | UnitKind::View { .. }
                | UnitKind::Sun { .. }
                | UnitKind::DirectSky { .. }
        );
        // Sun coefficients carry each row's (sender, window, patch) in
        // their first column: bfloat16 holds integers exactly only up to
        // 256, so a unit of more senders (a view's 4096 pixels) stays in
        // floats.
        let exact_ids = match u.kind {
            UnitKind::Sun { .. } => (0..m.rows()).all(|r| {
                m.row(r)[..3]
                    .iter()
                    .all(|&v| half::bf16::from_f32(v).to_f32() == v)
            }),
            _ => true,
        };
        let half = self.cache_precision == super::config::CachePrecision::Half
            && grid_rows
            && exact_ids
            && m.data()
                .iter()
                .all(|v| half::bf16::from_f32(*v).is_finite());
        let format = if half {
            for v in m.data_mut() {
                *v = half::bf16::from_f32(*v).to_f32();
            }
            Format::BFloat16
        } else {
            Format::Float
        };
        let path = u.cache_file(&self.cache_dir);
        write_cache_file(&path, m, &self.header(&u.description), format)
    }

    /// Makes sure the cache holds unit `u` (not a product): left as it is
    /// if its file is there and whole, else computed (a D . S from its
    /// factors, which are read or computed in turn) and written. Returns
    /// whether it was cached. What the shards of a run and `daylight run
    /// --unit` do for each of their units.
    pub(super) fn ensure_unit(
        &self,
        u: &Unit,
        (backend, tracer): (&dyn Backend, &dyn TraceBackend),
        obs: &mut dyn Observer,
    ) -> Result<bool, ProjectError> {
        match &u.kind {
            UnitKind::Product { .. } => {
                unreachable!("products are made by the whole run, not by a unit alone")
            }
            UnitKind::DaylightSky { window, direct } => {
                let none = vec![None; self.windows.len()];
                let res = Results {
                    d: none.clone(),
                    dd: none.clone(),
                    ds: none.clone(),
                    dsd: none,
                    ..Results::default()
                };
                Ok(self
                    .daylight_sky(u, &res, *window, *direct, backend, tracer, obs)?
                    .1)
            }
            // Skies, D and the grids' traced rows: the header's shape tells
            // a whole file from another version's.
            _ => self.trace_unit(u, tracer, obs),
        }
    }

    /// The traced coefficients of senders `range` of grid `grid`: the rows
    /// of every unit that covers them, from the cache (a unit whose file
    /// is unusable is traced again).
    pub(super) fn load_block(
        &self,
        grid: usize,
        range: std::ops::Range<usize>,
        tracer: &dyn TraceBackend,
        obs: &mut dyn Observer,
    ) -> Result<Block, ProjectError> {
        let mut dc = Vec::new();
        let mut v = Vec::new();
        let mut vd = Vec::new();
        let mut cds = Vec::new();
        let mut dsky = Vec::new();
        for u in &self.units {
            let senders = match &u.kind {
                UnitKind::Dc { grid: g, senders }
                | UnitKind::View {
                    grid: g, senders, ..
                }
                | UnitKind::Sun { grid: g, senders }
                | UnitKind::DirectSky { grid: g, senders }
                    if *g == grid =>
                {
                    senders
                }
                _ => continue,
            };
            let (lo, hi) = (range.start.max(senders.start), range.end.min(senders.end));
            if lo >= hi {
                continue;
            }
            let local = lo - senders.start..hi - senders.start;
            let (m, _) = self.matrix_unit(u, tracer, obs)?;
            match &u.kind {
                UnitKind::Dc { .. } => dc.push(row_range(&m, local)?),
                UnitKind::View { direct: false, .. } => v.push(row_range(&m, local)?),
                UnitKind::View { direct: true, .. } => vd.push(row_range(&m, local)?),
                UnitKind::DirectSky { .. } => dsky.push(row_range(&m, local)?),
                _ => {
                    // A file that is not a sun coefficient matrix after all
                    // (damaged, or of a version that rounded its row ids)
                    // is traced again.
                    let c = match WindowSunCoefficients::from_matrix(&m) {
                        Ok(c) => c,
                        Err(_) => {
                            let m = self.recompute(u, tracer, obs)?;
                            WindowSunCoefficients::from_matrix(&m).map_err(|e| {
                                ProjectError::Cache {
                                    path: u.cache_file(&self.cache_dir),
                                    message: e.to_string(),
                                }
                            })?
                        }
                    };
                    cds.push(sun_rows(c, local));
                }
            }
        }
        let stacked = |parts: Vec<Matrix>| -> Result<Option<Matrix>, ProjectError> {
            Ok(match parts.len() {
                0 => None,
                1 => parts.into_iter().next(),
                _ => Some(Matrix::stack_rows(&parts)?),
            })
        };
        Ok(Block {
            first: range.start,
            len: range.len(),
            dc: stacked(dc)?,
            v: stacked(v)?,
            vd: stacked(vd)?,
            direct_sky: stacked(dsky)?,
            cds: if cds.is_empty() {
                None
            } else {
                Some(stack_sun_rows(cds)?)
            },
        })
    }

    pub(super) fn matrix_unit(
        &self,
        u: &Unit,
        tracer: &dyn TraceBackend,
        obs: &mut dyn Observer,
    ) -> Result<(Matrix, bool), ProjectError> {
        if let Some(m) = self.cached(u) {
            return Ok((m, true));
        }
        // What the GPU tracer does not trace (antimatter, a tensor tree
        // deeper than its walk) the tracer's `auto` policy sends to the
        // CPU: the same matrix in expectation.
        Ok((self.recompute(u, tracer, obs)?, false))
    }

    /// Computes unit `u`, refuses a value that is not finite (naming the
    /// unit), and writes it to the cache: the one path of every traced or
    /// sky matrix into the cache.
    fn recompute(
        &self,
        u: &Unit,
        tracer: &dyn TraceBackend,
        obs: &mut dyn Observer,
    ) -> Result<Matrix, ProjectError> {
        let mut m = self.compute(u, tracer, obs)?;
        finite(&u.description, &m, 0)?;
        self.write_cache(u, &mut m)?;
        Ok(m)
    }

    /// A unit's matrix from the cache, if there and of the right shape.
    fn cached(&self, u: &super::plan::Unit) -> Option<Matrix> {
        let path = u.cache_file(&self.cache_dir);
        if !(u.cached || path.exists()) {
            return None;
        }
        // A value that is not finite (a damaged file: the run never
        // writes one) makes the unit recomputed, not a number in results.
        io::read(&path)
            .ok()
            .map(|(m, _)| m)
            .filter(|m| self.fits(&u.kind, m) && m.data().iter().all(|v| v.is_finite()))
    }

    /// Whether a cached matrix has the shape of `kind`'s result (a file
    /// of another version or a cut-short write is recomputed).
    fn fits(&self, kind: &UnitKind, m: &Matrix) -> bool {
        match kind {
            // Per-patch rows: at least one per sender, and the index column.
            // (the run loop parses the index column whole, once).
            UnitKind::Sun { senders, .. } => {
                m.cols() == self.suns.len() + 1
                    && (0..m.rows())
                        .filter(|&r| m.element(r, 0)[1] == -1.0)
                        .count()
                        == senders.len()
            }
            _ => (m.rows(), m.cols()) == self.expected_shape(kind),
        }
    }

    fn expected_shape(&self, kind: &UnitKind) -> (usize, usize) {
        let patches = ReinhartSky::new(self.sky.subdivision)
            .map(|s| s.len())
            .unwrap_or(0);
        let steps = self.weather.records.len();
        match kind {
            UnitKind::Sky(_) => (patches, steps),
            UnitKind::Dc { senders, .. } | UnitKind::DirectSky { senders, .. } => {
                (senders.len(), patches)
            }
            UnitKind::View { senders, .. } => {
                (senders.len(), FULL_BASIS_PATCHES * self.windows.len())
            }
            UnitKind::Daylight { .. } => (FULL_BASIS_PATCHES, patches),
            UnitKind::Sun { senders, .. } => (senders.len(), self.suns.len() + 1),
            UnitKind::DaylightSky { .. } => (FULL_BASIS_PATCHES, steps),
            UnitKind::Product { .. } => (0, 0),
        }
    }

    fn compute(
        &self,
        u: &Unit,
        tracer: &dyn TraceBackend,
        obs: &mut dyn Observer,
    ) -> Result<Matrix, ProjectError> {
        let sky_rec = || -> Result<Receivers, ProjectError> {
            Ok(Receivers::sky(ReinhartSky::new(self.sky.subdivision)?))
        };
        let windows_rec = || {
            let mut r = Receivers::none();
            for w in &self.windows {
                r = r.with_window(w.window.clone()).0;
            }
            r
        };
        let what = &u.description;
        Ok(match &u.kind {
            UnitKind::Sky(SkyKind::Full) => sky_matrix(&self.weather, &self.sky)?.into_matrix(),
            UnitKind::Sky(SkyKind::Direct) => {
                sky_matrix(&self.weather, &self.sky.clone().sun_only())?.into_matrix()
            }
            UnitKind::Dc { grid, senders } => {
                let p = self.grids[*grid].params;
                let s = &self.grids[*grid].senders[senders.clone()];
                self.trace_rows(tracer, senders.start, s, &sky_rec()?, &p, what, obs)?
            }
            UnitKind::DirectSky { grid, senders } => {
                // The sky seen directly: surfaces black, one bounce (the
                // first direction from the eye), glazing passing light.
                let mut p = self.grids[*grid].params;
                p.black = true;
                p.bounces = 1;
                let s = &self.grids[*grid].senders[senders.clone()];
                self.trace_rows(tracer, senders.start, s, &sky_rec()?, &p, what, obs)?
            }
            UnitKind::View {
                grid,
                senders,
                direct,
            } => {
                let mut p = self.grids[*grid].params;
                if *direct {
                    p.black = true;
                    p.bounces = 1;
                }
                match self.strata(*grid, senders.clone())? {
                    // Each stratum gets its share of the pixel's paths; the
                    // pixel's row is their mean.
                    Some(sub) => {
                        let k = crate::matrices::JITTER_STRATA;
                        p.samples = (p.samples / k as u32).max(1);
                        let m = self.trace_rows(
                            tracer,
                            senders.start * k,
                            &sub,
                            &windows_rec(),
                            &p,
                            what,
                            obs,
                        )?;
                        crate::matrices::mean_of_strata(&m, k)
                    }
                    None => {
                        let s = &self.grids[*grid].senders[senders.clone()];
                        self.trace_rows(tracer, senders.start, s, &windows_rec(), &p, what, obs)?
                    }
                }
            }
            UnitKind::Daylight { window, direct } => {
                let mut p = self.daylight_params;
                if *direct {
                    p.black = true;
                }
                tracer.trace_window(&self.scene, &self.windows[*window].window, &sky_rec()?, &p)?
            }
            UnitKind::Sun { grid, senders } => {
                let layout = ReinhartSky::new(SUN_SUBDIVISION)?;
                let dirs: Vec<[f64; 3]> = self.suns.iter().map(|&p| layout.direction(p)).collect();
                let strata = self.strata(*grid, senders.clone())?;
                let s = match &strata {
                    Some(sub) => &sub[..],
                    None => &self.grids[*grid].senders[senders.clone()],
                };
                let p = self.grids[*grid].params;
                let merged = |c: WindowSunCoefficients| match &strata {
                    Some(_) => {
                        crate::matrices::merge_sun_strata(&c, crate::matrices::JITTER_STRATA)
                    }
                    None => c,
                };
                if self.scene.has_bsdf() {
                    // Sunlight scattered by BSDF surfaces, kept per window
                    // patch so that the windows' BSDFs are applied in the
                    // products. Only the CPU engine scatters sunlight
                    // through BSDFs: the plan gives this unit to it
                    // whichever tracer was asked for (README, `tracer`).
                    let windows: Vec<daylight_trace::Window> =
                        self.windows.iter().map(|w| w.window.clone()).collect();
                    merged(CpuTracer.sun_coefficients_by_patch(&self.scene, s, &dirs, &p, &windows))
                        .to_matrix()
                } else {
                    merged(WindowSunCoefficients::direct(tracer.sun_coefficients(
                        &self.scene,
                        s,
                        &dirs,
                    )?))
                    .to_matrix()
                }
            }
            UnitKind::Product { .. } | UnitKind::DaylightSky { .. } => {
                unreachable!("products are computed by the run loop")
            }
        })
    }

    /// The strata senders of pixels `range` of a view traced with jitter
    /// (None for sensors and views without jitter).
    fn strata(
        &self,
        grid: usize,
        range: std::ops::Range<usize>,
    ) -> Result<Option<Vec<daylight_trace::Sender>>, ProjectError> {
        Ok(match &self.grids[grid].kind {
            GridKind::View {
                xres,
                yres,
                view,
                jitter,
                ..
            } if *jitter > 0.0 => Some(crate::matrices::jittered_pixel_senders(
                &view.setup()?,
                *xres,
                *yres,
                *jitter,
                range,
            )),
            _ => None,
        })
    }

    /// Rows of `senders` (the first of them sender `first` of its grid,
    /// which seeds its paths), traced in pieces for progress (the rows do
    /// not depend on the piece size).
    #[allow(clippy::too_many_arguments)]
    fn trace_rows(
        &self,
        tracer: &dyn TraceBackend,
        first: usize,
        senders: &[daylight_trace::Sender],
        rec: &Receivers,
        params: &TraceParams,
        what: &str,
        obs: &mut dyn Observer,
    ) -> Result<Matrix, ProjectError> {
        // Pieces big enough to keep a GPU busy, small enough for progress.
        let piece = 256;
        let mut m = Matrix::zeros(senders.len(), rec.bins(), 3);
        obs.start(what, senders.len() as u64);
        for (i, chunk) in senders.chunks(piece).enumerate() {
            if obs.cancelled() {
                return Err(ProjectError::Cancelled);
            }
            let part = tracer.trace_from(&self.scene, first + i * piece, chunk, rec, params)?;
            for r in 0..part.rows() {
                m.row_mut(i * piece + r).copy_from_slice(part.row(r));
            }
            obs.progress((i * piece + chunk.len()) as u64);
        }
        Ok(m)
    }

    /// The Klems T of every window's shading states, and in five-phase
    /// their BSDF factors for the suns, read once per run.
    fn transmissions(&self) -> Result<Transmissions, ProjectError> {
        let five = self.method.method == Method::FivePhase;
        let layout = ReinhartSky::new(SUN_SUBDIVISION)?;
        let dirs: Vec<[f64; 3]> = self.suns.iter().map(|&p| layout.direction(p)).collect();
        let mut out = Transmissions::default();
        for w in &self.windows {
            let bad = |e: daylight_bsdf::BsdfError| ProjectError::Config {
                path: self.config_path.clone(),
                message: format!("window {}: {e}", w.window.name()),
            };
            let mut t = Vec::new();
            let mut sun = Vec::new();
            for st in &w.states {
                let mut b = daylight_bsdf::Bsdf::load(&st.bsdf).map_err(bad)?;
                t.push(b.transmission_matrix());
                if five {
                    if self.sun_bsdf == super::config::SunBsdf::Klems {
                        // bsdf2klems's conversion; 8 x 8 points per
                        // incident patch (a Klems file maps to itself).
                        b = b.to_klems_transmission(&daylight_bsdf::KlemsBasis::full(), 8);
                    }
                    sun.push(daylight_trace::patch_factors(&b, &w.window, &dirs));
                }
            }
            out.t.push(t);
            out.sun.push(sun);
        }
        Ok(out)
    }

    /// The sum over `terms` of `sign V T (D S)`, over windows and shading
    /// states, for the sky columns `cols` (record indices). Each term is
    /// (V, the D . S of each window, sign): three-phase is one term,
    /// five-phase's V T D S - Vd T Dd Sd two. The terms of one state are
    /// one product, `[V T | -Vd T] . [D S; Dd Sd]`: the small `V T`
    /// factors first (always on the CPU), then a single pass over the
    /// hours on `backend` with K = 145 per term (D . S is a cached unit of
    /// its own), with no separate direct-only product to subtract.
    fn phases(
        &self,
        terms: &[(&Matrix, &[Option<Matrix>], f32)],
        ts: &Transmissions,
        cols: &[usize],
        backend: &dyn Backend,
        state: StateOf,
    ) -> Result<Matrix, ProjectError> {
        let rows = terms.first().map_or(0, |t| t.0.rows());
        let mut e: Option<Matrix> = None;
        for wi in 0..self.windows.len() {
            let patches: Vec<usize> =
                (wi * FULL_BASIS_PATCHES..(wi + 1) * FULL_BASIS_PATCHES).collect();
            for (si, t) in ts.t[wi].iter().enumerate() {
                // The columns of this state's hours.
                let mine: Vec<usize> = (0..cols.len())
                    .filter(|&j| state(wi, cols[j]) == Some(si))
                    .collect();
                if mine.is_empty() {
                    continue;
                }
                let hours: Vec<usize> = mine.iter().map(|&j| cols[j]).collect();
                let mut factors = Vec::with_capacity(terms.len());
                let mut skies = Vec::with_capacity(terms.len());
                for (v, ds, sign) in terms {
                    let vw = if self.windows.len() == 1 {
                        (*v).clone()
                    } else {
                        v.select_columns(&patches)
                    };
                    let dsw = ds[wi]
                        .as_ref()
                        .expect("D . S units come before the products");
                    // The factors are at most a few thousand rows by 145:
                    // on the CPU they cost less than one GPU submission.
                    let cpu = daylight_matrix::product::CpuBackend::default();
                    let mut vt = cpu.multiply(&vw, t)?;
                    if *sign != 1.0 {
                        vt.data_mut().iter_mut().for_each(|x| *x *= sign);
                    }
                    factors.push(vt);
                    let every =
                        hours.len() == dsw.cols() && hours.iter().enumerate().all(|(j, &c)| j == c);
                    skies.push(if every {
                        dsw.clone()
                    } else {
                        dsw.select_columns(&hours)
                    });
                }
                let a = side_by_side(&factors)?;
                let b = Matrix::stack_rows(&skies)?;
                let part = backend.multiply(&a, &b)?;
                let every = mine.len() == cols.len();
                match e.as_mut() {
                    None if every => e = Some(part),
                    None => {
                        let mut z = Matrix::zeros(rows, cols.len(), 3);
                        scatter_add(&mut z, &part, &mine, 1.0);
                        e = Some(z);
                    }
                    Some(z) => scatter_add(z, &part, &mine, 1.0),
                }
            }
        }
        Ok(e.unwrap_or_else(|| Matrix::zeros(rows, cols.len(), 3)))
    }

    /// Adds Cds . Ssun for the sky columns `cols` to `e`: a gather, each
    /// hour's one sun, through each window's BSDF of that hour's shading
    /// state (the per-patch Cds re-weighted, never retraced).
    pub(super) fn add_sun_term(
        &self,
        e: &mut Matrix,
        cds: &WindowSunCoefficients,
        ts: &Transmissions,
        cols: &[usize],
        state: StateOf,
    ) {
        let col_of: std::collections::HashMap<usize, usize> =
            self.suns.iter().enumerate().map(|(i, &p)| (p, i)).collect();
        let by_record: std::collections::HashMap<usize, &daylight_sky::SunEntry> =
            self.sun_hours.iter().map(|s| (s.record, s)).collect();
        let nsuns = self.suns.len();
        // Hours grouped by the windows' shading states, so that each group
        // is one pass over the coefficients.
        let mut groups: std::collections::BTreeMap<
            Vec<Option<usize>>,
            Vec<daylight_trace::SunHour>,
        > = Default::default();
        for (j, &rec) in cols.iter().enumerate() {
            let Some(sun) = by_record.get(&rec) else {
                continue;
            };
            let Some(&c) = col_of.get(&sun.patch) else {
                continue; // culled: behind every window
            };
            let states: Vec<Option<usize>> =
                (0..self.windows.len()).map(|w| state(w, rec)).collect();
            groups.entry(states).or_default().push((j, c, sun.rgb));
        }
        for (states, hours) in &groups {
            let factor = |w: u32, p: u32, c: usize| -> f64 {
                match states[w as usize] {
                    Some(s) => ts.sun[w as usize][s][p as usize * nsuns + c],
                    None => 0.0,
                }
            };
            cds.apply(e, 0, hours, &factor);
        }
    }

    /// The hourly values of a grid (RGB radiance or irradiance) for the
    /// sky columns `cols`, and in five-phase the direct sun alone
    /// (Cds . Ssun, what ASE counts).
    pub(super) fn hourly(
        &self,
        block: &Block,
        res: &Results,
        ts: &Transmissions,
        cols: &[usize],
        backend: &dyn Backend,
        state: StateOf,
    ) -> Result<(Matrix, Option<Matrix>), ProjectError> {
        let missing = |what: &str| {
            daylight_matrix::MatrixError::dimensions(format!(
                "no {what} rows for senders {}..{}",
                block.first,
                block.first + block.len
            ))
        };
        Ok(match self.method.method {
            Method::TwoPhase => {
                let sky = res.sky.as_ref().expect("the sky unit comes first");
                let dc = block.dc.as_ref().ok_or_else(|| missing("DC"))?;
                let every =
                    cols.len() == sky.cols() && cols.iter().enumerate().all(|(j, &c)| j == c);
                if every {
                    (backend.multiply(dc, sky)?, None)
                } else {
                    (backend.multiply(dc, &sky.select_columns(cols))?, None)
                }
            }
            Method::ThreePhase => {
                let v = block.v.as_ref().ok_or_else(|| missing("V"))?;
                (
                    self.phases(&[(v, &res.ds, 1.0)], ts, cols, backend, state)?,
                    None,
                )
            }
            _ => {
                let v = block.v.as_ref().ok_or_else(|| missing("V"))?;
                let vd = block.vd.as_ref().ok_or_else(|| missing("Vd"))?;
                let cds = block.cds.as_ref().ok_or_else(|| missing("Cds"))?;
                let mut e = self.phases(
                    &[(v, &res.ds, 1.0), (vd, &res.dsd, -1.0)],
                    ts,
                    cols,
                    backend,
                    state,
                )?;
                // The direct sun is gathered once: added to E and kept
                // alone (for ASE).
                let mut esun = Matrix::zeros(e.rows(), cols.len(), 3);
                self.add_sun_term(&mut esun, cds, ts, cols, state);
                for (x, y) in e.data_mut().iter_mut().zip(esun.data()) {
                    *x += y;
                }
                (e, Some(esun))
            }
        })
    }

    /// The outputs of one grid: annual illuminance, or a view's images.
    #[allow(clippy::too_many_arguments)]
    fn product(
        &self,
        grid: usize,
        res: &Results,
        ts: &Transmissions,
        (backend, tracer): (&dyn Backend, &dyn TraceBackend),
        out: &mut super::publish::Results,
        obs: &mut dyn Observer,
        states: &super::metrics::States,
        metrics: &mut super::metrics::Collector,
    ) -> Result<Vec<String>, ProjectError> {
        let g = &self.grids[grid];
        let mut written = Vec::new();
        let state = &|w: usize, rec: usize| Some(states.schedule[w][rec]);
        match &g.kind {
            GridKind::Sensors => {
                return self.sensor_products(
                    grid,
                    res,
                    ts,
                    (backend, tracer),
                    out,
                    obs,
                    (state, states, metrics),
                );
            }
            GridKind::ViewRays { .. } => {
                written.extend(self.ray_products(
                    grid,
                    res,
                    ts,
                    (backend, tracer),
                    out,
                    obs,
                    state,
                )?);
            }
            GridKind::View { .. } => {
                written.extend(self.view_products(
                    grid,
                    res,
                    ts,
                    (backend, tracer),
                    out,
                    obs,
                    state,
                )?);
            }
        }
        Ok(written)
    }

    /// The annual illuminance of a sensor grid, a block of sensors at a
    /// time: `<grid>.ill.mtx` (hours x sensors, lux), in five-phase
    /// `<grid>.direct.ill.mtx` (the direct sun alone, for ASE), each block
    /// a band of their columns written in place, and the CSV (if
    /// `output.csv` writes it for this grid) from the finished matrix.
    // The grid, the shared matrices, the engines, the two sinks (files and
    // observer) and the shading state with its metrics: a struct would
    // only rename them.
    #[allow(clippy::too_many_arguments)]
    fn sensor_products(
        &self,
        grid: usize,
        res: &Results,
        ts: &Transmissions,
        (backend, tracer): (&dyn Backend, &dyn TraceBackend),
        out: &mut super::publish::Results,
        obs: &mut dyn Observer,
        (state, states, metrics): (
            StateOf,
            &super::metrics::States,
            &mut super::metrics::Collector,
        ),
    ) -> Result<Vec<String>, ProjectError> {
        let g = &self.grids[grid];
        let n = g.senders.len();
        let steps: Vec<usize> = (0..self.weather.records.len()).collect();
        let five = self.method.method == Method::FivePhase;
        let mut written = Vec::new();
        let mtx = format!("{}.ill.mtx", g.name);
        let direct_name = format!("{}.direct.ill.mtx", g.name);
        // A grid generated over the scene's floors: its points and cell
        // areas, as the sensor file and areas file it stands for.
        if let Some(gen) = self.generated.get(grid).and_then(Option::as_ref) {
            for (name, text) in [
                (format!("{}.pts", g.name), gen.pts.clone()),
                (format!("{}.areas", g.name), gen.areas_text()),
            ] {
                write_atomic(&out.staged(&name), text.as_bytes())?;
                written.push(out.published(&name).display().to_string());
            }
        }
        let mut ill = io::BlockWriter::create(
            out.staged(&mtx),
            steps.len(),
            n,
            1,
            &self.header("illuminance in lux, hours x sensors"),
            Format::Float,
        )?;
        let mut direct = if five {
            Some(io::BlockWriter::create(
                out.staged(&direct_name),
                steps.len(),
                n,
                1,
                &self.header("direct-sun illuminance in lux (Cds . Ssun), hours x sensors"),
                Format::Float,
            )?)
        } else {
            None
        };
        let size = self.resources.block_sensors.clamp(1, n.max(1));
        let mut arrays = self
            .honeybee
            .then(|| super::honeybee::GridArrays::new(self, grid));
        let lm83 = states.operated[grid].is_some();
        let blocks = n.div_ceil(size);
        if blocks > 1 {
            obs.start(
                &format!("{}: {blocks} blocks of {size} sensors", g.name),
                blocks as u64,
            );
        }
        for (i, first) in (0..n).step_by(size).enumerate() {
            if obs.cancelled() {
                return Err(ProjectError::Cancelled);
            }
            let range = first..(first + size).min(n);
            let block = self.load_block(grid, range.clone(), tracer, obs)?;
            if let Some(a) = arrays.as_mut() {
                a.block(self, first, &block, res, ts, backend, out)?;
            }
            let (e, esun) = self.hourly(&block, res, ts, &steps, backend, state)?;
            let stage = format!("products of {}", g.name);
            finite(&stage, &e, first)?;
            if let Some(d) = &esun {
                finite(&format!("{stage} (direct sun)"), d, first)?;
            }
            if self.metrics.is_some() {
                // ASE counts the direct sun with every group open under
                // LM-83's blinds, else the direct sun as scheduled.
                let ase = match (&block.cds, lm83) {
                    (Some(cds), true) => {
                        Some(super::metrics::all_open(self, cds, ts, range.len())?)
                    }
                    _ => esun.as_ref().map(super::metrics::lux).transpose()?,
                };
                metrics.add(self, grid, first, &e, ase.as_ref())?;
            }
            drop(block);
            // The RGB values are dropped as soon as their lux are made.
            let photometric = |m: Matrix| m.to_photometric();
            let e = photometric(e)?;
            let esun = esun.map(photometric).transpose()?;
            ill.write_block(0, first, range.len(), e.transpose().data())?;
            if let (Some(w), Some(d)) = (direct.as_mut(), esun.as_ref()) {
                w.write_block(0, first, range.len(), d.transpose().data())?;
            }
            obs.sensor_block(&SensorBlock {
                grid: &g.name,
                first,
                sensors: range.len(),
                steps: steps.len(),
                illuminance: e.data(),
                direct: esun.as_ref().map(Matrix::data),
            });
            if blocks > 1 {
                obs.progress(i as u64 + 1);
            }
        }
        if let Some(a) = arrays {
            written.extend(a.finish(out)?);
        }
        if let Some(w) = direct {
            w.finish()?;
            written.push(out.published(&direct_name).display().to_string());
        }
        let csv = format!("{}.ill.csv", g.name);
        let with_csv = self.csv.writes(n);
        if with_csv {
            self.write_csv(&out.staged(&csv), &mut ill, n, &steps)?;
        }
        ill.finish()?;
        written.push(out.published(&mtx).display().to_string());
        if with_csv {
            written.push(out.published(&csv).display().to_string());
        }
        Ok(written)
    }

    /// `month,day,hour,<sensor 0>,...` with one line per time step, lux,
    /// read back from the hours x sensors matrix a row at a time.
    fn write_csv(
        &self,
        path: &Path,
        ill: &mut io::BlockWriter,
        sensors: usize,
        hours: &[usize],
    ) -> Result<(), ProjectError> {
        use std::fmt::Write as _;
        crate::files::write_atomic(path, |f| {
            let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
            let mut s = String::from("month,day,hour");
            for i in 0..sensors {
                let _ = write!(s, ",s{i}");
            }
            s.push('\n');
            let mut row = Vec::new();
            for (t, &rec) in hours.iter().enumerate() {
                let r = &self.weather.records[rec];
                let _ = write!(s, "{},{},{}", r.month, r.day, r.hour);
                ill.read_row(t, &mut row)?;
                for v in &row {
                    let _ = write!(s, ",{v:.1}");
                }
                s.push('\n');
                w.write_all(s.as_bytes()).map_err(io_err(path))?;
                s.clear();
            }
            w.flush().map_err(io_err(path))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_that_is_not_finite_names_the_stage_row_and_column() {
        let mut m = Matrix::zeros(4, 5, 3);
        assert!(finite("V desks 0..4", &m, 0).is_ok());
        // Row 2, column 3, green.
        m.row_mut(2)[3 * 3 + 1] = f32::INFINITY;
        let e = finite("products of desks", &m, 256)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("products of desks: row 258")
                && e.contains("column 3")
                && e.contains("inf"),
            "{e}"
        );
    }
}
