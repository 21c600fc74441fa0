//! `daylight backend`: which product backend `auto` picks here, and why.

use std::io::Write;

use daylight::backend::{self, Choice};

/// Arguments of `daylight backend`.
#[derive(clap::Args)]
pub struct Args {
    /// The choice to resolve.
    #[arg(long, default_value = "auto")]
    backend: Choice,
}

/// Runs the command.
pub fn run(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let (be, notice) = backend::select(args.backend)?;
    if let Some(n) = notice {
        writeln!(out, "note: {n}")?;
    }
    writeln!(out, "{}", be.name())?;
    Ok(())
}
