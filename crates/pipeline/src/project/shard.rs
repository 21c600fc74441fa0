//! A plan's units run anywhere: in shards on a scheduler's array job, or
//! one at a time, all writing one shared cache, and a final `daylight run`
//! that finds every traced unit cached and makes only the products.
//!
//! - [`Plan::plan_json`]: the units with their keys, kinds, dependencies,
//!   outputs and cost estimates, in the schema of docs/plan-json.md.
//! - [`Shard`]: `I/N` (1-based, as people count and as Slurm arrays are
//!   usually numbered), or the scheduler's environment (`--shard auto`).
//! - [`Plan::shard_assignment`]: the independent units (skies and every
//!   traced matrix: they depend on no other unit) dealt to N shards by
//!   longest processing time first (LPT): units sorted by cost, largest
//!   first (ties by key), each to the least loaded shard (ties to the
//!   lowest). It depends only on the plan's keys and costs, never on
//!   what a machine's cache holds, so every shard computes the same
//!   assignment and the shards together cover every independent unit
//!   exactly once.
//! - [`Plan::speedups`]: the estimated speed-up of N shards: the serial
//!   cost over the LPT makespan of the independent units plus the gather
//!   (D . S and the products, one machine after the shards).
//! - [`Plan::run_shard`], [`Plan::run_unit`]: compute units into the cache
//!   (skipping those already there), publishing no results.
//! - [`Plan::status`]: which units are cached, per kind.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use super::config::Method;
use super::plan::{GridKind, Plan, SkyKind, Unit, UnitKind};
use super::run::{Observer, StageReport};
use super::ProjectError;
use crate::backend::Choice;

/// The version of the `daylight plan --json` schema (docs/plan-json.md).
pub const PLAN_JSON_VERSION: u32 = 1;

/// What is wrong with a shard, a unit key or the cache of a shard's run;
/// nothing is written when one is returned.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    /// `--shard I/N` that is not one.
    #[error("--shard {spec:?}: {why}")]
    Spec {
        /// As given.
        spec: String,
        /// What is wrong.
        why: String,
    },
    /// `--shard auto` found no scheduler's index, or no count.
    #[error("--shard auto: {0}")]
    Environment(String),
    /// `--unit KEY` names no unit of the plan.
    #[error("{config}: no unit has the key {key:?} (`daylight plan --json` lists them)")]
    UnknownUnit {
        /// The configuration file.
        config: PathBuf,
        /// As given.
        key: String,
    },
    /// `--unit KEY` names a product: the outputs are made by the whole run.
    #[error("{config}: unit {key} is {what}: the products are made by `daylight run` without --unit, once the units are cached")]
    Product {
        /// The configuration file.
        config: PathBuf,
        /// Its key.
        key: String,
        /// Its description.
        what: String,
    },
    /// The cache folder cannot be written.
    #[error("{}: the cache folder is not writable: {error}", path.display())]
    NotWritable {
        /// The cache folder.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

/// One shard of N: `index` counts from 0 (shard `index + 1` of `count`
/// as people and `--shard I/N` count).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Shard {
    /// From 0.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index + 1, self.count)
    }
}

impl Shard {
    /// `I/N`, 1-based: `1/4` to `4/4`.
    pub fn parse(spec: &str) -> Result<Shard, ShardError> {
        let bad = |why: &str| ShardError::Spec {
            spec: spec.to_string(),
            why: why.to_string(),
        };
        let (i, n) = spec
            .split_once('/')
            .ok_or_else(|| bad("expected I/N (shard I of N, counted from 1), or auto"))?;
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| bad("I is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if i == 0 || i > n {
            return Err(bad(&format!(
                "I must be from 1 to N = {n} (shards are counted from 1)"
            )));
        }
        Ok(Shard {
            index: i - 1,
            count: n,
        })
    }

