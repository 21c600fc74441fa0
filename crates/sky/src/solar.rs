//! Solar position: Radiance's formula exactly, and a more accurate one.
//!
//! Conventions (docs/conventions.md, "Solar position"): angles in radians;
//! altitude above the horizon; azimuth measured from north (+Y) turning
//! east (+X). Longitude and standard meridian are positive **west**, as in Radiance's
//! `.wea` files and `sun.c`; hours are local standard (clock) time, Feb 29
//! excluded from the day count as gendaymtx does.
//!
//! [`SolarModel::Radiance`] is the low-order formula of Radiance's `sun.c`
//! (declination `0.4093 sin(2 pi (jd - 81) / 365)`, a two-term equation of
//! time). Matching gendaymtx digit for digit needs exactly this formula.
//! [`SolarModel::Michalsky`] is the Astronomical Almanac's approximate solar
//! position (Michalsky 1988, Solar Energy 40(3)), good to about 0.01 degree
//! between 1950 and 2050; it needs the year, and it includes atmospheric
//! refraction, which Radiance's formula leaves out. Over every daytime hour
//! of 2001 at Oakland (37.72 N, 122.22 W) with both suns above 2.9 degrees,
//! the two differ by at most 1.00 degree in altitude and 1.15 degrees in
//! direction (the test `radiance_vs_michalsky_over_a_year` measures it).

use std::f64::consts::PI;

/// The site, in the units the formulas use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    /// Latitude, radians north.
    pub latitude: f64,
    /// Longitude, radians **west** of Greenwich.
    pub longitude_west: f64,
    /// Standard meridian of the time zone, radians **west** of Greenwich.
    pub meridian_west: f64,
}

impl Site {
    /// A site from degrees (latitude north, longitude and meridian west).
    pub fn from_degrees(latitude: f64, longitude_west: f64, meridian_west: f64) -> Self {
        Site {
            latitude: latitude * (PI / 180.),
            longitude_west: longitude_west * (PI / 180.),
            meridian_west: meridian_west * (PI / 180.),
        }
    }
}

/// Which solar position algorithm to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SolarModel {
    /// Radiance's `sun.c`, as gendaymtx uses it (the default: it reproduces gendaymtx).
    #[default]
    Radiance,
    /// The Astronomical Almanac algorithm (Michalsky 1988), about 0.01 degree.
    Michalsky,
}

/// Where the sun is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunPosition {
    /// Altitude above the horizon, radians (negative below).
    pub altitude: f64,
    /// Azimuth from north turning east, radians in `[0, 2 pi)` for Michalsky;
    /// Radiance's value is `sazi + pi` and may fall slightly outside.
    pub azimuth: f64,
}

impl SunPosition {
    /// Unit vector towards the sun (+X east, +Y north, +Z up).
    pub fn direction(&self) -> [f64; 3] {
        let c = self.altitude.cos();
        [
            c * self.azimuth.sin(),
            c * self.azimuth.cos(),
            self.altitude.sin(),
        ]
    }
}

