//! `[[point_in_time]]`: illuminance at the sensor grids and luminance
//! images of the views under one moment's sky: a CIE standard sky as
//! Radiance's gensky makes it (overcast, uniform, clear and intermediate,
//! with or without the sun), or one hour's Perez sky as gendaylit makes it
//! from direct normal and diffuse horizontal irradiance (a weather
//! record's, or given). Under the CIE overcast sky the sensors' values are
//! also daylight factors. `[metrics] daylight_factor = true` adds the
//! overcast study `daylight-factor` without writing one.
//!
//! How it is computed (README, "Point in time and daylight factor"):
//! each grid's daylight coefficients are traced at a fine Reinhart
//! subdivision (`sky_subdivision`, MF:6 by default) and multiplied by the
//! sky's mean radiance over each patch ([`daylight_sky::patch_radiances`],
//! the ground the mean over the lower hemisphere), except what a sender
//! sees straight through glass (a pixel's whole direct view, a sensor's
//! view of the ground), which is the sky function in its own direction:
//! gensky's horizon blends into the ground over a few degrees, finer than
//! the ground's one patch. The sun is a source:
//!
//! - its direct light is the sun coefficients (a shadow ray to its centre
//!   through glass, as rtrace's `-dj 0`; through BSDF surfaces as the
//!   five-phase sun term traces it);
//! - its light reflected by the scene is traced by paths of their own
//!   with next-event estimation, as rtrace's `-aa 0` does: from a sensor
//!   cosine-weighted (stratified at the first step), from a pixel from
//!   the surface it sees, at each diffuse surface a shadow ray to the sun,
//!   then on in a cosine-weighted direction ([`sun_probe`] finds the
//!   surfaces, the tracer's sun coefficients cast the shadow rays).
//!
//! In scenes with BSDF, trans or antimatter materials (which those paths
//! do not pass) the reflected sun comes from the daylight coefficients of
//! the paths with a diffuse reflection, `DC(-ab N) - DC(-ab 1)` (the
//! shorter paths are prefixes of the longer ones, so the difference has
//! no noise of its own), times the sun's energy spread over the patches
//! within [`SUN_SPREAD_DEG`] of it. Results are not cached: the tracing is
//! that of one daylight-coefficient matrix per grid, done again each run.
//!
//! [`sun_probe`]: super::sun_probe

use std::f64::consts::PI;
use std::path::PathBuf;
use std::time::Instant;

use daylight_matrix::Matrix;
use daylight_scene::Scene;
use daylight_sky::gensky::{Brightness, CieSky, GenskyOptions, SunPlace};
use daylight_sky::weather::{DirectKind, Weather};
use daylight_sky::{
    patch_radiances, sun_spread, Gendaylit, GendaylitOptions, Gensky, ReinhartSky, SkyFunction,
    SkySun,
};
use daylight_trace::{
    sun_solid_angle, CpuTracer, Receivers, Sender, TraceBackend, TraceParams, SUN_DIAMETER_DEG,
};
use serde::Deserialize;

use super::plan::{GridKind, Plan};
use super::run::{Observer, StageReport};
use super::{Project, ProjectError};

/// One `[[point_in_time]]` study, as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointInTime {
    /// The study's name: its results go to `point_in_time/<name>/`.
    pub name: String,
    /// The sky: `cie-overcast`, `cie-uniform`, `cie-clear`,
    /// `cie-intermediate` (gensky `-c`, `-u`, `+s`/`-s`, `+i`/`-i`) or
    /// `perez` (gendaylit; alias `weather`).
    pub sky: MomentSky,
    /// The sun as a source (default true): gensky's `+s`/`-s`, `+i`/`-i`,
    /// gendaylit's `-s`. The overcast skies have none.
    #[serde(default = "yes")]
    pub sun: bool,
    /// `"month/day hour[:minute]"`, local standard time at the weather
    /// file's site (gensky's and gendaylit's `month day hour`); a `+`
    /// before the hour makes it solar time.
    pub time: Option<String>,
    /// Instead of `time`: solar altitude and azimuth in degrees, the
    /// azimuth west of south (gensky's and gendaylit's `-ang`).
    pub solar_angles: Option<[f64; 2]>,
    /// gensky's and gendaylit's `-y`: the year of `time`, for the
    /// Michalsky solar position.
    pub year: Option<i32>,
    /// `perez`: the weather record `"month/day hour"`, as `[[views]] hours`
    /// name records: the time step whose middle falls in that clock hour
    /// (`"3/21 11"`: 11:00 to 12:00, an EPW's hour 12), its direct normal
    /// and diffuse horizontal irradiance and dew point, the sky at the
    /// middle of its interval (11:30).
    pub weather_hour: Option<String>,
    /// `perez` with `time` or `solar_angles`: direct normal irradiance,
    /// W/m2 (gendaylit `-W`).
    pub direct_normal: Option<f64>,
    /// `perez` with `time` or `solar_angles`: diffuse horizontal
    /// irradiance, W/m2.
    pub diffuse_horizontal: Option<f64>,
    /// `perez`: the dew point, C (gendaylit `-d`; default the record's,
    /// else gendaylit's 10.97).
    pub dew_point: Option<f64>,
    /// gensky `-b`: zenith radiance, W/sr/m2.
    pub zenith_radiance: Option<f64>,
    /// gensky `-B`: the sky's horizontal diffuse irradiance, W/m2 (179
    /// lm/W: 10,000 lux is 55.866). Default for the overcast skies without
    /// `time` or `solar_angles`: 558.659 (100,000 lux, honeybee's
    /// daylight-factor sky).
    pub horizontal_irradiance: Option<f64>,
    /// gensky `-r`: solar radiance, W/sr/m2.
    pub solar_radiance: Option<f64>,
    /// gensky `-R`: horizontal direct irradiance, W/m2.
    pub solar_irradiance: Option<f64>,
    /// gensky `-t` (2.45).
    pub turbidity: Option<f64>,
    /// gensky and gendaylit `-g` (0.2).
    pub ground_reflectance: Option<f64>,
    /// The `[[sensors]]` grids, by name (default: every one).
    pub grids: Option<Vec<String>>,
    /// The `[[views]]`, by name (default: every one).
    pub views: Option<Vec<String>>,
    /// The Reinhart subdivision MF:n the sky is averaged over (default 6).
    pub sky_subdivision: Option<usize>,
}

