//! Running a plan: each unit from the cache or computed, then the outputs,
//! written atomically, and a summary of what ran.

use std::io::Write as _;
use std::path::Path;
use std::time::Instant;

use daylight_matrix::io;
use daylight_matrix::product::Backend;
use daylight_matrix::{Format, Header, Matrix};
use daylight_sky::{sky_matrix, ReinhartSky};
use daylight_trace::{CpuTracer, Receivers, TraceBackend, TraceParams, WindowSunCoefficients};

use super::config::{ImageFormat, Method};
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

/// Writes `text` to `path` through a temporary file in the same folder.
pub(super) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ProjectError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut tmp = crate::files::temp_in(dir).map_err(io_err(path))?;
    tmp.write_all(bytes).map_err(io_err(path))?;
    tmp.persist(path).map_err(|e| ProjectError::Io {
        path: path.to_path_buf(),
        source: e.error,
    })?;
    Ok(())
}

/// The shading state of window group `w` at weather record `rec`; `None`
/// leaves the group's light out (the products of one group alone).
pub(super) type StateOf<'a> = &'a (dyn Fn(usize, usize) -> Option<usize> + Sync);

/// The matrices the units made, by kind.
#[derive(Default)]
pub(super) struct Results {
    sky: Option<Matrix>,
    sky_direct: Option<Matrix>,
    /// Per grid: row blocks of DC, V, Vd and Cds, in sender order.
    dc: Vec<Vec<Matrix>>,
    v: Vec<Vec<Matrix>>,
    vd: Vec<Vec<Matrix>>,
    pub(super) cds: Vec<Vec<WindowSunCoefficients>>,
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

fn stack(blocks: &[Matrix]) -> Result<Matrix, ProjectError> {
    Ok(Matrix::stack_rows(blocks)?)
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

impl Plan {
    /// Runs every unit (from the cache where it can) and writes the outputs.
    pub fn run(&self, obs: &mut dyn Observer) -> Result<Summary, ProjectError> {
        let t0 = Instant::now();
        std::fs::create_dir_all(&self.cache_dir).map_err(io_err(&self.cache_dir))?;
        let mut results = super::publish::Results::open(&self.out_dir, &self.cache_dir)?;
        let mut stages = Vec::new();
        let mut res = Results {
            dc: vec![Vec::new(); self.grids.len()],
            v: vec![Vec::new(); self.grids.len()],
            vd: vec![Vec::new(); self.grids.len()],
            cds: vec![Vec::new(); self.grids.len()],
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
                    if states.is_none() {
                        states = Some(super::metrics::States::of(self, &res, ts)?);
                    }
                    let st = states.as_ref().expect("made above");
                    outputs.extend(self.product(
                        *grid,
                        &res,
                        ts,
                        backend,
                        &mut results,
                        st,
                        &mut metrics,
                    )?);
                    false
                }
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
                        UnitKind::Dc { grid, .. } => res.dc[grid].push(m),
                        UnitKind::View {
                            grid,
                            direct: false,
                            ..
                        } => res.v[grid].push(m),
                        UnitKind::View {
                            grid, direct: true, ..
                        } => res.vd[grid].push(m),
                        UnitKind::Daylight {
                            window,
                            direct: false,
                        } => res.d[window] = Some(m),
                        UnitKind::Daylight {
                            window,
                            direct: true,
                        } => res.dd[window] = Some(m),
                        UnitKind::Sun { grid, .. } => {
                            res.cds[grid].push(WindowSunCoefficients::from_matrix(&m).map_err(
                                |e| ProjectError::Cache {
                                    path: u.cache_file(&self.cache_dir),
                                    message: e.to_string(),
                                },
                            )?)
                        }
                        UnitKind::Product { .. } | UnitKind::DaylightSky { .. } => {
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
        io::write(&path, &m, &self.header(&u.description), Format::Float)?;
        Ok((m, false))
    }

    fn matrix_unit(
        &self,
        u: &Unit,
        tracer: &dyn TraceBackend,
        obs: &mut dyn Observer,
    ) -> Result<(Matrix, bool), ProjectError> {
        let path = u.cache_file(&self.cache_dir);
        if let Some(m) = self.cached(u) {
            return Ok((m, true));
        }
        // What the GPU tracer does not trace (antimatter, a tensor tree
        // deeper than its walk) the tracer's `auto` policy sends to the
        // CPU: the same matrix in expectation.
        let m = self.compute(u, tracer, obs)?;
        io::write(&path, &m, &self.header(&u.description), Format::Float)?;
        Ok((m, false))
    }

    /// A unit's matrix from the cache, if there and of the right shape.
    fn cached(&self, u: &super::plan::Unit) -> Option<Matrix> {
        let path = u.cache_file(&self.cache_dir);
        if !(u.cached || path.exists()) {
            return None;
        }
        io::read(&path)
            .ok()
            .map(|(m, _)| m)
            .filter(|m| self.fits(&u.kind, m))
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
            UnitKind::Dc { senders, .. } => (senders.len(), patches),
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
                self.trace_rows(tracer, *grid, senders.clone(), &sky_rec()?, &p, what, obs)?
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
                self.trace_rows(
                    tracer,
                    *grid,
                    senders.clone(),
                    &windows_rec(),
                    &p,
                    what,
                    obs,
                )?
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
                let s = &self.grids[*grid].senders[senders.clone()];
                let p = self.grids[*grid].params;
                if self.scene.has_bsdf() {
                    // Sunlight scattered by BSDF surfaces, kept per window
                    // patch so that the windows' BSDFs are applied in the
                    // products. Only the CPU engine scatters sunlight
                    // through BSDFs: the plan gives this unit to it
                    // whichever tracer was asked for (README, `tracer`).
                    let windows: Vec<daylight_trace::Window> =
                        self.windows.iter().map(|w| w.window.clone()).collect();
                    CpuTracer
                        .sun_coefficients_by_patch(&self.scene, s, &dirs, &p, &windows)
                        .to_matrix()
                } else {
                    WindowSunCoefficients::direct(tracer.sun_coefficients(&self.scene, s, &dirs)?)
                        .to_matrix()
                }
            }
            UnitKind::Product { .. } | UnitKind::DaylightSky { .. } => {
                unreachable!("products are computed by the run loop")
            }
        })
    }

