//! `daylight glare`: glare of luminance pictures as evalglare prints it,
//! or of every hour of a year from a view matrix and a sky matrix.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Context};
use daylight::backend::{self, Choice};
use daylight::metrics::glare::annual::{self, AnnualGlareInputs, ViewOperands};
use daylight::metrics::glare::output::luminance_picture;
use daylight::metrics::glare::{evaluate_image, pixel_position, GlareOptions, Zones};
use daylight::metrics::hdr::HdrImage;

/// Arguments of `daylight glare`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  daylight glare view.hdr                       # as `evalglare view.hdr`, values named
  daylight glare -d -b 2500 -B 0.4 view.hdr     # sources, fixed threshold, band
  daylight glare --annual view.mtx sky.smx --vf occupant.vf --res 256 256 -o glare/
  daylight glare --annual v.mtx blinds.xml d.mtx sky.smx --vf occupant.vf --res 128 128 -o glare/

Options follow evalglare's letters: -b (threshold: above 100 cd/m2, else a
factor on the task or average luminance), -r (search angle), -x (no peak
extraction), -Y (peak limit), -t (task zone), -B (band), -l / -L (zones).
DGP includes the low-light correction (Ev < 1000 lux) unless
--no-low-light, which prints what evalglare 3.06 prints.")]
pub struct Args {
    /// Pictures (.hdr), or with --annual: VIEW.mtx SKY.smx, or the
    /// three-phase V.mtx T.mtx|T.xml D.mtx SKY.smx.
    #[arg(required = true, value_name = "FILE")]
    inputs: Vec<PathBuf>,
    /// Glare source threshold (cd/m2 above 100, else a factor).
    #[arg(short = 'b', default_value_t = 2000.0)]
    threshold: f64,
    /// Search angle for grouping source pixels (radians).
    #[arg(short = 'r', default_value_t = 0.2)]
    search: f64,
    /// No peak extraction.
    #[arg(short = 'x')]
    no_peaks: bool,
    /// Peak extraction limit (cd/m2).
    #[arg(short = 'Y', default_value_t = 50000.0)]
    peak_limit: f64,
    /// Task zone: X Y ANGLE (pixels from the left and the bottom).
    #[arg(short = 't', num_args = 3, value_names = ["X", "Y", "ANGLE"])]
    task: Vec<f64>,
    /// Band statistics within ANGLE (radians) of the horizontal midline.
    #[arg(short = 'B', value_name = "ANGLE")]
    band: Option<f64>,
    /// One zone: X Y ANGLE.
    #[arg(short = 'l', num_args = 3, value_names = ["X", "Y", "ANGLE"])]
    zone: Vec<f64>,
    /// Two zones: X Y ANGLE1 ANGLE2.
    #[arg(short = 'L', num_args = 4, value_names = ["X", "Y", "A1", "A2"])]
    zones: Vec<f64>,
    /// Print the glare sources too (evalglare's -d).
    #[arg(short = 'd')]
    detail: bool,
    /// No low-light correction of DGP.
    #[arg(long)]
    no_low_light: bool,
    /// Write a false-colour luminance picture of each input into DIR.
    #[arg(long, value_name = "DIR")]
    png: Option<PathBuf>,
    /// Annual glare from VIEW.mtx (pixels x sky patches) and SKY.smx.
    #[arg(long)]
    annual: bool,
    /// The view of the view matrix (annual).
    #[arg(long, value_name = "FILE")]
    vf: Option<PathBuf>,
    /// The view matrix's picture size X Y (annual; vwrays' -x -y).
    #[arg(long, num_args = 2, value_names = ["X", "Y"])]
    res: Vec<usize>,
    /// Hours per product chunk (annual).
    #[arg(long, default_value_t = 64)]
    chunk: usize,
    /// Product backend (annual): auto, gpu or cpu.
    #[arg(long, default_value = "auto")]
    backend: Choice,
    /// On a GPU, do not screen hours with the reduction kernel first
    /// (every hour's picture goes through the host).
    #[arg(long)]
    no_screen: bool,
    /// Output folder (annual): glare.csv, glare_summary.csv, DGP temporal map.
    #[arg(short = 'o', long, value_name = "DIR")]
    output: Option<PathBuf>,
}

fn options(a: &Args) -> anyhow::Result<GlareOptions> {
    let px = |v: f64, flag: &str| pixel_position(v).with_context(|| flag.to_string());
    let zones = match (a.zones.as_slice(), a.zone.as_slice()) {
        (&[x, y, inner, outer], _) => Some(Zones {
            x: px(x, "-L")?,
            y: px(y, "-L")?,
            inner,
            outer: Some(outer),
        }),
        (_, &[x, y, inner]) => Some(Zones {
            x: px(x, "-l")?,
            y: px(y, "-l")?,
            inner,
            outer: None,
        }),
        _ => None,
    };
    let task = match a.task.as_slice() {
        &[x, y, angle] => Some((px(x, "-t")?, px(y, "-t")?, angle)),
        _ => None,
    };
    Ok(GlareOptions {
        threshold: a.threshold,
        search_angle: a.search,
        peak_extraction: !a.no_peaks,
        peak_limit: a.peak_limit,
        task,
        band: a.band,
        zones,
        low_light_correction: !a.no_low_light,
    })
}

/// Runs the command.
pub fn run(a: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let opts = options(&a)?;
    if a.annual {
        return run_annual(&a, opts, out);
    }
    for p in &a.inputs {
        let img = HdrImage::read(p)?;
        let r = evaluate_image(&img, None, &opts).with_context(|| format!("{}", p.display()))?;
        if a.inputs.len() > 1 {
            writeln!(out, "{}:", p.display())?;
        }
        write!(out, "{}", r.evalglare_text(a.detail))?;
        if let Some(dir) = &a.png {
            luminance_picture(dir, p, &img, &r)?;
        }
    }
    Ok(())
}

fn run_annual(a: &Args, opts: GlareOptions, out: &mut dyn Write) -> anyhow::Result<()> {
    let (operands, sky) = ViewOperands::from_files(&a.inputs)?;
    let Some(vf) = &a.vf else {
        bail!("--annual needs the view: --vf FILE");
    };
    let [w, h] = a.res.as_slice() else {
        bail!("--annual needs the view matrix's picture size: --res X Y");
    };
    let mut inputs = AnnualGlareInputs::new(operands, sky, vf, *w, *h).with_options(opts, a.chunk);
    inputs.screen = !a.no_screen;
    let (backend, device, notice) = backend::select_with_device(a.backend)?;
    if let Some(n) = notice {
        eprintln!("daylight: {n}");
    }
    let r = annual::run(&inputs, backend.as_ref(), device.as_ref())?;
    write!(out, "{r}")?;
    if let Some(dir) = &a.output {
        annual::write_outputs(dir, &r)?;
        writeln!(out, "wrote {}", dir.display())?;
    }
    Ok(())
}