fn yes() -> bool {
    true
}

/// `point_in_time[].sky`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum MomentSky {
    /// gensky `-c`.
    CieOvercast,
    /// gensky `-u`.
    CieUniform,
    /// gensky `+s` / `-s`.
    CieClear,
    /// gensky `+i` / `-i`.
    CieIntermediate,
    /// gendaylit `-W`.
    #[serde(alias = "weather")]
    Perez,
}

/// The default subdivision the sky is averaged over.
pub const DEFAULT_SUBDIVISION: usize = 6;
/// In scenes with BSDF or trans materials, the angle (degrees) within
/// which the sun's energy is spread for the light it gives after a
/// diffuse reflection (blinds pass the sun by its direction, so the
/// spread stays narrow).
pub const SUN_SPREAD_DEG: f64 = 6.0;
/// Rays of the sun's paths per pixel at least, and per sensor at most.
const PIXEL_PATHS_MIN: usize = 16;
const SENSOR_PATHS_MAX: usize = 8192;
/// honeybee-radiance's daylight-factor sky: `gensky -c -B 558.659`.
pub const DF_HORIZONTAL_IRRADIANCE: f64 = 558.659;
/// Radiance's white luminous efficacy and RGB weights (lux from RGB).
const K: f64 = 179.0;
const RGB_Y: [f64; 3] = [0.265, 0.670, 0.065];

/// The sky of a study, computed.
pub(crate) enum Moment {
    Cie(Box<Gensky>),
    Perez(Box<Gendaylit>),
}

impl Moment {
    fn function(&self) -> &dyn SkyFunction {
        match self {
            Moment::Cie(g) => g.as_ref(),
            Moment::Perez(g) => g.as_ref(),
        }
    }
    fn text(&self) -> String {
        match self {
            Moment::Cie(g) => g.text(),
            Moment::Perez(g) => g.text(),
        }
    }
}

/// A resolved study.
pub(crate) struct Study {
    pub name: String,
    pub moment: Moment,
    /// The equivalent Radiance command line.
    pub command: String,
    /// Plan grid indices (sensor grids and views).
    pub grids: Vec<usize>,
    pub mf: usize,
    /// Under the CIE overcast sky: the daylight factor's reference, the
    /// unobstructed horizontal illuminance `7/9 pi Lz` (lux).
    pub df_reference: Option<f64>,
    pub notes: Vec<String>,
}

/// The `[[point_in_time]]` studies of a plan.
#[derive(Default)]
pub(crate) struct PitPlan {
    pub studies: Vec<Study>,
    /// Whether the scene lets sunlit surfaces be sampled by next-event
    /// estimation (no BSDF, no trans materials).
    pub nee: bool,
    /// Whether the scene has BSDF materials.
    pub bsdf: bool,
    /// The scene's surfaces for the fans' second reflection (with `nee`
    /// and a sun).
    pub probe: Option<super::sun_probe::SunProbe>,
}

fn bad(p: &Project, key: String, message: String) -> ProjectError {
    ProjectError::Config {
        path: p.path.clone(),
        message: format!("{key}: {message}"),
    }
}

/// `"month/day hour[:minute]"` with an optional `+` (solar time).
fn parse_time(text: &str) -> Option<(u32, u32, f64, bool)> {
    let (md, h) = text.trim().split_once(' ')?;
    let (m, d) = md.split_once('/')?;
    let h = h.trim();
    let solar = h.starts_with('+');
    let h = h.trim_start_matches('+');
    let hour = match h.split_once(':') {
        Some((a, b)) => a.parse::<u32>().ok()? as f64 + b.parse::<u32>().ok()? as f64 / 60.0,
        None => h.parse::<f64>().ok()?,
    };
    let (m, d): (u32, u32) = (m.parse().ok()?, d.parse().ok()?);
    if !(1..=12).contains(&m) || !(1..=31).contains(&d) || !(0.0..24.0).contains(&hour) {
        return None;
    }
    Some((m, d, hour, solar))
}

/// The weather record of "month/day hour" (the step whose middle falls in
/// that clock hour), as `[[views]] hours` find theirs.
fn record_of(weather: &Weather, text: &str) -> Option<usize> {
    let (md, h) = text.trim().split_once(' ')?;
    let (m, d) = md.split_once('/')?;
    let (m, d, h): (u32, u32, f64) = (m.parse().ok()?, d.parse().ok()?, h.trim().parse().ok()?);
    weather
        .records
        .iter()
        .position(|r| r.month == m && r.day == d && r.hour.floor() == h.floor())
}

