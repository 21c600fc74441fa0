//! One hour's Perez all-weather sky as Radiance's `gendaylit` (6.0a,
//! gendaylit.c 2.21 with perezlum.cal 1.2) makes it from direct normal and
//! diffuse horizontal irradiance (`-W`, output `-O 0`: visible watts).
//!
//! This is not gendaymtx's Perez sky ([`crate::perez`]): gendaylit
//! normalises the relative luminance by a sum over 145 Tregenza patch
//! centres with the sun placed at azimuth 0, clamps epsilon to
//! `[1, 12.01)` and Delta to `[0.01, 0.6]`, takes the dew point from `-d`
//! (default 10.97 C), treats its coefficient table in `float`, computes the
//! ground from the zenith with gensky's normalisations, and prints an
//! "error sky" (all zero) for a sun below the horizon, a positive Perez
//! coefficient b, or irradiances it refuses. [`Gendaylit::new`] follows it
//! statement by statement and keeps each number as it prints them
//! (`%.3e`, `%lf`, `%f`), so the sky here is the one rtrace sees;
//! [`Gendaylit::radiance`] is perezlum.cal's `skybright` (the horizon
//! blended into the ground as skybright.cal does).

use std::f64::consts::PI;

use crate::error::SkyError;
use crate::gensky::{blend, c_exp, SunPlace};
use crate::solar::Site;

/// gendaylit's coefficient table (float, Perez 1993).
#[rustfmt::skip]
const COEFF_PEREZ: [f32; 160] = [
    1.3525,-0.2576,-0.2690,-1.4366,-0.7670,0.0007,1.2734,-0.1233,2.8000,0.6004,1.2375,1.000,1.8734,0.6297,
    0.9738,0.2809,0.0356,-0.1246,-0.5718,0.9938,-1.2219,-0.7730,1.4148,1.1016,-0.2054,0.0367,-3.9128,0.9156,
    6.9750,0.1774,6.4477,-0.1239,-1.5798,-0.5081,-1.7812,0.1080,0.2624,0.0672,-0.2190,-0.4285,-1.1000,-0.2515,
    0.8952,0.0156,0.2782,-0.1812,-4.5000,1.1766,24.7219,-13.0812,-37.7000,34.8438,-5.0000,1.5218,3.9229,
    -2.6204,-0.0156,0.1597,0.4199,-0.5562,-0.5484,-0.6654,-0.2672,0.7117,0.7234,-0.6219,-5.6812,2.6297,
    33.3389,-18.3000,-62.2500,52.0781,-3.5000,0.0016,1.1477,0.1062,0.4659,-0.3296,-0.0876,-0.0329,-0.6000,
    -0.3566,-2.5000,2.3250,0.2937,0.0496,-5.6812,1.8415,21.0000,-4.7656,-21.5906,7.2492,-3.5000,-0.1554,
    1.4062,0.3988,0.0032,0.0766,-0.0656,-0.1294,-1.0156,-0.3670,1.0078,1.4051,0.2875,-0.5328,-3.8500,3.3750,
    14.0000,-0.9999,-7.1406,7.5469,-3.4000,-0.1078,-1.0750,1.5702,-0.0672,0.4016,0.3017,-0.4844,-1.0000,
    0.0211,0.5025,-0.5119,-0.3000,0.1922,0.7023,-1.6317,19.0000,-5.0000,1.2438,-1.9094,-4.0000,0.0250,0.3844,
    0.2656,1.0468,-0.3788,-2.4517,1.4656,-1.0500,0.0289,0.4260,0.3590,-0.3250,0.1156,0.7781,0.0025,31.0625,
    -14.5000,-46.1148,55.3750,-7.2312,0.4050,13.3500,0.6234,1.5000,-0.6426,1.8564,0.5636,
];

