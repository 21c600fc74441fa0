//! What a glare evaluation gives people: evalglare's printed lines
//! ([`GlareResult::evalglare_text`]) and a false-colour picture of the
//! evaluated pixels ([`luminance_picture`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{Geometry, GlareResult};
use crate::error::{MetricsError, Result};
use crate::hdr::HdrImage;
use crate::plot::{luminance_map, ColorScale};

impl GlareResult {
    /// The lines evalglare prints for this result: the band and zone
    /// statistics when computed, the sources when `detail` (`-d`), then
    /// the `dgp,av_lum,...` line; each line ends in a newline.
    pub fn evalglare_text(&self, detail: bool) -> String {
        let mut s = String::new();
        // Writing into a String cannot fail.
        let _ = self.write_text(&mut s, detail);
        s
    }

    fn write_text(&self, s: &mut String, detail: bool) -> std::fmt::Result {
        if let Some(b) = &self.band {
            writeln!(
                s,
                "band:band_omega,band_av_lum,band_median_lum,band_std_lum,band_perc_75,band_perc_95,band_lum_min,band_lum_max: {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6}",
                b.omega, b.average, b.median, b.std_dev, b.p75, b.p95, b.min, b.max
            )?;
        }
        for (n, z) in [("z1", &self.zone1), ("z2", &self.zone2)] {
            if let Some(z) = z {
                writeln!(
                    s,
                    "zoning:{n}_omega,{n}_av_lum,{n}_median_lum,{n}_std_lum,{n}_perc_75,{n}_perc_95,{n}_lum_min,{n}_lum_max: {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6}",
                    z.omega, z.average, z.median, z.std_dev, z.p75, z.p95, z.min, z.max
                )?;
            }
        }
        if detail {
            writeln!(
                s,
                "{} No pixels x-pos y-pos L_s Omega_s Posindx Eglare glare_zone",
                self.sources.len()
            )?;
            for (i, g) in self.sources.iter().enumerate() {
                writeln!(
                    s,
                    "{} {} {:.6} {:.6} {:.6} {:.10} {:.6} {:.6} {}",
                    i + 1,
                    g.pixels,
                    g.x,
                    g.y,
                    g.luminance,
                    g.omega,
                    g.position_index,
                    g.e_glare,
                    g.zone
                )?;
            }
        }
        writeln!(
            s,
            "dgp,av_lum,E_v,lum_backg,E_v_dir,dgi,ugr,lum_sources,omega_sources: {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6}",
            self.dgp,
            self.average_luminance,
            self.ev,
            self.background_luminance,
            self.ev_direct,
            self.dgi,
            self.ugr,
            self.source_luminance,
            self.source_omega
        )
    }
}

/// Writes `DIR/<stem>_luminance.png`: the picture `img` (read from
/// `picture`, whose file stem names the output) in false colour on a log
/// scale from 10 to 10000 cd/m2, pixels outside the view's evaluated area
/// masked, titled with the DGP of `result`. Creates `dir`; returns the
/// path written.
pub fn luminance_picture(
    dir: &Path,
    picture: &Path,
    img: &HdrImage,
    result: &GlareResult,
) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).map_err(|e| MetricsError::from(e).in_file(dir))?;
    let view = img.view.as_ref().ok_or_else(|| {
        MetricsError::view("the picture has no VIEW= line in its header").in_file(picture)
    })?;
    let g = Geometry::new(view, img.width, img.height)?;
    let mask: Vec<bool> = (0..img.width * img.height)
        .map(|i| {
            let (row, col) = (i / img.width, i % img.width);
            g.valid[g.index(col, img.height - 1 - row)]
        })
        .collect();
    let stem = picture
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("picture");
    let out = dir.join(format!("{stem}_luminance.png"));
    luminance_map(
        &out,
        img.width,
        img.height,
        &img.luminances(),
        Some(&mask),
        &ColorScale::log(10.0, 10000.0),
        &format!("{stem}: DGP {:.2}", result.dgp),
    )?;
    Ok(out)
}