/// Resolves the studies (`grid_names`: the plan's grids in order, with
/// whether each is a view).
pub(crate) fn resolve(
    p: &Project,
    weather: &Weather,
    scene: &Scene,
    origin: [f64; 3],
    grid_names: &[(String, bool)],
) -> Result<PitPlan, ProjectError> {
    let c = &p.config;
    let mut specs: Vec<(String, PointInTime)> = c
        .point_in_time
        .iter()
        .enumerate()
        .map(|(i, s)| (format!("point_in_time[{i}]"), s.clone()))
        .collect();
    if c.metrics.as_ref().is_some_and(|m| m.daylight_factor) {
        specs.push((
            "metrics.daylight_factor".into(),
            PointInTime {
                name: "daylight-factor".into(),
                sky: MomentSky::CieOvercast,
                sun: false,
                time: None,
                solar_angles: None,
                year: None,
                weather_hour: None,
                direct_normal: None,
                diffuse_horizontal: None,
                dew_point: None,
                zenith_radiance: None,
                horizontal_irradiance: None,
                solar_radiance: None,
                solar_irradiance: None,
                turbidity: None,
                ground_reflectance: None,
                grids: None,
                views: Some(Vec::new()),
                sky_subdivision: None,
            },
        ));
    }
    let kinds: Vec<&str> = scene.primitives.iter().map(|m| m.kind.as_str()).collect();
    let bsdf = kinds.iter().any(|k| matches!(*k, "BSDF" | "aBSDF"));
    let trans = kinds.iter().any(|k| {
        matches!(
            *k,
            "trans" | "trans2" | "transfunc" | "transdata" | "transpict" | "antimatter"
        )
    });
    let mut studies: Vec<Study> = Vec::new();
    let site = weather.location.site();
    let loc = &weather.location;
    for (key, s) in &specs {
        let k = |field: &str| format!("{key}.{field}");
        if s.name.is_empty() || s.name.contains(['/', '\\']) || s.name.starts_with('.') {
            return Err(bad(
                p,
                format!("{} = {:?}", k("name"), s.name),
                "expected a name that can be a folder name".into(),
            ));
        }
        if studies.iter().any(|o| o.name == s.name) {
            return Err(bad(
                p,
                format!("{} = {:?}", k("name"), s.name),
                "two point-in-time studies have this name".into(),
            ));
        }
        let finite = |field: &str, v: Option<f64>, lo: f64, hi: f64| match v {
            Some(x) if !(x.is_finite() && x >= lo && x <= hi) => Err(bad(
                p,
                format!("{} = {x}", k(field)),
                format!("expected a number from {lo} to {hi}"),
            )),
            _ => Ok(()),
        };
        finite("zenith_radiance", s.zenith_radiance, 0.0, 1e7)?;
        finite("horizontal_irradiance", s.horizontal_irradiance, 0.0, 1e5)?;
        finite("solar_radiance", s.solar_radiance, 0.0, 1e12)?;
        finite("solar_irradiance", s.solar_irradiance, 0.0, 1e5)?;
        finite("direct_normal", s.direct_normal, 0.0, 1e5)?;
        finite("diffuse_horizontal", s.diffuse_horizontal, 0.0, 1e5)?;
        finite("dew_point", s.dew_point, -100.0, 100.0)?;
        finite("turbidity", s.turbidity, 1.0, 100.0)?;
        finite("ground_reflectance", s.ground_reflectance, 0.0, 1.0)?;
        if let Some([a, z]) = s.solar_angles {
            if !(a.is_finite() && z.is_finite() && (-90.0..=90.0).contains(&a) && z.abs() <= 360.0)
            {
                return Err(bad(
                    p,
                    format!("{} = [{a}, {z}]", k("solar_angles")),
                    "expected [altitude, azimuth] in degrees, altitude -90 to 90".into(),
                ));
            }
        }
        let mf = s.sky_subdivision.unwrap_or(DEFAULT_SUBDIVISION);
        if mf == 0 || mf > 30 {
            return Err(bad(
                p,
                format!("{} = {mf}", k("sky_subdivision")),
                "expected a Reinhart subdivision MF:1 to MF:30".into(),
            ));
        }
        if s.zenith_radiance.is_some() && s.horizontal_irradiance.is_some() {
            return Err(bad(
                p,
                k("horizontal_irradiance"),
                "give zenith_radiance (-b) or horizontal_irradiance (-B), not both".into(),
            ));
        }
        if s.solar_radiance.is_some() && s.solar_irradiance.is_some() {
            return Err(bad(
                p,
                k("solar_irradiance"),
                "give solar_radiance (-r) or solar_irradiance (-R), not both".into(),
            ));
        }
        let places = [
            s.time.is_some(),
            s.solar_angles.is_some(),
            s.weather_hour.is_some(),
        ]
        .iter()
        .filter(|&&b| b)
        .count();
        if places > 1 {
            return Err(bad(
                p,
                k("time"),
                "give one of time, solar_angles and weather_hour".into(),
            ));
        }
        let time_place = |year: Option<i32>| -> Result<Option<SunPlace>, ProjectError> {
            if let Some(t) = &s.time {
                let (month, day, hour, solar_time) = parse_time(t).ok_or_else(|| {
                    bad(
                        p,
                        format!("{} = {t:?}", k("time")),
                        "expected \"month/day hour[:minute]\", e.g. \"3/21 12:00\" (\"+12:00\": solar time)"
                            .into(),
                    )
                })?;
                return Ok(Some(SunPlace::Time {
                    month,
                    day,
                    hour,
                    solar_time,
                    year,
                }));
            }
            Ok(s.solar_angles
                .map(|[altitude, azimuth]| SunPlace::Angles { altitude, azimuth }))
        };
        let site_args = format!(
            "-a {} -o {} -m {}",
            loc.latitude, loc.longitude_west, loc.meridian_west
        );
        let place_args = |place: &SunPlace| match *place {
            SunPlace::Angles { altitude, azimuth } => format!("-ang {altitude} {azimuth}"),
            SunPlace::Time {
                month,
                day,
                hour,
                solar_time,
                year,
            } => format!(
                "{month} {day} {}{hour}{} {site_args}",
                if solar_time { "+" } else { "" },
                year.map(|y| format!(" -y {y}")).unwrap_or_default()
            ),
        };
        let rho = s.ground_reflectance.unwrap_or(0.2);
        let mut notes = Vec::new();
        let (moment, command, df_reference) = if s.sky == MomentSky::Perez {
            for f in [
                ("zenith_radiance", s.zenith_radiance.is_some()),
                ("horizontal_irradiance", s.horizontal_irradiance.is_some()),
                ("solar_radiance", s.solar_radiance.is_some()),
                ("solar_irradiance", s.solar_irradiance.is_some()),
                ("turbidity", s.turbidity.is_some()),
            ] {
                if f.1 {
                    return Err(bad(
                        p,
                        k(f.0),
                        "a gensky option: the perez sky takes direct_normal and diffuse_horizontal"
                            .into(),
                    ));
                }
            }
            let (place, dn, dh, td, horizontal) = if let Some(h) = &s.weather_hour {
                if s.direct_normal.is_some() || s.diffuse_horizontal.is_some() {
                    return Err(bad(
                        p,
                        k("direct_normal"),
                        "weather_hour gives the irradiance: remove direct_normal and diffuse_horizontal"
                            .into(),
                    ));
                }
                let r = record_of(weather, h).ok_or_else(|| {
                    bad(
                        p,
                        format!("{} = {h:?}", k("weather_hour")),
                        format!(
                            "no such time step in {} (expected \"month/day hour\", e.g. \"6/21 12\")",
                            c.site.weather
                        ),
                    )
                })?;
                let r = &weather.records[r];
                notes.push(format!(
                    "the weather record {}/{} {} (line {}): the sky at {:.2} h",
                    r.month,
                    r.day,
                    h.split_whitespace().last().unwrap_or(""),
                    r.line,
                    r.hour
                ));
                (
                    SunPlace::Time {
                        month: r.month,
                        day: r.day,
                        hour: r.hour,
                        solar_time: false,
                        year: s.year,
                    },
                    r.direct,
                    r.diffuse,
                    s.dew_point.or(r.dew_point),
                    weather.direct_kind == DirectKind::Horizontal,
                )
            } else {
                let place = time_place(s.year)?.ok_or_else(|| {
                    bad(
                        p,
                        k("sky"),
                        "sky = \"perez\" needs weather_hour, or time or solar_angles with direct_normal and diffuse_horizontal"
                            .into(),
                    )
                })?;
                let (Some(dn), Some(dh)) = (s.direct_normal, s.diffuse_horizontal) else {
                    return Err(bad(
                        p,
                        k("direct_normal"),
                        "sky = \"perez\" at a time or solar_angles needs direct_normal and diffuse_horizontal (W/m2)"
                            .into(),
                    ));
                };
                (place, dn, dh, s.dew_point, false)
            };
            // The weather's numbers are f32 (as gendaymtx reads them): the
            // sky is made of them as the command line below prints them.
            let printed = |v: f64| format!("{}", v as f32).parse::<f64>().unwrap_or(v);
            let (dn, dh, td) = (printed(dn), printed(dh), td.map(printed));
            let o = GendaylitOptions {
                place,
                site,
                direct_normal: dn,
                diffuse_horizontal: dh,
                dew_point: td.unwrap_or(daylight_sky::gendaylit::DEFAULT_DEW_POINT),
                ground_reflectance: rho,
                sun: s.sun,
                direct_horizontal: horizontal,
            };
            let g = Gendaylit::new(&o).map_err(|e| bad(p, k("sky"), e.to_string()))?;
            if let Some(why) = &g.error_sky {
                notes.push(format!("gendaylit prints an error sky (all zero): {why}"));
            }
            let command = format!(
                "gendaylit {} {} {} {}{} -g {rho}{}",
                place_args(&place),
                if horizontal { "-G" } else { "-W" },
                dn,
                dh,
                td.map(|t| format!(" -d {t}")).unwrap_or_default(),
                if s.sun { "" } else { " -s" },
            );
            (Moment::Perez(Box::new(g)), command, None)
        } else {
            for f in [
                ("weather_hour", s.weather_hour.is_some()),
                ("direct_normal", s.direct_normal.is_some()),
                ("diffuse_horizontal", s.diffuse_horizontal.is_some()),
                ("dew_point", s.dew_point.is_some()),
            ] {
                if f.1 {
                    return Err(bad(
                        p,
                        k(f.0),
                        "a perez (gendaylit) option: a CIE sky takes time or solar_angles".into(),
                    ));
                }
            }
            let sky = match s.sky {
                MomentSky::CieOvercast => CieSky::Overcast,
                MomentSky::CieUniform => CieSky::Uniform,
                MomentSky::CieClear => CieSky::Clear,
                MomentSky::CieIntermediate => CieSky::Intermediate,
                MomentSky::Perez => unreachable!("above"),
            };
            let overcast = matches!(sky, CieSky::Overcast | CieSky::Uniform);
            let mut horizontal = s.horizontal_irradiance;
            let place = match time_place(s.year)? {
                Some(pl) => pl,
                None if overcast => {
                    if s.zenith_radiance.is_none() && horizontal.is_none() {
                        horizontal = Some(DF_HORIZONTAL_IRRADIANCE);
                    }
                    SunPlace::Angles {
                        altitude: 45.0,
                        azimuth: 0.0,
                    }
                }
                None => {
                    return Err(bad(
                        p,
                        k("sky"),
                        "a CIE clear or intermediate sky needs time or solar_angles".into(),
                    ))
                }
            };
            let zenith = match (s.zenith_radiance, horizontal) {
                (Some(b), _) => Brightness::Radiance(b),
                (None, Some(b)) => Brightness::Irradiance(b),
                _ => Brightness::Default,
            };
            let solar = match (s.solar_radiance, s.solar_irradiance) {
                (Some(r), _) => Brightness::Radiance(r),
                (None, Some(r)) => Brightness::Irradiance(r),
                _ => Brightness::Default,
            };
            let o = GenskyOptions {
                sky,
                sun: s.sun,
                place,
                site,
                zenith,
                solar,
                turbidity: s.turbidity.unwrap_or(2.45),
                ground_reflectance: rho,
            };
            let g = Gensky::new(&o).map_err(|e| bad(p, k("sky"), e.to_string()))?;
            notes.extend(g.warnings.iter().map(|w| format!("gensky: {w}")));
            let flag = match sky {
                CieSky::Overcast => "-c".to_string(),
                CieSky::Uniform => "-u".to_string(),
                CieSky::Clear => format!("{}s", if s.sun { '+' } else { '-' }),
                CieSky::Intermediate => format!("{}i", if s.sun { '+' } else { '-' }),
            };
            let mut command = format!("gensky {} {flag}", place_args(&place));
            match zenith {
                Brightness::Radiance(b) => command.push_str(&format!(" -b {b}")),
                Brightness::Irradiance(b) => command.push_str(&format!(" -B {b}")),
                Brightness::Default => {}
            }
            match solar {
                Brightness::Radiance(b) => command.push_str(&format!(" -r {b}")),
                Brightness::Irradiance(b) => command.push_str(&format!(" -R {b}")),
                Brightness::Default => {}
            }
            if let Some(t) = s.turbidity {
                command.push_str(&format!(" -t {t}"));
            }
            command.push_str(&format!(" -g {rho}"));
            let df = (sky == CieSky::Overcast).then(|| g.horizontal_sky_illuminance());
            (Moment::Cie(Box::new(g)), command, df)
        };
        // Grids and views by name.
        let mut grids = Vec::new();
        let pick = |names: &Option<Vec<String>>,
                    field: &str,
                    view: bool,
                    grids: &mut Vec<usize>|
         -> Result<(), ProjectError> {
            match names {
                None => grids.extend(
                    grid_names
                        .iter()
                        .enumerate()
                        .filter(|(_, (_, v))| *v == view)
                        .map(|(i, _)| i),
                ),
                Some(list) => {
                    for (j, n) in list.iter().enumerate() {
                        let i = grid_names
                            .iter()
                            .position(|(g, v)| g == n && *v == view)
                            .ok_or_else(|| {
                                bad(
                                    p,
                                    format!("{}[{j}] = {n:?}", k(field)),
                                    format!(
                                        "no {} of that name",
                                        if view {
                                            "[[views]]"
                                        } else {
                                            "[[sensors]] grid"
                                        }
                                    ),
                                )
                            })?;
                        grids.push(i);
                    }
                }
            }
            Ok(())
        };
        pick(&s.grids, "grids", false, &mut grids)?;
        pick(&s.views, "views", true, &mut grids)?;
        if grids.is_empty() {
            return Err(bad(
                p,
                k("grids"),
                "no sensor grid and no view to compute: add [[sensors]] or [[views]]".into(),
            ));
        }
        studies.push(Study {
            name: s.name.clone(),
            moment,
            command,
            grids,
            mf,
            df_reference,
            notes,
        });
    }
    let probe = if !bsdf && !trans && !studies.is_empty() {
        super::sun_probe::SunProbe::new(scene, origin)
    } else {
        None
    };
    Ok(PitPlan {
        studies,
        nee: probe.is_some(),
        bsdf,
        probe,
    })
}