/// The Tregenza bands of gendaylit's `defangle_theta` (zenith angle,
/// degrees) with their patch counts: phi steps 360 / count from 0.
const BANDS: [(f32, usize); 8] = [
    (84., 30),
    (72., 30),
    (60., 24),
    (48., 24),
    (36., 18),
    (24., 12),
    (12., 6),
    (0., 1),
];

const SOLAR_CONSTANT_E: f64 = 1367.0;
const SOLAR_CONSTANT_L: f64 = 127500.0;
const HALF_SUN_ANGLE: f64 = 0.2665;
const SKYCLEARINF: f64 = 1.0;
const SKYCLEARSUP: f64 = 12.01;
const SKYBRIGINF: f64 = 0.01;
const SKYBRIGSUP: f64 = 0.6;
/// Radiance's WHTEFFICACY.
const WHTEFFICACY: f64 = 179.0;
/// gendaylit's default dew point (C).
pub const DEFAULT_DEW_POINT: f64 = 10.97353115;

/// gendaylit's arguments for `-W` (direct normal and diffuse horizontal
/// irradiance, W/m2), output `-O 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GendaylitOptions {
    /// `-ang altitude azimuth` or `month day hour` (with `-y`).
    pub place: SunPlace,
    /// `-a`, `-o`, `-m`.
    pub site: Site,
    /// Direct normal irradiance, W/m2.
    pub direct_normal: f64,
    /// Diffuse horizontal irradiance, W/m2.
    pub diffuse_horizontal: f64,
    /// `-d` (dew point, C; outside -40..40 gendaylit uses its default).
    pub dew_point: f64,
    /// `-g` (0.2).
    pub ground_reflectance: f64,
    /// `-s`: no sun (the sun is a source by default).
    pub sun: bool,
    /// `-G` instead of `-W`: `direct_normal` holds the direct horizontal
    /// irradiance (divided by the sine of the altitude, as gendaylit does).
    pub direct_horizontal: bool,
}

/// A gendaylit sky, computed.
#[derive(Clone, Debug, PartialEq)]
pub struct Gendaylit {
    /// Solar altitude (radians; at most 87 degrees).
    pub altitude: f64,
    /// Solar azimuth (radians west of south).
    pub azimuth: f64,
    /// Local solar time, for a sky placed by time.
    pub solar_time: Option<f64>,
    /// Clearness epsilon and brightness Delta, after gendaylit's clamps.
    pub epsilon: f64,
    /// Brightness Delta.
    pub delta: f64,
    /// Precipitable water (cm) from the dew point.
    pub precipitable_water: f64,
    /// Unit vector toward the sun, as printed.
    pub sun_direction: [f64; 3],
    /// perezlum.cal's A1: the diffuse normalisation, as printed.
    pub diffuse_norm: f64,
    /// A2: the ground radiance, as printed.
    pub ground: f64,
    /// A3..A7: the Perez coefficients a..e, as printed (`%lf`).
    pub coefficients: [f64; 5],
    /// The sun's radiance, as printed, when the sun is a source (0 when
    /// gendaylit prints a dark sun).
    pub sun: Option<f64>,
    /// Diffuse horizontal and direct normal illuminance (lux) by Perez's
    /// luminous efficacies.
    pub diffuse_illuminance: f64,
    /// Direct normal illuminance, lux.
    pub direct_illuminance: f64,
    /// Why gendaylit printed an all-zero "error sky", if it did.
    pub error_sky: Option<String>,
    /// gendaylit's other warnings.
    pub warnings: Vec<String>,
}

fn printed_exp(v: f64) -> f64 {
    c_exp(v, 3).parse().expect("reads back")
}
fn printed_f(v: f64) -> f64 {
    format!("{v:.6}").parse().expect("reads back")
}

/// gendaylit's `get_numlin` (its argument a `float`).
fn numlin(epsilon: f64) -> usize {
    let e = epsilon as f32;
    let bounds = [1.065f32, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200];
    bounds.iter().position(|&b| e < b).unwrap_or(7)
}