    /// The shard a scheduler's array job gives this process, from its
    /// environment (`env` reads a variable), the first that is set of:
    /// - Slurm: `SLURM_ARRAY_TASK_ID` less `SLURM_ARRAY_TASK_MIN` (0 if
    ///   unset), of `SLURM_ARRAY_TASK_COUNT` (else `MAX - MIN + 1`);
    /// - AWS Batch: `AWS_BATCH_JOB_ARRAY_INDEX` (from 0) of
    ///   `AWS_BATCH_JOB_ARRAY_SIZE`;
    /// - Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX` (from 0) of
    ///   `DAYLIGHT_SHARD_COUNT` (Kubernetes does not export the count).
    ///
    /// `count`, where given (`--shards-count`), is the number of shards
    /// whatever the environment says. An array with a step (`--array=1-7:2`)
    /// is refused when its index falls outside the count.
    pub fn from_env(
        env: impl Fn(&str) -> Option<String>,
        count: Option<usize>,
    ) -> Result<Shard, ShardError> {
        let num = |name: &str| -> Result<Option<usize>, ShardError> {
            match env(name) {
                None => Ok(None),
                Some(v) => v.trim().parse().map(Some).map_err(|_| {
                    ShardError::Environment(format!("{name} = {v:?} is not a whole number"))
                }),
            }
        };
        let missing = |what: &str| {
            ShardError::Environment(format!(
                "{what}: give the number of shards with --shards-count N"
            ))
        };
        let (name, index, n) = if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let n = match (count, num("SLURM_ARRAY_TASK_COUNT")?) {
                (Some(c), _) | (None, Some(c)) => c,
                (None, None) => match num("SLURM_ARRAY_TASK_MAX")? {
                    Some(max) if max >= min => max - min + 1,
                    _ => return Err(missing("SLURM_ARRAY_TASK_COUNT is not set")),
                },
            };
            let index = id.checked_sub(min).ok_or_else(|| {
                ShardError::Environment(format!(
                    "SLURM_ARRAY_TASK_ID = {id} is below SLURM_ARRAY_TASK_MIN = {min}"
                ))
            })?;
            ("SLURM_ARRAY_TASK_ID", index, n)
        } else if let Some(i) = num("AWS_BATCH_JOB_ARRAY_INDEX")? {
            let n = match count {
                Some(c) => c,
                None => num("AWS_BATCH_JOB_ARRAY_SIZE")?
                    .ok_or_else(|| missing("AWS_BATCH_JOB_ARRAY_SIZE is not set"))?,
            };
            ("AWS_BATCH_JOB_ARRAY_INDEX", i, n)
        } else if let Some(i) = num("JOB_COMPLETION_INDEX")? {
            let n = match count {
                Some(c) => c,
                None => num("DAYLIGHT_SHARD_COUNT")?
                    .ok_or_else(|| missing("DAYLIGHT_SHARD_COUNT is not set"))?,
            };
            ("JOB_COMPLETION_INDEX", i, n)
        } else {
            return Err(ShardError::Environment(
                "none of SLURM_ARRAY_TASK_ID, AWS_BATCH_JOB_ARRAY_INDEX, JOB_COMPLETION_INDEX \
                 is set: not in an array job (give --shard I/N)"
                    .into(),
            ));
        };
        if n == 0 || index >= n {
            return Err(ShardError::Environment(format!(
                "{name} gives shard {} of {n} (counted from 1): out of range",
                index + 1
            )));
        }
        Ok(Shard { index, count: n })
    }
}

/// The kind of a unit as the plan's JSON, the cache's file names and
/// `daylight status` name it.
pub fn kind_name(kind: &UnitKind) -> &'static str {
    match kind {
        UnitKind::Sky(SkyKind::Full) => "sky",
        UnitKind::Sky(SkyKind::Direct) => "skyd",
        UnitKind::Dc { .. } => "dc",
        UnitKind::View { direct: false, .. } => "v",
        UnitKind::View { direct: true, .. } => "vd",
        UnitKind::Daylight { direct: false, .. } => "d",
        UnitKind::Daylight { direct: true, .. } => "dd",
        UnitKind::Sun { .. } => "cds",
        UnitKind::DirectSky { .. } => "dsky",
        UnitKind::DaylightSky { direct: false, .. } => "ds",
        UnitKind::DaylightSky { direct: true, .. } => "dsd",
        UnitKind::Product { .. } => "product",
    }
}

