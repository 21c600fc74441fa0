//! `daylight bench`: the GPU and CPU paths timed on the same inputs.

use std::io::Write;

use daylight::bench::{Backends, TimestepBench};
use daylight::matrix::Format;

/// Arguments of `daylight bench`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// The hourly products: sensors, an image, and the five-phase sun product.
    #[command(after_help = "\
Cases (synthetic inputs; 8760 hours of which 4380 are daylight):
  sensors  DC(N x 146) . S(146 x 8760)
  image    V(65536 x 146) . S(146 x 8760), a 256x256 view (reduced to row sums)
  sun      Cds(N x 5186) . Ssun(5186 x 8760), one sun per hour: a gather,
           compared with the dense product on the CPU
With --radiance, Radiance's dctimestep (on PATH) runs the same job file to
file beside `daylight timestep`, with the same output format.")]
    Timestep(TimestepArgs),
}

#[derive(clap::Args)]
struct TimestepArgs {
    /// Which cases to run.
    #[arg(long, value_delimiter = ',', default_value = "sensors,sun")]
    cases: Vec<String>,
    /// Sensors (rows) for the sensors and sun cases.
    #[arg(long, default_value_t = 1000)]
    sensors: usize,
    /// Pixels for the image case.
    #[arg(long, default_value_t = 65536)]
    pixels: usize,
    /// Backends: cpu, gpu, or both (the CPU is the reference).
    #[arg(long, default_value = "both")]
    backend: String,
    /// Also time Radiance's dctimestep on the same inputs (needs it on PATH).
    #[arg(long)]
    radiance: bool,
    /// Output format for the file-to-file comparison with dctimestep.
    #[arg(long, default_value = "float")]
    format: String,
    /// Runs of each tool in the comparison with dctimestep (median reported).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Skip the dense CPU product in the sun case (it is slow by nature).
    #[arg(long)]
    no_dense_sun: bool,
}

/// Runs the command.
pub fn run(args: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let What::Timestep(a) = args.what;
    let (backends, notice) = Backends::open(&a.backend)?;
    if let Some(n) = notice {
        eprintln!("daylight: {n}");
    }
    writeln!(out, "{}", backends.machine())?;
    let format = Format::from_name(&a.format)
        .ok_or_else(|| anyhow::anyhow!("unknown format {:?}", a.format))?;
    let bench = TimestepBench {
        sensors: a.sensors,
        pixels: a.pixels,
        radiance: a.radiance,
        format,
        repeat: a.repeat,
        dense_sun: !a.no_dense_sun,
        exe: std::env::current_exe()?,
    };
    for case in &a.cases {
        write!(out, "{}", bench.run_case(case, &backends)?)?;
    }
    Ok(())
}
