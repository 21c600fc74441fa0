//! `daylight matrix`: coefficient matrices by contribution tracing, one
//! subcommand per matrix so a Radiance user can compare step by step.

use std::path::PathBuf;

use daylight::backend::{self, Choice};
use daylight::matrix::io::{self};
use daylight::matrix::{Format, Header};
use daylight_scene::sensors::read_pts;
use daylight_scene::ParseOptions;
use daylight_sky::ReinhartSky;
use daylight_trace::{load_scene, Receivers, Sender, TraceParams};

/// Arguments of `daylight matrix`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// Daylight coefficients of sensors (rcontrib -I+ with reinhartb.cal):
    /// one row per sensor, one column per sky patch (row 0 of a sky
    /// matrix is the ground).
    #[command(after_help = "\
Example (the rcontrib run it replaces):
  daylight matrix dc --sensors grid.pts --ab 4 --ad 8192 --lw 1e-5 -o dc.mtx room.rad
  rcontrib -I+ -ab 4 -ad 8192 -lw 1e-5 -e MF:1 -f reinhartb.cal -b rbin \\
      -bn Nrbins -m skyglow room.oct < grid.pts > dc.mtx")]
    Dc(DcArgs),
}

#[derive(clap::Args)]
struct DcArgs {
    /// Radiance scene and material files (sky glow sources are ignored:
    /// the sky is whatever the paths escape to).
    #[arg(required = true)]
    scene: Vec<PathBuf>,
    /// Sensor points: x y z dx dy dz per line.
    #[arg(long)]
    sensors: PathBuf,
    /// Reinhart sky subdivision (MF:n).
    #[arg(short = 'm', long = "mf", default_value_t = 1)]
    mf: usize,
    /// Diffuse bounces (-ab).
    #[arg(long, default_value_t = 4)]
    ab: u32,
    /// Paths per sensor (-ad).
    #[arg(long, default_value_t = 4096)]
    ad: u32,
    /// Russian roulette weight limit (-lw).
    #[arg(long, default_value_t = 1e-4)]
    lw: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output file (atomic).
    #[arg(short = 'o', long)]
    output: PathBuf,
    /// Output format.
    #[arg(long, default_value = "float")]
    format: String,
    /// Demote unsupported scene types to warnings.
    #[arg(long)]
    allow_unsupported: bool,
    /// Tracer backend: auto (GPU if present, else CPU), gpu or cpu. The
    /// two agree within Monte Carlo noise, not path for path.
    #[arg(long, default_value = "auto")]
    backend: Choice,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Dc(a) => dc(a),
    }
}

fn dc(a: DcArgs) -> anyhow::Result<()> {
    let format = Format::from_name(&a.format)
        .ok_or_else(|| anyhow::anyhow!("unknown format {:?} (ascii, float or double)", a.format))?;
    let opts = ParseOptions {
        allow_unsupported: a.allow_unsupported,
        ..ParseOptions::default()
    };
    let (scene, tracer) = load_scene(&a.scene, &opts)?;
    for w in &scene.warnings {
        eprintln!("daylight: warning: {w}");
    }
    let sensors = read_pts(&a.sensors)?;
    let senders: Vec<Sender> = sensors
        .iter()
        .map(|s| Sender::Sensor {
            origin: s.pos,
            normal: s.dir,
        })
        .collect();
    let rec = Receivers::sky(ReinhartSky::new(a.mf)?);
    let params = TraceParams {
        bounces: a.ab,
        samples: a.ad,
        weight_limit: a.lw,
        seed: a.seed,
        black: false,
    };
    let (engine, notice) = backend::select_trace(a.backend)?;
    if let Some(n) = notice {
        eprintln!("daylight: {n}");
    }
    let start = std::time::Instant::now();
    let m = engine.trace(&tracer, &senders, &rec, &params)?;
    eprintln!(
        "daylight: {} sensors x {} bins, {} paths each, in {:.2} s on {}",
        m.rows(),
        m.cols(),
        a.ad,
        start.elapsed().as_secs_f64(),
        engine.name()
    );
    io::write(
        &a.output,
        &m,
        &Header::with_command(super::timestep::command_line()),
        format,
    )?;
    Ok(())
}