/// Whether a unit depends on no other unit (a sky, a traced matrix): what
/// shards compute.
pub fn is_independent(kind: &UnitKind) -> bool {
    !matches!(
        kind,
        UnitKind::DaylightSky { .. } | UnitKind::Product { .. }
    )
}

/// One unit in the plan's JSON (docs/plan-json.md).
#[derive(Clone, Debug, Serialize)]
pub struct UnitJson {
    /// The cache key (content hash of its inputs).
    pub key: String,
    /// `sky`, `skyd`, `dc`, `v`, `vd`, `d`, `dd`, `cds`, `ds`, `dsd`, `product`.
    pub kind: &'static str,
    /// For people.
    pub description: String,
    /// The grid or view, for grid units and products.
    pub grid: Option<String>,
    /// The window group, for D, Dd, D . S and Dd . Sd.
    pub window: Option<String>,
    /// `[first, end)` of the grid's senders, for traced grid units.
    pub senders: Option<[usize; 2]>,
    /// In the cache when planned.
    pub cached: bool,
    /// Depends on no other unit: computed by the shards.
    pub independent: bool,
    /// The keys of the units whose results it reads.
    pub inputs: Vec<String>,
    /// Every unit that must be done before it (its inputs, theirs, ...).
    pub dependencies: Vec<String>,
    /// The files it writes: its cache file, or a product's results
    /// (a view's images as a pattern, `<view>_MMDD_HHMM.<ext>`).
    pub outputs: Vec<String>,
    /// Estimated seconds to compute it (cached or not).
    pub cost_s: f64,
    /// Paths or shadow rays it starts.
    pub paths: u64,
}

/// The plan as `daylight plan --json` prints it (docs/plan-json.md).
#[derive(Clone, Debug, Serialize)]
pub struct PlanJson {
    /// Always `"daylight-plan"`.
    pub schema: &'static str,
    /// [`PLAN_JSON_VERSION`].
    pub version: u32,
    /// The configuration file.
    pub config: String,
    /// `two-phase`, `three-phase` or `five-phase`.
    pub method: String,
    /// The results folder.
    pub out_dir: String,
    /// The cache folder.
    pub cache_dir: String,
    /// Sum of every unit's cost: one machine, nothing cached.
    pub total_s: f64,
    /// The longest chain of dependent units: the time with unlimited shards.
    pub critical_path_s: f64,
    /// The units that depend on others (D . S, the products): the final run.
    pub gather_s: f64,
    /// Every unit, in an order that respects dependencies.
    pub units: Vec<UnitJson>,
}

/// The estimate for one number of shards.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Speedup {
    /// Shards.
    pub shards: usize,
    /// The most loaded shard's cost (LPT assignment).
    pub makespan_s: f64,
    /// The gather run after the shards.
    pub gather_s: f64,
    /// `makespan_s + gather_s`.
    pub wall_s: f64,
    /// Serial cost over `wall_s`.
    pub speedup: f64,
}

/// Cached units of one kind.
#[derive(Clone, Debug, Serialize)]
pub struct KindStatus {
    /// [`kind_name`].
    pub kind: &'static str,
    /// In the cache.
    pub cached: usize,
    /// In the plan.
    pub total: usize,
}

/// What a shard's or a unit's run did: the units computed or found
/// cached; no results were published.
#[derive(Clone, Debug, Serialize)]
pub struct ShardSummary {
    /// The configuration file.
    pub config: String,
    /// `I/N` (1-based), or `None` for `--unit`.
    pub shard: Option<String>,
    /// The units, in the order run.
    pub stages: Vec<StageReport>,
    /// Wall seconds.
    pub seconds: f64,
}