/// gendaylit's `coeff_lum_perez`: the five coefficients.
fn coefficients(z: f64, epsilon: f64, delta: f64) -> [f64; 5] {
    let delta = if epsilon > 1.065 && epsilon < 2.8 && delta < 0.2 {
        0.2
    } else {
        delta
    };
    let n = numlin(epsilon);
    let x = |i: usize, j: usize| COEFF_PEREZ[20 * n + 4 * i + j] as f64;
    let lin = |i: usize| x(i, 0) + x(i, 1) * z + delta * (x(i, 2) + x(i, 3) * z);
    if n != 0 {
        [lin(0), lin(1), lin(2), lin(3), lin(4)]
    } else {
        [
            lin(0),
            lin(1),
            (delta * (x(2, 0) + x(2, 1) * z)).powf(x(2, 2)).exp() - x(2, 3),
            -(delta * (x(3, 0) + x(3, 1) * z)).exp() + x(3, 2) + delta * x(3, 3),
            lin(4),
        ]
    }
}

/// gendaylit's `calc_rel_lum_perez`.
fn rel_lum(dzeta: f64, gamma: f64, c: &[f64; 5]) -> f64 {
    (1.0 + c[0] * (c[1] / dzeta.cos()).exp())
        * (1.0 + c[2] * (c[3] * gamma).exp() + c[4] * gamma.cos() * gamma.cos())
}

// Perez's efficacy tables, as gendaylit has them: perez.rs's.
use crate::perez::{DIFFUSE_EFF, DIRECT_EFF};
const BOUNDS: [f64; 9] = [1.0, 1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200, 12.01];

/// The efficacy bin of epsilon as gendaylit's loops find it (the last bin
/// whose bounds hold it), `upper` the table's last bound.
fn category(epsilon: f64, upper: f64) -> Option<usize> {
    let mut found = None;
    for i in 0..8 {
        let hi = if i == 7 { upper } else { BOUNDS[i + 1] };
        if epsilon >= BOUNDS[i] && epsilon < hi {
            found = Some(i);
        }
    }
    found
}

