//! The Perez all-weather sky (Perez, Seals and Michalsky 1993) with the
//! luminous efficacy model of Perez et al. 1990, as gendaymtx computes it.
//!
//! Every clamp of gendaymtx is kept (docs/conventions.md, "Sky matrices
//! (gendaymtx)"): sun zenith in `[3, 90]` degrees, clearness epsilon in
//! `[1, 11.9]`, brightness Delta in `[0.01, 0.6]` and at least 0.2 when
//! `1.065 < epsilon < 2.8`, Kasten's air mass, the eccentricity from the
//! day angle, a negative direct luminous efficacy floored at 0. The
//! functions take and return `f64`; the sky matrix code decides where
//! gendaymtx rounds to `f32`.

use std::f64::consts::PI;

/// Solar constant, W/m2.
pub const SOLAR_CONSTANT: f64 = 1367.0;

/// Radiance's luminous efficacy of white light (lm/W).
pub const WHITE_EFFICACY: f64 = 179.0;

/// Perez 1993 Table 1: for each clearness bin, a..e each as x0 + x1 Z + Delta (x2 + x3 Z).
const PEREZ: [[f64; 20]; 8] = [
    [
        1.3525, -0.2576, -0.2690, -1.4366, -0.7670, 0.0007, 1.2734, -0.1233, 2.8000, 0.6004,
        1.2375, 1.0000, 1.8734, 0.6297, 0.9738, 0.2809, 0.0356, -0.1246, -0.5718, 0.9938,
    ],
    [
        -1.2219, -0.7730, 1.4148, 1.1016, -0.2054, 0.0367, -3.9128, 0.9156, 6.9750, 0.1774, 6.4477,
        -0.1239, -1.5798, -0.5081, -1.7812, 0.1080, 0.2624, 0.0672, -0.2190, -0.4285,
    ],
    [
        -1.1000, -0.2515, 0.8952, 0.0156, 0.2782, -0.1812, -4.5000, 1.1766, 24.7219, -13.0812,
        -37.7000, 34.8438, -5.0000, 1.5218, 3.9229, -2.6204, -0.0156, 0.1597, 0.4199, -0.5562,
    ],
    [
        -0.5484, -0.6654, -0.2672, 0.7117, 0.7234, -0.6219, -5.6812, 2.6297, 33.3389, -18.3000,
        -62.2500, 52.0781, -3.5000, 0.0016, 1.1477, 0.1062, 0.4659, -0.3296, -0.0876, -0.0329,
    ],
    [
        -0.6000, -0.3566, -2.5000, 2.3250, 0.2937, 0.0496, -5.6812, 1.8415, 21.0000, -4.7656,
        -21.5906, 7.2492, -3.5000, -0.1554, 1.4062, 0.3988, 0.0032, 0.0766, -0.0656, -0.1294,
    ],
    [
        -1.0156, -0.3670, 1.0078, 1.4051, 0.2875, -0.5328, -3.8500, 3.3750, 14.0000, -0.9999,
        -7.1406, 7.5469, -3.4000, -0.1078, -1.0750, 1.5702, -0.0672, 0.4016, 0.3017, -0.4844,
    ],
    [
        -1.0000, 0.0211, 0.5025, -0.5119, -0.3000, 0.1922, 0.7023, -1.6317, 19.0000, -5.0000,
        1.2438, -1.9094, -4.0000, 0.0250, 0.3844, 0.2656, 1.0468, -0.3788, -2.4517, 1.4656,
    ],
    [
        -1.0500, 0.0289, 0.4260, 0.3590, -0.3250, 0.1156, 0.7781, 0.0025, 31.0625, -14.5000,
        -46.1148, 55.3750, -7.2312, 0.4050, 13.3500, 0.6234, 1.5000, -0.6426, 1.8564, 0.5636,
    ],
];

/// Upper bounds of the 8 clearness bins (lower bound of bin 0 is 1).
const CLEARNESS_UPPER: [f64; 8] = [1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200, 12.01];
const CLEARNESS_LOWER: [f64; 8] = [1.000, 1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200];

