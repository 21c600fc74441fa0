//! Imageless annual glare of view rays (`[[view_rays]]`), as Radiance's
//! dcglare computes it: for each position, view direction and hour, DGP
//! from the eye's vertical illuminance and the sky patches seen directly,
//! without rendering an image.
//!
//! - Ev: the illuminance of a sensor at the eye facing the view direction,
//!   from the project's own method (two-, three- or five-phase, the direct
//!   sun included): the hemisphere a 180-degree fisheye sees, cosine
//!   weighted, as evalglare integrates it.
//! - Glare sources: the direct-only coefficients of each sky patch (black
//!   room, one bounce, glazing passing light: dcglare's direct matrix)
//!   times the sky of the hour give each patch's direct contribution E_p
//!   to Ev; its luminance is taken as E_p / (omega_p cos theta_p), theta_p
//!   between the view direction and the patch's centre, and it is a source
//!   when that is above the threshold (2000 cd/m2). Its position index is
//!   Guth's (evalglare's), at the patch centre.
//! - DGP = evalglare's formula with the low-light correction
//!   ([`daylight_metrics::glare::dgp`]).
//!
//! Where it departs from an image (docs/conventions.md, "Imageless
//! glare"): a patch seen through part of a window gets the luminance of
//! the whole patch scaled by the visible share (its L^2 omega term then
//! too small by that share), the sun is spread over its sky patch (its
//! luminance lower and its solid angle larger than the disc's), and a
//! scattering BSDF (blinds) sends each path to the sky patch its
//! scattered direction meets, not to the window area the eye sees.
//!
//! Glare autonomy per ray: the share of occupied hours with DGP below
//! 0.40 (hours not computed count as free of glare); spatial glare
//! autonomy: the share of rays whose glare autonomy reaches the target.

use daylight_matrix::io::BlockWriter;
use daylight_matrix::product::Backend;
use daylight_matrix::{Format, Header};
use daylight_metrics::glare::geometry::position_index;
use daylight_metrics::glare::{annual::AUTONOMY_LIMIT, dgp};
use daylight_metrics::hdr::luminance;
use daylight_sky::ReinhartSky;
use daylight_trace::{Sender, TraceBackend};
use rayon::prelude::*;

use super::plan::{GridKind, Plan, SkyKind, UnitKind};
use super::run::{finite, write_atomic, Observer, Results, StateOf, Transmissions};
use super::ProjectError;

/// A sky patch as a ray sees it: index, solid angle, cosine to the view
/// direction, position index.
struct SeenPatch {
    patch: usize,
    omega: f64,
    cos: f64,
    position: f64,
}

/// DGP of one hour from the eye's illuminance `ev` (lux), the patches a
/// ray sees directly with their direct coefficients `direct` (the ray's
/// row, RGB per patch) and the sky `sky_col(p)` (RGB radiance of patch
/// `p` this hour), sources above `threshold` cd/m2.
fn hour_dgp(
    ev: f64,
    seen: &[SeenPatch],
    direct: &[f32],
    sky: &dyn Fn(usize) -> [f32; 3],
    threshold: f64,
) -> f64 {
    let sources = seen.iter().filter_map(|s| {
        let c = &direct[3 * s.patch..3 * s.patch + 3];
        let l = sky(s.patch);
        let e = luminance([c[0] * l[0], c[1] * l[1], c[2] * l[2]]);
        let lum = e / (s.omega * s.cos);
        (lum > threshold).then_some((lum, s.omega, s.position))
    });
    dgp(ev, sources)
}