impl ShardSummary {
    /// For people.
    pub fn text(&self) -> String {
        let mut s = format!(
            "{}: {} ({} units, results not published)\n",
            self.config,
            self.shard
                .as_ref()
                .map_or_else(|| "unit".to_string(), |x| format!("shard {x}")),
            self.stages.len()
        );
        for st in &self.stages {
            let _ = writeln!(
                s,
                "  {:>8.2} s  {}{}",
                st.seconds,
                if st.cached { "[cache] " } else { "" },
                st.stage
            );
        }
        let _ = writeln!(s, "  {:>8.2} s  total", self.seconds);
        s
    }
}

impl Plan {
    /// The indices of the units unit `i` reads directly, in plan order.
    pub fn inputs_of(&self, i: usize) -> Vec<usize> {
        let units = &self.units;
        let find = |k: &UnitKind| units.iter().position(|u| u.kind == *k);
        match &units[i].kind {
            UnitKind::DaylightSky { window, direct } => {
                let sky = if *direct {
                    SkyKind::Direct
                } else {
                    SkyKind::Full
                };
                let mut v: Vec<usize> = [
                    find(&UnitKind::Daylight {
                        window: *window,
                        direct: *direct,
                    }),
                    find(&UnitKind::Sky(sky)),
                ]
                .into_iter()
                .flatten()
                .collect();
                v.sort_unstable();
                v
            }
            UnitKind::Product { grid } => {
                let blinds = self.metrics.as_ref().is_some_and(|m| m.blinds);
                (0..units.len())
                    .filter(|&j| match &units[j].kind {
                        UnitKind::Dc { grid: g, .. } | UnitKind::View { grid: g, .. } => g == grid,
                        // LM-83 blinds read every grid's sun coefficients.
                        UnitKind::Sun { grid: g, .. } => g == grid || blinds,
                        UnitKind::Sky(SkyKind::Full) => self.method.method == Method::TwoPhase,
                        UnitKind::DaylightSky { .. } => true,
                        _ => false,
                    })
                    .collect()
            }
            _ => Vec::new(),
        }
    }

    /// Unit `i`'s inputs, theirs, and so on, in plan order.
    fn dependencies_of(&self, i: usize) -> Vec<usize> {
        let mut seen = vec![false; self.units.len()];
        let mut stack = self.inputs_of(i);
        while let Some(j) = stack.pop() {
            if !std::mem::replace(&mut seen[j], true) {
                stack.extend(self.inputs_of(j));
            }
        }
        (0..self.units.len()).filter(|&j| seen[j]).collect()
    }

    /// The units of each of `count` shards (indices into [`Plan::units`]),
    /// by longest processing time first over the independent units (the
    /// module doc).
    pub fn shard_assignment(&self, count: usize) -> Vec<Vec<usize>> {
        let count = count.max(1);
        let mut order: Vec<usize> = (0..self.units.len())
            .filter(|&i| is_independent(&self.units[i].kind))
            .collect();
        order.sort_by(|&a, &b| {
            let (ua, ub) = (&self.units[a], &self.units[b]);
            ub.cost_s
                .total_cmp(&ua.cost_s)
                .then_with(|| ua.key.cmp(&ub.key))
        });
        let mut loads = vec![0.0f64; count];
        let mut shards = vec![Vec::new(); count];
        for i in order {
            let s = (0..count)
                .min_by(|&a, &b| loads[a].total_cmp(&loads[b]).then(a.cmp(&b)))
                .expect("at least one shard");
            loads[s] += self.units[i].cost_s;
            shards[s].push(i);
        }
        // Each shard runs its units in plan order (skies first).
        for s in &mut shards {
            s.sort_unstable();
        }
        shards
    }

