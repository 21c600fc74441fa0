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
//! A line that cannot be read is an error naming file, line and field;
//! numbers must be finite (`nan`, `inf`, and `1e39`, which is infinite as
//! the `f32` it is kept as, are errors at their line). Data that reads but
//! looks wrong is not an error: it is counted in [`Warning`]s returned with
//! the data (the library never prints).
//!
//! Records that do not cover the period the file declares (an EPW's DATA
//! PERIODS; a year for `.wea` and TMY3, which declare none) are such a
//! warning ([`WarningKind::PartialPeriod`]), and [`Weather::coverage`] says
//! how many time steps were expected and found, so that a caller can refuse
//! partial weather or accept it when told to ([`Coverage::is_complete`]).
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
    /// The records do not cover the period the file declares (EPW DATA
    /// PERIODS) or, where it declares none (`.wea`, TMY3), a year: a
    /// truncated or partial file. `count` is the number of time steps
    /// missing (or in excess); [`Weather::coverage`] has the numbers.
    PartialPeriod,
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
    /// How the records cover the declared period: time steps expected
    /// and found. Weather that is not [`Coverage::is_complete`] gives no
    /// annual result; a caller should refuse it unless partial weather is
    /// asked for explicitly.
    pub coverage: Coverage,
}

/// How a file's records cover the period it declares: an EPW's DATA
/// PERIODS at its records per hour, or for `.wea` and TMY3 (which declare
/// no period) a year, 365 days (366 with February 29 present) at the rate
/// the records come at (their count per day, rounded; at least 1 an hour).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Coverage {
    /// The period, in words: `"1/1 to 12/31 (DATA PERIODS, line 8)"`,
    /// `"a year (a .wea declares no period)"`.
    pub period: String,
    /// Days in that period.
    pub days: usize,
    /// Time steps per hour it is counted at.
    pub per_hour: usize,
    /// Time steps the period holds: `days * 24 * per_hour`.
    pub expected: usize,
    /// Time steps the file holds.
    pub found: usize,
}

impl Coverage {
    /// Whether the file holds exactly the time steps of its period.
    pub fn is_complete(&self) -> bool {
        self.expected == self.found
    }

    fn new(period: String, days: usize, per_hour: usize, found: usize) -> Self {
        Coverage {
            period,
            days,
            per_hour,
            expected: days * 24 * per_hour,
            found,
        }
    }

    /// A year at the rate of `records` (formats that declare no period).
    fn year(records: &[Record], format: &str) -> Self {
        let leap = records.iter().any(|r| r.month == 2 && r.day == 29);
        let mut days: Vec<(u32, u32)> = records.iter().map(|r| (r.month, r.day)).collect();
        days.sort_unstable();
        days.dedup();
        let per_day = records.len() as f64 / days.len().max(1) as f64;
        let per_hour = ((per_day / 24.).round() as usize).max(1);
        Coverage::new(
            format!("a year ({format} declares no period)"),
            if leap { 366 } else { 365 },
            per_hour,
            records.len(),
        )
    }

    /// The warning for records that miss (or exceed) the period;
    /// `after`: the line after the last record.
    fn warning(&self, records: &[Record], after: usize) -> Option<Warning> {
        if self.is_complete() {
            return None;
        }
        let first_line = if self.found > self.expected {
            records.get(self.expected).map_or(after, |r| r.line)
        } else {
            after
        };
        let rate = if self.per_hour == 1 {
            "1 an hour".to_string()
        } else {
            format!("{} an hour", self.per_hour)
        };
        Some(Warning {
            kind: WarningKind::PartialPeriod,
            count: self.expected.abs_diff(self.found),
            first_line,
            message: format!(
                "the file holds {} time steps, but {} at {rate} is {} ({} days): \
                 partial weather, not an annual result",
                self.found, self.period, self.expected, self.days
            ),
        })
    }
}

/// The line after the last record (where missing records would be).
fn after_last(records: &[Record], text: &str) -> usize {
    records
        .last()
        .map_or(text.lines().count() + 1, |r| r.line + 1)
}

