//! Plan stage: a view's `hours`, from what a user writes to the weather
//! records they name.
//!
//! Accepted forms (one string, or a list of them whose hours are joined):
//! - `"all"`: every time step of the weather file;
//! - `"daylit"`: the time steps whose sky is not black (diffuse or direct
//!   irradiance above zero in the weather file: the hours the sky matrix
//!   has light in);
//! - `"occupied"`: the occupied hours of `[metrics]` (its `occupancy`
//!   clock hours or its `occupancy_file`), 8:00 to 18:00 without
//!   `[metrics]`;
//! - `"month/day hour"`: one time step, e.g. `"6/21 12"`;
//! - ranges: `"6/21 8-18"` (clock hours 8 to 18 of one day, both ends
//!   included), `"1/1-12/31 9,12,15"` (three hours of every day of the
//!   year), `"3/1-3/31 8-10,14"`.
//!
//! An hour matches a record whose hour (as the weather file writes it,
//! e.g. 12.5 for the interval 12:00 to 13:00) has that whole part, the
//! rule a single `"6/21 12"` always followed. The records come out in
//! weather order, each once.

use daylight_sky::weather::Weather;

/// What the accepted forms are, for error messages.
pub(super) const FORMS: &str = "\"all\", \"daylit\", \"occupied\", \"month/day hour\" (\"6/21 12\"), or a range of days and hours (\"6/21 8-18\", \"1/1-12/31 9,12,15\")";

/// The weather records `specs` name, in weather order; `occupied` says
/// whether a record is in the occupied hours. On error, the spec that
/// failed and why.
pub(super) fn records(
    weather: &Weather,
    specs: &[String],
    occupied: &dyn Fn(usize) -> bool,
) -> Result<Vec<usize>, (usize, String)> {
    let n = weather.records.len();
    let mut chosen = vec![false; n];
    for (i, s) in specs.iter().enumerate() {
        let t = s.trim();
        match t {
            "all" => chosen.iter_mut().for_each(|c| *c = true),
            "daylit" => {
                for (j, r) in weather.records.iter().enumerate() {
                    if r.diffuse > 0.0 || r.direct > 0.0 {
                        chosen[j] = true;
                    }
                }
            }
            "occupied" => {
                for (j, c) in chosen.iter_mut().enumerate() {
                    if occupied(j) {
                        *c = true;
                    }
                }
            }
            _ => {
                let (days, hours) = parse_range(t).map_err(|why| (i, why))?;
                let mut any = false;
                for (j, r) in weather.records.iter().enumerate() {
                    let h = r.hour.floor() as i64;
                    if days.contains(r.month, r.day) && hours.iter().any(|&(a, b)| a <= h && h <= b)
                    {
                        chosen[j] = true;
                        any = true;
                    }
                }
                if !any {
                    return Err((i, "no such time step in the weather file".into()));
                }
            }
        }
    }
    Ok((0..n).filter(|&j| chosen[j]).collect())
}

/// Days `from ..= to` as (month, day), where `to` may be earlier in the
/// year than `from` (a range across New Year: "12/1-1/31").
struct Days {
    from: (u32, u32),
    to: (u32, u32),
}

impl Days {
    fn contains(&self, month: u32, day: u32) -> bool {
        let d = (month, day);
        if self.from <= self.to {
            self.from <= d && d <= self.to
        } else {
            d >= self.from || d <= self.to
        }
    }
}