    /// Seconds of the units that depend on others: the gather run.
    fn gather_cost(&self) -> f64 {
        self.units
            .iter()
            .filter(|u| !is_independent(&u.kind))
            .map(|u| u.cost_s)
            .sum()
    }

    /// The estimated speed-up of 1 to `max` shards (see the module doc).
    pub fn speedups(&self, max: usize) -> Vec<Speedup> {
        let total: f64 = self.units.iter().map(|u| u.cost_s).sum();
        let gather = self.gather_cost();
        (1..=max.max(1))
            .map(|n| {
                let makespan = self
                    .shard_assignment(n)
                    .iter()
                    .map(|s| s.iter().map(|&i| self.units[i].cost_s).sum::<f64>())
                    .fold(0.0, f64::max);
                let wall = makespan + gather;
                Speedup {
                    shards: n,
                    makespan_s: makespan,
                    gather_s: gather,
                    wall_s: wall,
                    speedup: if wall > 0.0 { total / wall } else { 1.0 },
                }
            })
            .collect()
    }

    /// The longest chain of units, in estimated seconds.
    fn critical_path(&self) -> f64 {
        let mut finish = vec![0.0f64; self.units.len()];
        // Units come in an order that respects dependencies.
        for i in 0..self.units.len() {
            let ready = self
                .inputs_of(i)
                .iter()
                .map(|&j| finish[j])
                .fold(0.0, f64::max);
            finish[i] = ready + self.units[i].cost_s;
        }
        // The gather is one machine: its units run one after the other.
        let independent = self
            .units
            .iter()
            .filter(|u| is_independent(&u.kind))
            .map(|u| u.cost_s)
            .fold(0.0, f64::max);
        (independent + self.gather_cost()).max(finish.iter().copied().fold(0.0, f64::max))
    }

    /// The table of `daylight plan --shards N`: for 1 to `max` shards, the
    /// estimated wall time and speed-up, with the critical path.
    pub fn speedup_text(&self, max: usize) -> String {
        let total: f64 = self.units.iter().map(|u| u.cost_s).sum();
        let independent = self
            .units
            .iter()
            .filter(|u| is_independent(&u.kind))
            .count();
        let mut s = String::new();
        let _ = writeln!(
            s,
            "estimated speed-up of N shards for {} (cost model: docs/plan-json.md)",
            self.config_path.display()
        );
        let _ = writeln!(
            s,
            "one machine: {total:.1} s; {independent} independent units for the shards; \
             gather (D . S, products): {:.1} s; critical path: {:.1} s (at most {:.1}x)",
            self.gather_cost(),
            self.critical_path(),
            if self.critical_path() > 0.0 {
                total / self.critical_path()
            } else {
                1.0
            }
        );
        let _ = writeln!(
            s,
            "{:>6} {:>10} {:>10} {:>10} {:>8}",
            "shards", "largest s", "gather s", "wall s", "speed-up"
        );
        for x in self.speedups(max) {
            let _ = writeln!(
                s,
                "{:>6} {:>10.2} {:>10.2} {:>10.2} {:>7.2}x",
                x.shards, x.makespan_s, x.gather_s, x.wall_s, x.speedup
            );
        }
        s
    }

    /// The plan as data: every unit with its key, kind, inputs,
    /// dependencies, outputs and cost (docs/plan-json.md).
    pub fn plan_json(&self) -> PlanJson {
        let units = self
            .units
            .iter()
            .enumerate()
            .map(|(i, u)| self.unit_json(i, u))
            .collect();
        PlanJson {
            schema: "daylight-plan",
            version: PLAN_JSON_VERSION,
            config: self.config_path.display().to_string(),
            method: self.method.method.name().to_string(),
            out_dir: self.out_dir.display().to_string(),
            cache_dir: self.cache_dir.display().to_string(),
            total_s: self.units.iter().map(|u| u.cost_s).sum(),
            critical_path_s: self.critical_path(),
            gather_s: self.gather_cost(),
            units,
        }
    }

