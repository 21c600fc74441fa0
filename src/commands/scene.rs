//! `daylight scene`: check Radiance scene files, summarise them, and make
//! rays (views as vwrays does, sensors, floor grids, Klems window samples).

use anyhow::{bail, Context};
use daylight_accel::klems::{sample_window, NormalSide};
use daylight_accel::{mesh_scene, Accel, Quality, Tessellation};
use daylight_scene::sensors::{format_pts, grid_on_polygon, read_pts, GridSpec};
use daylight_scene::view::View;
use daylight_scene::{check_files, parse_files, ParseOptions, Scene};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    Rays(Rays),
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

#[derive(clap::Subcommand)]
enum Rays {
    /// The pixel rays of a view (vwrays order; zeros outside a fisheye).
    View {
        /// View file (.vf).
        #[arg(long = "vf")]
        view_file: Option<PathBuf>,
        /// View options, e.g. "-vta -vp 3 4 1.2 -vd 0 -1 0 -vh 180 -vv 180".
        #[arg(long, allow_hyphen_values = true)]
        view: Option<String>,
        /// Horizontal resolution requested.
        #[arg(short = 'x', default_value_t = 512)]
        x: usize,
        /// Vertical resolution requested.
        #[arg(short = 'y', default_value_t = 512)]
        y: usize,
        /// Pixel aspect ratio (0: keep both resolutions).
        #[arg(long, default_value_t = 1.0)]
        pa: f64,
        /// Print only the resolution, as `vwrays -d`.
        #[arg(short = 'd')]
        dims: bool,
    },
    /// Sensor rays from a .pts file (checked, normalised).
    Sensors {
        /// The .pts file.
        pts: PathBuf,
    },
    /// A sensor grid over a floor polygon of the scene, as .pts.
    Grid {
        #[command(flatten)]
        files: Files,
        /// Name of the floor polygon.
        #[arg(long)]
        polygon: String,
        /// Grid spacing.
        #[arg(long, default_value_t = 0.5)]
        spacing: f64,
        /// Height above the floor.
        #[arg(long, default_value_t = 0.8)]
        height: f64,
        /// Minimum distance from the polygon's edges (walls).
        #[arg(long, default_value_t = 0.5)]
        offset: f64,
    },
    /// Klems full-basis samples leaving a window polygon (genklemsamp):
    /// origin, direction and patch index per line.
    Window {
        #[command(flatten)]
        files: Files,
        /// Name of the window polygon.
        #[arg(long)]
        polygon: String,
        /// Samples per Klems patch.
        #[arg(long, default_value_t = 100)]
        samples: usize,
        /// Leave from the back side (against the polygon normal).
        #[arg(long)]
        back: bool,
        /// Up vector, "x,y,z".
        #[arg(long, default_value = "0,0,1", value_parser = parse_vec3)]
        up: [f64; 3],
        /// Seed of the hashed random numbers.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
}

fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|w| w.trim().parse::<f64>().map_err(|e| format!("{w}: {e}")))
        .collect::<Result<_, _>>()?;
    v.try_into().map_err(|_| "expected x,y,z".to_string())
}

fn load(f: &Files) -> anyhow::Result<Scene> {
    let opts = ParseOptions {
        allow_unsupported: f.allow_unsupported,
        ..Default::default()
    };
    let s = parse_files(&f.files, &opts)?;
    for w in &s.warnings {
        eprintln!("{w}");
    }
    Ok(s)
}