/// `"M/D[-M/D] H[-H][,H[-H]...]"`.
fn parse_range(t: &str) -> Result<(Days, Vec<(i64, i64)>), String> {
    let (days, hours) = t
        .split_once(char::is_whitespace)
        .ok_or("expected days and hours separated by a space")?;
    let day = |s: &str| -> Result<(u32, u32), String> {
        let (m, d) = s
            .trim()
            .split_once('/')
            .ok_or_else(|| format!("{s:?} is not month/day"))?;
        let (m, d): (u32, u32) = (
            m.parse()
                .map_err(|_| format!("month {m:?} is not a number"))?,
            d.parse()
                .map_err(|_| format!("day {d:?} is not a number"))?,
        );
        if !(1..=12).contains(&m) || !(1..=31).contains(&d) {
            return Err(format!("{m}/{d} is not a day of the year"));
        }
        Ok((m, d))
    };
    let days = match days.split_once('-') {
        Some((a, b)) => Days {
            from: day(a)?,
            to: day(b)?,
        },
        None => {
            let d = day(days)?;
            Days { from: d, to: d }
        }
    };
    let hour = |s: &str| -> Result<i64, String> {
        let h: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("hour {s:?} is not a number"))?;
        if !(0.0..=24.0).contains(&h) {
            return Err(format!("hour {h} is outside 0 to 24"));
        }
        Ok(h.floor() as i64)
    };
    let mut out = Vec::new();
    for part in hours.trim().split(',') {
        out.push(match part.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (hour(a)?, hour(b)?);
                if a > b {
                    return Err(format!("hours {a}-{b} run backwards"));
                }
                (a, b)
            }
            None => {
                let h = hour(part)?;
                (h, h)
            }
        });
    }
    Ok((days, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two days of hourly records at half past each hour, with light
    /// from 6:00 to 18:00.
    fn two_days() -> Weather {
        let mut t = String::from(
            "place test\nlatitude 37.7\nlongitude 122.2\ntime_zone 120\nsite_elevation 0\nweather_data_file_units 1\n",
        );
        for (m, d) in [(6, 21), (6, 22)] {
            for h in 0..24 {
                let lit = if (6..18).contains(&h) {
                    (100, 50)
                } else {
                    (0, 0)
                };
                t += &format!("{m} {d} {h}.5 {} {}\n", lit.0, lit.1);
            }
        }
        daylight_sky::weather::parse_wea(&t).unwrap()
    }

    fn of(specs: &[&str]) -> Result<Vec<usize>, (usize, String)> {
        let s: Vec<String> = specs.iter().map(|s| s.to_string()).collect();
        records(&two_days(), &s, &|j| (8..18).contains(&(j % 24)))
    }

    #[test]
    fn every_form_names_the_records_a_person_would_count() {
        assert_eq!(of(&["all"]).unwrap().len(), 48);
        // 6:00 to 17:00 each day.
        let daylit = of(&["daylit"]).unwrap();
        assert_eq!(daylit.len(), 24);
        assert_eq!(daylit[0], 6);
        assert_eq!(daylit[12], 24 + 6);
        assert_eq!(of(&["occupied"]).unwrap().len(), 20);
        assert_eq!(of(&["6/21 12"]).unwrap(), vec![12]);
        // 8 to 18 inclusive: eleven hours.
        assert_eq!(of(&["6/21 8-18"]).unwrap(), (8..=18).collect::<Vec<_>>());
        assert_eq!(
            of(&["6/1-6/30 9,12,15"]).unwrap(),
            vec![9, 12, 15, 33, 36, 39]
        );
        assert_eq!(of(&["6/22 8-9,14"]).unwrap(), vec![32, 33, 38]);
        // A list joins, in weather order, each record once.
        assert_eq!(of(&["6/22 3", "6/21 12", "6/21 12"]).unwrap(), vec![12, 27]);
        // Across New Year.
        assert_eq!(of(&["12/1-6/21 0"]).unwrap(), vec![0]);
    }

    #[test]
    fn a_bad_spec_says_which_and_why() {
        let (i, why) = of(&["all", "sunny"]).unwrap_err();
        assert_eq!(i, 1);
        assert!(why.contains("space"), "{why}");
        let (_, why) = of(&["13/1 12"]).unwrap_err();
        assert!(why.contains("13/1"), "{why}");
        let (_, why) = of(&["6/21 18-8"]).unwrap_err();
        assert!(why.contains("backwards"), "{why}");
        let (_, why) = of(&["7/4 12"]).unwrap_err();
        assert!(why.contains("no such time step"), "{why}");
        let (_, why) = of(&["6/21 noon"]).unwrap_err();
        assert!(why.contains("noon"), "{why}");
    }
}