impl Gendaylit {
    /// The sky gendaylit makes of `o`.
    pub fn new(o: &GendaylitOptions) -> Result<Gendaylit, SkyError> {
        for (name, v) in [
            ("direct normal irradiance", o.direct_normal),
            ("diffuse horizontal irradiance", o.diffuse_horizontal),
            ("dew point", o.dew_point),
            ("ground reflectance", o.ground_reflectance),
        ] {
            if !v.is_finite() {
                return Err(SkyError::option(format!(
                    "gendaylit {name}: not a finite number: {v}"
                )));
            }
        }
        let mut warnings = Vec::new();
        let td = if (-40.0..=40.0).contains(&o.dew_point) {
            o.dew_point
        } else {
            DEFAULT_DEW_POINT
        };
        let apw = (0.07 * td - 0.075).exp();
        let site = o.site;
        let (mut altitude, azimuth, solar_time, daynumber) = match o.place {
            SunPlace::Angles { .. } => {
                let (a, z, _) = crate::gensky::sun_at(&site, &o.place);
                (a, z, None, 0.0)
            }
            SunPlace::Time {
                month,
                day,
                hour,
                solar_time,
                ..
            } => {
                if !(1..=12).contains(&month) || !(1..=31).contains(&day) {
                    return Err(SkyError::option(format!(
                        "gendaylit: bad date {month}/{day}"
                    )));
                }
                if !(0.0..24.0).contains(&hour) {
                    return Err(SkyError::option(format!("gendaylit: bad hour {hour}")));
                }
                let (a, z, st) = crate::gensky::sun_at(&site, &o.place);
                let st = st.expect("placed by time");
                let _ = solar_time;
                let jd = crate::solar::jdate(month, day);
                // gendaylit's sunrise and sunset (its W in float).
                let w = (-(site.latitude.tan() * crate::solar::sdec(jd).tan())) as f32 as f64;
                let half = (PI / 2. - w.atan2((1. - w * w).sqrt())) * 180. / (PI * 15.);
                let (rise, set) = (12. - half, 12. + half);
                if st < rise || st > set {
                    return Ok(Gendaylit::error_sky(
                        a,
                        z,
                        Some(st),
                        apw,
                        format!("sun altitude below zero at time step {month} {day} {hour:.2}"),
                    ));
                }
                (a, z, Some(st), jd as f64)
            }
        };
        if altitude > 87. * PI / 180. {
            warnings.push("sun too close to zenith, reducing altitude to 87 degrees".into());
            altitude = 87. * PI / 180.;
        }
        let sundir = [
            -azimuth.sin() * altitude.cos(),
            -azimuth.cos() * altitude.cos(),
            altitude.sin(),
        ];
        let mut sunzenith = 90. - altitude * 180. / PI;
        let error = |why: String| {
            Ok(Gendaylit::error_sky(
                altitude, azimuth, solar_time, apw, why,
            ))
        };
        let mut direct = o.direct_normal;
        let mut diffuse = o.diffuse_horizontal;
        if o.direct_horizontal {
            if altitude <= 0.0 {
                warnings.push("sun altitude < 0, proceed with irradiance values of zero".into());
                direct = 0.0;
                diffuse = 0.0;
            } else {
                direct /= altitude.sin();
            }
        }
        // check_irradiances
        if direct < 0.0 {
            warnings.push("direct irradiance < 0. Using 0.0".into());
            direct = 0.0;
        }
        if diffuse < 0.0 {
            warnings.push("diffuse irradiance < 0. Using 0.0".into());
            diffuse = 0.0;
        }
        if direct + diffuse == 0.0 && altitude > 0.0 {
            return error("zero irradiance at sun altitude > 0".into());
        }
        if direct > SOLAR_CONSTANT_E {
            return error("direct irradiance exceeds solar constant".into());
        }
        let day_angle = 2. * PI * (daynumber - 1.) / 365.;
        let e0 = 1.00011
            + 0.034221 * day_angle.cos()
            + 0.00128 * day_angle.sin()
            + 0.000719 * (2. * day_angle).cos()
            + 0.000077 * (2. * day_angle).sin();
        if sunzenith > 90. {
            warnings.push("air mass has reached the maximal value".into());
            sunzenith = 90.;
        }
        let air_mass = 1.
            / ((sunzenith * PI / 180.).cos() + 0.15 * ((93.885 - sunzenith).ln() * -1.253).exp());
        let mut delta = diffuse * air_mass / (SOLAR_CONSTANT_E * e0);
        let z = sunzenith * PI / 180.;
        let z3 = 1.041 * z * z * z;
        let mut epsilon = ((diffuse + direct) / diffuse + z3) / (1. + z3);
        // check_parametrization
        let clamp = |eps: &mut f64, del: &mut f64| {
            if *eps < SKYCLEARINF || eps.is_nan() {
                *eps = SKYCLEARINF;
            }
            if *eps > SKYCLEARSUP {
                *eps = SKYCLEARSUP - 0.001;
            }
            if *del < SKYBRIGINF || del.is_nan() {
                *del = SKYBRIGINF;
            }
            if *del > SKYBRIGSUP {
                *del = SKYBRIGSUP;
            }
        };
        clamp(&mut epsilon, &mut delta);
        let Some(dc) = category(epsilon, 12.01) else {
            return error(format!("sky clearness (= {epsilon:.3}) too high"));
        };
        let d = DIFFUSE_EFF[dc];
        let diffuse_illuminance = diffuse
            * (d[0] + d[1] * apw + d[2] * (sunzenith * PI / 180.).cos() + d[3] * delta.ln());
        let t = DIRECT_EFF[category(epsilon, 12.1).unwrap_or(7)];
        let mut eff =
            t[0] + t[1] * apw + t[2] * (5.73 * sunzenith * PI / 180. - 5.).exp() + t[3] * delta;
        if eff < 0. {
            eff = 0.;
        }
        let mut direct_illuminance = direct * eff;
        let mut diffuse_illuminance = diffuse_illuminance;
        // check_illuminances
        if direct_illuminance < 0. {
            direct_illuminance = 0.;
        }
        if diffuse_illuminance < 0. {
            warnings.push("diffuse illuminance < 0. Using 0.0".into());
            diffuse_illuminance = 0.;
        }
        if direct_illuminance + diffuse_illuminance == 0. && altitude > 0. {
            return error("zero illuminance at sun altitude > 0".into());
        }
        if direct_illuminance > SOLAR_CONSTANT_L {
            return error("direct illuminance exceeds solar constant".into());
        }
        let c = coefficients(z, epsilon, delta);
        // The 145 patch centres, stored as float, summed with the sun at
        // azimuth 0.
        let mut sum = 0.0;
        for &(theta, count) in &BANDS {
            for j in 0..count {
                let phi = (j * 360 / count) as f32;
                let th = (theta as f64) * (PI / 180.);
                let ph = (phi as f64) * (PI / 180.);
                let cg = z.cos() * th.cos() + z.sin() * th.sin() * ph.cos();
                let gamma = if cg > 1. && cg < 1.1 { 0. } else { cg.acos() };
                let lv = rel_lum(th, gamma, &c) as f32;
                sum += lv as f64 * th.cos();
            }
        }
        let integ = sum * (2. * PI / 145.);
        let diffnorm = diffuse_illuminance / integ / WHTEFFICACY;
        let solarradiance = direct_illuminance
            / (2. * PI * (1. - (HALF_SUN_ANGLE * PI / 180.).cos()))
            / WHTEFFICACY;
        let zenithbr = rel_lum(0.0, z, &c) * diffnorm;
        let intermediate = epsilon > 1. && epsilon < 6.;
        let normfactor = if epsilon >= 6. || intermediate {
            let f2 = if intermediate {
                (2.739 + 0.9891 * (0.3119 + 2.6 * altitude).sin())
                    * (-(PI / 2.0 - altitude) * (0.4441 + 1.48 * altitude)).exp()
            } else {
                0.274
                    * (0.91
                        + 10.0 * (-3.0 * (PI / 2.0 - altitude)).exp()
                        + 0.45 * sundir[2] * sundir[2])
            };
            normsc(altitude, intermediate) / f2 / PI
        } else {
            0.777778
        };
        let mut groundbr = zenithbr * normfactor;
        let sun_lit = o.sun && epsilon > 1.;
        if sun_lit {
            groundbr += 6.8e-5 / PI * solarradiance * sundir[2];
        }
        groundbr *= o.ground_reflectance;
        if c[1] > 0. {
            return error(format!("positive Perez parameter B (= {:.6})", c[1]));
        }
        Ok(Gendaylit {
            altitude,
            azimuth,
            solar_time,
            epsilon,
            delta,
            precipitable_water: apw,
            sun_direction: sundir.map(printed_f),
            diffuse_norm: printed_exp(diffnorm),
            ground: printed_exp(groundbr),
            coefficients: c.map(printed_f),
            sun: o.sun.then(|| {
                if sun_lit {
                    printed_exp(solarradiance)
                } else {
                    0.0
                }
            }),
            diffuse_illuminance,
            direct_illuminance,
            error_sky: None,
            warnings,
        })
    }

