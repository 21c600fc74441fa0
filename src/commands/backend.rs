//! `daylight backend`: which product backend `auto` picks here, and why.

use daylight::backend::{self, Choice};

/// Arguments of `daylight backend`.
#[derive(clap::Args)]
pub struct Args {
    /// The choice to resolve.
    #[arg(long, default_value = "auto")]
    backend: Choice,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (be, notice) = backend::select(args.backend)?;
    if let Some(n) = notice {
        println!("note: {n}");
    }
    println!("{}", be.name());
    Ok(())
}
