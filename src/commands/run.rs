//! `daylight plan` and `daylight run`: a project from its config file.

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use daylight::project::{Observer, StageReport};
use daylight::Project;
use indicatif::{ProgressBar, ProgressStyle};

/// Arguments of `daylight plan` and `daylight run`.
#[derive(clap::Args)]
#[command(after_help = "\
The config file (TOML) names the weather, the scene, the sensor grids, the
method and accuracy, and the results folder; see the commented example in
scenes/demo-room/daylight.toml and the README. Every matrix is cached under
a hash of what it depends on (results/cache), so a second run after
changing only the weather re-traces nothing.")]
pub struct Args {
    /// The project's config file.
    config: PathBuf,
    /// No progress bars or plan.
    #[arg(long, short)]
    quiet: bool,
    /// Print the summary as JSON (for machines).
    #[arg(long)]
    json: bool,
}

/// `daylight plan`: prints what would be computed and why.
pub fn plan(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let plan = Project::from_config(&args.config)?.plan()?;
    write!(out, "{}", plan.describe())?;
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

/// `daylight run`: runs the project.
pub fn run(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let plan = Project::from_config(&args.config)?.plan()?;
    if !args.quiet && !args.json {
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
    let summary = plan.run(&mut bars)?;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&summary)?)?;
    } else if !args.quiet {
        write!(out, "{}", summary.text())?;
    }
    Ok(())
}
