//! `daylight matrix`: coefficient matrices by contribution tracing, one
//! subcommand per matrix so a Radiance user can compare step by step.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use daylight::backend::{self, Choice};
use daylight::matrix::io::{self};
use daylight::matrix::{Format, Header};
use daylight_scene::sensors::read_pts;
use daylight_scene::view::View;
use daylight_scene::{ParseOptions, Scene};
use daylight_sky::ReinhartSky;
use daylight_trace::{
    bsdf_windows, load_scene, window_of_material, GpuTraceError, Receivers, Sender, TraceParams,
    TraceScene, Window,
};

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
struct Senders {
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
    senders: Senders,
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
    senders: Senders,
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

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Dc(a) => dc(a),
        What::View(a) => view(a),
        What::Daylight(a) => daylight(a),
        What::Sun(a) => sun(a),
    }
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

fn load(a: &SceneArgs) -> anyhow::Result<(Scene, TraceScene)> {
    let opts = ParseOptions {
        allow_unsupported: a.allow_unsupported,
        ..ParseOptions::default()
    };
    let (scene, tracer) = load_scene(&a.scene, &opts)?;
    for w in &scene.warnings {
        eprintln!("daylight: warning: {w}");
    }
    Ok((scene, tracer))
}

fn senders(s: &Senders) -> anyhow::Result<Vec<Sender>> {
    if let Some(p) = &s.sensors {
        return Ok(read_pts(p)?
            .iter()
            .map(|s| Sender::Sensor {
                origin: s.pos,
                normal: s.dir,
            })
            .collect());
    }
    let Some(vf) = &s.view else {
        bail!("give the senders: --sensors FILE or --view FILE");
    };
    let (x, y) = resolution(&s.res)?;
    let setup = View::from_file(vf)?.setup()?;
    Ok(setup
        .pixel_rays(x, y)
        .into_iter()
        .map(|r| match r {
            Some(r) => Sender::Ray {
                origin: r.origin,
                dir: r.dir,
            },
            // Pixels outside a fisheye's circle: a zero row, as vwrays.
            None => Sender::Ray {
                origin: [0.0; 3],
                dir: [0.0; 3],
            },
        })
        .collect())
}

fn windows(scene: &Scene, w: &WindowArgs) -> anyhow::Result<Vec<Window>> {
    let found = match &w.window {
        Some(name) => window_of_material(scene, name, [w.up[0], w.up[1], w.up[2]])?
            .into_iter()
            .collect(),
        None => bsdf_windows(scene)?,
    };
    if found.is_empty() {
        match &w.window {
            Some(name) => bail!("no polygon of material {name:?} in the scene"),
            None => bail!("the scene has no polygon with a BSDF material; name the window's material with --window"),
        }
    }
    Ok(found)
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
    Ok(())
}

fn report(
    what: &str,
    m: &daylight::matrix::Matrix,
    paths: u64,
    start: std::time::Instant,
    out: &Path,
) {
    let secs = start.elapsed().as_secs_f64();
    eprintln!(
        "daylight: {what} {} x {} from {paths} paths in {secs:.2} s ({:.2} M paths/s) -> {}",
        m.rows(),
        m.cols(),
        paths as f64 / secs.max(1e-9) / 1e6,
        out.display()
    );
}

/// Traces on the backend `choice` picks, printing its notice; `auto` also
/// falls back to the CPU, with a notice, for what the GPU does not trace
/// yet. Returns the matrix and the backend's name.
fn trace_on(
    choice: Choice,
    tracer: &TraceScene,
    senders: &[Sender],
    rec: &Receivers,
    params: &TraceParams,
) -> anyhow::Result<(daylight::matrix::Matrix, String)> {
    let (engine, notice) = backend::select_trace(choice)?;
    if let Some(n) = notice {
        eprintln!("daylight: {n}");
    }
    match engine.trace(tracer, senders, rec, params) {
        Ok(m) => Ok((m, engine.name())),
        Err(e @ GpuTraceError::Unsupported(_)) if choice == Choice::Auto => {
            eprintln!("daylight: {e}; tracing on the CPU");
            Ok((tracer.trace(senders, rec, params), "cpu".into()))
        }
        Err(e) => Err(e.into()),
    }
}

fn dc(a: DcArgs) -> anyhow::Result<()> {
    let (_, tracer) = load(&a.scene)?;
    let senders = senders(&Senders {
        sensors: Some(a.sensors.clone()),
        view: None,
        res: String::new(),
    })?;
    let rec = Receivers::sky(ReinhartSky::new(a.mf)?);
    let start = std::time::Instant::now();
    let (m, on) = trace_on(a.backend, &tracer, &senders, &rec, &params(&a.trace, a.ad))?;
    report(
        &format!("DC on {on}"),
        &m,
        senders.len() as u64 * a.ad as u64,
        start,
        &a.scene.output,
    );
    write(&a.scene, &m)
}