/// One grid's values under one study.
#[derive(Clone, Debug)]
pub struct PointInTimeGrid {
    /// The study.
    pub study: String,
    /// The grid or view.
    pub grid: String,
    /// The study's sky as a Radiance command line (gensky or gendaylit
    /// with the options that make the same sky).
    pub command: String,
    /// Sensors: irradiance (W/m2, RGB); views: radiance (W/sr/m2, RGB),
    /// one per sensor or pixel.
    pub rgb: Vec<[f64; 3]>,
    /// Sensors: illuminance, lux (179 lm/W, Radiance's RGB weights).
    pub lux: Vec<f64>,
    /// Under the CIE overcast sky: daylight factors, percent.
    pub daylight_factor: Option<Vec<f64>>,
}

/// splitmix64: the jitter of the sun's fan of rays.
fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

fn unit(x: u64) -> f64 {
    (x >> 11) as f64 / (1u64 << 53) as f64
}

/// `m` cosine-weighted directions about `n`, stratified on a grid of
/// (1 - cos^2 theta, azimuth) cells.
fn cosine_fan(n: [f64; 3], m: usize, seed: u64) -> Vec<[f64; 3]> {
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len == 0.0 {
        return Vec::new();
    }
    let n = [n[0] / len, n[1] / len, n[2] / len];
    let a = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let t = cross(n, a);
    let tl = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
    let t = [t[0] / tl, t[1] / tl, t[2] / tl];
    let b = cross(n, t);
    let side = (m as f64).sqrt().ceil() as usize;
    let mut out = Vec::with_capacity(m);
    for i in 0..m {
        let (cu, cv) = (i % side, (i / side) % side);
        let h = mix(seed ^ mix(i as u64));
        let u = (cu as f64 + unit(h)) / side as f64;
        let v = (cv as f64 + unit(mix(h))) / side as f64;
        let (r, phi) = (u.sqrt(), 2.0 * PI * v);
        let z = (1.0 - u).max(0.0).sqrt();
        let (x, y) = (r * phi.cos(), r * phi.sin());
        out.push([
            t[0] * x + b[0] * y + n[0] * z,
            t[1] * x + b[1] * y + n[1] * z,
            t[2] * x + b[2] * y + n[2] * z,
        ]);
    }
    out
}

