//! Annual glare from a view matrix through the `daylight` facade alone:
//! the matrix times a year of sky, each hour's picture evaluated as
//! evalglare does (DGP, sources), on the engines `auto` picks (the GPU
//! screens hours on the same device as the products), and the tables
//! written: what `daylight glare --annual` does.
//!
//! ```sh
//! cargo run --example annual_glare -- VIEW.mtx SKY.smx VIEW.vf 24 24 /tmp/glare
//! ```

use std::path::{Path, PathBuf};

use daylight::backend::{Choice, Engines};
use daylight::metrics::glare::annual::{self, AnnualGlareInputs, AnnualGlareRun, ViewOperands};
use daylight::metrics::glare::GlareOptions;

/// Annual glare of `view_matrix` (pixels x sky patches, traced for the
/// `width x height` picture of `view`) under `sky`, with evalglare 3.06's
/// DGP (no low-light correction) when `evalglare_dgp`; the tables written
/// into `out`.
pub fn run(
    view_matrix: &Path,
    sky: &Path,
    view: &Path,
    (width, height): (usize, usize),
    evalglare_dgp: bool,
    out: &Path,
    choice: Choice,
) -> Result<AnnualGlareRun, Box<dyn std::error::Error>> {
    let mut engines = Engines::open(choice, Choice::Cpu)?;
    for n in engines.take_notices() {
        eprintln!("note: {n}");
    }
    let glare = GlareOptions {
        low_light_correction: !evalglare_dgp,
        ..GlareOptions::default()
    };
    let inputs = AnnualGlareInputs::new(
        ViewOperands::Direct(view_matrix.to_path_buf()),
        sky,
        view,
        width,
        height,
    )
    .with_options(glare, 64);
    // The device the products run on, shared with glare's screening.
    let r = annual::run(&inputs, engines.products(), engines.device())?;
    annual::write_outputs(out, &r)?;
    Ok(r)
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let [vm, sky, vf, w, h, out] = a.as_slice() else {
        return Err("usage: annual_glare VIEW.mtx SKY.smx VIEW.vf WIDTH HEIGHT OUT_DIR".into());
    };
    let r = run(
        Path::new(vm),
        Path::new(sky),
        Path::new(vf),
        (w.parse()?, h.parse()?),
        false,
        &PathBuf::from(out),
        Choice::Auto,
    )?;
    println!("{r}");
    Ok(())
}