impl Plan {
    /// The products of view-ray grid `grid`: DGP and Ev per hour and ray,
    /// glare autonomy per ray, the spatial glare autonomy and its
    /// temporal map, a block of rays at a time.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn ray_products(
        &self,
        grid: usize,
        res: &Results,
        ts: &Transmissions,
        (backend, tracer): (&dyn Backend, &dyn TraceBackend),
        out: &mut super::publish::Results,
        obs: &mut dyn Observer,
        state: StateOf,
    ) -> Result<Vec<String>, ProjectError> {
        let g = &self.grids[grid];
        let GridKind::ViewRays {
            hours,
            up,
            threshold,
            autonomy_target,
            occupied,
        } = &g.kind
        else {
            unreachable!("ray products of view rays")
        };
        let n = g.senders.len();
        let steps = self.weather.records.len();
        // The full sky (the sun spread over its patches), read here if the
        // run did not need it (every D . S cached).
        let own_sky;
        let sky = match res.sky() {
            Some(s) => s,
            None => {
                let unit = self
                    .units
                    .iter()
                    .find(|u| u.kind == UnitKind::Sky(SkyKind::Full))
                    .expect("every plan has the full sky");
                own_sky = self.matrix_unit(unit, tracer, obs)?.0;
                &own_sky
            }
        };
        let layout = ReinhartSky::new(self.sky.subdivision)?;
        let header = |what: &str| {
            Header::with_command(format!(
                "daylight run {} ({what}, weather time steps x view rays; zero where not computed)",
                self.config_path.display()
            ))
        };
        let (dgp_name, ev_name) = (format!("{}.dgp.mtx", g.name), format!("{}.ev.mtx", g.name));
        let mut dgp_out = BlockWriter::create(
            out.staged(&dgp_name),
            steps,
            n,
            1,
            &header("DGP"),
            Format::Float,
        )?;
        let mut ev_out = BlockWriter::create(
            out.staged(&ev_name),
            steps,
            n,
            1,
            &header("vertical eye illuminance in lux"),
            Format::Float,
        )?;
        let size = self.resources.block_sensors.clamp(1, n.max(1));
        let mut autonomy = vec![0.0f64; n];
        let mut glaring = vec![0u32; steps];
        let occupied_hours = occupied.iter().filter(|&&o| o).count();
        for first in (0..n).step_by(size) {
            if obs.cancelled() {
                return Err(ProjectError::Cancelled);
            }
            let range = first..(first + size).min(n);
            let block = self.load_block(grid, range.clone(), tracer, obs)?;
            let (e, _) = self.hourly(&block, res, ts, hours, backend, state)?;
            finite(&format!("imageless glare of {}", g.name), &e, first)?;
            let ev = e.to_photometric()?;
            let direct = block.direct_sky.as_ref().ok_or_else(|| {
                daylight_matrix::MatrixError::dimensions(format!(
                    "no direct-sky rows for view rays {}..{}",
                    range.start, range.end
                ))
            })?;
            // DGP of each ray (rows) and hour (columns), a ray per task.
            let per_ray: Vec<Vec<f64>> = range
                .clone()
                .into_par_iter()
                .map(|r| {
                    let Sender::Sensor { normal: vdir, .. } = g.senders[r] else {
                        unreachable!("view rays are sensors facing the view")
                    };
                    let row = direct.row(r - first);
                    let seen: Vec<SeenPatch> = (0..layout.len())
                        .filter(|&p| row[3 * p..3 * p + 3].iter().any(|&c| c > 0.0))
                        .filter_map(|p| {
                            let d = layout.direction(p);
                            let cos = vdir[0] * d[0] + vdir[1] * d[1] + vdir[2] * d[2];
                            (cos > 1e-6).then(|| SeenPatch {
                                patch: p,
                                omega: layout.solid_angle(p) as f64,
                                cos,
                                position: position_index(vdir, *up, d),
                            })
                        })
                        .collect();
                    hours
                        .iter()
                        .enumerate()
                        .map(|(j, &rec)| {
                            let sky_of = |p: usize| {
                                let v = sky.element(p, rec);
                                [v[0], v[1], v[2]]
                            };
                            let e = ev.element(r - first, j)[0] as f64;
                            hour_dgp(e, &seen, row, &sky_of, *threshold)
                        })
                        .collect()
                })
                .collect();
            drop(block);
            // Hours x rays of the block, in place in the files.
            let b = range.len();
            let mut dgp_block = vec![0.0f32; steps * b];
            let mut ev_block = vec![0.0f32; steps * b];
            for (i, d) in per_ray.iter().enumerate() {
                let r = first + i;
                let mut free = 0usize;
                for (j, &rec) in hours.iter().enumerate() {
                    dgp_block[rec * b + i] = d[j] as f32;
                    ev_block[rec * b + i] = ev.element(i, j)[0];
                    if d[j] >= AUTONOMY_LIMIT {
                        glaring[rec] += 1;
                    }
                }
                for (t, &occ) in occupied.iter().enumerate() {
                    if occ && dgp_block[t * b + i] < AUTONOMY_LIMIT as f32 {
                        free += 1;
                    }
                }
                autonomy[r] = if occupied_hours == 0 {
                    1.0
                } else {
                    free as f64 / occupied_hours as f64
                };
            }
            dgp_out.write_block(0, first, b, &dgp_block)?;
            ev_out.write_block(0, first, b, &ev_block)?;
        }
        dgp_out.finish()?;
        ev_out.finish()?;
        let mut written = vec![
            out.published(&dgp_name).display().to_string(),
            out.published(&ev_name).display().to_string(),
        ];
        written.extend(self.write_autonomy(
            g,
            &autonomy,
            &glaring,
            occupied_hours,
            *autonomy_target,
            out,
        )?);
        Ok(written)
    }

    /// `<grid>.glare_autonomy.csv` (per ray), `<grid>.glare.json` (the
    /// spatial glare autonomy) and `<grid>.glare.png` (the share of rays
    /// with DGP of 0.40 or more per hour, for a year of hourly weather).
    fn write_autonomy(
        &self,
        g: &super::plan::Grid,
        autonomy: &[f64],
        glaring: &[u32],
        occupied_hours: usize,
        target: f64,
        out: &mut super::publish::Results,
    ) -> Result<Vec<String>, ProjectError> {
        use std::fmt::Write as _;
        let mut written = Vec::new();
        let mut csv = String::from("ray,x,y,z,dx,dy,dz,glare_autonomy\n");
        for (i, (s, ga)) in g.senders.iter().zip(autonomy).enumerate() {
            let Sender::Sensor {
                origin: o,
                normal: d,
            } = s
            else {
                unreachable!("view rays are sensors facing the view")
            };
            let _ = writeln!(
                csv,
                "{i},{},{},{},{},{},{},{ga:.4}",
                o[0], o[1], o[2], d[0], d[1], d[2]
            );
        }
        let name = format!("{}.glare_autonomy.csv", g.name);
        write_atomic(&out.staged(&name), csv.as_bytes())?;
        written.push(out.published(&name).display().to_string());
        let passing = autonomy.iter().filter(|&&a| a >= target).count();
        let json = serde_json::json!({
            "grid": g.name,
            "rays": autonomy.len(),
            "occupied_hours": occupied_hours,
            "dgp_limit": AUTONOMY_LIMIT,
            "autonomy_target": target,
            "mean_glare_autonomy": autonomy.iter().sum::<f64>() / autonomy.len().max(1) as f64,
            "spatial_glare_autonomy": passing as f64 / autonomy.len().max(1) as f64,
            "method": "dcglare's: Ev from the project's method, sources from the sky patches seen directly (black room, one bounce) above the threshold",
        });
        let name = format!("{}.glare.json", g.name);
        let text = serde_json::to_string_pretty(&json).expect("plain data serialises");
        write_atomic(&out.staged(&name), text.as_bytes())?;
        written.push(out.published(&name).display().to_string());
        if glaring.len() == 8760 {
            use daylight_metrics::plot::{temporal_map, ColorScale};
            let n = autonomy.len().max(1) as f64;
            let share: Vec<f64> = glaring.iter().map(|&c| 100.0 * c as f64 / n).collect();
            let name = format!("{}.glare.png", g.name);
            temporal_map(
                out.staged(&name),
                &share,
                &ColorScale::linear(0.0, 100.0),
                &format!("{}: view rays with DGP of 0.40 or more", g.name),
                "%",
            )?;
            written.push(out.published(&name).display().to_string());
        }
        Ok(written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_patch_above_the_threshold_is_a_source_with_dgp_by_hand() {
        // One patch straight ahead (P = 1), omega 0.01 sr, a direct
        // coefficient of 0.005 (white) and a sky radiance of 2000 W/sr/m2:
        // E_p = 179 * 0.005 * 2000 = 1790 lux, L = 1790 / 0.01 = 179000.
        let seen = [SeenPatch {
            patch: 0,
            omega: 0.01,
            cos: 1.0,
            position: 1.0,
        }];
        let direct = [0.005f32; 3];
        let sky = |_: usize| [2000.0f32; 3];
        let ev: f64 = 3000.0;
        let l = 179.0 * 0.005 * 2000.0 / 0.01;
        let by_hand =
            5.87e-5 * ev + 0.092 * (1.0f64 + l * l * 0.01 / ev.powf(1.87)).log10() + 0.159;
        let d = hour_dgp(ev, &seen, &direct, &sky, 2000.0);
        assert!((d - by_hand.min(1.0)).abs() < 1e-3, "{d} vs {by_hand}");
        // Below the threshold: no source.
        let dim = |_: usize| [0.01f32; 3];
        let d = hour_dgp(ev, &seen, &direct, &dim, 2000.0);
        assert!((d - (5.87e-5 * ev + 0.159)).abs() < 1e-9, "{d}");
    }
}