impl Plan {
    /// Computes the `[[point_in_time]]` studies (no file is written):
    /// each study's values at each of its grids and views.
    pub fn point_in_time(
        &self,
        obs: &mut dyn Observer,
    ) -> Result<Vec<PointInTimeGrid>, ProjectError> {
        if self.point_in_time.studies.is_empty() {
            return Ok(Vec::new());
        }
        let engines = crate::backend::Engines::open(self.backend, self.tracer_choice)?;
        self.point_in_time_with(engines.tracer(), obs)
    }

    /// As [`Plan::point_in_time`] with the run's tracer.
    pub(crate) fn point_in_time_with(
        &self,
        tracer: &dyn TraceBackend,
        obs: &mut dyn Observer,
    ) -> Result<Vec<PointInTimeGrid>, ProjectError> {
        let pit = &self.point_in_time;
        let mut out: Vec<PointInTimeGrid> = Vec::new();
        // Every (grid, subdivision) is traced once for all its studies.
        let mut groups: Vec<(usize, usize)> = Vec::new();
        for s in &pit.studies {
            for &g in &s.grids {
                if !groups.contains(&(g, s.mf)) {
                    groups.push((g, s.mf));
                }
            }
        }
        let omega_cds = sun_solid_angle(SUN_DIAMETER_DEG);
        for (gi, mf) in groups {
            let start = Instant::now();
            let grid = &self.grids[gi];
            let view = matches!(grid.kind, GridKind::View { .. });
            let layout = ReinhartSky::new(mf)?;
            let members: Vec<&Study> = pit
                .studies
                .iter()
                .filter(|s| s.mf == mf && s.grids.contains(&gi))
                .collect();
            let skies: Vec<Vec<f64>> = members
                .iter()
                .map(|s| patch_radiances(s.moment.function(), &layout))
                .collect();
            let suns: Vec<Option<SkySun>> =
                members.iter().map(|s| s.moment.function().sun()).collect();
            let spreads: Vec<Option<Vec<f64>>> = suns
                .iter()
                .map(|s| s.map(|s| sun_spread(&s, &layout, SUN_SPREAD_DEG.to_radians())))
                .collect();
            let any_sun = suns.iter().any(Option::is_some);
            let sun_dirs: Vec<[f64; 3]> = suns.iter().flatten().map(|s| s.direction).collect();
            let params = grid.params;
            // The paths that see the sky with no diffuse reflection (the
            // sensor's own hemisphere is its first diffuse event): what a
            // sender sees straight through glass, and, where the sun's
            // paths cannot be traced, what the spread sun leaves to the sun
            // coefficients.
            let direct_only = TraceParams {
                bounces: if view { 0 } else { 1 },
                ..params
            };
            let rec = Receivers::sky(layout.clone());
            let n = grid.senders.len();
            let mut values: Vec<Vec<[f64; 3]>> = vec![vec![[0.0; 3]; n]; members.len()];
            let what = format!(
                "point in time: {} under {} ({}), MF:{mf}",
                grid.name,
                members
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                if view { "pixels" } else { "sensors" },
            );
            obs.start(&what, n as u64);
            const PIECE: usize = 256;
            let fan = (params.samples as usize).clamp(256, 4096);
            for (bi, chunk) in grid.senders.chunks(PIECE).enumerate() {
                if obs.cancelled() {
                    return Err(ProjectError::Cancelled);
                }
                let first = bi * PIECE;
                let full = tracer.trace_from(&self.scene, first, chunk, &rec, &params)?;
                let part = if any_sun && !pit.nee {
                    Some(tracer.trace_from(&self.scene, first, chunk, &rec, &direct_only)?)
                } else {
                    None
                };
                // What the senders see of the sky straight through glass
                // (a pixel: all of it; a sensor: the ground), evaluated in
                // its own direction instead of as the patch mean: the
                // horizon's blend into the ground is sharper than the
                // ground's one patch.
                let (seen, exact) = match &pit.probe {
                    Some(probe) => {
                        let seen =
                            tracer.trace_from(&self.scene, first, chunk, &rec, &direct_only)?;
                        let mut exact = vec![vec![[0.0f64; 3]; chunk.len()]; members.len()];
                        for (j, s) in chunk.iter().enumerate() {
                            let (origin, dirs, weight) = match *s {
                                Sender::Sensor { origin, normal } => (
                                    origin,
                                    cosine_fan(
                                        normal,
                                        fan,
                                        mix(params.seed ^ 0x4f ^ (first + j) as u64),
                                    ),
                                    PI / fan as f64,
                                ),
                                Sender::Ray { origin, dir } => (origin, vec![dir], 1.0),
                            };
                            for d in dirs {
                                let Some((out, w)) = probe.escape(origin, d) else {
                                    continue;
                                };
                                if !view && out[2] >= 0.0 {
                                    continue;
                                }
                                for (si, m) in members.iter().enumerate() {
                                    let l = m.moment.function().radiance(out) * weight;
                                    for c in 0..3 {
                                        exact[si][j][c] += w[c] * l;
                                    }
                                }
                            }
                        }
                        (Some(seen), exact)
                    }
                    None => (None, Vec::new()),
                };
                // The sun's own light: RGB per sender and sun, per unit sun
                // radiance over a 0.533-degree disk.
                let direct: Option<Matrix> = if sun_dirs.is_empty() {
                    None
                } else if pit.bsdf {
                    let through =
                        CpuTracer.sun_coefficients_through(&self.scene, chunk, &sun_dirs, &params);
                    if view {
                        // A pixel's sunlit surfaces come from the spread:
                        // only what a BSDF surface it sees scatters.
                        let plain = tracer.sun_coefficients(&self.scene, chunk, &sun_dirs)?;
                        let mut m = through;
                        for (d, s) in m.data_mut().iter_mut().zip(plain.data()) {
                            *d -= s;
                        }
                        Some(m)
                    } else {
                        Some(through)
                    }
                } else if pit.nee || !view {
                    Some(tracer.sun_coefficients(&self.scene, chunk, &sun_dirs)?)
                } else {
                    None
                };
                // The sun reflected by the scene, by paths with next-event
                // estimation at every diffuse surface (scenes without BSDF,
                // trans or antimatter).
                let fan_sum: Option<Matrix> = match (&pit.probe, sun_dirs.is_empty()) {
                    (Some(probe), false) => {
                        Some(self.sun_paths(probe, tracer, chunk, first, &sun_dirs, &params)?)
                    }
                    _ => None,
                };
                for (si, sky) in skies.iter().enumerate() {
                    let sun_col = suns[..si].iter().filter(|s| s.is_some()).count();
                    for j in 0..chunk.len() {
                        let f = full.row(j);
                        let mut v = [0.0f64; 3];
                        for (pi, &l) in sky.iter().enumerate() {
                            if l == 0.0 {
                                continue;
                            }
                            for c in 0..3 {
                                v[c] += f[pi * 3 + c] as f64 * l;
                            }
                        }
                        if let Some(seen) = &seen {
                            let r = seen.row(j);
                            // A pixel's whole direct view, a sensor's ground.
                            let bins = if view { sky.len() } else { 1 };
                            for (pi, &l) in sky.iter().enumerate().take(bins) {
                                for c in 0..3 {
                                    v[c] -= r[pi * 3 + c] as f64 * l;
                                }
                            }
                            for c in 0..3 {
                                v[c] += exact[si][j][c];
                            }
                        }
                        if let (Some(sun), Some(spread)) = (&suns[si], &spreads[si]) {
                            if let Some(part) = &part {
                                let pr = part.row(j);
                                for (pi, &l) in spread.iter().enumerate() {
                                    if l == 0.0 {
                                        continue;
                                    }
                                    for c in 0..3 {
                                        v[c] += (f[pi * 3 + c] as f64 - pr[pi * 3 + c] as f64) * l;
                                    }
                                }
                            }
                            let scale = sun.normal_irradiance() / omega_cds;
                            for m in [&direct, &fan_sum].into_iter().flatten() {
                                let e = m.element(j, sun_col);
                                for c in 0..3 {
                                    v[c] += e[c] as f64 * scale;
                                }
                            }
                        }
                        values[si][first + j] = v;
                    }
                }
                obs.progress((first + chunk.len()) as u64);
            }
            for (si, s) in members.iter().enumerate() {
                let rgb = std::mem::take(&mut values[si]);
                let lux: Vec<f64> = if view {
                    Vec::new()
                } else {
                    rgb.iter()
                        .map(|v| K * (RGB_Y[0] * v[0] + RGB_Y[1] * v[1] + RGB_Y[2] * v[2]))
                        .collect()
                };
                let daylight_factor = s
                    .df_reference
                    .filter(|_| !view)
                    .map(|e| lux.iter().map(|l| 100.0 * l / e).collect());
                out.push(PointInTimeGrid {
                    study: s.name.clone(),
                    grid: grid.name.clone(),
                    command: s.command.clone(),
                    rgb,
                    lux,
                    daylight_factor,
                });
            }
            obs.finish(&StageReport {
                stage: what,
                key: String::new(),
                cached: false,
                seconds: start.elapsed().as_secs_f64(),
            });
        }
        // In the order of the studies, then of their grids.
        let mut ordered = Vec::with_capacity(out.len());
        for s in &pit.studies {
            for &g in &s.grids {
                if let Some(i) = out
                    .iter()
                    .position(|r| r.study == s.name && r.grid == self.grids[g].name)
                {
                    ordered.push(out.swap_remove(i));
                }
            }
        }
        Ok(ordered)
    }

