//! `daylight glare`: glare of luminance pictures as evalglare prints it,
//! or of every hour of a year from a view matrix and a sky matrix.

use std::path::PathBuf;

use anyhow::{bail, Context};
use daylight::backend::{self, Choice};
use daylight::matrix::io;
use daylight_metrics::annual::{annual_glare, annual_glare_screened, AnnualOptions};
use daylight_metrics::glare::{evaluate_image, Geometry, GlareOptions, GlareResult, Zones};
use daylight_metrics::hdr::HdrImage;
use daylight_metrics::plot::{luminance_map, temporal_map, ColorScale};
use daylight_metrics::schedule::Schedule;
use daylight_scene::view::View;

/// Arguments of `daylight glare`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  daylight glare view.hdr                       # as `evalglare view.hdr`, values named
  daylight glare -d -b 2500 -B 0.4 view.hdr     # sources, fixed threshold, band
  daylight glare --annual view.mtx sky.smx --vf occupant.vf --res 256 256 -o glare/

Options follow evalglare's letters: -b (threshold: above 100 cd/m2, else a
factor on the task or average luminance), -r (search angle), -x (no peak
extraction), -Y (peak limit), -t (task zone), -B (band), -l / -L (zones).
DGP includes the low-light correction (Ev < 1000 lux) unless
--no-low-light, which prints what evalglare 3.06 prints.")]
pub struct Args {
    /// Pictures (.hdr), or with --annual: VIEW.mtx SKY.smx.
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
    let px = |v: f64, what: &str| -> anyhow::Result<usize> {
        if v < 0.0 || v.fract() != 0.0 {
            bail!("{what}: pixel position {v} must be a whole number >= 0");
        }
        Ok(v as usize)
    };
    let zones = if a.zones.len() == 4 {
        Some(Zones {
            x: px(a.zones[0], "-L")?,
            y: px(a.zones[1], "-L")?,
            inner: a.zones[2],
            outer: Some(a.zones[3]),
        })
    } else if a.zone.len() == 3 {
        Some(Zones {
            x: px(a.zone[0], "-l")?,
            y: px(a.zone[1], "-l")?,
            inner: a.zone[2],
            outer: None,
        })
    } else {
        None
    };
    Ok(GlareOptions {
        threshold: a.threshold,
        search_angle: a.search,
        peak_extraction: !a.no_peaks,
        peak_limit: a.peak_limit,
        task: if a.task.len() == 3 {
            Some((px(a.task[0], "-t")?, px(a.task[1], "-t")?, a.task[2]))
        } else {
            None
        },
        band: a.band,
        zones,
        low_light_correction: !a.no_low_light,
    })
}