    /// Rows of a grid's senders, traced in pieces for progress (the rows
    /// do not depend on the piece size).
    #[allow(clippy::too_many_arguments)]
    fn trace_rows(
        &self,
        tracer: &dyn TraceBackend,
        grid: usize,
        range: std::ops::Range<usize>,
        rec: &Receivers,
        params: &TraceParams,
        what: &str,
        obs: &mut dyn Observer,
    ) -> Result<Matrix, ProjectError> {
        let senders = &self.grids[grid].senders[range.clone()];
        // Pieces big enough to keep a GPU busy, small enough for progress.
        let piece = 256;
        let mut m = Matrix::zeros(senders.len(), rec.bins(), 3);
        obs.start(what, senders.len() as u64);
        for (i, chunk) in senders.chunks(piece).enumerate() {
            if obs.cancelled() {
                return Err(ProjectError::Cancelled);
            }
            let part =
                tracer.trace_from(&self.scene, range.start + i * piece, chunk, rec, params)?;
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
        cds: &[WindowSunCoefficients],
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
            let mut first = 0;
            for part in cds {
                part.apply(e, first, hours, &factor);
                first += part.senders();
            }
        }
    }

    /// The hourly values of a grid (RGB radiance or irradiance) for the
    /// sky columns `cols`, and in five-phase the direct sun alone
    /// (Cds . Ssun, what ASE counts).
    pub(super) fn hourly(
        &self,
        grid: usize,
        res: &Results,
        ts: &Transmissions,
        cols: &[usize],
        backend: &dyn Backend,
        state: StateOf,
    ) -> Result<(Matrix, Option<Matrix>), ProjectError> {
        Ok(match self.method.method {
            Method::TwoPhase => {
                let sky = res.sky.as_ref().expect("the sky unit comes first");
                let dc = stack(&res.dc[grid])?;
                (backend.multiply(&dc, &sky.select_columns(cols))?, None)
            }
            Method::ThreePhase => {
                let v = stack(&res.v[grid])?;
                (
                    self.phases(&[(&v, &res.ds, 1.0)], ts, cols, backend, state)?,
                    None,
                )
            }
            _ => {
                let (v, vd) = (stack(&res.v[grid])?, stack(&res.vd[grid])?);
                let mut e = self.phases(
                    &[(&v, &res.ds, 1.0), (&vd, &res.dsd, -1.0)],
                    ts,
                    cols,
                    backend,
                    state,
                )?;
                // The direct sun is gathered once: added to E and kept
                // alone (for ASE).
                let mut esun = Matrix::zeros(e.rows(), cols.len(), 3);
                self.add_sun_term(&mut esun, &res.cds[grid], ts, cols, state);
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
        backend: &dyn Backend,
        out: &mut super::publish::Results,
        states: &super::metrics::States,
        metrics: &mut super::metrics::Collector,
    ) -> Result<Vec<String>, ProjectError> {
        let g = &self.grids[grid];
        let mut written = Vec::new();
        let state = &|w: usize, rec: usize| Some(states.schedule[w][rec]);
        match &g.kind {
            GridKind::Sensors => {
                let steps: Vec<usize> = (0..self.weather.records.len()).collect();
                if self.honeybee {
                    written.extend(super::honeybee::light_paths(
                        self, grid, res, ts, backend, out,
                    )?);
                }
                let (e, direct) = self.hourly(grid, res, ts, &steps, backend, state)?;
                metrics.add(self, grid, &e, direct.as_ref())?;
                if let Some(direct) = direct {
                    // The direct sun alone, for ASE (IES LM-83).
                    let name = format!("{}.direct.ill.mtx", g.name);
                    io::write(
                        out.staged(&name),
                        &direct.to_photometric()?.transpose(),
                        &self.header("direct-sun illuminance in lux (Cds . Ssun), hours x sensors"),
                        Format::Float,
                    )?;
                    written.push(out.published(&name).display().to_string());
                }
                let e = e.to_photometric()?;
                let ill = e.transpose(); // hours x sensors, as .ill files
                let mtx = format!("{}.ill.mtx", g.name);
                io::write(
                    out.staged(&mtx),
                    &ill,
                    &self.header("illuminance in lux, hours x sensors"),
                    Format::Float,
                )?;
                let csv = format!("{}.ill.csv", g.name);
                write_atomic(&out.staged(&csv), self.csv(&ill, &steps).as_bytes())?;
                written.push(out.published(&mtx).display().to_string());
                written.push(out.published(&csv).display().to_string());
            }
            GridKind::View {
                xres,
                yres,
                hours,
                format,
                view_args,
            } => {
                if hours.is_empty() {
                    return Ok(written);
                }
                let (e, _) = self.hourly(grid, res, ts, hours, backend, state)?;
                for (j, &rec) in hours.iter().enumerate() {
                    let r = &self.weather.records[rec];
                    let ext = match format {
                        ImageFormat::Hdr => "hdr",
                        ImageFormat::Exr => "exr",
                    };
                    let name = format!(
                        "{}_{:02}{:02}_{:02}{:02}.{ext}",
                        g.name,
                        r.month,
                        r.day,
                        r.hour.floor() as u32,
                        ((r.hour.fract()) * 60.0).round() as u32
                    );
                    let path = out.published(&name);
                    let pixels: Vec<f32> = (0..e.rows())
                        .flat_map(|p| e.element(p, j).to_vec())
                        .collect();
                    let bytes = crate::images::encode(&pixels, *xres, *yres, *format, view_args)
                        .map_err(|message| ProjectError::Config {
                            path: path.clone(),
                            message,
                        })?;
                    write_atomic(&out.staged(&name), &bytes)?;
                    written.push(path.display().to_string());
                }
            }
        }
        Ok(written)
    }

    /// `month,day,hour,<sensor 0>,...` with one line per time step, lux.
    fn csv(&self, ill: &Matrix, hours: &[usize]) -> String {
        let mut s = String::from("month,day,hour");
        for i in 0..ill.cols() {
            s += &format!(",s{i}");
        }
        s.push('\n');
        for t in 0..ill.rows() {
            let r = hours.get(t).map(|&i| &self.weather.records[i]);
            match r {
                Some(r) => s += &format!("{},{},{}", r.month, r.day, r.hour),
                None => s += &format!(",,{t}"),
            }
            for v in ill.row(t) {
                s += &format!(",{v:.1}");
            }
            s.push('\n');
        }
        s
    }
}
