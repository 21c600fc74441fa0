//! `daylight matrix`: coefficient matrices by contribution tracing, one
//! subcommand per matrix so a Radiance user can compare step by step.

use anyhow::{bail, Context};
use daylight::backend::Choice;
use daylight::matrices::{self, MatrixJob, MatrixKind, SceneInput, Senders, WindowSelect};
use daylight::matrix::{io, Format, Header};
use daylight::trace::TraceParams;

mod args;

pub use args::Args;
use args::{SceneArgs, SendersArgs, TraceArgs, What, WindowArgs};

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
            search: super::search_path(),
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