/// Day of the year (1..=365) as Radiance's `jdate`, no leap day.
pub fn jdate(month: u32, day: u32) -> i32 {
    const MO_DA: [i32; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
    MO_DA[(month.clamp(1, 12) - 1) as usize] + day as i32
}

/// Solar declination (radians) from the day of the year, Radiance's `sdec`.
pub fn sdec(jd: i32) -> f64 {
    0.4093 * ((2. * PI / 365.) * (jd - 81) as f64).sin()
}

/// Hours to add to clock time to get solar time, Radiance's `stadj`.
pub fn stadj(site: &Site, jd: i32) -> f64 {
    0.170 * ((4. * PI / 373.) * (jd - 80) as f64).sin()
        - 0.129 * ((2. * PI / 355.) * (jd - 8) as f64).sin()
        + (12. / PI) * (site.meridian_west - site.longitude_west)
}

/// Solar altitude from declination and solar time (hours), Radiance's `salt`.
pub fn salt(site: &Site, sd: f64, st: f64) -> f64 {
    (site.latitude.sin() * sd.sin() - site.latitude.cos() * sd.cos() * (st * (PI / 12.)).cos())
        .asin()
}

/// Solar azimuth from declination and solar time, Radiance's `sazi`:
/// measured from **south** turning west; add `pi` for east of north.
pub fn sazi(site: &Site, sd: f64, st: f64) -> f64 {
    -(sd.cos() * (st * (PI / 12.)).sin()).atan2(
        -site.latitude.cos() * sd.sin() - site.latitude.sin() * sd.cos() * (st * (PI / 12.)).cos(),
    )
}

/// Sun position by Radiance's formula for day of year `jd` and clock hour `hour`.
pub fn radiance_position(site: &Site, jd: i32, hour: f64) -> SunPosition {
    let sd = sdec(jd);
    let st = hour + stadj(site, jd);
    SunPosition {
        altitude: salt(site, sd, st),
        azimuth: sazi(site, sd, st) + PI,
    }
}

fn norm_cir(mut r: f64, p: f64) -> f64 {
    r = r.rem_euclid(p);
    if r >= p {
        r -= p;
    }
    r
}

fn is_leap(year: i32) -> bool {
    (year % 4 == 0 && year % 100 != 0) || year % 400 == 0
}

/// Days from noon UT on 2000-01-01 (the Almanac's epoch) for a local
/// standard time `hour` on `year-month-day` at a site with meridian `meridian_west`.
pub fn almanac_days(year: i32, month: u32, day: u32, hour: f64, meridian_west: f64) -> f64 {
    let mut jd = jdate(month, day) + i32::from(month > 2 && is_leap(year));
    // whole days from 1949-12-31 0h to 0h of day 1 of `year`
    let y = year - 1949;
    jd += y * 365 + y.div_euclid(4) - (year - 1).div_euclid(100)
        + 1949 / 100
        + (year - 1).div_euclid(400)
        - 1949 / 400;
    let ut = hour + meridian_west * (12. / PI);
    jd as f64 + ut / 24. + (2432916.5 - 2451545.)
}

/// Sun position by the Astronomical Almanac algorithm (Michalsky 1988),
/// with the refraction correction of that paper for altitudes above -0.56 degree.
pub fn michalsky_position(site: &Site, year: i32, month: u32, day: u32, hour: f64) -> SunPosition {
    const DEG: f64 = PI / 180.;
    let n = almanac_days(year, month, day, hour, site.meridian_west);
    let l = norm_cir(280.460 * DEG + 0.9856474 * DEG * n, 2. * PI);
    let g = norm_cir(357.528 * DEG + 0.9856003 * DEG * n, 2. * PI);
    let lam = l + 1.915 * DEG * g.sin() + 0.020 * DEG * (2. * g).sin();
    let ep = 23.439 * DEG - 4e-7 * DEG * n;
    let ra = (ep.cos() * lam.sin()).atan2(lam.cos());
    let dec = (ep.sin() * lam.sin()).asin();
    let ut = (n + 0.5).rem_euclid(1.) * 24.;
    let gmst = norm_cir(6.697375 + 0.0657098242 * n + ut, 24.);
    let lmst = norm_cir(gmst - site.longitude_west / (15. * DEG), 24.);
    let mut ha = lmst * 15. * DEG - ra;
    if ha < -PI {
        ha += 2. * PI;
    } else if ha > PI {
        ha -= 2. * PI;
    }
    let lat = site.latitude;
    let sin_el = (dec.sin() * lat.sin() + dec.cos() * lat.cos() * ha.cos()).clamp(-1., 1.);
    let mut el = sin_el.asin();
    // azimuth east of north
    let az =
        (-(dec.cos()) * ha.sin()).atan2(dec.sin() * lat.cos() - dec.cos() * lat.sin() * ha.cos());
    let az = norm_cir(az, 2. * PI);
    let el_deg = el / DEG;
    if el_deg > -0.56 {
        // Michalsky's refraction (Astronomical Almanac), degrees
        let r = 3.51561 * (0.1594 + 0.0196 * el_deg + 0.00002 * el_deg * el_deg)
            / (1. + 0.505 * el_deg + 0.0845 * el_deg * el_deg);
        el += r * DEG;
    }
    SunPosition {
        altitude: el.min(PI / 2.),
        azimuth: az,
    }
}

/// Sun position by `model`; `year` is used only by [`SolarModel::Michalsky`].
pub fn sun_position(
    model: SolarModel,
    site: &Site,
    year: i32,
    month: u32,
    day: u32,
    hour: f64,
) -> SunPosition {
    match model {
        SolarModel::Radiance => radiance_position(site, jdate(month, day), hour),
        SolarModel::Michalsky => michalsky_position(site, year, month, day, hour),
    }
}

/// Sine and cosine, exact or read from a 1024-entry quarter-wave table at
/// the nearest entry, as Radiance's `tcos.c` (an older gendaymtx build took
/// the sine of patch altitudes in the sky's normalisation from the table;
/// see [`crate::SkyOptions::sine_table`]).
#[derive(Clone, Debug)]
pub struct Trig {
    table: Option<Vec<f64>>,
}

const NCOSENTRY: usize = 1024;

impl Trig {
    /// Exact `sin`/`cos`.
    pub fn exact() -> Self {
        Trig { table: None }
    }

    /// Radiance's table-based `tcos`/`tsin`.
    pub fn table() -> Self {
        let t = (0..=NCOSENTRY)
            .map(|i| ((PI / 2. / NCOSENTRY as f64) * i as f64).cos())
            .collect();
        Trig { table: Some(t) }
    }

    /// Cosine.
    pub fn cos(&self, x: f64) -> f64 {
        let Some(tab) = &self.table else {
            return x.cos();
        };
        let x = x.abs();
        let mut i = ((NCOSENTRY as f64 * 2. / PI) * x + 0.5) as usize;
        i %= 4 * NCOSENTRY;
        match i / NCOSENTRY {
            0 => tab[i],
            1 => -tab[2 * NCOSENTRY - i],
            2 => -tab[i - 2 * NCOSENTRY],
            _ => tab[4 * NCOSENTRY - i],
        }
    }

    /// Sine (`tcos(x - pi/2)` for the table, as Radiance's `tsin`).
    pub fn sin(&self, x: f64) -> f64 {
        if self.table.is_none() {
            return x.sin();
        }
        self.cos(x - PI / 2.)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oakland() -> Site {
        Site::from_degrees(37.72, 122.22, 120.)
    }

    #[test]
    fn radiance_noon_near_south_at_equinox() {
        let s = oakland();
        // solar noon is near 12:00 + (122.22 - 120)/15 h
        let p = radiance_position(&s, jdate(3, 21), 12.15);
        assert!((p.azimuth.to_degrees() - 180.).abs() < 3., "{p:?}");
        assert!(
            (p.altitude.to_degrees() - (90. - 37.72)).abs() < 1.5,
            "{p:?}"
        );
    }

    #[test]
    fn michalsky_matches_almanac_example() {
        // Michalsky (1988) validation style check: at 2000-01-01 12:00 UT on
        // the Greenwich meridian, declination -23.0 deg, sun due south.
        let s = Site::from_degrees(0., 0., 0.);
        let p = michalsky_position(&s, 2000, 1, 1, 12.0);
        // altitude = 90 - |lat - dec| ~ 90 - 23.03 = 66.97 deg (+ tiny refraction)
        assert!((p.altitude.to_degrees() - 66.98).abs() < 0.05, "{p:?}");
        // the equation of time (-3.3 min) puts transit at 12:03 UT: the sun
        // is still 1.9 degrees east of south
        assert!((p.azimuth.to_degrees() - 178.06).abs() < 0.1, "{p:?}");
    }

    #[test]
    fn radiance_vs_michalsky_over_a_year() {
        let s = oakland();
        let mut max_alt: f64 = 0.;
        let mut max_dir: f64 = 0.;
        let mut n = 0;
        for month in 1..=12u32 {
            let days = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31][month as usize - 1];
            for day in 1..=days {
                for h in 0..24 {
                    let hour = h as f64 + 0.5;
                    let a = radiance_position(&s, jdate(month, day), hour);
                    let b = michalsky_position(&s, 2001, month, day, hour);
                    if a.altitude > 0.05 && b.altitude > 0.05 {
                        n += 1;
                        max_alt = max_alt.max((a.altitude - b.altitude).abs().to_degrees());
                        let (u, v) = (a.direction(), b.direction());
                        let dot = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]).clamp(-1., 1.);
                        max_dir = max_dir.max(dot.acos().to_degrees());
                    }
                }
            }
        }
        assert!(n > 4000);
        // Documented in the module doc: the two agree to about a degree,
        // refraction included; more would mean a bug in one of them.
        eprintln!("max differences: altitude {max_alt} deg, direction {max_dir} deg");
        assert!(max_alt < 1.1, "max altitude difference {max_alt} deg");
        assert!(max_dir < 1.2, "max angular difference {max_dir} deg");
        assert!(max_alt > 0.05, "suspiciously equal: {max_alt}");
    }

    #[test]
    fn table_trig_is_close_and_steps() {
        let t = Trig::table();
        for k in 0..1000 {
            let x = -7.0 + k as f64 * 0.0141;
            assert!((t.cos(x) - x.cos()).abs() < 1e-3);
            assert!((t.sin(x) - x.sin()).abs() < 1e-3);
        }
        assert_eq!(t.cos(0.0001), 1.0);
    }
}