fn print_result(r: &GlareResult, detail: bool) {
    if let Some(b) = &r.band {
        println!(
            "band:band_omega,band_av_lum,band_median_lum,band_std_lum,band_perc_75,band_perc_95,band_lum_min,band_lum_max: {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6}",
            b.omega, b.average, b.median, b.std_dev, b.p75, b.p95, b.min, b.max
        );
    }
    for (n, z) in [("z1", &r.zone1), ("z2", &r.zone2)] {
        if let Some(z) = z {
            println!(
                "zoning:{n}_omega,{n}_av_lum,{n}_median_lum,{n}_std_lum,{n}_perc_75,{n}_perc_95,{n}_lum_min,{n}_lum_max: {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6}",
                z.omega, z.average, z.median, z.std_dev, z.p75, z.p95, z.min, z.max
            );
        }
    }
    if detail {
        println!(
            "{} No pixels x-pos y-pos L_s Omega_s Posindx Eglare glare_zone",
            r.sources.len()
        );
        for (i, s) in r.sources.iter().enumerate() {
            println!(
                "{} {} {:.6} {:.6} {:.6} {:.10} {:.6} {:.6} {}",
                i + 1,
                s.pixels,
                s.x,
                s.y,
                s.luminance,
                s.omega,
                s.position_index,
                s.e_glare,
                s.zone
            );
        }
    }
    println!(
        "dgp,av_lum,E_v,lum_backg,E_v_dir,dgi,ugr,lum_sources,omega_sources: {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6}",
        r.dgp,
        r.average_luminance,
        r.ev,
        r.background_luminance,
        r.ev_direct,
        r.dgi,
        r.ugr,
        r.source_luminance,
        r.source_omega
    );
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<()> {
    let opts = options(&a)?;
    if a.annual {
        return run_annual(&a, opts);
    }
    for p in &a.inputs {
        let img = HdrImage::read(p)?;
        let r = evaluate_image(&img, None, &opts).with_context(|| format!("{}", p.display()))?;
        if a.inputs.len() > 1 {
            println!("{}:", p.display());
        }
        print_result(&r, a.detail);
        if let Some(dir) = &a.png {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            let g = Geometry::new(img.view.as_ref().expect("evaluated"), img.width, img.height)?;
            let mask: Vec<bool> = (0..img.width * img.height)
                .map(|i| {
                    let (row, col) = (i / img.width, i % img.width);
                    g.valid[g.index(col, img.height - 1 - row)]
                })
                .collect();
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("picture");
            let out = dir.join(format!("{stem}_luminance.png"));
            luminance_map(
                &out,
                img.width,
                img.height,
                &img.luminances(),
                Some(&mask),
                &ColorScale::log(10.0, 10000.0),
                &format!("{stem}: DGP {:.2}", r.dgp),
            )?;
        }
    }
    Ok(())
}

fn run_annual(a: &Args, opts: GlareOptions) -> anyhow::Result<()> {
    let [vm_path, sky_path] = a.inputs.as_slice() else {
        bail!("--annual takes two files: VIEW.mtx SKY.smx");
    };
    let Some(vf) = &a.vf else {
        bail!("--annual needs the view: --vf FILE");
    };
    let [w, h] = a.res.as_slice() else {
        bail!("--annual needs the view matrix's picture size: --res X Y");
    };
    let view = View::from_file(vf)?;
    let g = Geometry::new(&view, *w, *h)?;
    let (vm, _) = io::read(vm_path).with_context(|| format!("reading {}", vm_path.display()))?;
    let (sky, _) = io::read(sky_path).with_context(|| format!("reading {}", sky_path.display()))?;
    let (backend, device, notice) = backend::select_with_device(a.backend)?;
    if let Some(n) = notice {
        eprintln!("daylight: {n}");
    }
    let t0 = std::time::Instant::now();
    let ao = AnnualOptions {
        glare: opts,
        chunk_hours: a.chunk,
    };
    // On a GPU, hours are screened first by the reduction kernel: those
    // without a pixel above the threshold need no picture on the host.
    let res = match device {
        Some(ctx) if !a.no_screen => {
            let reduce = daylight::gpu::glare::GlareReduce::new(&ctx)?;
            annual_glare_screened(backend.as_ref(), &reduce, &vm, &sky, &g, &ao)?
        }
        _ => annual_glare(backend.as_ref(), &vm, &sky, &g, &ao)?,
    };
    let secs = t0.elapsed().as_secs_f64();
    let steps = res.hours.len();
    let schedule = Schedule::office(steps);
    let s = res.summary(&schedule, 0.40)?;
    println!(
        "{} hours ({} evaluated) in {secs:.2} s on {}",
        steps,
        res.evaluated,
        backend.name()
    );
    println!(
        "occupied hours {}: glare autonomy (DGP < 0.40) {:.1}%, hours above 0.35: {}, 0.40: {}, 0.45: {}",
        s.occupied_hours,
        100.0 * s.autonomy,
        s.hours_above[0].1,
        s.hours_above[1].1,
        s.hours_above[2].1
    );
    if let Some(dir) = &a.output {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let mut csv = String::from("hour,dgp,ev,av_lum,sources\n");
        for (t, hg) in res.hours.iter().enumerate() {
            csv += &format!(
                "{t},{:.4},{:.2},{:.2},{}\n",
                hg.dgp, hg.ev, hg.average_luminance, hg.sources
            );
        }
        std::fs::write(dir.join("glare.csv"), csv)?;
        let sum = format!(
            "view,occupied_hours,glare_autonomy_pct,hours_above_0.35,hours_above_0.40,hours_above_0.45\n{},{},{:.2},{},{},{}\n",
            vf.display(),
            s.occupied_hours,
            100.0 * s.autonomy,
            s.hours_above[0].1,
            s.hours_above[1].1,
            s.hours_above[2].1
        );
        std::fs::write(dir.join("glare_summary.csv"), sum)?;
        if steps == 8760 {
            temporal_map(
                dir.join("dgp_temporal.png"),
                &res.dgp(),
                &ColorScale::linear(0.15, 0.55),
                &format!("DGP, {}", vf.display()),
                "DGP",
            )?;
        }
        println!("wrote {}", dir.display());
    }
    Ok(())
}
