//! Weather files: EnergyPlus `.epw`, Radiance `.wea` and TMY3 CSV.
//!
//! Every reader returns the same plain record: the site ([`Location`]) and
//! one [`Record`] per time step with the hour at the **middle** of its
//! interval in local standard time (EPW and TMY3 stamp the end of the hour:
//! hour `h` becomes `h - 0.5`), direct normal and diffuse horizontal
//! irradiance (W/m2), the dew point where the file has one, and the line it
//! came from. Longitude and time-zone meridian are stored positive **west**
//! (Radiance's convention), whatever the file uses.
//!
//! A line that cannot be read is an error naming file, line and field.
//! Data that reads but looks wrong is not an error: it is counted in
//! [`Warning`]s returned with the data (the library never prints).
//!
//! Irradiances are kept at `f32` precision, as Radiance's loader keeps them,
//! so that skies computed from them match gendaymtx to its printed digits.

use std::path::{Path, PathBuf};

use crate::error::{ErrorKind, SkyError};
use crate::solar::{self, Site};

/// Where the weather was measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Location {
    /// Place name as the file gives it.
    pub place: String,
    /// Latitude, degrees north.
    pub latitude: f64,
    /// Longitude, degrees **west** of Greenwich.
    pub longitude_west: f64,
    /// Standard meridian of the time zone, degrees **west** (120 = US Pacific).
    pub meridian_west: f64,
    /// Site elevation, metres.
    pub elevation: f64,
}

impl Location {
    /// The site in the radians the solar formulas use.
    pub fn site(&self) -> Site {
        Site::from_degrees(self.latitude, self.longitude_west, self.meridian_west)
    }
}

/// Which file format the data came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WeatherFormat {
    /// EnergyPlus weather file.
    Epw,
    /// Radiance `.wea`.
    Wea,
    /// TMY3 CSV (NREL, as pvlib ships it).
    Tmy3,
}

/// What the first irradiance column of each record holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirectKind {
    /// Direct normal irradiance (W/m2): EPW, TMY3, `.wea` units 1.
    Normal,
    /// Direct horizontal irradiance (W/m2): `.wea` units 2.
    Horizontal,
}

/// One time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// Year, where the file gives one (EPW, TMY3).
    pub year: Option<i32>,
    /// Month, 1..=12.
    pub month: u32,
    /// Day of the month, 1..=31.
    pub day: u32,
    /// Hour at the middle of the interval, local standard time (0..24).
    pub hour: f64,
    /// Direct irradiance, W/m2 (normal or horizontal, see [`DirectKind`]).
    pub direct: f64,
    /// Diffuse horizontal irradiance, W/m2.
    pub diffuse: f64,
    /// Dew point, degrees C, where the file has it.
    pub dew_point: Option<f64>,
    /// The 1-based line of the file this record came from.
    pub line: usize,
}

/// Kinds of suspicious data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WarningKind {
    /// Longitude and time-zone meridian more than 30 degrees apart: likely
    /// a sign mistake (east vs west).
    MeridianFarFromLongitude,
    /// Direct irradiance above 0 while the sun is below the horizon.
    DirectWithSunDown,
    /// Direct normal or diffuse above the extraterrestrial irradiance
    /// (1367 W/m2 times the orbit eccentricity factor).
    AboveExtraterrestrial,
    /// Negative irradiance (kept as is).
    NegativeIrradiance,
    /// Missing irradiance (EPW 9999, TMY3 -9900), replaced by 0.
    MissingIrradiance,
    /// February 29 present (a leap year).
    LeapDay,
}

/// Suspicious data of one kind: how many steps, and the first line.
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// What looks wrong.
    pub kind: WarningKind,
    /// How many time steps (or 1 for a header problem).
    pub count: usize,
    /// First line where it was seen.
    pub first_line: usize,
    /// A lowercase description with numbers.
    pub message: String,
}

/// A weather file, read.
#[derive(Clone, Debug)]
pub struct Weather {
    /// The file it came from, if any.
    pub path: Option<PathBuf>,
    /// The format.
    pub format: WeatherFormat,
    /// The site.
    pub location: Location,
    /// What `Record::direct` holds.
    pub direct_kind: DirectKind,
    /// The time steps, in file order.
    pub records: Vec<Record>,
    /// Suspicious data, counted.
    pub warnings: Vec<Warning>,
}

