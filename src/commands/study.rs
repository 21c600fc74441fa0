//! `daylight study accuracy CONFIG`: the accuracy study of a scene.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use daylight::study::{Ladder, Options};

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
fn parse_list<T: std::str::FromStr<Err = String>>(
    flag: &str,
    items: &[String],
) -> anyhow::Result<Vec<T>> {
    items
        .iter()
        .map(|p| p.parse().map_err(|e| anyhow::anyhow!("{flag} {e}")))
        .collect()
}

/// `daylight study ...`.
pub fn run(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let What::Accuracy(a) = args.what;
    let project = super::project(&a.config)?;
    let mut ladder = Ladder::default_for(&project);
    ladder.products = parse_list("--products", &a.products)?;
    ladder.tracers = parse_list("--tracers", &a.tracers)?;
    ladder.keep_rungs(&a.rungs).context("--rungs")?;
    let dir = a
        .out
        .unwrap_or_else(|| daylight::study::default_out(&a.config));
    let opts = Options {
        out: dir.clone(),
        budget_s: a.budget_minutes.map(|m| m * 60.0),
    };
    let study = daylight::study::run(&a.config, &ladder, &opts, &mut |line| {
        eprintln!("daylight: {line}")
    })?;
    let title = format!("accuracy study of {}", a.config.display());
    let w = daylight::study::write(&study, &dir, &title)?;
    write!(out, "{}", daylight::study::report::markdown(&study))?;
    for s in &study.skipped {
        writeln!(out, "skipped: {s}")?;
    }
    writeln!(out, "study took {:.0} s", study.seconds)?;
    for p in [&w.csv, &w.markdown, &w.png, &w.svg] {
        writeln!(out, "wrote {}", p.display())?;
    }
    Ok(())
}