fn polygon(scene: &Scene, name: &str) -> anyhow::Result<Vec<[f64; 3]>> {
    let p = scene
        .primitives
        .iter()
        .rev()
        .find(|p| p.name == name && p.kind == "polygon")
        .with_context(|| format!("no polygon named \"{name}\""))?;
    Ok(p.vertices().collect())
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let out = std::io::stdout();
    let mut out = std::io::BufWriter::new(out.lock());
    match args.command {
        Sub::Check(f) => {
            let opts = ParseOptions {
                allow_unsupported: f.allow_unsupported,
                ..Default::default()
            };
            let c = check_files(&f.files, &opts);
            for w in &c.scene.warnings {
                eprintln!("{w}");
            }
            for e in &c.errors {
                match &e.location {
                    Some(l) => eprintln!("{l}: error: {}", e.kind),
                    None => eprintln!("error: {}", e.kind),
                }
            }
            writeln!(
                out,
                "{} primitives from {} files: {} errors, {} warnings",
                c.scene.primitives.len(),
                c.scene.files.len(),
                c.errors.len(),
                c.scene.warnings.len()
            )?;
            if !c.errors.is_empty() {
                out.flush()?;
                bail!("{} errors", c.errors.len());
            }
        }
        Sub::Info(f) => {
            let s = load(&f)?;
            writeln!(out, "files: {}", s.files.len())?;
            for (k, n) in s.counts() {
                writeln!(out, "  {k:<12} {n}")?;
            }
            let mesh = mesh_scene(&s, &Tessellation::default());
            writeln!(out, "triangles: {}", mesh.triangles.len())?;
            for (i, why) in &mesh.skipped {
                let p = &s.primitives[*i];
                writeln!(
                    out,
                    "  skipped {} {} ({}): {why}",
                    p.kind, p.name, p.location
                )?;
            }
            if !mesh.triangles.is_empty() {
                let mut lo = [f64::INFINITY; 3];
                let mut hi = [f64::NEG_INFINITY; 3];
                for t in &mesh.triangles {
                    for v in &t.v {
                        for k in 0..3 {
                            lo[k] = lo[k].min(v[k]);
                            hi[k] = hi[k].max(v[k]);
                        }
                    }
                }
                writeln!(out, "bounds: {lo:?} .. {hi:?}")?;
                let t0 = Instant::now();
                let accel = Accel::build(&mesh, Quality::Medium);
                writeln!(
                    out,
                    "bvh: {} nodes in {:.3} s",
                    accel.node_count(),
                    t0.elapsed().as_secs_f64()
                )?;
            }
        }
        Sub::Rays(r) => rays(r, &mut out)?,
    }
    out.flush()?;
    Ok(())
}

fn rays(r: Rays, out: &mut impl Write) -> anyhow::Result<()> {
    match r {
        Rays::View {
            view_file,
            view,
            x,
            y,
            pa,
            dims,
        } => {
            let mut v = View::default();
            if let Some(f) = &view_file {
                v = View::from_file(f)?;
            }
            if let Some(o) = &view {
                let words: Vec<String> = o.split_whitespace().map(String::from).collect();
                v.apply_args(&words, Path::new(""))?;
            }
            if view_file.is_none() && view.is_none() {
                bail!("give a view with --vf or --view");
            }
            let s = v.setup()?;
            let (xr, yr) = s.resolution(x, y, pa);
            if dims {
                writeln!(out, "-x {xr} -y {yr}")?;
                return Ok(());
            }
            for ray in s.pixel_rays(xr, yr) {
                match ray {
                    Some(r) => {
                        let l = if r.max_dist > 0.0 { r.max_dist } else { 1.0 };
                        let [a, b, c] = r.origin;
                        let [d, e, f] = r.dir.map(|k| k * l);
                        writeln!(out, "{a:e} {b:e} {c:e} {d:e} {e:e} {f:e}")?;
                    }
                    None => writeln!(out, "0 0 0 0 0 0")?,
                }
            }
        }
        Rays::Sensors { pts } => {
            for r in daylight_accel::rays::sensor_rays(&read_pts(&pts)?) {
                let [a, b, c] = r.origin;
                let [d, e, f] = r.dir;
                writeln!(out, "{a} {b} {c} {d} {e} {f}")?;
            }
        }
        Rays::Grid {
            files,
            polygon: name,
            spacing,
            height,
            offset,
        } => {
            let s = load(&files)?;
            let g = grid_on_polygon(
                &polygon(&s, &name)?,
                &GridSpec {
                    spacing,
                    height,
                    offset,
                },
            )?;
            write!(out, "{}", format_pts(&g))?;
        }
        Rays::Window {
            files,
            polygon: name,
            samples,
            back,
            up,
            seed,
        } => {
            let s = load(&files)?;
            let side = if back {
                NormalSide::Against
            } else {
                NormalSide::Along
            };
            for w in sample_window(&polygon(&s, &name)?, side, up, samples, seed)? {
                let [a, b, c] = w.origin;
                let [d, e, f] = w.dir;
                writeln!(out, "{a} {b} {c} {d} {e} {f} {}", w.patch)?;
            }
        }
    }
    Ok(())
}
