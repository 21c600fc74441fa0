//! Occupancy schedules: which time steps of a year count for the metrics.
//!
//! Time steps are hourly from 1 January 0:00 local standard time (as the
//! pipeline's 8760-step years: step `i` covers clock hour `i % 24` to
//! `i % 24 + 1` of day `i / 24`, Feb 29 skipped). The default schedule is
//! occupied from 8:00 to 18:00 every day: the ten steps starting at 8, ...,
//! 17 (3650 hours a year), which is also the occupancy LM-83 prescribes for
//! sDA and ASE (8 am to 6 pm local standard time) and the count honeybee's
//! default schedule gives. A schedule can also be read from a CSV file of
//! one 0/1 value per step (honeybee and EnergyPlus-style exports).

use std::path::Path;

use crate::error::{MetricsError, Result};

/// Which time steps are occupied.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Schedule {
    occupied: Vec<bool>,
}

impl Schedule {
    /// Every one of `steps` steps occupied.
    pub fn always(steps: usize) -> Schedule {
        Schedule {
            occupied: vec![true; steps],
        }
    }

    /// Occupied on every day from clock hour `start` (inclusive) to `end`
    /// (exclusive), for `steps` hourly steps: step `i` is occupied when
    /// `start <= i % 24 < end`. `Schedule::daily(8760, 8, 18)` is the default.
    pub fn daily(steps: usize, start: u32, end: u32) -> Result<Schedule> {
        if start >= end || end > 24 {
            return Err(MetricsError::parameter(format!(
                "occupancy from {start}:00 to {end}:00: need 0 <= start < end <= 24"
            )));
        }
        Ok(Schedule {
            occupied: (0..steps)
                .map(|i| {
                    let h = (i % 24) as u32;
                    start <= h && h < end
                })
                .collect(),
        })
    }

    /// The default office schedule, 8:00 to 18:00 every day.
    pub fn office(steps: usize) -> Schedule {
        Schedule::daily(steps, 8, 18).expect("8 < 18")
    }

    /// A schedule from explicit flags.
    pub fn from_flags(occupied: Vec<bool>) -> Schedule {
        Schedule { occupied }
    }

    /// Reads a CSV of 0/1 values, one per step: one value per line or
    /// several per line separated by commas; the last field of a line is
    /// taken when a line has several fields and a value count of one per
    /// line is detected from the first data line. A first line that is not
    /// a number is a header and skipped. Values other than 0 and 1 are
    /// errors naming the line.
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Schedule> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|e| MetricsError::from(e).in_file(path))?;
        Schedule::parse_csv(&text).map_err(|e| e.in_file(path))
    }

    /// Parses the text of a schedule CSV (see [`Schedule::read_csv`]).
    pub fn parse_csv(text: &str) -> Result<Schedule> {
        let mut occupied = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let numeric = fields.iter().all(|f| f.parse::<f64>().is_ok());
            if !numeric {
                if occupied.is_empty() && n == 0 {
                    continue; // header
                }
                return Err(
                    MetricsError::parse(format!("expected 0 or 1 values, got \"{line}\""))
                        .at_line(n + 1),
                );
            }
            for f in fields {
                match f.parse::<f64>() {
                    Ok(0.0) => occupied.push(false),
                    Ok(1.0) => occupied.push(true),
                    _ => {
                        return Err(MetricsError::parse(format!(
                            "occupancy value \"{f}\": expected 0 or 1"
                        ))
                        .at_line(n + 1))
                    }
                }
            }
        }
        if occupied.is_empty() {
            return Err(MetricsError::parse("no occupancy values"));
        }
        Ok(Schedule { occupied })
    }

    /// Number of steps.
    pub fn len(&self) -> usize {
        self.occupied.len()
    }

    /// Whether the schedule has no steps.
    pub fn is_empty(&self) -> bool {
        self.occupied.is_empty()
    }

    /// Whether step `i` is occupied.
    pub fn is_occupied(&self, i: usize) -> bool {
        self.occupied.get(i).copied().unwrap_or(false)
    }

    /// Number of occupied steps.
    pub fn occupied_hours(&self) -> usize {
        self.occupied.iter().filter(|&&o| o).count()
    }

    /// The occupied step indices.
    pub fn occupied_steps(&self) -> Vec<usize> {
        (0..self.len()).filter(|&i| self.occupied[i]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn office_hours_are_3650_a_year() {
        let s = Schedule::office(8760);
        assert_eq!(s.occupied_hours(), 3650);
        assert!(!s.is_occupied(7) && s.is_occupied(8) && s.is_occupied(17) && !s.is_occupied(18));
        assert!(s.is_occupied(24 + 8));
        assert!(Schedule::daily(10, 18, 8).is_err());
        assert!(Schedule::daily(10, 0, 25).is_err());
    }

    #[test]
    fn csv_schedules_with_header_and_errors() {
        let s = Schedule::parse_csv("occupied\n0\n1\n1\n0\n").unwrap();
        assert_eq!(s.occupied_steps(), vec![1, 2]);
        let s = Schedule::parse_csv("0,1,1\n1,0,0\n").unwrap();
        assert_eq!(s.occupied_steps(), vec![1, 2, 3]);
        let e = Schedule::parse_csv("0\n1\n2\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        let e = Schedule::parse_csv("0\nyes\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(Schedule::parse_csv("").is_err());
    }
}