/// 0-based day of a non-leap year of `month/day` (February 29 counts as
/// February 28).
fn day_of_year(month: u32, day: u32) -> Option<usize> {
    const DAYS: [u32; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    if !(1..=12).contains(&month) || day < 1 || day > DAYS[month as usize - 1] + (month == 2) as u32
    {
        return None;
    }
    let before: u32 = DAYS[..month as usize - 1].iter().sum();
    Some((before + day.min(DAYS[month as usize - 1]) - 1) as usize)
}

/// Parses an EPW DATA PERIODS date, `" 1/ 1"` or `"1/1/1999"`.
fn period_date(s: &str) -> Option<(u32, u32)> {
    let mut p = s.trim().split('/');
    let m = p.next()?.trim().parse().ok()?;
    let d = p.next()?.trim().parse().ok()?;
    Some((m, d))
}

/// The coverage an EPW's DATA PERIODS line (`g`, fields; `line`, its
/// number) declares, at `per_hour`; a year if its dates do not read.
fn epw_coverage(g: &[&str], line: usize, per_hour: usize, records: &[Record]) -> Coverage {
    let leap = records.iter().any(|r| r.month == 2 && r.day == 29);
    let periods: usize = g
        .get(1)
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(1)
        .max(1);
    let mut days = 0;
    let mut words = Vec::new();
    for k in 0..periods {
        let (Some(a), Some(b)) = (g.get(5 + 4 * k), g.get(6 + 4 * k)) else {
            return Coverage::new(
                format!("a year (DATA PERIODS, line {line}, lists fewer than {periods} periods)"),
                if leap { 366 } else { 365 },
                per_hour,
                records.len(),
            );
        };
        let (Some((ma, da)), Some((mb, db))) = (period_date(a), period_date(b)) else {
            return Coverage::new(
                format!(
                    "a year (the dates {:?} to {:?} of DATA PERIODS, line {line}, do not read)",
                    a.trim(),
                    b.trim()
                ),
                if leap { 366 } else { 365 },
                per_hour,
                records.len(),
            );
        };
        let (Some(s), Some(e)) = (day_of_year(ma, da), day_of_year(mb, db)) else {
            return Coverage::new(
                format!("a year (DATA PERIODS, line {line}, has no such dates as {ma}/{da} to {mb}/{db})"),
                if leap { 366 } else { 365 },
                per_hour,
                records.len(),
            );
        };
        // a period may run over the new year
        let contains = |d: usize| {
            if s <= e {
                (s..=e).contains(&d)
            } else {
                d >= s || d <= e
            }
        };
        let n = if s <= e { e - s + 1 } else { 365 - s + e + 1 };
        // February 29 counts where the records have it and the period spans it
        days += n + (leap && contains(58) && contains(59)) as usize;
        words.push(format!("{ma}/{da} to {mb}/{db}"));
    }
    Coverage::new(
        format!("{} (DATA PERIODS, line {line})", words.join(", ")),
        days,
        per_hour,
        records.len(),
    )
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
    let coverage = Coverage::year(&records, "a .wea");
    let mut warnings = warnings.finish();
    warnings.extend(coverage.warning(&records, after_last(&records, text)));
    Ok(Weather {
        path: None,
        format: WeatherFormat::Wea,
        location,
        direct_kind,
        records,
        warnings,
        coverage,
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
    let mut periods: Option<(Vec<&str>, usize)> = None;
    for (i, l) in text.lines().enumerate().skip(1).take(7) {
        if l.to_ascii_uppercase().starts_with("DATA PERIODS,") {
            let g: Vec<&str> = l.split(',').collect();
            periods = Some((g.clone(), i + 1));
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
    let coverage = match &periods {
        Some((g, line)) => epw_coverage(g, *line, per_hour as usize, &records),
        None => Coverage::year(&records, "the EPW"),
    };
    let mut warnings = warnings.finish();
    warnings.extend(coverage.warning(&records, after_last(&records, text)));
    Ok(Weather {
        path: None,
        format: WeatherFormat::Epw,
        location,
        direct_kind: DirectKind::Normal,
        records,
        warnings,
        coverage,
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
    let coverage = Coverage::year(&records, "a TMY3 file");
    let mut warnings = warnings.finish();
    warnings.extend(coverage.warning(&records, after_last(&records, text)));
    Ok(Weather {
        path: None,
        format: WeatherFormat::Tmy3,
        location,
        direct_kind: DirectKind::Normal,
        records,
        warnings,
        coverage,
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
        WarningKind::PartialPeriod => "the records do not cover the declared period",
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

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures")
            .join(name)
    }

    fn epw_text() -> String {
        // The example projects' Oakland year, kept once in scenes/weather.
        let epw = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/weather/oakland.epw");
        std::fs::read_to_string(epw).unwrap()
    }

    fn partial(w: &Weather) -> Option<&Warning> {
        w.warnings
            .iter()
            .find(|x| x.kind == WarningKind::PartialPeriod)
    }

    #[test]
    fn truncated_epw_is_flagged_as_partial_weather() {
        let text = epw_text();
        let full = parse(&text, None).unwrap();
        assert!(full.coverage.is_complete(), "{:?}", full.coverage);
        assert_eq!((full.coverage.expected, full.coverage.found), (8760, 8760));
        assert!(partial(&full).is_none());
        // 4,000 of 8,760 records, the header still 1/1 to 12/31
        let cut: Vec<&str> = text.lines().take(8 + 4000).collect();
        let w = parse(&cut.join("\n"), None).unwrap();
        let c = &w.coverage;
        assert!(!c.is_complete());
        assert_eq!(
            (c.expected, c.found, c.days, c.per_hour),
            (8760, 4000, 365, 1)
        );
        assert!(c.period.contains("1/1 to 12/31"), "{}", c.period);
        let warn = partial(&w).expect("a partial-period warning");
        assert_eq!((warn.count, warn.first_line), (4760, 4009));
        assert!(
            warn.message.contains("4000") && warn.message.contains("8760"),
            "{}",
            warn.message
        );
        // a period the header declares, and records that fill it, are whole
        // The first `records` records under a header declaring January.
        let january = |records: usize| -> String {
            let lines: Vec<&str> = text
                .lines()
                .take(8 + records)
                .map(|l| {
                    if l.starts_with("DATA PERIODS") {
                        "DATA PERIODS,1,1,Data,Sunday, 1/ 1, 1/31"
                    } else {
                        l
                    }
                })
                .collect();
            lines.join("\n")
        };
        let w = parse(&january(744), None).unwrap();
        assert!(w.coverage.is_complete(), "{:?}", w.coverage);
        assert!(partial(&w).is_none());
        // more records than the period holds is partial (mislabelled) too
        let w = parse(&january(800), None).unwrap();
        let warn = partial(&w).expect("excess records");
        assert_eq!((warn.count, warn.first_line), (56, 8 + 745));
    }

    #[test]
    fn wea_and_tmy3_are_checked_against_a_year() {
        let w = read(fixture("test.wea")).unwrap();
        assert_eq!((w.coverage.expected, w.coverage.found), (8760, 56));
        assert!(partial(&w).is_some());
        for name in ["oak.wea", "723170TYA.CSV", "leap.wea"] {
            // The TMY3 CSV is kept gzipped: a plain copy for the reader.
            let file = daylight_testkit::unpacked(fixture(name));
            let w = read(file.path()).unwrap();
            assert!(w.coverage.is_complete(), "{name}: {:?}", w.coverage);
            assert!(partial(&w).is_none(), "{name}");
        }
        assert_eq!(read(fixture("leap.wea")).unwrap().coverage.expected, 8784);
    }

    #[test]
    fn non_finite_weather_numbers_are_refused_with_file_and_line() {
        let dir =
            std::env::temp_dir().join(format!("daylight-sky-nonfinite-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text = epw_text();
        for (field, bad) in [(14, "nan"), (15, "inf"), (14, "1e39"), (7, "-inf")] {
            let mut lines: Vec<String> = text.lines().take(8 + 24).map(String::from).collect();
            let mut f: Vec<String> = lines[19].split(',').map(String::from).collect();
            f[field] = bad.into();
            lines[19] = f.join(",");
            let path = dir.join("bad.epw");
            std::fs::write(&path, lines.join("\n")).unwrap();
            let e = read(&path).unwrap_err();
            assert_eq!(e.line, Some(20), "{bad}: {e}");
            let msg = e.to_string();
            assert!(msg.contains("bad.epw:20:") && msg.contains(bad), "{msg}");
        }
        let wea = "place x\nlatitude 37\nlongitude 122\ntime_zone 120\nsite_elevation 0\nweather_data_file_units 1\n6 21 12.5 1e39 10\n";
        let path = dir.join("bad.wea");
        std::fs::write(&path, wea).unwrap();
        let msg = read(&path).unwrap_err().to_string();
        assert!(msg.contains("bad.wea:7:") && msg.contains("1e39"), "{msg}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
