//! `daylight import honeybee FOLDER`: a configuration from a honeybee-radiance
//! model folder.

use daylight::project::import_honeybee::write_honeybee_config;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `daylight import`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// A folder written by `honeybee-radiance translate model-to-rad-folder`.
    Honeybee(Honeybee),
}

#[derive(clap::Args)]
struct Honeybee {
    /// The model folder (the one holding `model/`).
    #[arg(value_name = "FOLDER")]
    folder: PathBuf,
    /// The configuration written, inside FOLDER (default FOLDER/daylight.toml).
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// The weather file (EPW, .wea), written as `site.weather`: relative to FOLDER.
    #[arg(long, value_name = "FILE")]
    weather: String,
}

/// Runs the command.
pub fn run(a: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let What::Honeybee(h) = a.what;
    let path = h.output.unwrap_or_else(|| h.folder.join("daylight.toml"));
    let import = write_honeybee_config(&h.folder, &path, &h.weather)?;
    for n in &import.notes {
        eprintln!("daylight: note: {n}");
    }
    writeln!(out, "wrote {}", path.display())?;
    Ok(())
}
