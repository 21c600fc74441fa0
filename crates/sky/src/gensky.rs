//! The CIE standard skies of Radiance's `gensky` (6.0a, gensky.c 2.31 and
//! skybright.cal 2.7): clear (`+s`, `-s`), overcast (`-c`), uniform (`-u`)
//! and intermediate (`+i`, `-i`), with gensky's defaults and its zenith
//! and sun brightness options (`-b`, `-B`, `-r`, `-R`, `-t`, `-g`).
//!
//! [`Gensky::new`] computes what gensky computes (the sun's direction, the
//! zenith and ground brightness, the clear sky's normalisation F2, the
//! solar radiance) and keeps each number as gensky prints it (`%.3e`, the
//! direction `%f`), so that the sky evaluated here is the one rtrace sees
//! from gensky's output; [`Gensky::text`] is that output, line for line.
//! [`Gensky::radiance`] is skybright.cal's `skybr` in any direction,
//! the ground included: every direction is a weighted mean of the sky
//! formula and the ground brightness, with weights `(Dz + 1.01)^10` and
//! `(Dz + 1.01)^-10`, so the sky fades into the ground over about 15
//! degrees either side of the horizon (at the horizon itself 55% sky).
//! Radiance scenes apply it to the sky and the ground glows alike
//! (`skyfunc glow skyglow ...`, `skyfunc glow groundglow ...`).
//!
//! Units are Radiance's: radiance in W/sr/m2 of "visible" watts, 179 lm/W
//! (gensky converts its lux and cd/m2 formulas with 203 lm/W for the sky,
//! SKYEFFICACY, and 208 lm/W for the sun, SUNEFFICACY, as its source does).

use std::f64::consts::PI;

use crate::error::SkyError;
use crate::solar::Site;

/// Radiance's SKYEFFICACY (color.h: D65EFFICACY, 203 lm/W).
pub const SKY_EFFICACY: f64 = 203.0;
/// Radiance's SUNEFFICACY (color.h: 208 lm/W).
pub const SUN_EFFICACY: f64 = 208.0;
/// gensky's overcast normalisation: the horizontal irradiance of the CIE
/// overcast sky is `0.777778 pi Lz` (7/9, printed to six digits).
pub const OVERCAST_NORM: f64 = 0.777778;

/// Which CIE sky.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CieSky {
    /// CIE clear sky (`+s` with the sun, `-s` without).
    Clear,
    /// CIE overcast sky (`-c`).
    Overcast,
    /// Uniform cloudy sky (`-u`).
    Uniform,
    /// CIE intermediate sky (`+i` with the sun, `-i` without).
    Intermediate,
}

impl CieSky {
    /// gensky's sky type number (skybright.cal's A1).
    pub fn number(self) -> i32 {
        match self {
            CieSky::Clear => 1,
            CieSky::Overcast => 2,
            CieSky::Uniform => 3,
            CieSky::Intermediate => 4,
        }
    }

    fn overcast(self) -> bool {
        matches!(self, CieSky::Overcast | CieSky::Uniform)
    }
}

/// Where the sun is: gensky's `-ang altitude azimuth`, or `month day hour`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SunPlace {
    /// Solar altitude and azimuth in degrees; the azimuth as gensky takes
    /// it, from south turning west (90 = west).
    Angles {
        /// Degrees above the horizon.
        altitude: f64,
        /// Degrees west of south.
        azimuth: f64,
    },
    /// A date and hour at the site.
    Time {
        /// 1..=12.
        month: u32,
        /// 1..=31.
        day: u32,
        /// Hours, local standard time (or solar time with `solar_time`).
        hour: f64,
        /// gensky's `+hour`: the hour is solar time.
        solar_time: bool,
        /// gensky's `-y`: the year, for the Michalsky solar position.
        year: Option<i32>,
    },
}

/// A brightness given by the user: gensky's lower-case option (a
/// radiance) or its upper-case one (an irradiance), or neither.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Brightness {
    /// gensky's own formula.
    #[default]
    Default,
    /// `-b` (zenith radiance, W/sr/m2) or `-r` (solar radiance).
    Radiance(f64),
    /// `-B` (horizontal diffuse irradiance, W/m2) or `-R` (horizontal
    /// direct irradiance, W/m2).
    Irradiance(f64),
}

