//! `daylight scene`: check Radiance scene files, summarise them, and make
//! rays (views as vwrays does, sensors, floor grids, Klems window samples).

use anyhow::bail;
use daylight::accel::text::SceneInfo;
use daylight::scene::{check_files, parse_files, ParseOptions, Scene};
use std::io::Write;
use std::path::PathBuf;

mod rays;

/// Arguments of `daylight scene`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Sub,
}

#[derive(clap::Subcommand)]
enum Sub {
    /// Parse scene files and report every error and warning with file:line.
    Check(Files),
    /// Summarise a scene: primitives by type, triangles, bounds, BVH.
    Info(Files),
    /// Print rays (origin and direction per line), as vwrays prints them.
    #[command(subcommand)]
    Rays(rays::Rays),
}

#[derive(clap::Args)]
struct Files {
    /// Scene and material files, in oconv order.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Accept unsupported primitive types and commands with a warning.
    #[arg(long)]
    allow_unsupported: bool,
}

fn load(f: &Files) -> anyhow::Result<Scene> {
    let s = parse_files(&f.files, &options(f))?;
    for w in &s.warnings {
        eprintln!("{w}");
    }
    Ok(s)
}

fn options(f: &Files) -> ParseOptions {
    ParseOptions {
        allow_unsupported: f.allow_unsupported,
        search: super::search_path(),
        ..Default::default()
    }
}

/// Runs the command.
pub fn run(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let mut out = std::io::BufWriter::new(out);
    match args.command {
        Sub::Check(f) => {
            let c = check_files(&f.files, &options(&f));
            for d in c.diagnostics() {
                eprintln!("{d}");
            }
            writeln!(out, "{}", c.summary())?;
            if !c.errors.is_empty() {
                out.flush()?;
                bail!("{} errors", c.errors.len());
            }
        }
        Sub::Info(f) => write!(out, "{}", SceneInfo::of(&load(&f)?))?,
        Sub::Rays(r) => rays::run(r, &mut out)?,
    }
    out.flush()?;
    Ok(())
}
