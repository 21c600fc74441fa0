//! `daylight matrix`: coefficient matrices by contribution tracing, one
//! subcommand per matrix so a Radiance user can compare step by step.

use std::path::PathBuf;

use anyhow::{bail, Context};
use daylight::backend::Choice;
use daylight::matrices::{self, MatrixJob, MatrixKind, SceneInput, Senders, WindowSelect};
use daylight::matrix::{io, Format, Header};
use daylight::trace::TraceParams;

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
    /// The view matrix V of the three-phase method: sensors or view pixels
    /// to the 145 Klems patches of each window group (rfluxmtx with an
    /// `h=kf` receiver on the window, facing the room).
    #[command(after_help = "\
A window group is every polygon of one BSDF material (the default: all of
them, one group each, 145 columns per group), or of the material --window
names. Its frame: +Z the polygon's normal, which faces the room; +Y the up
vector (the BSDF material's, or --up).
Example:
  daylight matrix view --sensors grid.pts --ab 4 --ad 8192 -o v.mtx office.rad window.rad
  rfluxmtx -I+ -ab 4 -ad 8192 - window_receiver.rad -i office.oct < grid.pts > v.mtx")]
    View(ViewArgs),
    /// The daylight matrix D: from the outside of each window group's
    /// Klems patches to the sky (rfluxmtx with an `h=-kf` sender).
    #[command(after_help = "\
Rows are the incident Klems patches of the window (the columns of a BSDF's
transmission matrix), columns the sky patches with the ground first.
Example:
  daylight matrix daylight -c 1000 --ab 2 -o d.mtx office.rad window.rad
  rfluxmtx -c 1000 -ab 2 window_sender.rad sky.rad -i office.oct > d.mtx")]
    Daylight(DaylightArgs),
    /// Sun coefficients Cds of the five-phase method: the direct light of
    /// each Reinhart MF:n patch-centre sun (0.533 degree disk) at each sensor
    /// or pixel; one column per sky-matrix row, the ground column zero.
    #[command(after_help = "\
Multiply by a sun-only sky (gendaymtx -5 .533 -m 6) to get the direct sun.
Only direct sunlight is traced, as Radiance's five-phase Cds (a black room,
-ab 1, -dj 0): a sensor gets the beam through glass and trans; a pixel
gets the sunlit surface it sees. BSDF surfaces block the beam here: the
sunlight a BSDF window scatters is added by `daylight run` (five-phase),
which keeps it per window patch so that any BSDF or shading state can be
applied. Interreflected sunlight is the three-phase terms' part.
Example:
  daylight matrix sun --sensors grid.pts -m 6 -o cds.mtx office.rad window.rad
  rcontrib -I+ -ab 1 -dj 0 -e MF:6 -f reinhartb.cal -b rbin -bn Nrbins -m solar \
      black_office_with_suns.oct < grid.pts > cds.mtx")]
    Sun(SunArgs),
}

#[derive(clap::Args)]
struct SceneArgs {
    /// Radiance scene and material files (sky glow sources are ignored:
    /// the sky is whatever the paths escape to).
    #[arg(required = true)]
    scene: Vec<PathBuf>,
    /// Demote unsupported scene types to warnings.
    #[arg(long)]
    allow_unsupported: bool,
    /// Output file (written atomically).
    #[arg(short = 'o', long)]
    output: PathBuf,
    /// Output format.
    #[arg(long, default_value = "float")]
    format: String,
}

#[derive(clap::Args)]
struct TraceArgs {
    /// Diffuse bounces (-ab).
    #[arg(long, default_value_t = 4)]
    ab: u32,
    /// Russian roulette weight limit (-lw).
    #[arg(long, default_value_t = 1e-4)]
    lw: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Every reflecting surface black (the direct-only Vd and Dd).
    #[arg(long)]
    black: bool,
}

#[derive(clap::Args)]
struct SendersArgs {
    /// Sensor points: x y z dx dy dz per line.
    #[arg(long, conflicts_with = "view")]
    sensors: Option<PathBuf>,
    /// A view file (.vf, rvu options); one row per pixel, scanlines from
    /// the top as vwrays.
    #[arg(long)]
    view: Option<PathBuf>,
    /// Image size for --view, as XxY.
    #[arg(long, default_value = "128x128")]
    res: String,
}

