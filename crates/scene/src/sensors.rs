//! Sensor points: `.pts` files (`x y z dx dy dz` per line, as rtrace reads
//! them) and regular grids laid over a floor polygon.
//!
//! A grid is laid in the polygon's plane along its first edge, with the
//! given spacing; a point is kept when it lies inside the polygon and at
//! least `offset` from every edge (the wall setback), then lifted `height`
//! along the polygon's normal turned to face up (+Z). Grid points sit at
//! cell centres, so a 6 m room with 1 m spacing gets points at 0.5 .. 5.5.

use crate::error::{ErrorKind, Location, Result, SceneError};
use std::path::Path;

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

/// How to lay a grid over a floor polygon.
#[derive(Clone, Copy, Debug)]
pub struct GridSpec {
    /// Distance between neighbouring points.
    pub spacing: f64,
    /// Height above the floor, along its (upward) normal.
    pub height: f64,
    /// Minimum distance from every edge of the polygon.
    pub offset: f64,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    a.map(|c| c / l)
}

/// Lays a sensor grid over a polygon (vertices in order, planar).
pub fn grid_on_polygon(vertices: &[[f64; 3]], spec: &GridSpec) -> Result<Vec<Sensor>> {
    let bad = |m: &str| SceneError::new(ErrorKind::BadSensor(m.into()));
    if vertices.len() < 3 {
        return Err(bad("a grid polygon needs at least 3 vertices"));
    }
    if !(spec.spacing > 0.0 && spec.spacing.is_finite()) {
        return Err(bad("grid spacing must be positive"));
    }
    if spec.offset.is_nan() || spec.offset < 0.0 || !spec.height.is_finite() {
        return Err(bad("grid offset must be non-negative and height finite"));
    }
    let mut n = [0.0; 3];
    for i in 0..vertices.len() {
        let a = vertices[i];
        let b = vertices[(i + 1) % vertices.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    if dot(n, n) == 0.0 {
        return Err(bad("grid polygon has zero area"));
    }
    let mut n = unit(n);
    if n[2] < 0.0 {
        n = n.map(|c| -c);
    }
    let o = vertices[0];
    let e = vertices
        .iter()
        .map(|v| sub(*v, o))
        .find(|d| dot(*d, *d) > 0.0)
        .ok_or_else(|| bad("grid polygon has zero area"))?;
    let u = unit(sub(e, n.map(|c| c * dot(e, n))));
    let v = cross(n, u);
    let pts: Vec<[f64; 2]> = vertices
        .iter()
        .map(|p| [dot(sub(*p, o), u), dot(sub(*p, o), v)])
        .collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &pts {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let nx = ((hi[0] - lo[0]) / spec.spacing).floor() as usize;
    let ny = ((hi[1] - lo[1]) / spec.spacing).floor() as usize;
    // Centre the grid within the bounding box.
    let sx = lo[0] + 0.5 * (hi[0] - lo[0] - (nx as f64 - 1.0) * spec.spacing);
    let sy = lo[1] + 0.5 * (hi[1] - lo[1] - (ny as f64 - 1.0) * spec.spacing);
    let mut out = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let q = [sx + i as f64 * spec.spacing, sy + j as f64 * spec.spacing];
            if !inside(&pts, q) || edge_distance(&pts, q) < spec.offset {
                continue;
            }
            let p = [0, 1, 2].map(|k| o[k] + q[0] * u[k] + q[1] * v[k] + spec.height * n[k]);
            out.push(Sensor { pos: p, dir: n });
        }
    }
    Ok(out)
}

fn inside(poly: &[[f64; 2]], q: [f64; 2]) -> bool {
    let mut c = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > q[1]) != (b[1] > q[1])
            && q[0] < (b[0] - a[0]) * (q[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            c = !c;
        }
        j = i;
    }
    c
}

fn edge_distance(poly: &[[f64; 2]], q: [f64; 2]) -> f64 {
    let mut d = f64::INFINITY;
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        let ab = [b[0] - a[0], b[1] - a[1]];
        let l2 = ab[0] * ab[0] + ab[1] * ab[1];
        let t = if l2 > 0.0 {
            (((q[0] - a[0]) * ab[0] + (q[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let p = [a[0] + t * ab[0] - q[0], a[1] + t * ab[1] - q[1]];
        d = d.min((p[0] * p[0] + p[1] * p[1]).sqrt());
    }
    d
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

    #[test]
    fn grid_over_room_floor() {
        let floor = [
            [0.0, 0.0, 0.0],
            [6.0, 0.0, 0.0],
            [6.0, 8.0, 0.0],
            [0.0, 8.0, 0.0],
        ];
        let spec = GridSpec {
            spacing: 1.0,
            height: 0.8,
            offset: 0.0,
        };
        let g = grid_on_polygon(&floor, &spec).unwrap();
        assert_eq!(g.len(), 48);
        assert!(g
            .iter()
            .all(|s| (s.pos[2] - 0.8).abs() < 1e-12 && s.dir == [0.0, 0.0, 1.0]));
        assert!((g[0].pos[0] - 0.5).abs() < 1e-12 && (g[0].pos[1] - 0.5).abs() < 1e-12);
        // A 0.6 m setback drops the outer ring.
        let g = grid_on_polygon(
            &floor,
            &GridSpec {
                offset: 0.6,
                ..spec
            },
        )
        .unwrap();
        assert_eq!(g.len(), 4 * 6);
        // Reversed winding (normal down) still faces up.
        let rev: Vec<_> = floor.iter().rev().cloned().collect();
        let g = grid_on_polygon(&rev, &spec).unwrap();
        assert_eq!(g.len(), 48);
        assert!(g.iter().all(|s| s.dir[2] == 1.0));
        // An L-shaped floor keeps only points inside.
        let l = [
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [4.0, 2.0, 0.0],
            [2.0, 2.0, 0.0],
            [2.0, 4.0, 0.0],
            [0.0, 4.0, 0.0],
        ];
        let g = grid_on_polygon(&l, &spec).unwrap();
        assert_eq!(g.len(), 12);
    }
}
