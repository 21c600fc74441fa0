//! `daylight study accuracy CONFIG`: the accuracy study of a scene.

use std::path::PathBuf;

use daylight::Project;
use daylight_study::{Ladder, Options};

/// Arguments of `daylight study`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// Runs the scene at a ladder of settings against a converged reference
    /// (computed once, cached in OUT/reference) and writes accuracy.csv,
    /// accuracy.md, accuracy.png and accuracy.svg into OUT.
    Accuracy(AccuracyArgs),
}

/// Arguments of `daylight study accuracy`.
#[derive(clap::Args)]
struct AccuracyArgs {
    /// The project's config file.
    config: PathBuf,
    /// The study's folder (default: results/study beside the config).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Skip rungs whose estimate exceeds what is left of this many minutes.
    #[arg(long)]
    budget_minutes: Option<f64>,
    /// Product backends to run every rung on.
    #[arg(long, value_delimiter = ',', default_value = "cpu,gpu")]
    products: Vec<String>,
    /// Tracing backends to run every rung on (gpu: the WGSL tracer, BSDF
    /// materials included).
    #[arg(long, value_delimiter = ',', default_value = "cpu")]
    tracers: Vec<String>,
    /// Only these rungs (names as in the table, e.g. draft,mf4,sun-klems);
    /// the reference always runs.
    #[arg(long, value_delimiter = ',')]
    rungs: Vec<String>,
}

/// The values of a `cpu,gpu` list option.
fn cpu_or_gpu<T: Copy>(flag: &str, items: &[String], cpu: T, gpu: T) -> anyhow::Result<Vec<T>> {
    items
        .iter()
        .map(|p| match p.as_str() {
            "cpu" => Ok(cpu),
            "gpu" => Ok(gpu),
            _ => Err(anyhow::anyhow!("{flag} {p:?}: expected cpu or gpu")),
        })
        .collect()
}

/// `daylight study ...`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let What::Accuracy(a) = args.what;
    let project = Project::from_config(&a.config)?;
    let mut ladder = Ladder::default_for(&project);
    ladder.products = cpu_or_gpu(
        "--products",
        &a.products,
        daylight_study::Products::Cpu,
        daylight_study::Products::Gpu,
    )?;
    ladder.tracers = cpu_or_gpu(
        "--tracers",
        &a.tracers,
        daylight_study::Tracer::Cpu,
        daylight_study::Tracer::Gpu,
    )?;
    if !a.rungs.is_empty() {
        let known: Vec<String> = ladder.rungs.iter().map(|r| r.name.clone()).collect();
        if let Some(bad) = a.rungs.iter().find(|r| !known.contains(r)) {
            anyhow::bail!(
                "--rungs: no rung {bad:?} (this ladder has {})",
                known.join(", ")
            );
        }
        ladder.rungs.retain(|r| a.rungs.contains(&r.name));
    }
    let out = a.out.unwrap_or_else(|| {
        a.config
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join("results/study")
    });
    let opts = Options {
        out: out.clone(),
        budget_s: a.budget_minutes.map(|m| m * 60.0),
    };
    let study = daylight_study::run(&a.config, &ladder, &opts, &mut |line| {
        eprintln!("daylight: {line}")
    })?;
    let title = format!("accuracy study of {}", a.config.display());
    let w = daylight_study::write(&study, &out, &title)?;
    print!("{}", daylight_study::report::markdown(&study));
    for s in &study.skipped {
        println!("skipped: {s}");
    }
    println!("study took {:.0} s", study.seconds);
    for p in [&w.csv, &w.markdown, &w.png, &w.svg] {
        println!("wrote {}", p.display());
    }
    Ok(())
}