    /// The sun reflected by the scene toward each sender, per unit sun
    /// radiance over a 0.533-degree disk (as the sun coefficients): from a
    /// sensor, cosine-weighted paths (stratified at the first step); from
    /// a pixel, paths from the surface it sees; at every diffuse surface a
    /// path meets, a shadow ray to the sun (the sun coefficient of the ray
    /// that met it), then on in a cosine-weighted direction with the
    /// surface's reflectance as weight, Russian roulette below a tenth.
    fn sun_paths(
        &self,
        probe: &super::sun_probe::SunProbe,
        tracer: &dyn TraceBackend,
        chunk: &[Sender],
        first: usize,
        suns: &[[f64; 3]],
        params: &TraceParams,
    ) -> Result<Matrix, ProjectError> {
        use rayon::prelude::*;
        struct Path {
            sender: usize,
            origin: [f64; 3],
            dir: [f64; 3],
            weight: [f64; 3],
            start: f64,
            key: u64,
        }
        let mut sum = Matrix::zeros(chunk.len(), suns.len(), 3);
        let mut paths: Vec<Path> = Vec::new();
        for (j, s) in chunk.iter().enumerate() {
            let key = mix(params.seed ^ 0x5ca1 ^ ((first + j) as u64) << 24);
            match *s {
                Sender::Sensor { origin, normal } => {
                    let n = (params.samples as usize).clamp(256, SENSOR_PATHS_MAX);
                    let w = PI / n as f64;
                    for (k, dir) in cosine_fan(normal, n, key).into_iter().enumerate() {
                        paths.push(Path {
                            sender: j,
                            origin,
                            dir,
                            weight: [w; 3],
                            start: w,
                            key: mix(key ^ k as u64),
                        });
                    }
                }
                Sender::Ray { origin, dir } => {
                    // The surface the pixel sees is lit directly by the
                    // sun coefficients; the paths start from it.
                    let Some(h) = probe.diffuse_hit(origin, dir) else {
                        continue;
                    };
                    let n = (params.samples as usize).max(PIXEL_PATHS_MIN);
                    for (k, d) in cosine_fan(h.normal, n, key).into_iter().enumerate() {
                        let w = h.reflectance.map(|r| r / n as f64);
                        paths.push(Path {
                            sender: j,
                            origin: h.point,
                            dir: d,
                            weight: w,
                            start: w.iter().copied().fold(0.0, f64::max),
                            key: mix(key ^ k as u64),
                        });
                    }
                }
            }
        }
        let depth = params.bounces.max(1);
        for step in 0..depth {
            if paths.is_empty() {
                break;
            }
            let rays: Vec<Sender> = paths
                .iter()
                .map(|p| Sender::Ray {
                    origin: p.origin,
                    dir: p.dir,
                })
                .collect();
            let c = tracer.sun_coefficients(&self.scene, &rays, suns)?;
            for (i, p) in paths.iter().enumerate() {
                let row = c.row(i);
                let dst = sum.row_mut(p.sender);
                for (k, d) in dst.iter_mut().enumerate() {
                    *d += (row[k] as f64 * p.weight[k % 3]) as f32;
                }
            }
            if step + 1 == depth {
                break;
            }
            paths = paths
                .into_par_iter()
                .filter_map(|mut p| {
                    let h = probe.diffuse_hit(p.origin, p.dir)?;
                    let mut w = [0, 1, 2].map(|k| p.weight[k] * h.reflectance[k]);
                    let key = mix(p.key ^ (step as u64 + 1));
                    let rel = w.iter().copied().fold(0.0, f64::max) / p.start;
                    if rel < 0.1 {
                        let survive = rel / 0.1;
                        if unit(key) >= survive || survive <= 0.0 {
                            return None;
                        }
                        w = w.map(|x| x / survive);
                    }
                    let d = cosine_fan(h.normal, 1, mix(key));
                    p.origin = h.point;
                    p.dir = *d.first()?;
                    p.weight = w;
                    p.key = key;
                    Some(p)
                })
                .collect();
        }
        Ok(sum)
    }