/// Perez 1990 Table 4: diffuse luminous efficacy a, b, c, d per bin
/// (gendaylit's tables too).
pub(crate) const DIFFUSE_EFF: [[f64; 4]; 8] = [
    [97.24, -0.46, 12.00, -8.91],
    [107.22, 1.15, 0.59, -3.95],
    [104.97, 2.96, -5.53, -8.77],
    [102.39, 5.59, -13.95, -13.90],
    [100.71, 5.94, -22.75, -23.74],
    [106.42, 3.83, -36.15, -28.83],
    [141.88, 1.90, -53.24, -14.03],
    [152.23, 0.35, -45.27, -7.98],
];

/// Perez 1990 Table 4: direct luminous efficacy a, b, c, d per bin.
pub(crate) const DIRECT_EFF: [[f64; 4]; 8] = [
    [57.20, -4.55, -2.98, 117.12],
    [98.99, -3.46, -1.21, 12.38],
    [109.83, -4.90, -1.71, -8.81],
    [110.34, -5.84, -1.99, -4.56],
    [106.36, -3.97, -1.75, -6.16],
    [107.19, -1.25, -1.51, -26.73],
    [105.75, 0.77, -1.26, -34.44],
    [101.18, 1.58, -1.10, -8.29],
];

/// Earth orbit eccentricity correction for day of year `jd` (Sen 2008).
pub fn eccentricity(jd: i32) -> f64 {
    let da = (jd as f64 - 1.0) * (2.0 * PI / 365.0);
    1.00011
        + 0.034221 * da.cos()
        + 0.00128 * da.sin()
        + 0.000719 * (2.0 * da).cos()
        + 0.000077 * (2.0 * da).sin()
}

/// Kasten's relative air mass for sun zenith `sz` (radians).
pub fn air_mass(sz: f64) -> f64 {
    1.0 / (sz.cos() + 0.15 * (93.885 - sz * (180. / PI)).powf(-1.253))
}

/// Precipitable water (cm) from the dew point (C), Perez 1990 eqn 3.
pub fn precipitable_water(dew_point: f64) -> f64 {
    (0.07 * dew_point - 0.075).exp()
}

/// Sun zenith as the model uses it: 90 degrees at or below the horizon,
/// 3 degrees at or above 87 degrees altitude.
pub fn model_zenith(altitude: f64) -> f64 {
    if altitude <= 0.0 {
        90.0 * (PI / 180.)
    } else if altitude >= 87.0 * (PI / 180.) {
        3.0 * (PI / 180.)
    } else {
        90.0 * (PI / 180.) - altitude
    }
}

/// The sky condition of one time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyCondition {
    /// Model sun zenith (radians, clamped).
    pub zenith: f64,
    /// Clearness epsilon, clamped to `[1, 11.9]`.
    pub clearness: f64,
    /// Brightness Delta, clamped to `[0.01, 0.6]`.
    pub brightness: f64,
    /// Clearness bin 0..=7.
    pub bin: usize,
    /// Diffuse horizontal illuminance, lux (or W/m2 x 179 for solar output).
    pub diffuse_illuminance: f64,
    /// Direct normal illuminance, lux (or W/m2 x 179).
    pub direct_illuminance: f64,
}

/// Clearness bin of epsilon.
pub fn clearness_bin(eps: f64) -> usize {
    (0..8)
        .find(|&i| eps >= CLEARNESS_LOWER[i] && eps < CLEARNESS_UPPER[i])
        .unwrap_or(8)
        .min(7)
}