/// Reads a weather file, choosing the format from its first line.
pub fn read(path: impl AsRef<Path>) -> Result<Weather, SkyError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| SkyError::from(e).in_file(path))?;
    parse(&text, Some(path)).map_err(|e| e.in_file(path))
}

/// Parses weather text; `path` only labels the result.
pub fn parse(text: &str, path: Option<&Path>) -> Result<Weather, SkyError> {
    let first = text.lines().next().unwrap_or("");
    let mut w = if first.starts_with("place ") {
        parse_wea(text)?
    } else if first.to_ascii_uppercase().starts_with("LOCATION,") {
        parse_epw(text)?
    } else if text
        .lines()
        .nth(1)
        .is_some_and(|l| l.starts_with("Date (MM/DD/YYYY)"))
    {
        parse_tmy3(text)?
    } else {
        return Err(SkyError::new(ErrorKind::UnknownFormat(format!(
            "first line {:?} is neither \"place ...\" (.wea), \"LOCATION,...\" (EPW) nor a TMY3 CSV site line",
            truncate(first)
        )))
        .at_line(1));
    };
    w.path = path.map(Path::to_path_buf);
    if w.records.is_empty() {
        return Err(SkyError::new(ErrorKind::Empty));
    }
    let mut checks = check(&w);
    w.warnings.append(&mut checks);
    Ok(w)
}

fn truncate(s: &str) -> String {
    s.chars().take(60).collect()
}

fn header_err(line: usize, expected: &str, found: &str) -> SkyError {
    SkyError::new(ErrorKind::Header {
        expected: expected.to_string(),
        found: truncate(found),
    })
    .at_line(line)
}

fn field_err(
    line: usize,
    index: usize,
    name: &'static str,
    problem: &'static str,
    found: &str,
) -> SkyError {
    SkyError::new(ErrorKind::Field {
        index,
        name,
        problem,
        found: truncate(found),
    })
    .at_line(line)
}

/// A number a weather field may hold; floats must be finite (the text
/// "nan", "inf" or "1e39" read as an `f32` would poison every sky built
/// from the record, far from the line that caused it).
trait Field: std::str::FromStr {
    fn finite(&self) -> bool;
}

impl Field for f32 {
    fn finite(&self) -> bool {
        self.is_finite()
    }
}

impl Field for f64 {
    fn finite(&self) -> bool {
        // irradiances and angles are stored as f32 later
        self.is_finite() && (*self as f32).is_finite()
    }
}

macro_rules! integer_field {
    ($($t:ty),*) => {$(
        impl Field for $t {
            fn finite(&self) -> bool {
                true
            }
        }
    )*};
}
integer_field!(u32, i32);

/// Irradiances above this (W/m2, 700 times the solar constant) are not
/// data but garbage; near `f32::MAX` they would overflow the sky to
/// infinity, so they are errors at their line.
pub const MAX_IRRADIANCE: f64 = 1e6;

/// An irradiance field: a finite number of at most [`MAX_IRRADIANCE`].
fn irradiance<T: Field + Into<f64> + Copy>(
    line: usize,
    fields: &[&str],
    index: usize,
    name: &'static str,
) -> Result<T, SkyError> {
    let v: T = num(line, fields, index, name)?;
    if v.into() > MAX_IRRADIANCE {
        return Err(field_err(
            line,
            index + 1,
            name,
            "above 1e6 W/m2, not an irradiance",
            fields[index].trim(),
        ));
    }
    Ok(v)
}

fn num<T: Field>(
    line: usize,
    fields: &[&str],
    index: usize,
    name: &'static str,
) -> Result<T, SkyError> {
    let s = fields.get(index).map(|s| s.trim()).ok_or_else(|| {
        SkyError::new(ErrorKind::TooFewFields {
            expected: index + 1,
            found: fields.len(),
        })
        .at_line(line)
    })?;
    let v = s
        .parse::<T>()
        .map_err(|_| field_err(line, index + 1, name, "not a number", s))?;
    if !v.finite() {
        return Err(field_err(line, index + 1, name, "not a finite number", s));
    }
    Ok(v)
}

