//! Reinhart MF:n sky subdivision (Tregenza when n = 1): the patch layout
//! every part of daylight shares.
//!
//! Conventions (docs/conventions.md, "Sky patches"): index 0 is the
//! ground (solid angle 2 pi, the whole lower hemisphere); then the sky
//! patches band by band from the horizon up, each band starting at azimuth
//! 0 (north, +Y) and turning east (+X); the last index is the zenith cap.
//! With `alpha = (pi/2) / (7 n + 0.5)`, band `i` (0-based, `7 n` bands) spans
//! altitudes `[alpha i, alpha (i+1)]` and holds `n * [30,30,24,24,18,12,6][i / n]` patches; patch `j`
//! is centred at azimuth `2 pi j / count` and spans half a patch width to
//! either side. The zenith cap covers altitudes above `7 n alpha`.
//!
//! Centres, azimuths and solid angles are stored as `f32`, as gendaymtx
//! stores them, because the sky values are computed from those rounded
//! numbers; matching gendaymtx to its printed digits depends on it.

use std::f64::consts::PI;

use crate::error::SkyError;

const TNAZ: [usize; 7] = [30, 30, 24, 24, 18, 12, 6];

/// The bounds of one patch in altitude and azimuth (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatchBounds {
    /// Lowest altitude.
    pub alt_lo: f64,
    /// Highest altitude.
    pub alt_hi: f64,
    /// Azimuth where the patch starts (east of north; may be negative for
    /// the first patch of a band, which straddles north).
    pub azi_lo: f64,
    /// Azimuth where the patch ends.
    pub azi_hi: f64,
}

/// The Reinhart MF:n subdivision of the sky, with the ground as patch 0.
#[derive(Clone, Debug)]
pub struct ReinhartSky {
    n: usize,
    alpha: f64,
    alt: Vec<f32>,
    azi: Vec<f32>,
    dom: Vec<f32>,
    /// First patch index of each band (plus one past the last band).
    band_start: Vec<usize>,
}

impl ReinhartSky {
    /// The MF:`n` layout; `n` must be at least 1.
    pub fn new(n: usize) -> Result<Self, SkyError> {
        if n == 0 || n > 100 {
            return Err(SkyError::option(format!(
                "Reinhart subdivision must be 1..=100, got {n}"
            )));
        }
        let alpha = (PI / 2.) / ((7 * n) as f64 + 0.5);
        let total = 144 * n * n + 2;
        let mut alt = Vec::with_capacity(total);
        let mut azi = Vec::with_capacity(total);
        let mut dom = Vec::with_capacity(total);
        let mut band_start = Vec::with_capacity(7 * n + 2);
        alt.push((-PI / 2.) as f32);
        azi.push(0.);
        dom.push((2. * PI) as f32);
        for i in 0..7 * n {
            band_start.push(alt.len());
            let ralt = (alpha * (i as f64 + 0.5)) as f32;
            let count = TNAZ[i / n] * n;
            let d = (2. * PI * ((alpha * (i + 1) as f64).sin() - (alpha * i as f64).sin())
                / count as f64) as f32;
            for j in 0..count {
                alt.push(ralt);
                azi.push((2. * PI * j as f64 / count as f64) as f32);
                dom.push(d);
            }
        }
        band_start.push(alt.len());
        alt.push((PI / 2.) as f32);
        azi.push(0.);
        dom.push((2. * PI * (1. - (alpha * 0.5).cos())) as f32);
        band_start.push(alt.len());
        debug_assert_eq!(alt.len(), total);
        Ok(ReinhartSky {
            n,
            alpha,
            alt,
            azi,
            dom,
            band_start,
        })
    }

    /// The subdivision `n`.
    pub fn subdivision(&self) -> usize {
        self.n
    }

    /// Number of rows of a sky matrix: sky patches plus the ground
    /// (146, 578, 2306, 5186 for n = 1, 2, 4, 6).
    pub fn len(&self) -> usize {
        self.alt.len()
    }

    /// Always false: there is at least the ground and the zenith.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Band height `alpha` in radians.
    pub fn band_height(&self) -> f64 {
        self.alpha
    }

    /// Number of altitude bands above the horizon, the zenith cap included.
    pub fn band_count(&self) -> usize {
        7 * self.n + 1
    }

    /// Index range of the patches of band `b` (0 = lowest; the last is the zenith).
    pub fn band(&self, b: usize) -> std::ops::Range<usize> {
        self.band_start[b]..self.band_start[b + 1]
    }

    /// Altitude of patch `p`'s centre (radians, as gendaymtx's `f32`); the
    /// ground reports `-pi/2`.
    pub fn altitude(&self, p: usize) -> f32 {
        self.alt[p]
    }

    /// Azimuth of patch `p`'s centre (radians east of north, `f32`).
    pub fn azimuth(&self, p: usize) -> f32 {
        self.azi[p]
    }

    /// Solid angle of patch `p` in steradians (`f32`; the ground is 2 pi).
    pub fn solid_angle(&self, p: usize) -> f32 {
        self.dom[p]
    }

    /// All centre altitudes.
    pub fn altitudes(&self) -> &[f32] {
        &self.alt
    }

