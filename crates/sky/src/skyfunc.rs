//! A sky for one moment as a function of direction (gensky's and
//! gendaylit's `skyfunc`) and its sun as a source, and the vector of its
//! mean radiance over the Reinhart patches: what a daylight-coefficient
//! row is multiplied by to give a point-in-time value.
//!
//! The patch values are solid-angle means of the function over each patch
//! (a `k x k` grid of equal solid-angle cells, evaluated at their centres),
//! and the ground (patch 0) is the mean over the whole lower hemisphere,
//! as Radiance's genskyvec samples it (uniformly in solid angle). The sun
//! is not in the vector: a point-in-time run adds it as a source.

use std::f64::consts::PI;

use crate::gendaylit::Gendaylit;
use crate::gensky::Gensky;
use crate::patches::ReinhartSky;

/// The sun of a moment's sky, as a Radiance `source`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkySun {
    /// Unit vector toward the sun.
    pub direction: [f64; 3],
    /// Its radiance (W/sr/m2).
    pub radiance: f64,
    /// The source's diameter, degrees (gensky 0.5, gendaylit 0.533).
    pub diameter_deg: f64,
}

impl SkySun {
    /// The source's solid angle as Radiance computes it for a `source` of
    /// this angle: `2 pi (1 - cos(diameter / 2))`.
    pub fn solid_angle(&self) -> f64 {
        2. * PI * (1. - (self.diameter_deg.to_radians() / 2.).cos())
    }

    /// Its irradiance on a surface facing it (W/m2).
    pub fn normal_irradiance(&self) -> f64 {
        self.radiance * self.solid_angle()
    }
}

/// A sky of one moment.
pub trait SkyFunction: Sync {
    /// The radiance toward unit vector `d` (W/sr/m2), the ground below the
    /// horizon included.
    fn radiance(&self, d: [f64; 3]) -> f64;
    /// The sun as a source, if the sky has one lit.
    fn sun(&self) -> Option<SkySun>;
}

impl SkyFunction for Gensky {
    fn radiance(&self, d: [f64; 3]) -> f64 {
        Gensky::radiance(self, d)
    }
    fn sun(&self) -> Option<SkySun> {
        self.sun.filter(|&r| r > 0.0).map(|r| SkySun {
            direction: self.sun_direction,
            radiance: r,
            diameter_deg: crate::gensky::SUN_DIAMETER,
        })
    }
}

impl SkyFunction for Gendaylit {
    fn radiance(&self, d: [f64; 3]) -> f64 {
        Gendaylit::radiance(self, d)
    }
    fn sun(&self) -> Option<SkySun> {
        self.sun.filter(|&r| r > 0.0).map(|r| SkySun {
            direction: self.sun_direction,
            radiance: r,
            diameter_deg: Gendaylit::sun_diameter(),
        })
    }
}

/// Cells per side of the grid each sky patch is averaged over.
pub const PATCH_CELLS: usize = 8;
/// Cells per side of the grid the ground is averaged over.
pub const GROUND_CELLS: usize = 96;

/// The mean of `f` over altitudes `[alt_lo, alt_hi]` and azimuths
/// `[azi_lo, azi_hi]`, on `k x k` cells of equal solid angle.
fn mean_over(
    f: &dyn SkyFunction,
    (alt_lo, alt_hi): (f64, f64),
    (azi_lo, azi_hi): (f64, f64),
    k: usize,
) -> f64 {
    let (s0, s1) = (alt_lo.sin(), alt_hi.sin());
    let mut sum = 0.0;
    for i in 0..k {
        let z = s0 + (s1 - s0) * (i as f64 + 0.5) / k as f64;
        let c = (1. - z * z).max(0.).sqrt();
        for j in 0..k {
            let a = azi_lo + (azi_hi - azi_lo) * (j as f64 + 0.5) / k as f64;
            sum += f.radiance([c * a.sin(), c * a.cos(), z]);
        }
    }
    sum / (k * k) as f64
}

/// The sky's mean radiance over each patch of `layout` (the ground first),
/// W/sr/m2, the sun left out.
pub fn patch_radiances(f: &dyn SkyFunction, layout: &ReinhartSky) -> Vec<f64> {
    use rayon::prelude::*;
    (0..layout.len())
        .into_par_iter()
        .map(|p| {
            let b = layout.bounds(p);
            let k = if p == 0 { GROUND_CELLS } else { PATCH_CELLS };
            mean_over(f, (b.alt_lo, b.alt_hi), (b.azi_lo, b.azi_hi), k)
        })
        .collect()
}

/// The sun's energy spread evenly (in radiance) over the patches of
/// `layout` whose centres lie within `half_angle` (radians) of it, or its
/// own patch when none does: a vector (the ground first) whose product
/// with a coefficient row is the sun's contribution, blurred by at most
/// that angle. Sums `L omega` to the sun's normal irradiance.
pub fn sun_spread(sun: &SkySun, layout: &ReinhartSky, half_angle: f64) -> Vec<f64> {
    let d = sun.direction;
    let cos_max = half_angle.cos();
    let mut near: Vec<usize> = (1..layout.len())
        .filter(|&p| {
            let c = layout.direction(p);
            c[0] * d[0] + c[1] * d[1] + c[2] * d[2] >= cos_max
        })
        .collect();
    if near.is_empty() {
        near.push(layout.patch_of(d));
    }
    let omega: f64 = near.iter().map(|&p| layout.solid_angle(p) as f64).sum();
    let mut v = vec![0.0; layout.len()];
    for p in near {
        v[p] = sun.normal_irradiance() / omega;
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gensky::{Brightness, CieSky, GenskyOptions, SunPlace};

    #[test]
    fn overcast_patches_integrate_to_seven_ninths_pi_lz_less_the_horizon_blend() {
        let o = GenskyOptions {
            zenith: Brightness::Radiance(10.0),
            ..GenskyOptions::new(
                CieSky::Overcast,
                SunPlace::Angles {
                    altitude: 40.0,
                    azimuth: 0.0,
                },
            )
        };
        let g = Gensky::new(&o).unwrap();
        let sky = ReinhartSky::new(6).unwrap();
        let v = patch_radiances(&g, &sky);
        // Horizontal irradiance: sum of L sin(alt) omega over the sky.
        let e: f64 = (1..sky.len())
            .map(|p| {
                let b = sky.bounds(p);
                // the exact cosine weight of the patch
                let w =
                    (b.azi_hi - b.azi_lo) * (b.alt_hi.sin().powi(2) - b.alt_lo.sin().powi(2)) / 2.;
                v[p] * w
            })
            .sum();
        let analytic = 7. / 9. * PI * 10.0;
        // gensky blends the sky into the ground near the horizon: 0.142% less.
        assert!((e / analytic - 0.99858).abs() < 2e-4, "{}", e / analytic);
    }
}