    /// Writes the studies' results into the run's results folder:
    /// `point_in_time/<study>/<grid>.csv`, `<view>.hdr|exr`, `sky.rad`,
    /// and `point_in_time/summary.csv|json`. Returns the files written.
    pub(super) fn write_point_in_time(
        &self,
        results: &[PointInTimeGrid],
        out: &mut super::publish::Results,
    ) -> Result<Vec<String>, ProjectError> {
        let pit = &self.point_in_time;
        if pit.studies.is_empty() {
            return Ok(Vec::new());
        }
        let mut written = Vec::new();
        let mut put = |name: String, bytes: &[u8], written: &mut Vec<String>| {
            super::run::write_atomic(&out.staged(&name), bytes)?;
            written.push(out.published(&name).display().to_string());
            Ok::<(), ProjectError>(())
        };
        let mut csv = String::from(
            "study,grid,sky,sensors,mean_lux,min_lux,max_lux,median_lux,uniformity,mean_df,min_df,median_df\n",
        );
        let mut json_studies = Vec::new();
        for s in &pit.studies {
            let dir = format!("point_in_time/{}", s.name);
            let mut sky = format!(
                "# {}\n# {}\n{}\n{}",
                s.command,
                "(the sky daylight computed, as Radiance's program prints it)",
                s.moment.text().trim_end(),
                "\nskyfunc glow skyglow\n0\n0\n4 1 1 1 0\n\nskyglow source sky\n0\n0\n4 0 0 1 180\n\n\
                 skyfunc glow groundglow\n0\n0\n4 1 1 1 0\n\ngroundglow source ground\n0\n0\n4 0 0 -1 180\n"
            );
            if !sky.ends_with('\n') {
                sky.push('\n');
            }
            put(format!("{dir}/sky.rad"), sky.as_bytes(), &mut written)?;
            let sun = s.moment.function().sun();
            let mut grids_json = Vec::new();
            for &gi in &s.grids {
                let g = &self.grids[gi];
                let Some(r) = results
                    .iter()
                    .find(|r| r.study == s.name && r.grid == g.name)
                else {
                    continue;
                };
                match &g.kind {
                    // View rays are sensors facing the view: their lux is
                    // the eye's vertical illuminance.
                    GridKind::Sensors | GridKind::ViewRays { .. } => {
                        let mut t = String::from("x,y,z,dx,dy,dz,lux");
                        if r.daylight_factor.is_some() {
                            t.push_str(",daylight_factor");
                        }
                        t.push('\n');
                        for (j, snd) in g.senders.iter().enumerate() {
                            let Sender::Sensor { origin, normal } = *snd else {
                                continue;
                            };
                            t.push_str(&format!(
                                "{},{},{},{},{},{},{:.6e}",
                                origin[0],
                                origin[1],
                                origin[2],
                                normal[0],
                                normal[1],
                                normal[2],
                                r.lux[j]
                            ));
                            if let Some(df) = &r.daylight_factor {
                                t.push_str(&format!(",{:.6}", df[j]));
                            }
                            t.push('\n');
                        }
                        put(format!("{dir}/{}.csv", g.name), t.as_bytes(), &mut written)?;
                        let areas = self
                            .metrics
                            .as_ref()
                            .and_then(|m| m.areas.get(gi).cloned().flatten());
                        let lux = stats(&r.lux, areas.as_deref());
                        let df = r
                            .daylight_factor
                            .as_ref()
                            .map(|d| stats(d, areas.as_deref()));
                        let f = |v: Option<f64>| v.map(|x| format!("{x:.6}")).unwrap_or_default();
                        csv.push_str(&format!(
                            "{},{},{},{},{:.3},{:.3},{:.3},{:.3},{:.4},{},{},{}\n",
                            s.name,
                            g.name,
                            s.command.split_whitespace().next().unwrap_or(""),
                            r.lux.len(),
                            lux.mean,
                            lux.min,
                            lux.max,
                            lux.median,
                            lux.uniformity,
                            f(df.as_ref().map(|d| d.mean)),
                            f(df.as_ref().map(|d| d.min)),
                            f(df.as_ref().map(|d| d.median)),
                        ));
                        grids_json.push(serde_json::json!({
                            "grid": g.name,
                            "sensors": r.lux.len(),
                            "lux": lux.json(),
                            "daylight_factor": df.as_ref().map(Stats::json),
                            "area_weighted": areas.is_some(),
                            "file": format!("{dir}/{}.csv", g.name),
                        }));
                    }
                    GridKind::View {
                        xres,
                        yres,
                        format,
                        view_args,
                        ..
                    } => {
                        let ext = match format {
                            super::config::ImageFormat::Hdr => "hdr",
                            super::config::ImageFormat::Exr
                            | super::config::ImageFormat::ExrHalf => "exr",
                        };
                        let name = format!("{dir}/{}.{ext}", g.name);
                        let pixels: Vec<f32> =
                            r.rgb.iter().flat_map(|v| v.map(|x| x as f32)).collect();
                        let bytes =
                            crate::images::encode(&pixels, *xres, *yres, *format, view_args)
                                .map_err(|message| ProjectError::Config {
                                    path: PathBuf::from(&name),
                                    message,
                                })?;
                        put(name.clone(), &bytes, &mut written)?;
                        grids_json.push(serde_json::json!({
                            "view": g.name,
                            "image": name,
                        }));
                    }
                }
            }
            json_studies.push(serde_json::json!({
                "name": s.name,
                "command": s.command,
                "sky_subdivision": s.mf,
                "sky_file": format!("{dir}/sky.rad"),
                "sun": sun.map(|s| serde_json::json!({
                    "direction": s.direction,
                    "radiance": s.radiance,
                    "diameter_deg": s.diameter_deg,
                    "normal_illuminance_lux": s.normal_irradiance() * K,
                })),
                "daylight_factor_reference_lux": s.df_reference,
                "notes": s.notes,
                "grids": grids_json,
            }));
        }
        put(
            "point_in_time/summary.csv".into(),
            csv.as_bytes(),
            &mut written,
        )?;
        let json = serde_json::to_string_pretty(&serde_json::json!({
            "studies": json_studies,
            "method": format!(
                "daylight coefficients at the study's Reinhart subdivision times the sky's mean \
                 radiance per patch (the ground the lower hemisphere's mean); the sun a source: \
                 direct by shadow rays, {}",
                if pit.nee {
                    "reflected by paths with a shadow ray at every diffuse surface".to_string()
                } else {
                    format!(
                        "reflected (BSDF or trans materials in this scene) by the daylight \
                         coefficients with the sun spread over {SUN_SPREAD_DEG} degrees"
                    )
                }
            ),
        }))
        .expect("plain data");
        put(
            "point_in_time/summary.json".into(),
            json.as_bytes(),
            &mut written,
        )?;
        Ok(written)
    }
}

