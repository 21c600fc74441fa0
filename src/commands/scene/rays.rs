//! `daylight scene rays`: rays one per line, as vwrays prints them (views),
//! from sensor files, sensor grids over floor polygons (as .pts), and
//! Klems samples leaving a window polygon (genklemsamp).

use std::io::Write;
use std::path::PathBuf;

use anyhow::bail;
use daylight::accel::klems::{sample_window, NormalSide};
use daylight::accel::text::{write_sensor_rays, write_view_rays, write_window_samples};
use daylight::scene::sensors::{format_pts, grid_on_polygon, read_pts, GridSpec};
use daylight::scene::view::View;

use super::{load, Files};

#[derive(clap::Subcommand)]
pub(super) enum Rays {
    /// The pixel rays of a view (vwrays order; zeros outside a fisheye).
    View(ViewRays),
    /// Sensor rays from a .pts file (checked, normalised).
    Sensors {
        /// The .pts file.
        pts: PathBuf,
    },
    /// A sensor grid over a floor polygon of the scene, as .pts.
    Grid(GridRays),
    /// Klems full-basis samples leaving a window polygon (genklemsamp):
    /// origin, direction and patch index per line.
    Window(WindowRays),
}

#[derive(clap::Args)]
pub(super) struct ViewRays {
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
}

#[derive(clap::Args)]
pub(super) struct GridRays {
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
}

#[derive(clap::Args)]
pub(super) struct WindowRays {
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
}

fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|w| w.trim().parse::<f64>().map_err(|e| format!("{w}: {e}")))
        .collect::<Result<_, _>>()?;
    v.try_into().map_err(|_| "expected x,y,z".to_string())
}

/// Runs `daylight scene rays ...`.
pub(super) fn run(r: Rays, out: &mut dyn Write) -> anyhow::Result<()> {
    match r {
        Rays::View(a) => {
            if a.view_file.is_none() && a.view.is_none() {
                bail!("give a view with --vf or --view");
            }
            let v = View::from_file_and_args(a.view_file.as_deref(), a.view.as_deref())?;
            let s = v.setup()?;
            let (xr, yr) = s.resolution(a.x, a.y, a.pa);
            if a.dims {
                writeln!(out, "-x {xr} -y {yr}")?;
            } else {
                write_view_rays(out, &s, xr, yr)?;
            }
        }
        Rays::Sensors { pts } => write_sensor_rays(out, &read_pts(&pts)?)?,
        Rays::Grid(a) => {
            let s = load(&a.files)?;
            let spec = GridSpec {
                spacing: a.spacing,
                height: a.height,
                margin: a.offset,
            };
            let grid = grid_on_polygon(&s.polygon(&a.polygon)?, &spec)?;
            write!(out, "{}", format_pts(&grid))?;
        }
        Rays::Window(a) => {
            let s = load(&a.files)?;
            let side = if a.back {
                NormalSide::Against
            } else {
                NormalSide::Along
            };
            let w = sample_window(&s.polygon(&a.polygon)?, side, a.up, a.samples, a.seed)?;
            write_window_samples(out, &w)?;
        }
    }
    Ok(())
}