/// The sky condition from direct normal and diffuse horizontal irradiance
/// (W/m2), as gendaymtx's `ComputeSky` up to the patch luminances.
/// `solar` replaces the luminous efficacies by Radiance's 179 lm/W (`-O1`).
pub fn condition(
    altitude: f64,
    jd: i32,
    dew_point: f64,
    dir_irrad: f64,
    diff_irrad: f64,
    solar: bool,
) -> SkyCondition {
    let apwc = precipitable_water(dew_point);
    let sz = model_zenith(altitude);
    let mut brightness = diff_irrad * air_mass(sz) / (SOLAR_CONSTANT * eccentricity(jd));
    let z3 = sz * sz * sz;
    let mut clearness = ((diff_irrad + dir_irrad) / diff_irrad + 1.041 * z3) / (1.0 + 1.041 * z3);
    if clearness > 11.9 {
        clearness = 11.9;
    } else if clearness < 1.0 || clearness.is_nan() {
        clearness = 1.0;
    }
    if brightness < 0.01 || brightness.is_nan() {
        brightness = 0.01;
    } else if brightness > 0.6 {
        brightness = 0.6;
    }
    let bin = clearness_bin(clearness);
    let d = &DIFFUSE_EFF[bin];
    let mut diffuse_illuminance =
        diff_irrad * (d[0] + d[1] * apwc + d[2] * sz.cos() + d[3] * brightness.ln());
    let t = &DIRECT_EFF[bin];
    let ratio = t[0] + t[1] * apwc + t[2] * (5.73 * sz - 5.0).exp() + t[3] * brightness;
    let mut direct_illuminance = dir_irrad * if ratio > 0.0 { ratio } else { 0.0 };
    if solar {
        diffuse_illuminance = diff_irrad * WHITE_EFFICACY;
        direct_illuminance = dir_irrad * WHITE_EFFICACY;
    }
    SkyCondition {
        zenith: sz,
        clearness,
        brightness,
        bin,
        diffuse_illuminance,
        direct_illuminance,
    }
}

/// The five Perez parameters a..e for a condition.
pub fn parameters(c: &SkyCondition) -> [f64; 5] {
    let (sz, eps, mut delta) = (c.zenith, c.clearness, c.brightness);
    if eps > 1.065 && eps < 2.8 && delta < 0.2 {
        delta = 0.2;
    }
    let x = &PEREZ[c.bin];
    let p = |i: usize| x[4 * i] + x[4 * i + 1] * sz + delta * (x[4 * i + 2] + x[4 * i + 3] * sz);
    if c.bin != 0 {
        [p(0), p(1), p(2), p(3), p(4)]
    } else {
        [
            p(0),
            p(1),
            (delta * (x[8] + x[9] * sz)).powf(x[10]).exp() - x[11],
            -(delta * (x[12] + x[13] * sz)).exp() + x[14] + delta * x[15],
            p(4),
        ]
    }
}

/// Relative luminance of a sky point at angle `gamma` from the sun and
/// zenith angle `zeta` (Perez 1993 eqn 1).
#[inline]
pub fn relative_luminance(p: &[f64; 5], gamma: f64, zeta: f64) -> f64 {
    (1.0 + p[0] * (p[1] / zeta.cos()).exp())
        * (1.0 + p[2] * (p[3] * gamma).exp() + p[4] * gamma.cos() * gamma.cos())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_cover_the_clamped_range() {
        assert_eq!(clearness_bin(1.0), 0);
        assert_eq!(clearness_bin(1.065), 1);
        assert_eq!(clearness_bin(6.2), 7);
        assert_eq!(clearness_bin(11.9), 7);
    }

    #[test]
    fn zero_diffuse_with_direct_stays_finite() {
        let c = condition(0.5, 100, 11.0, 500.0, 0.0, false);
        assert_eq!(c.clearness, 11.9);
        assert_eq!(c.brightness, 0.01);
        assert!(c.direct_illuminance.is_finite() && c.direct_illuminance > 0.);
        assert_eq!(c.diffuse_illuminance, 0.);
        let p = parameters(&c);
        assert!(p.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn overcast_sky_is_brighter_at_zenith() {
        let c = condition(0.6, 100, 11.0, 0.0, 100.0, false);
        assert_eq!(c.bin, 0);
        let p = parameters(&c);
        let z = relative_luminance(&p, PI / 2. - 0.6, 0.01);
        let h = relative_luminance(&p, 2.0, 1.5);
        assert!(z > h, "{z} {h}");
    }
}
