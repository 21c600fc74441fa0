//! `daylight timestep`: dctimestep's products, streamed to a matrix file.

use std::path::PathBuf;

/// Arguments of `daylight timestep`.
#[derive(clap::Args)]
pub struct Args {
    /// DC.mtx SKY.smx (two-phase) or V.mtx T.mtx D.mtx SKY.smx (three-phase).
    #[arg(num_args = 2..=4, required = true)]
    operands: Vec<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!("timestep is not wired yet ({} operands)", args.operands.len())
}
