//! `daylight plan`, `daylight run` and `daylight status`: a project from
//! its config file, whole or a shard of its units at a time.

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use daylight::project::{Observer, Shard, StageReport};
use indicatif::{ProgressBar, ProgressStyle};

/// Arguments of `daylight run`.
#[derive(clap::Args)]
#[command(after_help = "\
The config file (TOML) names the weather, the scene, the sensor grids, the
method and accuracy, and the results folder; see the commented example in
scenes/demo-room/daylight.toml and the README. Every matrix is cached under
a hash of what it depends on (results/cache), so a second run after
changing only the weather re-traces nothing.

With --shard I/N (counted from 1) the run computes only shard I's share of
the units that depend on no other (skies, traced matrices), balanced by the
plan's cost estimate, into the cache, and publishes nothing; a final
`daylight run CONFIG` then makes the products. --shard auto reads the
index from SLURM_ARRAY_TASK_ID, AWS_BATCH_JOB_ARRAY_INDEX or
JOB_COMPLETION_INDEX (docs/cluster.md).")]
pub struct Args {
    /// The project's config file.
    config: PathBuf,
    /// No progress bars or plan.
    #[arg(long, short)]
    quiet: bool,
    /// Print the summary as JSON (for machines).
    #[arg(long)]
    json: bool,
    /// Compute only shard I of N (`I/N`, from 1), or `auto` from the
    /// scheduler's environment; publishes no results.
    #[arg(long, value_name = "I/N|auto", conflicts_with = "unit")]
    shard: Option<String>,
    /// The number of shards for `--shard auto` where the environment does
    /// not say (Kubernetes' JOB_COMPLETION_INDEX).
    #[arg(long, value_name = "N", requires = "shard")]
    shards_count: Option<usize>,
    /// Compute only the unit with this cache key (or a unique prefix of at
    /// least 8 characters, as `daylight plan` prints it); publishes no results.
    #[arg(long, value_name = "KEY")]
    unit: Option<String>,
}

/// Arguments of `daylight plan`.
#[derive(clap::Args)]
pub struct PlanArgs {
    /// The project's config file.
    config: PathBuf,
    /// The work units as JSON (schema: docs/plan-json.md).
    #[arg(long, conflicts_with = "shards")]
    json: bool,
    /// The estimated speed-up of 1 to N shards (one line each), from the
    /// plan's cost estimate and its critical path.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=4096))]
    shards: Option<u64>,
}

/// Arguments of `daylight status`.
#[derive(clap::Args)]
pub struct StatusArgs {
    /// The project's config file.
    config: PathBuf,
    /// As JSON: `[{"kind", "cached", "total"}, ...]`.
    #[arg(long)]
    json: bool,
}

/// `daylight plan`: prints what would be computed and why.
pub fn plan(args: PlanArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let plan = super::project(&args.config)?.plan()?;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&plan.plan_json())?)?;
    } else if let Some(n) = args.shards {
        write!(out, "{}", plan.speedup_text(n as usize))?;
    } else {
        write!(out, "{}", plan.describe())?;
    }
    Ok(())
}

/// `daylight status`: which units are cached, per kind.
pub fn status(args: StatusArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let plan = super::project(&args.config)?.plan()?;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&plan.status())?)?;
    } else {
        write!(out, "{}", plan.status_text())?;
    }
    Ok(())
}

/// Progress bars for stages, with ETA; Ctrl-C asks the run to stop.
struct Bars {
    quiet: bool,
    bar: Option<ProgressBar>,
    stop: Arc<AtomicBool>,
}

impl Observer for Bars {
    fn cancelled(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    fn start(&mut self, stage: &str, total: u64) {
        if self.quiet {
            return;
        }
        if total == 0 {
            eprintln!("daylight: {stage}");
            return;
        }
        let bar = self.bar.get_or_insert_with(|| ProgressBar::new(total));
        bar.set_length(total);
        bar.set_position(0);
        bar.set_style(
            ProgressStyle::with_template("{msg:60!} [{bar:30}] {pos}/{len} {elapsed} ETA {eta}")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.set_message(stage.to_string());
    }
    fn progress(&mut self, done: u64) {
        if let Some(b) = &self.bar {
            b.set_position(done);
        }
    }
    fn finish(&mut self, r: &StageReport) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
        if !self.quiet {
            eprintln!(
                "{:>8.2} s  {}{}",
                r.seconds,
                if r.cached { "[cache] " } else { "" },
                r.stage
            );
        }
    }
}

/// `daylight run`: runs the project, or one shard or unit of it.
pub fn run(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    // A bad shard is refused before the config is read.
    let shard = match args.shard.as_deref() {
        None => None,
        Some("auto") => Some(Shard::from_env(
            |name| std::env::var(name).ok(),
            args.shards_count,
        )?),
        Some(spec) => Some(Shard::parse(spec)?),
    };
    let plan = super::project(&args.config)?.plan()?;
    if !args.quiet && !args.json && shard.is_none() && args.unit.is_none() {
        eprint!("{}", plan.describe());
    }
    // The first Ctrl-C lets the unit in flight finish (or drops it) and
    // publishes nothing; a second one ends the process at once.
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        eprintln!(
            "daylight: interrupted; stopping after the unit in flight (Ctrl-C again to quit now)"
        );
    });
    let mut bars = Bars {
        quiet: args.quiet || args.json,
        bar: None,
        stop,
    };
    let part = match (shard, &args.unit) {
        (Some(s), _) => Some(plan.run_shard(s, &mut bars)?),
        (None, Some(key)) => Some(plan.run_unit(key, &mut bars)?),
        (None, None) => None,
    };
    if let Some(part) = part {
        if args.json {
            writeln!(out, "{}", serde_json::to_string_pretty(&part)?)?;
        } else if !args.quiet {
            write!(out, "{}", part.text())?;
        }
        return Ok(());
    }
    let summary = plan.run(&mut bars)?;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&summary)?)?;
    } else if !args.quiet {
        write!(out, "{}", summary.text())?;
    }
    Ok(())
}
