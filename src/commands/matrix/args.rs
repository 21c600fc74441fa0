//! The clap arguments of `daylight matrix`'s subcommands: the scene, the
//! tracing settings, the senders and the window groups.

use std::path::PathBuf;

use daylight::backend::Choice;

/// Arguments of `daylight matrix`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub(super) what: What,
}

#[derive(clap::Subcommand)]
pub(super) enum What {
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
pub(super) struct SceneArgs {
    /// Radiance scene and material files (sky glow sources are ignored:
    /// the sky is whatever the paths escape to).
    #[arg(required = true)]
    pub(super) scene: Vec<PathBuf>,
    /// Demote unsupported scene types to warnings.
    #[arg(long)]
    pub(super) allow_unsupported: bool,
    /// Output file (written atomically).
    #[arg(short = 'o', long)]
    pub(super) output: PathBuf,
    /// Output format.
    #[arg(long, default_value = "float")]
    pub(super) format: String,
}

#[derive(clap::Args)]
pub(super) struct TraceArgs {
    /// Diffuse bounces (-ab).
    #[arg(long, default_value_t = 4)]
    pub(super) ab: u32,
    /// Russian roulette weight limit (-lw).
    #[arg(long, default_value_t = 1e-4)]
    pub(super) lw: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub(super) seed: u64,
    /// Every reflecting surface black (the direct-only Vd and Dd).
    #[arg(long)]
    pub(super) black: bool,
}

#[derive(clap::Args)]
pub(super) struct SendersArgs {
    /// Sensor points: x y z dx dy dz per line.
    #[arg(long, conflicts_with = "view")]
    pub(super) sensors: Option<PathBuf>,
    /// A view file (.vf, rvu options); one row per pixel, scanlines from
    /// the top as vwrays.
    #[arg(long)]
    pub(super) view: Option<PathBuf>,
    /// Image size for --view, as XxY.
    #[arg(long, default_value = "128x128")]
    pub(super) res: String,
}

#[derive(clap::Args)]
pub(super) struct DcArgs {
    #[command(flatten)]
    pub(super) scene: SceneArgs,
    #[command(flatten)]
    pub(super) trace: TraceArgs,
    /// Sensor points: x y z dx dy dz per line.
    #[arg(long)]
    pub(super) sensors: PathBuf,
    /// Reinhart sky subdivision (MF:n).
    #[arg(short = 'm', long = "mf", default_value_t = 1)]
    pub(super) mf: usize,
    /// Paths per sensor (-ad).
    #[arg(long, default_value_t = 4096)]
    pub(super) ad: u32,
    /// Tracer backend: auto (GPU if present, else CPU), gpu or cpu. The
    /// two agree within Monte Carlo noise, not path for path.
    #[arg(long, default_value = "auto")]
    pub(super) backend: Choice,
}

#[derive(clap::Args)]
pub(super) struct WindowArgs {
    /// The material of the window polygons (default: every BSDF material,
    /// one group each).
    #[arg(long)]
    pub(super) window: Option<String>,
    /// Up vector of the window's Klems frame when --window names a
    /// material that has none (a BSDF material's own is used otherwise).
    #[arg(long, num_args = 3, default_values_t = [0.0, 0.0, 1.0], allow_negative_numbers = true)]
    pub(super) up: Vec<f64>,
}

#[derive(clap::Args)]
pub(super) struct ViewArgs {
    #[command(flatten)]
    pub(super) scene: SceneArgs,
    #[command(flatten)]
    pub(super) trace: TraceArgs,
    #[command(flatten)]
    pub(super) senders: SendersArgs,
    #[command(flatten)]
    pub(super) window: WindowArgs,
    /// Paths per sensor (-ad) or per pixel (-c).
    #[arg(long, default_value_t = 4096)]
    pub(super) ad: u32,
    /// Tracer backend: auto (GPU if present, else CPU), gpu or cpu.
    #[arg(long, default_value = "auto")]
    pub(super) backend: Choice,
    /// With --view: also write one .hdr image per column (per Klems patch
    /// of each window) into this folder, as rfluxmtx -o view_%03d.hdr.
    #[arg(long, requires = "view")]
    pub(super) images: Option<PathBuf>,
}

#[derive(clap::Args)]
pub(super) struct DaylightArgs {
    #[command(flatten)]
    pub(super) scene: SceneArgs,
    #[command(flatten)]
    pub(super) trace: TraceArgs,
    #[command(flatten)]
    pub(super) window: WindowArgs,
    /// Reinhart sky subdivision (MF:n).
    #[arg(short = 'm', long = "mf", default_value_t = 1)]
    pub(super) mf: usize,
    /// Paths per Klems patch (rfluxmtx -c).
    #[arg(short = 'c', default_value_t = 1000)]
    pub(super) c: u32,
    /// Tracer backend: auto (GPU if present, else CPU), gpu or cpu.
    #[arg(long, default_value = "auto")]
    pub(super) backend: Choice,
}

#[derive(clap::Args)]
pub(super) struct SunArgs {
    #[command(flatten)]
    pub(super) scene: SceneArgs,
    #[command(flatten)]
    pub(super) senders: SendersArgs,
    /// Reinhart subdivision of the sun positions (MF:n).
    #[arg(short = 'm', long = "mf", default_value_t = 6)]
    pub(super) mf: usize,
    /// Shadow rays per sun: 1 traces to the disk's centre (rcontrib -dj 0);
    /// more sample the 0.533-degree disk (stratified), so a slat edge that
    /// cuts it gives the part seen. More than 1 traces on the CPU.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub(super) disk: u32,
    /// Tracer backend: auto (GPU if present, else CPU), gpu or cpu.
    #[arg(long, default_value = "auto")]
    pub(super) backend: Choice,
}
