//! `daylight report`: a one-page HTML report of a results folder.

use std::io::Write;
use std::path::PathBuf;

/// Arguments of `daylight report`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder with *summary.csv tables and .png pictures (from `daylight
    /// metrics` or `daylight glare`).
    #[arg(value_name = "DIR")]
    dir: PathBuf,

    /// The report's title.
    #[arg(long, default_value = "Daylight results")]
    title: String,
}

/// Runs the command.
pub fn run(a: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let path = daylight::metrics::report::write_report(&a.dir, &a.title)?;
    writeln!(out, "wrote {}", path.display())?;
    Ok(())
}