fn check_date(line: usize, month: u32, day: u32, month_field: usize) -> Result<(), SkyError> {
    const DAYS: [u32; 12] = [31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    if !(1..=12).contains(&month) {
        return Err(field_err(
            line,
            month_field,
            "month",
            "out of range 1..=12",
            &month.to_string(),
        ));
    }
    if day < 1 || day > DAYS[month as usize - 1] {
        return Err(field_err(
            line,
            month_field + 1,
            "day",
            "not a day of that month",
            &day.to_string(),
        ));
    }
    Ok(())
}

fn check_hour(line: usize, hour: f64, field: usize) -> Result<(), SkyError> {
    if !(0.0..=24.0).contains(&hour) {
        return Err(field_err(
            line,
            field,
            "hour",
            "out of range 0..=24",
            &hour.to_string(),
        ));
    }
    Ok(())
}

fn value_line<'a>(text: &'a str, n: usize, key: &str) -> Result<&'a str, SkyError> {
    let l = text.lines().nth(n).unwrap_or("");
    let rest = l
        .strip_prefix(key)
        .filter(|r| r.starts_with([' ', '\t']))
        .ok_or_else(|| header_err(n + 1, &format!("\"{key} VALUE\""), l))?;
    Ok(rest.trim())
}

/// Parses a Radiance `.wea` (six header lines, then `month day hour direct diffuse`).
pub fn parse_wea(text: &str) -> Result<Weather, SkyError> {
    let place = value_line(text, 0, "place")?.to_string();
    let hnum = |n: usize, key: &'static str| -> Result<f64, SkyError> {
        let v = value_line(text, n, key)?;
        v.split_whitespace()
            .next()
            .unwrap_or("")
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && (*x as f32).is_finite())
            .ok_or_else(|| field_err(n + 1, 2, key, "not a finite number", v))
    };
    let latitude = hnum(1, "latitude")?;
    let longitude_west = hnum(2, "longitude")?;
    let tz = hnum(3, "time_zone")? as f32;
    let elevation = hnum(4, "site_elevation")? as f32 as f64;
    let units = value_line(text, 5, "weather_data_file_units")?;
    let direct_kind = match units.split_whitespace().next() {
        Some("1") => DirectKind::Normal,
        Some("2") => DirectKind::Horizontal,
        _ => {
            return Err(field_err(
                6,
                2,
                "weather_data_file_units",
                "unsupported units (1: direct normal, 2: direct horizontal irradiance)",
                units,
            ))
        }
    };
    if !(-90.0..=90.0).contains(&latitude) {
        return Err(field_err(
            2,
            2,
            "latitude",
            "out of range -90..=90",
            &latitude.to_string(),
        ));
    }
    // As Radiance's loader: time zone degrees west -> hours east (float) -> meridian.
    let tz_hours = ((tz as f64) * (-1. / 15.)) as f32;
    let location = Location {
        place,
        latitude,
        longitude_west,
        meridian_west: -15. * tz_hours as f64,
        elevation,
    };
    let mut records = Vec::new();
    let mut warnings = Warnings::default();
    for (i, l) in text.lines().enumerate().skip(6) {
        let line = i + 1;
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.is_empty() {
            continue;
        }
        if f.len() < 5 {
            return Err(SkyError::new(ErrorKind::TooFewFields {
                expected: 5,
                found: f.len(),
            })
            .at_line(line));
        }
        let month: u32 = num(line, &f, 0, "month")?;
        let day: u32 = num(line, &f, 1, "day")?;
        check_date(line, month, day, 1)?;
        let hour = num::<f32>(line, &f, 2, "hour")? as f64;
        check_hour(line, hour, 3)?;
        let mut direct = irradiance::<f32>(line, &f, 3, "direct irradiance")?;
        let diffuse = irradiance::<f32>(line, &f, 4, "diffuse horizontal irradiance")?;
        if direct_kind == DirectKind::Horizontal {
            // Radiance's loader makes global = direct + diffuse, then direct = global - diffuse.
            direct = (direct + diffuse) - diffuse;
        }
        if month == 2 && day == 29 {
            warnings.add(WarningKind::LeapDay, line);
        }
        records.push(Record {
            year: None,
            month,
            day,
            hour,
            direct: direct as f64,
            diffuse: diffuse as f64,
            dew_point: None,
            line,
        });
    }
    Ok(Weather {
        path: None,
        format: WeatherFormat::Wea,
        location,
        direct_kind,
        records,
        warnings: warnings.finish(),
    })
}