#[derive(clap::Args)]
struct DcArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    trace: TraceArgs,
    /// Sensor points: x y z dx dy dz per line.
    #[arg(long)]
    sensors: PathBuf,
    /// Reinhart sky subdivision (MF:n).
    #[arg(short = 'm', long = "mf", default_value_t = 1)]
    mf: usize,
    /// Paths per sensor (-ad).
    #[arg(long, default_value_t = 4096)]
    ad: u32,
    /// Tracer backend: auto (GPU if present, else CPU), gpu or cpu. The
    /// two agree within Monte Carlo noise, not path for path.
    #[arg(long, default_value = "auto")]
    backend: Choice,
}

#[derive(clap::Args)]
struct WindowArgs {
    /// The material of the window polygons (default: every BSDF material,
    /// one group each).
    #[arg(long)]
    window: Option<String>,
    /// Up vector of the window's Klems frame when --window names a
    /// material that has none (a BSDF material's own is used otherwise).
    #[arg(long, num_args = 3, default_values_t = [0.0, 0.0, 1.0], allow_negative_numbers = true)]
    up: Vec<f64>,
}

#[derive(clap::Args)]
struct ViewArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    trace: TraceArgs,
    #[command(flatten)]
    senders: SendersArgs,
    #[command(flatten)]
    window: WindowArgs,
    /// Paths per sensor (-ad) or per pixel (-c).
    #[arg(long, default_value_t = 4096)]
    ad: u32,
    /// Tracer backend: auto (GPU if present, else CPU), gpu or cpu.
    #[arg(long, default_value = "auto")]
    backend: Choice,
    /// With --view: also write one .hdr image per column (per Klems patch
    /// of each window) into this folder, as rfluxmtx -o view_%03d.hdr.
    #[arg(long, requires = "view")]
    images: Option<PathBuf>,
}

#[derive(clap::Args)]
struct DaylightArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    trace: TraceArgs,
    #[command(flatten)]
    window: WindowArgs,
    /// Reinhart sky subdivision (MF:n).
    #[arg(short = 'm', long = "mf", default_value_t = 1)]
    mf: usize,
    /// Paths per Klems patch (rfluxmtx -c).
    #[arg(short = 'c', default_value_t = 1000)]
    c: u32,
    /// Tracer backend: auto (GPU if present, else CPU), gpu or cpu.
    #[arg(long, default_value = "auto")]
    backend: Choice,
}

#[derive(clap::Args)]
struct SunArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    senders: SendersArgs,
    /// Reinhart subdivision of the sun positions (MF:n).
    #[arg(short = 'm', long = "mf", default_value_t = 6)]
    mf: usize,
    /// Shadow rays per sun: 1 traces to the disk's centre (rcontrib -dj 0);
    /// more sample the 0.533-degree disk (stratified), so a slat edge that
    /// cuts it gives the part seen. More than 1 traces on the CPU.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    disk: u32,
    /// Tracer backend: auto (GPU if present, else CPU), gpu or cpu.
    #[arg(long, default_value = "auto")]
    backend: Choice,
}