/// gensky's arguments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenskyOptions {
    /// The sky type.
    pub sky: CieSky,
    /// The sun as a source (`+s`, `+i`); ignored by the overcast skies.
    pub sun: bool,
    /// Where the sun is.
    pub place: SunPlace,
    /// `-a`, `-o`, `-m` (gensky's default: 0.66 rad north, 2.13 rad west,
    /// 120 degrees west).
    pub site: Site,
    /// `-b` / `-B`.
    pub zenith: Brightness,
    /// `-r` / `-R`.
    pub solar: Brightness,
    /// `-t` (2.45).
    pub turbidity: f64,
    /// `-g` (0.2).
    pub ground_reflectance: f64,
}

impl GenskyOptions {
    /// gensky's defaults (`gensky -defaults`) for a sky at `place`.
    pub fn new(sky: CieSky, place: SunPlace) -> GenskyOptions {
        GenskyOptions {
            sky,
            sun: true,
            place,
            site: Site {
                latitude: 0.66,
                longitude_west: 2.13,
                meridian_west: 120.0 * (PI / 180.0),
            },
            zenith: Brightness::Default,
            solar: Brightness::Default,
            turbidity: 2.45,
            ground_reflectance: 0.2,
        }
    }
}

/// A gensky sky, computed.
#[derive(Clone, Debug, PartialEq)]
pub struct Gensky {
    /// The sky type.
    pub sky: CieSky,
    /// Solar altitude (radians; at most 87 degrees for the clear and
    /// intermediate skies, as gensky reduces it).
    pub altitude: f64,
    /// Solar azimuth (radians west of south), as gensky reports it.
    pub azimuth: f64,
    /// Local solar time, hours, when the sun was placed by a time.
    pub solar_time: Option<f64>,
    /// Unit vector toward the sun, as printed (`%f`).
    pub sun_direction: [f64; 3],
    /// Zenith radiance (W/sr/m2), as printed.
    pub zenith: f64,
    /// Ground radiance (W/sr/m2), as printed.
    pub ground: f64,
    /// The clear and intermediate skies' normalisation F2, as printed (0
    /// for the overcast skies).
    pub f2: f64,
    /// The sun's radiance (W/sr/m2), as printed, when the sun is a source.
    pub sun: Option<f64>,
    /// The ground ambient level gensky prints: the sky's horizontal
    /// irradiance over pi (before the sun and `-g`), unrounded.
    pub ground_ambient: f64,
    /// gensky's warnings (the sun too close to the zenith, a year outside
    /// 1950-2050, a meridian far from the longitude).
    pub warnings: Vec<String>,
}

/// The source diameter gensky gives its sun, degrees.
pub const SUN_DIAMETER: f64 = 0.5;