    fn unit_json(&self, i: usize, u: &Unit) -> UnitJson {
        let keys = |v: Vec<usize>| v.iter().map(|&j| self.units[j].key.clone()).collect();
        let (grid, window, senders) = match &u.kind {
            UnitKind::Dc { grid, senders }
            | UnitKind::View { grid, senders, .. }
            | UnitKind::Sun { grid, senders }
            | UnitKind::DirectSky { grid, senders } => (
                Some(self.grids[*grid].name.clone()),
                None,
                Some([senders.start, senders.end]),
            ),
            UnitKind::Daylight { window, .. } | UnitKind::DaylightSky { window, .. } => (
                None,
                Some(self.windows[*window].window.name().to_string()),
                None,
            ),
            UnitKind::Product { grid } => (Some(self.grids[*grid].name.clone()), None, None),
            UnitKind::Sky(_) => (None, None, None),
        };
        let outputs = match &u.kind {
            UnitKind::Product { grid } => self.product_outputs(*grid),
            _ => vec![u.cache_file(&self.cache_dir).display().to_string()],
        };
        UnitJson {
            key: u.key.clone(),
            kind: kind_name(&u.kind),
            description: u.description.clone(),
            grid,
            window,
            senders,
            cached: u.cached,
            independent: is_independent(&u.kind),
            inputs: keys(self.inputs_of(i)),
            dependencies: keys(self.dependencies_of(i)),
            outputs,
            cost_s: u.cost_s,
            paths: u.paths,
        }
    }

    /// The result files of grid `grid`'s product, in the results folder.
    fn product_outputs(&self, grid: usize) -> Vec<String> {
        let g = &self.grids[grid];
        let at = |name: String| self.out_dir.join(name).display().to_string();
        match &g.kind {
            GridKind::Sensors => {
                let mut v = vec![at(format!("{}.ill.mtx", g.name))];
                if self.generated.get(grid).is_some_and(Option::is_some) {
                    v.push(at(format!("{}.pts", g.name)));
                    v.push(at(format!("{}.areas", g.name)));
                }
                if self.method.method == Method::FivePhase {
                    v.push(at(format!("{}.direct.ill.mtx", g.name)));
                }
                if self.csv.writes(g.senders.len()) {
                    v.push(at(format!("{}.ill.csv", g.name)));
                }
                v
            }
            GridKind::View {
                hours,
                format,
                images,
                ..
            } if !hours.is_empty() => {
                let ext = match format {
                    super::config::ImageFormat::Hdr => "hdr",
                    super::config::ImageFormat::Exr | super::config::ImageFormat::ExrHalf => "exr",
                };
                let mut v = Vec::new();
                if *images {
                    v.push(at(format!("{}_MMDD_HHMM.{ext}", g.name)));
                }
                for f in ["glare.csv", "glare.mtx", "dgp.png", "ev.png"] {
                    v.push(at(format!("{}.{f}", g.name)));
                }
                v
            }
            GridKind::View { .. } => Vec::new(),
            GridKind::ViewRays { .. } => [
                "dgp.mtx",
                "ev.mtx",
                "glare_autonomy.csv",
                "glare.json",
                "glare.png",
            ]
            .iter()
            .map(|f| at(format!("{}.{f}", g.name)))
            .collect(),
        }
    }

    /// Which units are in the cache (as planned), per kind, in plan order.
    pub fn status(&self) -> Vec<KindStatus> {
        let mut by: BTreeMap<usize, KindStatus> = BTreeMap::new();
        let mut first: BTreeMap<&'static str, usize> = BTreeMap::new();
        for (i, u) in self.units.iter().enumerate() {
            let k = kind_name(&u.kind);
            let at = *first.entry(k).or_insert(i);
            let e = by.entry(at).or_insert(KindStatus {
                kind: k,
                cached: 0,
                total: 0,
            });
            e.total += 1;
            e.cached += usize::from(u.cached);
        }
        by.into_values().collect()
    }