/// Parses an EnergyPlus weather file (8 header lines, then 35 fields a line).
pub fn parse_epw(text: &str) -> Result<Weather, SkyError> {
    let mut lines = text.lines();
    let loc = lines.next().unwrap_or("");
    let f: Vec<&str> = loc.split(',').collect();
    if f.len() < 10 {
        return Err(SkyError::new(ErrorKind::TooFewFields {
            expected: 10,
            found: f.len(),
        })
        .at_line(1));
    }
    let latitude: f64 = num(1, &f, 6, "latitude")?;
    let longitude_east: f64 = num(1, &f, 7, "longitude")?;
    let tz: f32 = num(1, &f, 8, "time zone")?;
    let elevation: f32 = num(1, &f, 9, "elevation")?;
    if !(-90.0..=90.0).contains(&latitude) {
        return Err(field_err(1, 7, "latitude", "out of range -90..=90", f[6]));
    }
    if !(-180.0..=180.0).contains(&longitude_east) {
        return Err(field_err(
            1,
            8,
            "longitude",
            "out of range -180..=180",
            f[7],
        ));
    }
    if !(-12.0..=14.0).contains(&tz) {
        return Err(field_err(
            1,
            9,
            "time zone",
            "out of range -12..=14 hours",
            f[8],
        ));
    }
    let place = [f[1], f[2], f[3]]
        .iter()
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim())
        .collect::<Vec<_>>()
        .join(", ");
    let location = Location {
        place,
        latitude,
        longitude_west: -longitude_east,
        meridian_west: -15. * tz as f64,
        elevation: elevation as f64,
    };
    // Header lines 2..=8; DATA PERIODS gives records per hour.
    let mut per_hour = 1;
    let mut data_start = 8;
    for (i, l) in text.lines().enumerate().skip(1).take(7) {
        if l.to_ascii_uppercase().starts_with("DATA PERIODS,") {
            let g: Vec<&str> = l.split(',').collect();
            per_hour = num::<u32>(i + 1, &g, 2, "records per hour")?;
            if per_hour == 0 {
                return Err(field_err(
                    i + 1,
                    3,
                    "records per hour",
                    "must be at least 1",
                    g[2],
                ));
            }
            data_start = i + 1;
        }
    }
    if data_start != 8 {
        return Err(header_err(
            8,
            "\"DATA PERIODS,...\" as the eighth header line",
            text.lines().nth(7).unwrap_or(""),
        ));
    }
    let mut records = Vec::new();
    let mut warnings = Warnings::default();
    for (i, l) in text.lines().enumerate().skip(8) {
        let line = i + 1;
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split(',').collect();
        if f.len() < 16 {
            return Err(SkyError::new(ErrorKind::TooFewFields {
                expected: 16,
                found: f.len(),
            })
            .at_line(line));
        }
        let year: i32 = num(line, &f, 0, "year")?;
        let month: u32 = num(line, &f, 1, "month")?;
        let day: u32 = num(line, &f, 2, "day")?;
        check_date(line, month, day, 2)?;
        let h: i32 = num(line, &f, 3, "hour")?;
        let minute: i32 = num(line, &f, 4, "minute")?;
        if !(1..=24).contains(&h) {
            return Err(field_err(line, 4, "hour", "out of range 1..=24", f[3]));
        }
        let hour = if per_hour == 1 {
            (h - 1) as f32 + 0.5
        } else {
            (h - 1) as f32 + minute as f32 * (1. / 60.)
        } as f64;
        let dew: f64 = num(line, &f, 7, "dew point temperature")?;
        let dew_point = if (dew as f32) == 99.9f32 {
            None
        } else {
            Some(dew as f32 as f64)
        };
        let mut irr = |index: usize, name: &'static str| -> Result<f64, SkyError> {
            let v: f64 = num(line, &f, index, name)?;
            if v >= 9999. {
                warnings.add(WarningKind::MissingIrradiance, line);
                return Ok(0.);
            }
            Ok(v as f32 as f64)
        };
        let direct = irr(14, "direct normal irradiance")?;
        let diffuse = irr(15, "diffuse horizontal irradiance")?;
        if month == 2 && day == 29 {
            warnings.add(WarningKind::LeapDay, line);
        }
        records.push(Record {
            year: Some(year),
            month,
            day,
            hour,
            direct,
            diffuse,
            dew_point,
            line,
        });
    }
    Ok(Weather {
        path: None,
        format: WeatherFormat::Epw,
        location,
        direct_kind: DirectKind::Normal,
        records,
        warnings: warnings.finish(),
    })
}

