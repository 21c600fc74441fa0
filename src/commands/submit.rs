//! `daylight submit slurm`: a run in shards on Slurm, an array job of
//! `daylight run --shard auto CONFIG` and a gather job after it
//! (`daylight run CONFIG`), through `daylight::cluster`.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context as _;
use daylight::cluster::{Resources, Slurm, SlurmJobs};

/// Arguments of `daylight submit`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    scheduler: Scheduler,
}

#[derive(clap::Subcommand)]
enum Scheduler {
    /// Writes and submits (or with --dry-run only writes) an sbatch array
    /// job of the shards and a gather job after it; prints the job ids.
    Slurm(SlurmArgs),
}

#[derive(clap::Args)]
#[command(after_help = "\
The scripts (shards.sbatch, gather.sbatch) and the jobs' logs go to
<results>/slurm unless --dir says otherwise. Every task runs this binary
(its absolute path) on the config's absolute path, so the binary, the
project and its results folder must be on a file system every node sees
(the cache is shared by the shards). docs/cluster.md has the recipe.")]
struct SlurmArgs {
    /// The project's config file.
    config: PathBuf,
    /// Tasks of the array job: shards of the independent units.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10000))]
    shards: u64,
    /// sbatch --partition.
    #[arg(long)]
    partition: Option<String>,
    /// sbatch --time of each task (and of the gather job).
    #[arg(long)]
    time: Option<String>,
    /// sbatch --mem of each task.
    #[arg(long)]
    mem: Option<String>,
    /// sbatch --cpus-per-task.
    #[arg(long)]
    cpus: Option<u32>,
    /// Where the scripts and logs go (default: <results>/slurm).
    #[arg(long)]
    dir: Option<PathBuf>,
    /// Only write the scripts.
    #[arg(long)]
    dry_run: bool,
}

/// `daylight submit`.
pub fn run(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    match args.scheduler {
        Scheduler::Slurm(a) => slurm(a, out),
    }
}

fn slurm(a: SlurmArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    // The config is planned here first: a broken one is refused before
    // anything is submitted.
    let config =
        std::fs::canonicalize(&a.config).with_context(|| format!("{}", a.config.display()))?;
    let plan = super::project(&config)?.plan()?;
    let exe = std::env::current_exe()
        .and_then(std::fs::canonicalize)
        .context("the path of this daylight binary")?;
    let workdir = config
        .parent()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/"));
    let dir = match a.dir {
        Some(d) => std::path::absolute(d)?,
        None => plan.out_dir().join("slurm"),
    };
    let stem = config
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let words = |extra: &[&str]| -> Vec<String> {
        std::iter::once(exe.display().to_string())
            .chain(["run", "--quiet"].iter().map(|s| s.to_string()))
            .chain(extra.iter().map(|s| s.to_string()))
            .chain(std::iter::once(config.display().to_string()))
            .collect()
    };
    let jobs = SlurmJobs {
        name: format!("daylight-{stem}"),
        shards: a.shards as usize,
        shard_command: words(&["--shard", "auto"]),
        gather_command: words(&[]),
        workdir,
        dir,
        resources: Resources {
            partition: a.partition,
            time: a.time,
            mem: a.mem,
            cpus: a.cpus,
        },
    };
    if a.dry_run {
        let s = jobs.write()?;
        writeln!(out, "wrote {} ({} shards)", s.array.display(), a.shards)?;
        writeln!(out, "wrote {}", s.gather.display())?;
        writeln!(
            out,
            "submit: id=$(sbatch --parsable {}) && sbatch --dependency=afterok:$id {}",
            s.array.display(),
            s.gather.display()
        )?;
        return Ok(());
    }
    let (s, ids) = jobs.submit(&Slurm::default())?;
    writeln!(
        out,
        "shards: job {} ({} tasks, {})",
        ids.array,
        a.shards,
        s.array.display()
    )?;
    writeln!(
        out,
        "gather: job {} (afterok:{}, {})",
        ids.gather,
        ids.array,
        s.gather.display()
    )?;
    Ok(())
}