    /// `daylight status` for people.
    pub fn status_text(&self) -> String {
        let mut s = format!(
            "cache of {} ({}):\n",
            self.config_path.display(),
            self.cache_dir.display()
        );
        for k in self.status() {
            if k.kind == "product" {
                let _ = writeln!(
                    s,
                    "  {:>8}  {} products: made by `daylight run` (never cached)",
                    "", k.total
                );
                continue;
            }
            let _ = writeln!(
                s,
                "  {:>8}  {}",
                format!("{}/{}", k.cached, k.total),
                k.kind
            );
        }
        let missing = self
            .units
            .iter()
            .filter(|u| is_independent(&u.kind) && !u.cached)
            .count();
        if missing == 0 {
            let _ = writeln!(
                s,
                "every independent unit is cached: `daylight run` makes only the products"
            );
        } else {
            let _ = writeln!(
                s,
                "{missing} independent units to compute (`daylight run --shard I/N`)"
            );
        }
        s
    }

    /// Computes shard `shard`'s units into the cache (those already there
    /// are kept), publishing no results; the results folder is not opened,
    /// so that shards on several hosts may run at once.
    pub fn run_shard(
        &self,
        shard: Shard,
        obs: &mut dyn Observer,
    ) -> Result<ShardSummary, ProjectError> {
        if shard.index >= shard.count {
            return Err(ShardError::Spec {
                spec: shard.to_string(),
                why: "out of range".into(),
            }
            .into());
        }
        let mine = self.shard_assignment(shard.count).swap_remove(shard.index);
        self.run_units(&mine, Some(shard), obs)
    }

    /// Computes the unit whose key is `key` (or a unique prefix of it, of
    /// at least 8 characters) into the cache; a D . S reads or computes its
    /// factors. A product is refused.
    pub fn run_unit(
        &self,
        key: &str,
        obs: &mut dyn Observer,
    ) -> Result<ShardSummary, ProjectError> {
        let i = self.unit_by_key(key)?;
        let u = &self.units[i];
        if matches!(u.kind, UnitKind::Product { .. }) {
            return Err(ShardError::Product {
                config: self.config_path.clone(),
                key: u.key.clone(),
                what: u.description.clone(),
            }
            .into());
        }
        self.run_units(&[i], None, obs)
    }

    /// The index of the unit whose key is `key`, or starts with it (8
    /// characters at least, one unit only).
    pub fn unit_by_key(&self, key: &str) -> Result<usize, ShardError> {
        let unknown = || ShardError::UnknownUnit {
            config: self.config_path.clone(),
            key: key.to_string(),
        };
        if let Some(i) = self.units.iter().position(|u| u.key == key) {
            return Ok(i);
        }
        if key.len() < 8 {
            return Err(unknown());
        }
        let mut found = self
            .units
            .iter()
            .enumerate()
            .filter(|(_, u)| u.key.starts_with(key));
        match (found.next(), found.next()) {
            (Some((i, _)), None) => Ok(i),
            _ => Err(unknown()),
        }
    }

    /// The cache folder made, checked writable (a temporary file made and
    /// removed), and cleaned of stale temporaries.
    fn prepare_cache(&self) -> Result<(), ProjectError> {
        let not_writable = |error| ShardError::NotWritable {
            path: self.cache_dir.clone(),
            error,
        };
        std::fs::create_dir_all(&self.cache_dir).map_err(not_writable)?;
        drop(crate::files::temp_in(&self.cache_dir).map_err(not_writable)?);
        crate::files::remove_stale_temporaries(&self.cache_dir, crate::files::STALE_AFTER)?;
        Ok(())
    }

