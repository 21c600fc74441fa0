//! A five-phase project run through the `daylight` facade alone, with an
//! observer that prints each stage's progress: what an embedding tool
//! does instead of calling the `daylight run` command.
//!
//! ```sh
//! cargo run --example five_phase -- scenes/office/daylight.toml /tmp/office-results
//! ```

use std::path::{Path, PathBuf};

use daylight::project::{config::BackendName, Observer, StageReport};
use daylight::Project;

/// Prints each stage as it starts and ends, and a dot per tenth done.
struct Progress {
    total: u64,
    printed: u64,
}

impl Observer for Progress {
    fn start(&mut self, stage: &str, total: u64) {
        (self.total, self.printed) = (total, 0);
        eprintln!("start  {stage}");
    }
    fn progress(&mut self, done: u64) {
        let tenths = (done * 10).checked_div(self.total).unwrap_or(0);
        while self.printed < tenths {
            eprint!(".");
            self.printed += 1;
        }
    }
    fn finish(&mut self, r: &StageReport) {
        eprintln!(
            "\n{:>6.2} s {}{}",
            r.seconds,
            if r.cached { "[cache] " } else { "" },
            r.stage
        );
    }
}

/// Plans and runs the project of `config` with its results in `out`, on
/// the CPU, and returns the files written.
pub fn run(config: &Path, out: &Path) -> Result<Vec<String>, daylight::project::ProjectError> {
    let mut project = Project::from_config(config)?;
    project.set_output_dir(out);
    project.simulation_mut().backend = BackendName::Cpu;
    let plan = project.plan()?;
    println!(
        "{}: {} ({})",
        config.display(),
        plan.method().method.name(),
        plan.method().reason
    );
    for u in plan.units() {
        println!(
            "  [{}] {}",
            if u.cached { "cached" } else { "to run" },
            u.description
        );
    }
    let summary = plan.run(&mut Progress {
        total: 0,
        printed: 0,
    })?;
    println!("{:.2} s in total", summary.seconds);
    Ok(summary.outputs)
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args_os().skip(1);
    let config = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| "scenes/office/daylight.toml".into());
    let out = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("daylight-five-phase"));
    for f in run(&config, &out)? {
        println!("wrote {f}");
    }
    Ok(())
}