/// Splits one CSV line, honouring double quotes.
fn split_csv(l: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut start, mut quoted) = (0, false);
    for (i, c) in l.char_indices() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => {
                out.push(l[start..i].trim_matches('"'));
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(l[start..].trim_matches('"'));
    out
}

/// Parses a TMY3 CSV: a site line (id, name, state, time zone, latitude,
/// longitude, elevation), a column-name line, then hour-ending records.
pub fn parse_tmy3(text: &str) -> Result<Weather, SkyError> {
    let mut lines = text.lines();
    let site = split_csv(lines.next().unwrap_or(""));
    if site.len() < 7 {
        return Err(SkyError::new(ErrorKind::TooFewFields {
            expected: 7,
            found: site.len(),
        })
        .at_line(1));
    }
    let tz: f32 = num(1, &site, 3, "time zone")?;
    let latitude: f64 = num(1, &site, 4, "latitude")?;
    let longitude_east: f64 = num(1, &site, 5, "longitude")?;
    let elevation: f64 = num(1, &site, 6, "elevation")?;
    if !(-90.0..=90.0).contains(&latitude) {
        return Err(field_err(
            1,
            5,
            "latitude",
            "out of range -90..=90",
            site[4],
        ));
    }
    let names = split_csv(lines.next().unwrap_or(""));
    let col = |prefix: &str| -> Result<usize, SkyError> {
        names
            .iter()
            .position(|n| n.starts_with(prefix))
            .ok_or_else(|| header_err(2, &format!("a column \"{prefix}...\""), &names.join(",")))
    };
    let (c_date, c_time) = (col("Date (MM/DD/YYYY)")?, col("Time (HH:MM)")?);
    let (c_dni, c_dhi, c_dew) = (
        col("DNI (W/m^2)")?,
        col("DHI (W/m^2)")?,
        col("Dew-point (C)")?,
    );
    let location = Location {
        place: format!("{} {}", site[1].trim(), site[2].trim())
            .trim()
            .to_string(),
        latitude,
        longitude_west: -longitude_east,
        meridian_west: -15. * tz as f64,
        elevation,
    };
    let mut records = Vec::new();
    let mut warnings = Warnings::default();
    for (i, l) in text.lines().enumerate().skip(2) {
        let line = i + 1;
        if l.trim().is_empty() {
            continue;
        }
        let f = split_csv(l);
        let date = f.get(c_date).copied().unwrap_or("");
        let d: Vec<&str> = date.split('/').collect();
        if d.len() != 3 {
            return Err(field_err(line, c_date + 1, "date", "not MM/DD/YYYY", date));
        }
        let month: u32 = num(line, &d, 0, "date")
            .map_err(|_| field_err(line, c_date + 1, "date", "not MM/DD/YYYY", date))?;
        let day: u32 = num(line, &d, 1, "date")
            .map_err(|_| field_err(line, c_date + 1, "date", "not MM/DD/YYYY", date))?;
        let year: i32 = num(line, &d, 2, "date")
            .map_err(|_| field_err(line, c_date + 1, "date", "not MM/DD/YYYY", date))?;
        check_date(line, month, day, c_date + 1)
            .map_err(|_| field_err(line, c_date + 1, "date", "not a valid date", date))?;
        let time = f.get(c_time).copied().unwrap_or("");
        let (hh, mm) = time
            .split_once(':')
            .and_then(|(h, m)| Some((h.parse::<u32>().ok()?, m.parse::<u32>().ok()?)))
            .filter(|&(h, m)| (1..=24).contains(&h) && m < 60)
            .ok_or_else(|| field_err(line, c_time + 1, "time", "not HH:MM (01:00..24:00)", time))?;
        // hour-ending stamps: the interval is the hour before
        let hour = hh as f64 - 1. + mm as f64 / 60. + 0.5;
        let mut irr = |index: usize, name: &'static str| -> Result<f64, SkyError> {
            let v: f64 = irradiance(line, &f, index, name)?;
            if v <= -9900. {
                warnings.add(WarningKind::MissingIrradiance, line);
                return Ok(0.);
            }
            Ok(v as f32 as f64)
        };
        let direct = irr(c_dni, "direct normal irradiance")?;
        let diffuse = irr(c_dhi, "diffuse horizontal irradiance")?;
        let dew: f64 = num(line, &f, c_dew, "dew point temperature")?;
        if month == 2 && day == 29 {
            warnings.add(WarningKind::LeapDay, line);
        }
        records.push(Record {
            year: Some(year),
            month,
            day,
            hour,
            direct,
            diffuse,
            dew_point: (dew > -9900.).then_some(dew as f32 as f64),
            line,
        });
    }
    Ok(Weather {
        path: None,
        format: WeatherFormat::Tmy3,
        location,
        direct_kind: DirectKind::Normal,
        records,
        warnings: warnings.finish(),
    })
}