    fn error_sky(altitude: f64, azimuth: f64, st: Option<f64>, apw: f64, why: String) -> Gendaylit {
        let sundir = [
            -azimuth.sin() * altitude.cos(),
            -azimuth.cos() * altitude.cos(),
            altitude.sin(),
        ];
        Gendaylit {
            altitude,
            azimuth,
            solar_time: st,
            epsilon: 0.0,
            delta: 0.0,
            precipitable_water: apw,
            sun_direction: sundir.map(printed_f),
            diffuse_norm: 0.0,
            ground: 0.0,
            coefficients: [0.0; 5],
            sun: None,
            diffuse_illuminance: 0.0,
            direct_illuminance: 0.0,
            error_sky: Some(why),
            warnings: Vec::new(),
        }
    }

    /// What gendaylit prints after its command line.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let st = self.solar_time.unwrap_or(0.0);
        s.push_str(&format!("# Local solar time: {st:.2}\n"));
        s.push_str(&format!(
            "# Solar altitude and azimuth: {:.1} {:.1}\n",
            self.altitude.to_degrees(),
            self.azimuth.to_degrees()
        ));
        let [dx, dy, dz] = self.sun_direction;
        if self.error_sky.is_some() {
            s.push_str(&format!(
                "\nvoid brightfunc skyfunc\n2 skybright perezlum.cal\n0\n10 0.00 0.00  0.000 0.000 0.000 0.000 0.000  {dx:.6} {dy:.6} {dz:.6} \n"
            ));
            return s;
        }
        s.push_str(&format!(
            "# epsilon, delta, atmospheric precipitable water content : {:.4} {:.4} {:.4} \n",
            self.epsilon, self.delta, self.precipitable_water
        ));
        if let Some(sun) = self.sun {
            let v = if self.epsilon > 1. {
                let v = c_exp(sun, 3);
                format!("{v} {v} {v}")
            } else {
                "0.0 0.0 0.0".into()
            };
            s.push_str(&format!(
                "\nvoid light solar\n0\n0\n3 {v}\n\nsolar source sun\n0\n0\n4 {dx:.6} {dy:.6} {dz:.6} {:.6}\n",
                2. * HALF_SUN_ANGLE
            ));
        }
        let c = self.coefficients;
        s.push_str(&format!(
            "\nvoid brightfunc skyfunc\n2 skybright perezlum.cal\n0\n10 {} {} {:.6} {:.6} {:.6} {:.6} {:.6} {dx:.6} {dy:.6} {dz:.6} \n",
            c_exp(self.diffuse_norm, 3),
            c_exp(self.ground, 3),
            c[0],
            c[1],
            c[2],
            c[3],
            c[4]
        ));
        s
    }

    /// perezlum.cal's `skybright` toward unit vector `d` (W/sr/m2).
    pub fn radiance(&self, d: [f64; 3]) -> f64 {
        let [a8, a9, a10] = self.sun_direction;
        let c = self.coefficients;
        let cosgamma = d[0] * a8 + d[1] * a9 + d[2] * a10;
        let gamma = cosgamma.clamp(-1.0, 1.0).acos();
        let dz = d[2];
        let zt = if dz - 0.01 > 0.0 { dz } else { 0.01 };
        let sky = self.diffuse_norm
            * (1. + c[0] * (c[1] / zt).exp())
            * (1. + c[2] * (c[3] * gamma).exp() + c[4] * cosgamma * cosgamma);
        blend(dz, sky, self.ground)
    }

    /// The sun's source diameter (degrees).
    pub fn sun_diameter() -> f64 {
        2. * HALF_SUN_ANGLE
    }
}

/// gensky's and gendaylit's `normsc`.
fn normsc(altitude: f64, intermediate: bool) -> f64 {
    const NFC: [[f64; 5]; 2] = [
        [2.766521, 0.547665, -0.369832, 0.009237, 0.059229],
        [3.5556, -2.7152, -1.3081, 1.0660, 0.60227],
    ];
    let nf = &NFC[intermediate as usize];
    let x = (altitude - PI / 4.0) / (PI / 4.0);
    let mut nsc = nf[4];
    for i in (0..4).rev() {
        nsc = nsc * x + nf[i];
    }
    nsc
}