/// Runs the command: one matrix job, then the matrix written.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (scene, kind, params, backend) = match args.what {
        What::Dc(a) => {
            let kind = MatrixKind::Dc {
                sensors: a.sensors,
                mf: a.mf,
            };
            (a.scene, kind, params(&a.trace, a.ad), a.backend)
        }
        What::View(a) => {
            let kind = MatrixKind::View {
                senders: senders(&a.senders)?,
                windows: windows(&a.window),
            };
            if let (Some(dir), Some(vf)) = (&a.images, &a.senders.view) {
                let (x, y) = resolution(&a.senders.res)?;
                let job = job(&a.scene, kind, params(&a.trace, a.ad), a.backend);
                let t = traced("V", &job)?;
                let n = matrices::column_images(&t.matrix, vf, x, y, dir)?;
                eprintln!("daylight: {n} images in {}", dir.display());
                return write(&a.scene, &t.matrix);
            }
            (a.scene, kind, params(&a.trace, a.ad), a.backend)
        }
        What::Daylight(a) => {
            let kind = MatrixKind::Daylight {
                windows: windows(&a.window),
                mf: a.mf,
            };
            (a.scene, kind, params(&a.trace, a.c), a.backend)
        }
        What::Sun(a) => {
            let kind = MatrixKind::Sun {
                senders: senders(&a.senders)?,
                mf: a.mf,
                disk: a.disk,
            };
            // Cds traces direct sunlight only: no bounces, no samples.
            let p = TraceParams {
                bounces: 1,
                samples: 1,
                weight_limit: 1e-4,
                seed: 1,
                black: false,
            };
            (a.scene, kind, p, a.backend)
        }
    };
    let what = match kind {
        MatrixKind::Dc { .. } => "DC",
        MatrixKind::View { .. } => "V",
        MatrixKind::Daylight { .. } => "D",
        MatrixKind::Sun { .. } => "Cds",
    };
    let t = traced(what, &job(&scene, kind, params, backend))?;
    write(&scene, &t.matrix)
}

fn job(scene: &SceneArgs, kind: MatrixKind, params: TraceParams, backend: Choice) -> MatrixJob {
    MatrixJob {
        scene: SceneInput {
            files: scene.scene.clone(),
            allow_unsupported: scene.allow_unsupported,
        },
        kind,
        params,
        backend,
    }
}

/// Traces `job`, printing its warnings, notices and one line of what it did.
fn traced(what: &str, job: &MatrixJob) -> anyhow::Result<matrices::Traced> {
    let t = matrices::trace(job)?;
    for w in &t.warnings {
        eprintln!("daylight: warning: {w}");
    }
    for n in &t.notices {
        eprintln!("daylight: {n}");
    }
    let m = &t.matrix;
    eprintln!(
        "daylight: {what} on {} {} x {} from {} paths in {:.2} s ({:.2} M paths/s)",
        t.engine,
        m.rows(),
        m.cols(),
        t.paths,
        t.seconds,
        t.paths as f64 / t.seconds.max(1e-9) / 1e6,
    );
    Ok(t)
}

fn params(t: &TraceArgs, samples: u32) -> TraceParams {
    TraceParams {
        bounces: t.ab,
        samples,
        weight_limit: t.lw,
        seed: t.seed,
        black: t.black,
    }
}

fn senders(s: &SendersArgs) -> anyhow::Result<Senders> {
    if let Some(p) = &s.sensors {
        return Ok(Senders::Sensors(p.clone()));
    }
    let Some(vf) = &s.view else {
        bail!("give the senders: --sensors FILE or --view FILE");
    };
    let (xres, yres) = resolution(&s.res)?;
    Ok(Senders::View {
        file: vf.clone(),
        xres,
        yres,
    })
}

fn windows(w: &WindowArgs) -> WindowSelect {
    match &w.window {
        Some(name) => WindowSelect::Material {
            name: name.clone(),
            up: [w.up[0], w.up[1], w.up[2]],
        },
        None => WindowSelect::EveryBsdf,
    }
}

fn resolution(res: &str) -> anyhow::Result<(usize, usize)> {
    res.split_once('x')
        .and_then(|(x, y)| Some((x.parse::<usize>().ok()?, y.parse::<usize>().ok()?)))
        .filter(|&(x, y)| x > 0 && y > 0)
        .with_context(|| format!("--res {res:?}: expected XxY, e.g. 128x128"))
}

fn write(a: &SceneArgs, m: &daylight::matrix::Matrix) -> anyhow::Result<()> {
    let format = Format::from_name(&a.format)
        .ok_or_else(|| anyhow::anyhow!("unknown format {:?} (ascii, float or double)", a.format))?;
    io::write(
        &a.output,
        m,
        &Header::with_command(super::timestep::command_line()),
        format,
    )?;
    eprintln!("daylight: wrote {}", a.output.display());
    Ok(())
}