    fn run_units(
        &self,
        units: &[usize],
        shard: Option<Shard>,
        obs: &mut dyn Observer,
    ) -> Result<ShardSummary, ProjectError> {
        let t0 = Instant::now();
        self.prepare_cache()?;
        // The product backend is used only by a D . S (`--unit`); a shard
        // needs the tracer alone.
        let products = if units
            .iter()
            .any(|&i| matches!(self.units[i].kind, UnitKind::DaylightSky { .. }))
        {
            self.backend
        } else {
            Choice::Cpu
        };
        let mut engines = crate::backend::Engines::open(products, self.tracer_choice)?;
        for n in engines.take_notices() {
            obs.start(&n, 0);
        }
        let (backend, tracer) = (engines.products(), engines.tracer());
        let mut stages = Vec::new();
        for &i in units {
            if obs.cancelled() {
                return Err(ProjectError::Cancelled);
            }
            let u = &self.units[i];
            let start = Instant::now();
            obs.start(&u.description, 1);
            let cached = self.ensure_unit(u, (backend, tracer), obs)?;
            for n in tracer.take_notices() {
                obs.start(&n, 0);
            }
            let report = StageReport {
                stage: u.description.clone(),
                key: u.key.clone(),
                cached,
                seconds: start.elapsed().as_secs_f64(),
            };
            obs.finish(&report);
            stages.push(report);
        }
        Ok(ShardSummary {
            config: self.config_path.display().to_string(),
            shard: shard.map(|s| s.to_string()),
            stages,
            seconds: t0.elapsed().as_secs_f64(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            vars.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn shards_are_counted_from_one() {
        assert_eq!(Shard::parse("1/4").unwrap(), Shard { index: 0, count: 4 });
        assert_eq!(Shard::parse("4/4").unwrap().index, 3);
        for bad in ["5/4", "0/4", "0/0", "1/0", "x/4", "3", "-1/4"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--shard {bad:?}: ")), "{e}");
        }
        assert!(Shard::parse("5/4")
            .unwrap_err()
            .to_string()
            .contains("from 1 to N = 4"));
        assert!(Shard::parse("0/0")
            .unwrap_err()
            .to_string()
            .contains("at least 1"));
    }

    #[test]
    fn auto_reads_each_scheduler() {
        let s = |v: &[(&str, &str)], n| Shard::from_env(env(v), n);
        // Slurm: --array=1-4, task 3.
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(s(&slurm, None).unwrap(), Shard { index: 2, count: 4 });
        // No COUNT: from MAX.
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
        ];
        assert_eq!(s(&slurm, None).unwrap(), Shard { index: 0, count: 8 });
        // AWS Batch: 0-based index and its size.
        let aws = [
            ("AWS_BATCH_JOB_ARRAY_INDEX", "9"),
            ("AWS_BATCH_JOB_ARRAY_SIZE", "10"),
        ];
        assert_eq!(
            s(&aws, None).unwrap(),
            Shard {
                index: 9,
                count: 10
            }
        );
        // Kubernetes: the count from --shards-count or DAYLIGHT_SHARD_COUNT.
        let k8s = [("JOB_COMPLETION_INDEX", "2")];
        assert_eq!(s(&k8s, Some(3)).unwrap(), Shard { index: 2, count: 3 });
        assert!(s(&k8s, None)
            .unwrap_err()
            .to_string()
            .contains("--shards-count"));
        let k8s = [("JOB_COMPLETION_INDEX", "2"), ("DAYLIGHT_SHARD_COUNT", "5")];
        assert_eq!(s(&k8s, None).unwrap(), Shard { index: 2, count: 5 });
        // Out of range, nothing set, not a number.
        assert!(s(&aws, Some(4))
            .unwrap_err()
            .to_string()
            .contains("out of range"));
        assert!(s(&[], None)
            .unwrap_err()
            .to_string()
            .contains("not in an array job"));
        assert!(s(&[("AWS_BATCH_JOB_ARRAY_INDEX", "x")], None)
            .unwrap_err()
            .to_string()
            .contains("not a whole number"));
    }
}