    /// All centre azimuths.
    pub fn azimuths(&self) -> &[f32] {
        &self.azi
    }

    /// All solid angles.
    pub fn solid_angles(&self) -> &[f32] {
        &self.dom
    }

    /// Unit vector to patch `p`'s centre (+X east, +Y north, +Z up).
    pub fn direction(&self, p: usize) -> [f64; 3] {
        let (a, z) = (self.alt[p] as f64, self.azi[p] as f64);
        [a.cos() * z.sin(), a.cos() * z.cos(), a.sin()]
    }

    /// The bounds of patch `p` (the ground spans altitudes `[-pi/2, 0]`).
    pub fn bounds(&self, p: usize) -> PatchBounds {
        if p == 0 {
            return PatchBounds {
                alt_lo: -PI / 2.,
                alt_hi: 0.,
                azi_lo: 0.,
                azi_hi: 2. * PI,
            };
        }
        let b = self.band_start.partition_point(|&s| s <= p) - 1;
        if b == 7 * self.n {
            return PatchBounds {
                alt_lo: self.alpha * b as f64,
                alt_hi: PI / 2.,
                azi_lo: 0.,
                azi_hi: 2. * PI,
            };
        }
        let count = self.band_start[b + 1] - self.band_start[b];
        let j = (p - self.band_start[b]) as f64;
        let w = 2. * PI / count as f64;
        PatchBounds {
            alt_lo: self.alpha * b as f64,
            alt_hi: self.alpha * (b + 1) as f64,
            azi_lo: (j - 0.5) * w,
            azi_hi: (j + 0.5) * w,
        }
    }

    /// The patch that direction `d` (need not be normalised) falls in:
    /// 0 for `d.z < 0` (the ground), as Radiance's `reinhartb.cal` bins rays.
    /// A zero vector maps to the ground.
    pub fn patch_of(&self, d: [f64; 3]) -> usize {
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if len.is_nan() || len <= 0. || d[2] < 0. {
            return 0;
        }
        let alt = (d[2] / len).clamp(-1., 1.).asin();
        let b = (alt / self.alpha).floor() as usize;
        if b >= 7 * self.n {
            return self.len() - 1;
        }
        let count = self.band_start[b + 1] - self.band_start[b];
        let mut az = d[0].atan2(d[1]);
        if az < 0. {
            az += 2. * PI;
        }
        let j = ((az * count as f64 / (2. * PI)) + 0.5).floor() as usize % count;
        self.band_start[b] + j
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_design() {
        for (n, rows) in [(1, 146), (2, 578), (4, 2306), (6, 5186)] {
            assert_eq!(ReinhartSky::new(n).unwrap().len(), rows);
        }
        assert!(ReinhartSky::new(0).is_err());
    }

    #[test]
    fn sky_solid_angles_sum_to_hemisphere() {
        for n in 1..=6 {
            let s = ReinhartSky::new(n).unwrap();
            let total: f64 = (1..s.len()).map(|p| s.solid_angle(p) as f64).sum();
            assert!((total - 2. * PI).abs() < 1e-4, "n={n} {total}");
        }
    }

    #[test]
    fn centres_fall_in_their_own_patch() {
        for n in [1, 2, 3, 6] {
            let s = ReinhartSky::new(n).unwrap();
            for p in 0..s.len() {
                let d = if p == 0 {
                    [0., 0., -1.]
                } else {
                    s.direction(p)
                };
                assert_eq!(s.patch_of(d), p, "n={n} p={p}");
            }
        }
    }

    #[test]
    fn bounds_contain_centres_and_lookup_respects_them() {
        let s = ReinhartSky::new(2).unwrap();
        for p in 1..s.len() {
            let b = s.bounds(p);
            let (a, z) = (s.altitude(p) as f64, s.azimuth(p) as f64);
            assert!(b.alt_lo <= a && a <= b.alt_hi + 1e-6);
            let z = if z > b.azi_hi { z - 2. * PI } else { z };
            assert!(b.azi_lo <= z && z <= b.azi_hi, "p={p}");
            // a point just inside each corner maps back to p
            for (fa, fz) in [(0.01, 0.01), (0.99, 0.99), (0.01, 0.99), (0.99, 0.01)] {
                let alt = b.alt_lo + fa * (b.alt_hi - b.alt_lo);
                let azi = b.azi_lo + fz * (b.azi_hi - b.azi_lo);
                let d = [alt.cos() * azi.sin(), alt.cos() * azi.cos(), alt.sin()];
                assert_eq!(s.patch_of(d), p, "p={p} fa={fa} fz={fz}");
            }
        }
    }

    #[test]
    fn degenerate_directions() {
        let s = ReinhartSky::new(1).unwrap();
        assert_eq!(s.patch_of([0., 0., 0.]), 0);
        assert_eq!(s.patch_of([f64::NAN, 0., 1.]), 0);
        assert_eq!(s.patch_of([0., 0., 1.]), 145);
        assert_eq!(s.patch_of([0., 1., 0.]), 1); // horizon, due north
        assert_eq!(s.patch_of([1., 0., 1e-9]), 1 + 30 / 4); // due east
        assert_eq!(s.patch_of([0., 0., -1e-12]), 0);
    }
}