/// A number as C's `%.{digits}e` writes it (`7.177e+06`).
pub fn c_exp(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$e}");
    let (m, e) = s.split_once('e').expect("exponent form");
    let e: i32 = e.parse().expect("exponent");
    format!("{m}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}

/// `v` as C's `%.{digits}e` prints it, read back.
fn printed_exp(v: f64, digits: usize) -> f64 {
    c_exp(v, digits)
        .parse()
        .expect("a printed number reads back")
}

/// `v` as C's `%f` prints it, read back.
fn printed_f(v: f64) -> f64 {
    format!("{v:.6}")
        .parse()
        .expect("a printed number reads back")
}

/// Radiance's `mjdate` (sun.c): days from noon UT on 2000-01-01.
fn mjdate(site: &Site, year: i32, month: u32, day: u32, hour: f64) -> f64 {
    let mut jd = crate::solar::jdate(month, day);
    jd += ((month > 2) & (year & 3 == 0)) as i32;
    jd += (year - 1949) * 365 + (year - 1949) / 4;
    let hour = hour + site.meridian_west * (12. / PI);
    jd as f64 + hour * (1. / 24.) + (2432916.5 - 2451545.)
}

fn norm_cir(mut r: f64, p: f64) -> f64 {
    while r < 0. {
        r += p;
    }
    while r >= p {
        r -= p;
    }
    r
}

/// Radiance's `msdec` (sun.c): solar declination, and solar time, from
/// an Almanac date.
fn msdec(site: &Site, mjd: f64) -> (f64, f64) {
    let deg = PI / 180.;
    let l0 = norm_cir(280.460 * deg + 0.9856474 * deg * mjd, 2. * PI);
    let g = norm_cir(357.528 * deg + 0.9856003 * deg * mjd, 2. * PI);
    let l = l0 + 1.915 * deg * g.sin() + 0.020 * deg * (2. * g).sin();
    let ep = 23.439 * deg - 4e-7 * deg * mjd;
    let sin_l = l.sin();
    let ra = (sin_l * ep.cos()).atan2(l.cos());
    let utime = 24. * (mjd - mjd.floor()) + 12.;
    let gmst = 6.697375 + 0.0657098242 * mjd + utime;
    let lmst = gmst - site.longitude_west * (12. / PI);
    let st = norm_cir(lmst - ra * (12. / PI) + 12., 24.);
    ((ep.sin() * sin_l).asin(), st)
}

/// The solar altitude and azimuth (gensky's convention) and the solar
/// time of a place given by time, as gensky's `computesky` finds them.
pub(crate) fn sun_at(site: &Site, place: &SunPlace) -> (f64, f64, Option<f64>) {
    match *place {
        SunPlace::Angles { altitude, azimuth } => {
            (altitude * (PI / 180.), azimuth * (PI / 180.), None)
        }
        SunPlace::Time {
            month,
            day,
            hour,
            solar_time,
            year,
        } => {
            let (sd, st) = match year {
                Some(y) if y != 0 => {
                    let (sd, st) = msdec(site, mjdate(site, y, month, day, hour));
                    (sd, if solar_time { hour } else { st })
                }
                _ => {
                    let jd = crate::solar::jdate(month, day);
                    let sd = crate::solar::sdec(jd);
                    (
                        sd,
                        if solar_time {
                            hour
                        } else {
                            hour + crate::solar::stadj(site, jd)
                        },
                    )
                }
            };
            (
                crate::solar::salt(site, sd, st),
                crate::solar::sazi(site, sd, st),
                Some(st),
            )
        }
    }
}

/// gensky's `normsc`: the polynomial approximation of E0 F2 / L0.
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

impl Gensky {
    /// The sky gensky makes of `o`.
    pub fn new(o: &GenskyOptions) -> Result<Gensky, SkyError> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(SkyError::option(format!(
                    "gensky {name}: not a finite number: {v}"
                )))
            }
        };
        finite("-t", o.turbidity)?;
        finite("-g", o.ground_reflectance)?;
        for b in [o.zenith, o.solar] {
            if let Brightness::Radiance(v) | Brightness::Irradiance(v) = b {
                finite("brightness", v)?;
            }
        }
        let mut warnings = Vec::new();
        if let SunPlace::Time {
            month,
            day,
            solar_time,
            year,
            ..
        } = o.place
        {
            if !(1..=12).contains(&month) {
                return Err(SkyError::option(format!("gensky: bad month {month}")));
            }
            if !(1..=31).contains(&day) {
                return Err(SkyError::option(format!("gensky: bad day {day}")));
            }
            if let Some(y) = year.filter(|&y| y != 0) {
                if !(1950..=2050).contains(&y) {
                    warnings.push("year should be in range 1950-2050".into());
                }
            }
            if !solar_time && (o.site.meridian_west - o.site.longitude_west).abs() > 45. * PI / 180.
            {
                warnings.push(format!(
                    "{:.1} hours btwn. standard meridian and longitude",
                    (o.site.longitude_west - o.site.meridian_west) * 12. / PI
                ));
            }
        }
        let sky = o.sky;
        let overcast = sky.overcast();
        let (mut altitude, azimuth, solar_time) = sun_at(&o.site, &o.place);
        if !overcast && altitude > 87. * PI / 180. {
            warnings.push("sun too close to zenith, reducing altitude to 87 degrees".into());
            altitude = 87. * PI / 180.;
        }
        let sundir = [
            -azimuth.sin() * altitude.cos(),
            -azimuth.cos() * altitude.cos(),
            altitude.sin(),
        ];
        let mut f2 = 0.0;
        let normfactor = match sky {
            CieSky::Uniform => 1.0,
            CieSky::Overcast => OVERCAST_NORM,
            CieSky::Clear => {
                f2 = 0.274
                    * (0.91
                        + 10.0 * (-3.0 * (PI / 2.0 - altitude)).exp()
                        + 0.45 * sundir[2] * sundir[2]);
                normsc(altitude, false) / f2 / PI
            }
            CieSky::Intermediate => {
                f2 = (2.739 + 0.9891 * (0.3119 + 2.6 * altitude).sin())
                    * (-(PI / 2.0 - altitude) * (0.4441 + 1.48 * altitude)).exp();
                normsc(altitude, true) / f2 / PI
            }
        };
        let mut zenithbr = match o.zenith {
            Brightness::Irradiance(b) => b / (normfactor * PI),
            Brightness::Radiance(b) => b,
            Brightness::Default => {
                let mut z = if overcast {
                    8.6 * sundir[2] + 0.123
                } else {
                    (1.376 * o.turbidity - 1.81) * altitude.tan() + 0.38
                };
                if sky == CieSky::Intermediate {
                    z = (z + 8.6 * sundir[2] + 0.123) / 2.0;
                }
                if z < 0.0 {
                    0.0
                } else {
                    z * 1000.0 / SKY_EFFICACY
                }
            }
        };
        let mut groundbr = zenithbr * normfactor;
        let ground_ambient = groundbr;
        let (u_solar, mut solarbr) = match o.solar {
            Brightness::Default => (0, 0.0),
            Brightness::Radiance(r) => (1, r),
            Brightness::Irradiance(r) => (-1, r),
        };
        let mut dosun = o.sun;
        if !overcast && sundir[2] > 0.0 && (u_solar == 0 || solarbr > 0.0) {
            if u_solar == -1 {
                solarbr /= 5.98e-5 * sundir[2];
            } else if u_solar == 0 {
                solarbr = 1.5e9 / SUN_EFFICACY
                    * (1.147 - 0.147 / if sundir[2] > 0.16 { sundir[2] } else { 0.16 });
                if sky == CieSky::Intermediate {
                    solarbr *= 0.15;
                }
            }
            groundbr += 6e-5 / PI * solarbr * sundir[2];
        } else {
            dosun = false;
        }
        groundbr *= o.ground_reflectance;
        zenithbr = printed_exp(zenithbr, 3);
        Ok(Gensky {
            sky,
            altitude,
            azimuth,
            solar_time,
            sun_direction: sundir.map(printed_f),
            zenith: zenithbr,
            ground: printed_exp(groundbr, 3),
            f2: if overcast { 0.0 } else { printed_exp(f2, 3) },
            sun: dosun.then(|| printed_exp(solarbr, 3)),
            ground_ambient,
            warnings,
        })
    }

    /// What gensky prints after its command line: the solar time and
    /// position (for a sky placed by time), the ground ambient level, the
    /// sun (`void light solar`, `solar source sun`) and `skyfunc`.
    pub fn text(&self) -> String {
        let mut s = String::new();
        if let Some(st) = self.solar_time {
            s.push_str(&format!("# Local solar time: {st:.2}\n"));
            s.push_str(&format!(
                "# Solar altitude and azimuth: {:.1} {:.1}\n",
                self.altitude.to_degrees(),
                self.azimuth.to_degrees()
            ));
        }
        for w in &self.warnings {
            if w.starts_with("sun too close") {
                s.push_str(&format!("# warning - {w}\n"));
            }
        }
        s.push_str(&format!(
            "# Ground ambient level: {:.1}\n",
            self.ground_ambient
        ));
        let [dx, dy, dz] = self.sun_direction;
        if let Some(sun) = self.sun {
            let v = c_exp(sun, 3);
            s.push_str(&format!(
                "\nvoid light solar\n0\n0\n3 {v} {v} {v}\n\nsolar source sun\n0\n0\n4 {dx:.6} {dy:.6} {dz:.6} 0.5\n"
            ));
        }
        s.push_str("\nvoid brightfunc skyfunc\n2 skybr skybright.cal\n0\n");
        if self.sky.overcast() {
            s.push_str(&format!(
                "3 {} {} {}\n",
                self.sky.number(),
                c_exp(self.zenith, 3),
                c_exp(self.ground, 3)
            ));
        } else {
            s.push_str(&format!(
                "7 {} {} {} {} {dx:.6} {dy:.6} {dz:.6}\n",
                self.sky.number(),
                c_exp(self.zenith, 3),
                c_exp(self.ground, 3),
                c_exp(self.f2, 3)
            ));
        }
        s
    }

    /// skybright.cal's `skybr` toward `d` (a unit vector): the sky, the
    /// ground and the blend between them at the horizon (W/sr/m2).
    pub fn radiance(&self, d: [f64; 3]) -> f64 {
        let [a5, a6, a7] = self.sun_direction;
        let (a2, a3, a4) = (self.zenith, self.ground, self.f2);
        let dz = d[2];
        let sky = match self.sky {
            CieSky::Overcast => a2 * (1.0 + 2.0 * dz) / 3.0,
            CieSky::Uniform => a2,
            CieSky::Clear => {
                let cosgamma = d[0] * a5 + d[1] * a6 + dz * a7;
                let gamma = cosgamma.clamp(-1.0, 1.0).acos();
                a2 * (0.91 + 10.0 * (-3.0 * gamma).exp() + 0.45 * cosgamma * cosgamma)
                    * if dz - 0.01 > 0.0 {
                        1.0 - (-0.32 / dz).exp()
                    } else {
                        1.0
                    }
                    / a4
            }
            CieSky::Intermediate => {
                let cosgamma = d[0] * a5 + d[1] * a6 + dz * a7;
                let gamma = cosgamma.clamp(-1.0, 1.0).acos();
                let zt = a7.clamp(-1.0, 1.0).acos();
                let eta = dz.clamp(-1.0, 1.0).acos();
                a2 * ((1.35 * (5.631 - 3.59 * eta).sin() + 3.12) * (4.396 - 2.6 * zt).sin() + 6.37
                    - eta)
                    / 2.326
                    * (gamma * -0.563 * ((2.629 - eta) * (1.562 - zt) + 0.812)).exp()
                    / a4
            }
        };
        blend(dz, sky, a3)
    }

    /// The horizontal illuminance of the unobstructed sky by gensky's
    /// normalisation, in lux (`normfactor pi Lz`, 179 lm/W): for the
    /// overcast sky `7/9 pi Lz`, the daylight factor's reference.
    pub fn horizontal_sky_illuminance(&self) -> f64 {
        let norm = match self.sky {
            CieSky::Overcast => OVERCAST_NORM,
            CieSky::Uniform => 1.0,
            CieSky::Clear => normsc(self.altitude, false) / self.f2 / PI,
            CieSky::Intermediate => normsc(self.altitude, true) / self.f2 / PI,
        };
        norm * PI * self.zenith * crate::perez::WHITE_EFFICACY
    }
}

/// skybright.cal's (and perezlum.cal's) `wmean((Dz+1.01)^10, sky,
/// (Dz+1.01)^-10, ground)`.
pub(crate) fn blend(dz: f64, sky: f64, ground: f64) -> f64 {
    let a = (dz + 1.01).powi(10);
    let b = (dz + 1.01).powi(-10);
    (a * sky + b * ground) / (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_exp_writes_as_c() {
        assert_eq!(c_exp(7177000.0, 3), "7.177e+06");
        assert_eq!(c_exp(0.0123456, 3), "1.235e-02");
        assert_eq!(c_exp(0.0, 3), "0.000e+00");
    }

    #[test]
    fn overcast_ground_is_the_reflected_horizontal() {
        let o = GenskyOptions {
            zenith: Brightness::Irradiance(100.0),
            ..GenskyOptions::new(
                CieSky::Overcast,
                SunPlace::Angles {
                    altitude: 40.0,
                    azimuth: 0.0,
                },
            )
        };
        let g = Gensky::new(&o).unwrap();
        assert!((g.zenith - 40.93).abs() < 0.01, "{}", g.zenith);
        assert!((g.ground - 6.366).abs() < 1e-3, "{}", g.ground);
        assert!(g.sun.is_none());
    }
}
