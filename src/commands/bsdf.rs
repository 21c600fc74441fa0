//! `daylight bsdf`: inspect, convert and evaluate WINDOW XML BSDF files.

use std::path::PathBuf;

use anyhow::Context;
use daylight_bsdf::{direction_from_degrees, flags, Bsdf, Distribution, KlemsBasis, Side};
use daylight_matrix::{io, Format, Header};

/// Arguments of `daylight bsdf`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Basis, components, hemispherical totals at normal incidence and their
    /// range over incident Klems patches (warns where R + T exceeds 1).
    Info {
        /// The XML file.
        file: PathBuf,
    },
    /// Write the three-phase transmission matrix T, as `rmtxop -ff FILE.xml`.
    Klems {
        /// The XML file.
        file: PathBuf,
        /// Output matrix file.
        #[arg(short, long)]
        output: PathBuf,
        /// Data format: ascii, float or double.
        #[arg(long, default_value = "float")]
        format: String,
    },
    /// Evaluate the BSDF (1/sr) for one pair of directions (degrees; theta
    /// from +Z, the room side; phi from +X toward +Y; both pointing away
    /// from the surface, so straight through is theta 180 - t, phi + 180).
    Eval {
        /// The XML file.
        file: PathBuf,
        /// Incident theta and phi.
        #[arg(long = "in", num_args = 2, value_names = ["THETA", "PHI"], allow_negative_numbers = true)]
        inc: Vec<f64>,
        /// Outgoing theta and phi.
        #[arg(long = "out", num_args = 2, value_names = ["THETA", "PHI"], allow_negative_numbers = true)]
        out: Vec<f64>,
    },
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        Command::Info { file } => info(&file),
        Command::Klems {
            file,
            output,
            format,
        } => {
            let fmt = Format::from_name(&format)
                .with_context(|| format!("unknown format {format:?} (ascii, float, double)"))?;
            let t = daylight_bsdf::klems_transmission_matrix(&file)?;
            let header = Header::with_command(format!("daylight bsdf klems {}", file.display()));
            io::write(&output, &t, &header, fmt)
                .with_context(|| format!("writing {}", output.display()))?;
            Ok(())
        }
        Command::Eval { file, inc, out } => {
            let b = Bsdf::load(&file)?;
            let v = b.eval(
                direction_from_degrees(inc[0], inc[1]),
                direction_from_degrees(out[0], out[1]),
            );
            println!("{v:.7e}");
            Ok(())
        }
    }
}

fn info(file: &PathBuf) -> anyhow::Result<()> {
    let b = Bsdf::load(file)?;
    let layer = &b.document.layers[0];
    println!("file: {}", file.display());
    if let Some(n) = &layer.material.name {
        println!("material: {n}");
    }
    if let Some(t) = &layer.material.thickness {
        println!("thickness: {} {}", t.value, t.unit);
    }
    println!("data: {:?}", b.structure);
    for c in &b.components {
        let side = match c.kind.incident {
            Side::Interior => "front (+Z, room)",
            Side::Exterior => "back (-Z, exterior)",
        };
        let what = match &c.dist {
            Distribution::Klems(m) => format!(
                "Klems {} x {} ({} -> {})",
                m.outgoing.len(),
                m.incident.len(),
                m.incident.name,
                m.outgoing.name
            ),
            Distribution::Tree(t) => {
                let (nodes, values) = t.counts();
                format!(
                    "tensor tree {}D, {nodes} nodes, {values} values, smallest cell 1/{}",
                    t.ndim,
                    (1.0 / t.smallest_cell()).round()
                )
            }
        };
        println!(
            "component: {:?} incident from the {side}: {what}; Lambertian part {:.4}",
            c.kind.scattering,
            std::f64::consts::PI * c.lambertian
        );
    }
    let normal = [("front", [0.0, 0.0, 1.0]), ("back", [0.0, 0.0, -1.0])];
    for (name, v) in normal {
        println!(
            "normal incidence from the {name}: R {:.4}  T {:.4}",
            b.direct_hemi(v, flags::R | flags::SPECULAR | flags::DIFFUSE),
            b.direct_hemi(v, flags::T | flags::SPECULAR | flags::DIFFUSE)
        );
    }
    let basis = KlemsBasis::full();
    let mut over = Vec::new();
    for (name, sign) in [("front", 1.0), ("back", -1.0)] {
        let (mut rmin, mut rmax, mut tmin, mut tmax) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
        for i in 0..basis.len() {
            let c = basis.center(i).expect("patch");
            let v = [-c[0], -c[1], c[2] * sign];
            let r = b.direct_hemi(v, flags::R | flags::SPECULAR | flags::DIFFUSE);
            let t = b.direct_hemi(v, flags::T | flags::SPECULAR | flags::DIFFUSE);
            rmin = rmin.min(r);
            rmax = rmax.max(r);
            tmin = tmin.min(t);
            tmax = tmax.max(t);
            if r + t > 1.0 + 1e-3 {
                over.push(format!("{name} patch {i}: R + T = {:.4}", r + t));
            }
        }
        println!(
            "over the 145 Klems patches from the {name}: R {rmin:.4} .. {rmax:.4}  T {tmin:.4} .. {tmax:.4}"
        );
    }
    for o in &over {
        println!("warning: non-physical, {o}");
    }
    Ok(())
}
