//! Sensor points: `.pts` files (`x y z dx dy dz` per line, as rtrace reads
//! them). Grids laid over a floor polygon are [`crate::grid`]'s, named
//! here too.

use crate::error::{ErrorKind, Location, Result, SceneError};
use std::path::Path;

pub use crate::grid::{grid_on_polygon, GridSpec};

/// One sensor: a position and the direction it faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensor {
    /// Position.
    pub pos: [f64; 3],
    /// Direction (not necessarily unit length, as written).
    pub dir: [f64; 3],
}

/// Parses `.pts` text; blank lines and `#` comments are skipped.
pub fn parse_pts(text: &str, file: &Path) -> Result<Vec<Sensor>> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let err = |m: String| SceneError::at(Location::new(file, n + 1), ErrorKind::BadSensor(m));
        let vals: Vec<f64> = line
            .split_whitespace()
            .map(|w| {
                w.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| err(format!("not a finite number: \"{w}\"")))
            })
            .collect::<Result<_>>()?;
        if vals.len() != 6 {
            return Err(err(format!(
                "expected 6 numbers (x y z dx dy dz), found {}",
                vals.len()
            )));
        }
        if vals[3] == 0.0 && vals[4] == 0.0 && vals[5] == 0.0 {
            return Err(err("zero direction".into()));
        }
        out.push(Sensor {
            pos: [vals[0], vals[1], vals[2]],
            dir: [vals[3], vals[4], vals[5]],
        });
    }
    Ok(out)
}

/// Reads a `.pts` file.
pub fn read_pts(path: &Path) -> Result<Vec<Sensor>> {
    let text = std::fs::read_to_string(path).map_err(|source| {
        SceneError::new(ErrorKind::Io {
            path: path.to_path_buf(),
            source,
        })
    })?;
    parse_pts(&text, path)
}

/// Writes sensors as `.pts` text.
pub fn format_pts(sensors: &[Sensor]) -> String {
    let mut s = String::new();
    for p in sensors {
        s.push_str(&format!(
            "{} {} {} {} {} {}\n",
            p.pos[0], p.pos[1], p.pos[2], p.dir[0], p.dir[1], p.dir[2]
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pts_parse_and_errors() {
        let s = parse_pts("# x\n1 2 3 0 0 1\n\n4 5 6 0 1 0 # c\n", Path::new("a.pts")).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[1].pos, [4.0, 5.0, 6.0]);
        let e = parse_pts("1 2 3 0 0 1\n1 2 3 0 0\n", Path::new("a.pts")).unwrap_err();
        assert_eq!(e.location.unwrap().line, 2);
        assert!(parse_pts("1 2 nan 0 0 1", Path::new("a.pts")).is_err());
        assert!(parse_pts("1 2 3 0 0 0", Path::new("a.pts")).is_err());
    }
}
