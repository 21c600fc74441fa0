//! `daylight bench`: the GPU and CPU paths timed on the same inputs.

use daylight::bench::{self, Timing, HOURS};
use daylight::gpu::{GpuBackend, GpuContext};
use daylight::matrix::{Backend, CpuBackend, Format};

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
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Timestep(a) => timestep(a),
    }
}

fn timestep(a: TimestepArgs) -> anyhow::Result<()> {
    let cpu = CpuBackend::new();
    let gpu = if a.backend == "cpu" {
        None
    } else {
        match GpuContext::request()? {
            Some(ctx) => Some(GpuBackend::new(ctx)?),
            None if a.backend == "gpu" => anyhow::bail!("no GPU adapter found"),
            None => {
                eprintln!("daylight: no GPU adapter found; timing the CPU only");
                None
            }
        }
    };
    let mut backends: Vec<&dyn Backend> = Vec::new();
    if a.backend != "gpu" {
        backends.push(&cpu);
    }
    if let Some(g) = &gpu {
        backends.push(g);
    }
    println!(
        "machine: {} logical CPUs; adapter: {}",
        num_cpus(),
        gpu.as_ref().map_or("none".into(), |g| g.adapter_name())
    );
    let format = Format::from_name(&a.format)
        .ok_or_else(|| anyhow::anyhow!("unknown format {:?}", a.format))?;
    for case in &a.cases {
        match case.as_str() {
            "sensors" | "image" => {
                let n = if case == "sensors" {
                    a.sensors
                } else {
                    a.pixels
                };
                let dc = bench::coefficients(n, 146, 1);
                let sky = bench::sky(146, 2);
                let work = bench::work(&dc, &sky);
                println!("\n## {case}: DC({n} x 146) . S(146 x {HOURS}), {} multiply-adds after skipping night", work);
                let t = bench::time_products(&backends, &dc, &sky)?;
                let bytes = ((n * 146 + 146 * HOURS + n * HOURS) * 3 * 4) as f64;
                print_table(&t, Some((2.0 * work, bytes)));
                if a.radiance && case == "sensors" {
                    let dir = tempfile::tempdir()?;
                    let exe = std::env::current_exe()?;
                    let t = bench::time_against_dctimestep(
                        &exe,
                        dir.path(),
                        &[("dc", &dc), ("sky", &sky)],
                        format,
                        "cpu",
                        a.repeat,
                    )
                    .map_err(anyhow::Error::msg)?;
                    println!("\nfile to file, FORMAT={}:", format.header_name());
                    print_table(&t, None);
                    println!(
                        "speed-up over dctimestep: {:.1}x",
                        t[1].seconds / t[0].seconds
                    );
                }
            }
            "sun" => {
                let cds = bench::coefficients(a.sensors, 5186, 3);
                let sun = bench::sun_sky(5186, 4);
                println!(
                    "\n## sun: Cds({} x 5186) . Ssun(5186 x {HOURS}), one sun per daylight hour",
                    a.sensors
                );
                let t = bench::time_sun(
                    &cds,
                    &sun,
                    (!a.no_dense_sun).then_some(&cpu as &dyn Backend),
                )?;
                print_table(&t, None);
                if a.radiance {
                    let dir = tempfile::tempdir()?;
                    let exe = std::env::current_exe()?;
                    let dense = sun.to_dense();
                    let t = bench::time_against_dctimestep(
                        &exe,
                        dir.path(),
                        &[("cds", &cds), ("sun", &dense)],
                        format,
                        "cpu",
                        a.repeat,
                    )
                    .map_err(anyhow::Error::msg)?;
                    println!(
                        "\nfile to file (dctimestep multiplies densely), FORMAT={}:",
                        format.header_name()
                    );
                    print_table(&t, None);
                    println!(
                        "speed-up over dctimestep: {:.1}x",
                        t[1].seconds / t[0].seconds
                    );
                }
            }
            other => anyhow::bail!("unknown case {other:?} (sensors, image or sun)"),
        }
    }
    Ok(())
}

fn print_table(t: &[Timing], flops_bytes: Option<(f64, f64)>) {
    println!("| who | time (s) | GFLOP/s | GB/s | checksum | max error vs first |");
    println!("|---|---|---|---|---|---|");
    for x in t {
        let (gf, gb) = flops_bytes.map_or(("-".into(), "-".into()), |(f, b)| {
            (
                format!("{:.2}", f / x.seconds / 1e9),
                format!("{:.2}", b / x.seconds / 1e9),
            )
        });
        let err = x
            .max_error
            .map_or("reference".into(), |e| format!("{e:.1e}"));
        println!(
            "| {} | {:.3} | {gf} | {gb} | {:.9e} | {err} |",
            x.who, x.seconds, x.checksum
        );
    }
    if t.len() > 1 && flops_bytes.is_some() {
        println!("ratio (first / second): {:.2}", t[0].seconds / t[1].seconds);
    }
}

fn num_cpus() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