fn view(a: ViewArgs) -> anyhow::Result<()> {
    let (scene, tracer) = load(&a.scene)?;
    let senders = senders(&a.senders)?;
    let mut rec = Receivers::none();
    for w in windows(&scene, &a.window)? {
        rec = rec.with_window(w).0;
    }
    let start = std::time::Instant::now();
    let (m, on) = trace_on(a.backend, &tracer, &senders, &rec, &params(&a.trace, a.ad))?;
    report(
        &format!("V on {on}"),
        &m,
        senders.len() as u64 * a.ad as u64,
        start,
        &a.scene.output,
    );
    if let (Some(dir), Some(vf)) = (&a.images, &a.senders.view) {
        let (x, y) = resolution(&a.senders.res)?;
        let text = std::fs::read_to_string(vf).with_context(|| vf.display().to_string())?;
        let args = daylight::images::view_args(&text);
        std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
        for c in 0..m.cols() {
            let pixels: Vec<f32> = (0..m.rows())
                .flat_map(|r| m.element(r, c).to_vec())
                .collect();
            let bytes =
                daylight::images::encode(&pixels, x, y, daylight::images::ImageFormat::Hdr, &args)
                    .map_err(|e| anyhow::anyhow!(e))?;
            let path = dir.join(format!("view_{c:03}.hdr"));
            let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
            std::io::Write::write_all(&mut tmp, &bytes)?;
            tmp.persist(&path)
                .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.error))?;
        }
        eprintln!("daylight: {} images in {}", m.cols(), dir.display());
    }
    write(&a.scene, &m)
}

fn resolution(res: &str) -> anyhow::Result<(usize, usize)> {
    res.split_once('x')
        .and_then(|(x, y)| Some((x.parse::<usize>().ok()?, y.parse::<usize>().ok()?)))
        .filter(|&(x, y)| x > 0 && y > 0)
        .with_context(|| format!("--res {res:?}: expected XxY, e.g. 128x128"))
}

fn daylight(a: DaylightArgs) -> anyhow::Result<()> {
    let (scene, tracer) = load(&a.scene)?;
    let groups = windows(&scene, &a.window)?;
    let rec = Receivers::sky(ReinhartSky::new(a.mf)?);
    let (engine, notice) = backend::select_trace(a.backend)?;
    if let Some(n) = notice {
        eprintln!("daylight: {n}");
    }
    let mut on = engine.name();
    let p = params(&a.trace, a.c);
    let start = std::time::Instant::now();
    // One block of 145 rows per window group, stacked.
    let mut blocks = Vec::new();
    for w in &groups {
        blocks.push(match engine.trace_window(&tracer, w, &rec, &p) {
            Ok(m) => m,
            Err(e @ GpuTraceError::Unsupported(_)) if a.backend == Choice::Auto => {
                eprintln!("daylight: {e}; tracing on the CPU");
                on = "cpu".into();
                tracer.trace_window(w, &rec, &p)
            }
            Err(e) => return Err(e.into()),
        });
    }
    let m = daylight::matrix::Matrix::stack_rows(&blocks)?;
    report(
        &format!("D on {on}"),
        &m,
        m.rows() as u64 * a.c as u64,
        start,
        &a.scene.output,
    );
    write(&a.scene, &m)
}

fn sun(a: SunArgs) -> anyhow::Result<()> {
    let (_, tracer) = load(&a.scene)?;
    let senders = senders(&a.senders)?;
    let sky = ReinhartSky::new(a.mf)?;
    // Column 0 is the ground: no sun there (a zero direction gives zeros).
    let suns: Vec<[f64; 3]> = (0..sky.len())
        .map(|p| if p == 0 { [0.0; 3] } else { sky.direction(p) })
        .collect();
    let start = std::time::Instant::now();
    let (m, on) = if a.disk > 1 {
        if a.backend == Choice::Gpu {
            anyhow::bail!(
                "--disk {} traces on the CPU only; leave out --backend gpu",
                a.disk
            );
        }
        let m = tracer.sun_coefficients_disk(&senders, &suns, a.disk);
        (m, format!("cpu, {} rays per sun disk", a.disk))
    } else {
        let (engine, notice) = backend::select_trace(a.backend)?;
        if let Some(n) = notice {
            eprintln!("daylight: {n}");
        }
        (
            engine.sun_coefficients(&tracer, &senders, &suns)?,
            engine.name(),
        )
    };
    let pairs = (senders.len() * suns.len()) as u64 * a.disk as u64;
    report(&format!("Cds on {on}"), &m, pairs, start, &a.scene.output);
    write(&a.scene, &m)
}