/// Mean, minimum, maximum, median and uniformity (min / mean), area
/// weighted where cell areas are known.
struct Stats {
    mean: f64,
    min: f64,
    max: f64,
    median: f64,
    uniformity: f64,
}

impl Stats {
    fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "mean": self.mean, "min": self.min, "max": self.max,
            "median": self.median, "uniformity": self.uniformity,
        })
    }
}

fn stats(v: &[f64], areas: Option<&[f64]>) -> Stats {
    let w: Vec<f64> = match areas {
        Some(a) if a.len() == v.len() => a.to_vec(),
        _ => vec![1.0; v.len()],
    };
    let total: f64 = w.iter().sum();
    let mean = v.iter().zip(&w).map(|(x, w)| x * w).sum::<f64>() / total.max(f64::MIN_POSITIVE);
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut acc = 0.0;
    let mut median = v.first().copied().unwrap_or(0.0);
    for &i in &order {
        acc += w[i];
        if acc >= total / 2.0 {
            median = v[i];
            break;
        }
    }
    Stats {
        mean,
        min,
        max,
        median,
        uniformity: if mean > 0.0 { min / mean } else { 0.0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_parse_as_gensky_takes_them() {
        assert_eq!(parse_time("3/21 12:30"), Some((3, 21, 12.5, false)));
        assert_eq!(parse_time("12/1 +9"), Some((12, 1, 9.0, true)));
        assert_eq!(parse_time("13/1 9"), None);
        assert_eq!(parse_time("3/21"), None);
    }

    #[test]
    fn the_fan_is_cosine_weighted() {
        let d = cosine_fan([0.0, 0.0, 2.0], 4096, 7);
        let mean_cos: f64 = d.iter().map(|v| v[2]).sum::<f64>() / d.len() as f64;
        // E[cos] under cosine weighting is 2/3.
        assert!((mean_cos - 2.0 / 3.0).abs() < 1e-3, "{mean_cos}");
        assert!(d.iter().all(|v| v[2] >= 0.0));
    }
}