#[derive(Default)]
struct Warnings {
    list: Vec<(WarningKind, usize, usize)>,
}

impl Warnings {
    fn add(&mut self, kind: WarningKind, line: usize) {
        if let Some(w) = self.list.iter_mut().find(|w| w.0 == kind) {
            w.1 += 1;
        } else {
            self.list.push((kind, 1, line));
        }
    }

    fn finish(self) -> Vec<Warning> {
        self.list
            .into_iter()
            .map(|(kind, count, first_line)| Warning {
                kind,
                count,
                first_line,
                message: describe(kind, count),
            })
            .collect()
    }
}

fn describe(kind: WarningKind, count: usize) -> String {
    let what = match kind {
        WarningKind::MeridianFarFromLongitude => {
            "longitude and time-zone meridian are more than 30 degrees apart (east/west sign mistake?)"
        }
        WarningKind::DirectWithSunDown => "direct irradiance above 0 with the sun below the horizon",
        WarningKind::AboveExtraterrestrial => "irradiance above the extraterrestrial value",
        WarningKind::NegativeIrradiance => "negative irradiance",
        WarningKind::MissingIrradiance => "missing irradiance, taken as 0",
        WarningKind::LeapDay => "February 29 present",
    };
    if kind == WarningKind::MeridianFarFromLongitude {
        what.to_string()
    } else {
        format!(
            "{what}: {count} time step{}",
            if count == 1 { "" } else { "s" }
        )
    }
}

/// Checks that need the solar position: sign mistakes, direct sun at
/// night, irradiance above extraterrestrial, negative values.
pub fn check(w: &Weather) -> Vec<Warning> {
    let mut out = Warnings::default();
    let loc = &w.location;
    let mut d = (loc.longitude_west - loc.meridian_west).abs() % 360.;
    if d > 180. {
        d = 360. - d;
    }
    if d > 30. {
        out.add(WarningKind::MeridianFarFromLongitude, 1);
    }
    let site = loc.site();
    for r in &w.records {
        let jd = solar::jdate(r.month, r.day);
        let sun = solar::radiance_position(&site, jd, r.hour);
        if r.direct > 0. && sun.altitude <= -(0.533f64 / 2.).to_radians() {
            out.add(WarningKind::DirectWithSunDown, r.line);
        }
        let e0 = crate::perez::eccentricity(jd);
        let dn = match w.direct_kind {
            DirectKind::Normal => r.direct,
            DirectKind::Horizontal => 0.,
        };
        if dn > 1367. * e0 || r.diffuse > 1367. * e0 {
            out.add(WarningKind::AboveExtraterrestrial, r.line);
        }
        if r.direct < 0. || r.diffuse < 0. {
            out.add(WarningKind::NegativeIrradiance, r.line);
        }
    }
    let mut v = out.finish();
    if let Some(m) = v
        .iter_mut()
        .find(|w| w.kind == WarningKind::MeridianFarFromLongitude)
    {
        m.message = format!(
            "longitude {} W and time-zone meridian {} W are more than 30 degrees apart (east/west sign mistake?)",
            loc.longitude_west, loc.meridian_west
        );
    }
    v
}
