//! Sensor grids laid over floor polygons: regular points in the
//! polygon's plane, kept inside the polygon shrunk by a margin, lifted a
//! height above it.
//!
//! The rules, as `[[sensors]] from` and `daylight scene rays grid`
//! document them:
//!
//! - **Axes.** A horizontal polygon (its normal within 1e-9 of ±Z) gets
//!   a grid along +X and +Y; any other polygon a grid along its longest
//!   edge and the in-plane direction across it.
//! - **Side.** Points face and are lifted to the side of the normal with
//!   positive Z (up, for a horizontal floor, whichever way its vertices
//!   turn). A vertical polygon keeps the normal its vertex order gives
//!   (right-hand rule, as Radiance's).
//! - **Positions.** The grid's cells, `spacing` wide, tile the polygon's
//!   bounding rectangle in those axes, centred in it: a 6 m room with 1 m
//!   spacing gets points at 0.5 .. 5.5 (`floor(width / spacing)` cells a
//!   row, at least one). A cell's centre is a point when it lies inside
//!   the polygon (even-odd rule, so concave polygons work) and at least
//!   `margin` from every edge (to within 1e-9 of the polygon's size).
//! - **Holes.** A hole cut by Radiance's seam convention (the outline runs
//!   to the hole and back along the same seam) falls outside under the
//!   even-odd rule, so it gets no point; points within `margin` of the
//!   seam itself are dropped as near any other edge.
//! - **Area.** Every point carries its whole cell, `spacing²`, even a cell
//!   that the polygon's edge or margin clips: the grid's total area is
//!   then `points × spacing²`, not the polygon's own area.

use crate::error::{ErrorKind, Result, SceneError};
use crate::scene::Scene;
use crate::sensors::Sensor;

/// How to lay a grid over a floor polygon; lengths in the scene's units.
#[derive(Clone, Copy, Debug)]
pub struct GridSpec {
    /// Distance between neighbouring points (> 0).
    pub spacing: f64,
    /// Height of the points above the floor, along its normal turned up.
    pub height: f64,
    /// Minimum distance from every edge of the polygon (>= 0).
    pub margin: f64,
}

impl GridSpec {
    /// The area each point stands for: `spacing²`, in the scene's units
    /// squared.
    pub fn cell_area(&self) -> f64 {
        self.spacing * self.spacing
    }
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

/// The grid's frame of a polygon: origin, the two in-plane axes and the
/// normal the points face.
struct Frame {
    o: [f64; 3],
    u: [f64; 3],
    v: [f64; 3],
    n: [f64; 3],
}

/// The frame of the grid over `vertices`; `None` for a polygon of zero
/// area.
fn frame(vertices: &[[f64; 3]]) -> Option<Frame> {
    // Newell's normal: the polygon's area vector, robust to concave and
    // slightly non-planar outlines.
    let mut n = [0.0; 3];
    for i in 0..vertices.len() {
        let a = vertices[i];
        let b = vertices[(i + 1) % vertices.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    if dot(n, n) <= 0.0 || !n.iter().all(|c| c.is_finite()) {
        return None;
    }
    let mut n = unit(n);
    if n[2] < 0.0 {
        n = n.map(|c| -c);
    }
    let o = vertices[0];
    let u = if n[2] > 1.0 - 1e-9 {
        n = [0.0, 0.0, 1.0];
        [1.0, 0.0, 0.0]
    } else {
        let mut best = [0.0; 3];
        let mut len = 0.0;
        for i in 0..vertices.len() {
            let e = sub(vertices[(i + 1) % vertices.len()], vertices[i]);
            let e = sub(e, n.map(|c| c * dot(e, n)));
            if dot(e, e) > len {
                len = dot(e, e);
                best = e;
            }
        }
        if len <= 0.0 {
            return None;
        }
        unit(best)
    };
    let v = cross(n, u);
    Some(Frame { o, u, v, n })
}

/// Lays a sensor grid over a polygon (vertices in order, planar), by the
/// rules of the module's documentation; every point stands for
/// [`GridSpec::cell_area`]. An empty result (a margin that leaves
/// nothing) is not an error here: the caller names its own key.
pub fn grid_on_polygon(vertices: &[[f64; 3]], spec: &GridSpec) -> Result<Vec<Sensor>> {
    let bad = |m: String| SceneError::new(ErrorKind::BadSensor(m));
    if vertices.len() < 3 {
        return Err(bad(format!(
            "a grid polygon needs at least 3 vertices, this one has {}",
            vertices.len()
        )));
    }
    if !(spec.spacing > 0.0 && spec.spacing.is_finite()) {
        return Err(bad(format!(
            "grid spacing {}: expected a finite length above 0",
            spec.spacing
        )));
    }
    if !(spec.margin >= 0.0 && spec.margin.is_finite()) {
        return Err(bad(format!(
            "grid margin {}: expected a finite length of 0 or more",
            spec.margin
        )));
    }
    if !(spec.height >= 0.0 && spec.height.is_finite()) {
        return Err(bad(format!(
            "grid height {}: expected a finite length of 0 or more",
            spec.height
        )));
    }
    let Frame { o, u, v, n } =
        frame(vertices).ok_or_else(|| bad("the grid polygon has zero area".into()))?;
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
    let size = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt();
    let s = spec.spacing;
    let cells = |w: f64| ((w / s + 1e-9).floor() as usize).max(1);
    let (nx, ny) = (cells(hi[0] - lo[0]), cells(hi[1] - lo[1]));
    // Centre the cells in the bounding rectangle.
    let sx = lo[0] + 0.5 * (hi[0] - lo[0] - (nx as f64 - 1.0) * s);
    let sy = lo[1] + 0.5 * (hi[1] - lo[1] - (ny as f64 - 1.0) * s);
    let tol = 1e-9 * size;
    let mut out = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let q = [sx + i as f64 * s, sy + j as f64 * s];
            if !inside(&pts, q) || edge_distance(&pts, q) + tol < spec.margin {
                continue;
            }
            let p = [0, 1, 2].map(|k| o[k] + q[0] * u[k] + q[1] * v[k] + spec.height * n[k]);
            out.push(Sensor { pos: p, dir: n });
        }
    }
    Ok(out)
}

/// The polygons of `scene` that `name` picks, in scene order: those whose
/// identifier is `name`, whose modifier is `name`, or whose material (the
/// end of the modifier chain, aliases followed) is named `name`.
pub fn matching_polygons<'a>(scene: &'a Scene, name: &str) -> Vec<&'a crate::Primitive> {
    scene
        .primitives
        .iter()
        .enumerate()
        .filter(|(i, p)| {
            p.kind == "polygon"
                && (p.name == name
                    || p.modifier == name
                    || scene
                        .material_of(*i)
                        .is_some_and(|m| scene.primitives[m].name == name))
        })
        .map(|(_, p)| p)
        .collect()
}

/// Up to `k` names that a polygon of `scene` answers to (identifiers and
/// modifiers, each once), nearest to `name` first by edit distance: the
/// hint of an error when `name` matches nothing.
pub fn nearest_polygon_names(scene: &Scene, name: &str, k: usize) -> Vec<String> {
    let mut names: Vec<&str> = Vec::new();
    for p in scene.primitives.iter().filter(|p| p.kind == "polygon") {
        for n in [p.modifier.as_str(), p.name.as_str()] {
            if !names.contains(&n) {
                names.push(n);
            }
        }
    }
    let mut d: Vec<(usize, &str)> = names.iter().map(|n| (edit_distance(n, name), *n)).collect();
    d.sort();
    d.into_iter().take(k).map(|(_, n)| n.to_string()).collect()
}

/// Levenshtein distance over characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for j in 0..b.len() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != b[j]))
                .min(row[j] + 1)
                .min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Even-odd point-in-polygon test.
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

/// Distance from `q` to the nearest edge of `poly`.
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

    fn spec(spacing: f64, height: f64, margin: f64) -> GridSpec {
        GridSpec {
            spacing,
            height,
            margin,
        }
    }

    fn xy(g: &[Sensor]) -> Vec<[f64; 2]> {
        g.iter().map(|s| [s.pos[0], s.pos[1]]).collect()
    }

    /// Hand computation: a 6 x 8 rectangle, 1 spacing: 6 x 8 cells centred
    /// at 0.5 .. 5.5 by 0.5 .. 7.5, row by row (x fastest), at z = 0.8.
    #[test]
    fn rectangle_by_hand() {
        let floor = [
            [0.0, 0.0, 0.0],
            [6.0, 0.0, 0.0],
            [6.0, 8.0, 0.0],
            [0.0, 8.0, 0.0],
        ];
        let g = grid_on_polygon(&floor, &spec(1.0, 0.8, 0.0)).unwrap();
        let mut want = Vec::new();
        for j in 0..8 {
            for i in 0..6 {
                want.push([0.5 + i as f64, 0.5 + j as f64]);
            }
        }
        assert_eq!(xy(&g), want);
        assert!(g
            .iter()
            .all(|s| s.pos[2] == 0.8 && s.dir == [0.0, 0.0, 1.0]));
        // Margin 0.6: the outer ring (0.5 from an edge) goes, 4 x 6 stay.
        let g = grid_on_polygon(&floor, &spec(1.0, 0.8, 0.6)).unwrap();
        assert_eq!(g.len(), 24);
        assert!(xy(&g).iter().all(|p| p[0] >= 1.5 && p[0] <= 4.5));
        // Margin exactly 0.5 keeps the ring (at least `margin` away).
        assert_eq!(
            grid_on_polygon(&floor, &spec(1.0, 0.8, 0.5)).unwrap().len(),
            48
        );
        // A margin of 3 leaves nothing: a 6-wide room's centre line is 3
        // from the walls, but no cell centre lies on it.
        assert!(grid_on_polygon(&floor, &spec(1.0, 0.8, 3.0))
            .unwrap()
            .is_empty());
        // Reversed winding (normal down) still faces and lifts up, and the
        // axes stay x and y whatever the first edge.
        let rev: Vec<_> = floor.iter().rev().cloned().collect();
        let r = grid_on_polygon(&rev, &spec(1.0, 0.8, 0.0)).unwrap();
        assert_eq!(xy(&r), want);
        assert!(r
            .iter()
            .all(|s| s.pos[2] == 0.8 && s.dir == [0.0, 0.0, 1.0]));
        // Areas sum: 48 cells of 1.
        assert_eq!(48.0 * spec(1.0, 0.8, 0.0).cell_area(), 6.0 * 8.0);
    }

    /// An L of three 2 x 2 squares (x 0..4 by y 0..2, and x 0..2 by
    /// y 2..4), spacing 0.5: each square holds 4 x 4 cells, 48 in all;
    /// none in the missing square x 2..4, y 2..4.
    #[test]
    fn l_shape_by_hand() {
        let l = [
            [0.0, 0.0, 1.0],
            [4.0, 0.0, 1.0],
            [4.0, 2.0, 1.0],
            [2.0, 2.0, 1.0],
            [2.0, 4.0, 1.0],
            [0.0, 4.0, 1.0],
        ];
        let g = grid_on_polygon(&l, &spec(0.5, 0.75, 0.0)).unwrap();
        let mut want = Vec::new();
        for j in 0..8 {
            for i in 0..8 {
                let p = [0.25 + 0.5 * i as f64, 0.25 + 0.5 * j as f64];
                if p[0] < 2.0 || p[1] < 2.0 {
                    want.push(p);
                }
            }
        }
        assert_eq!(want.len(), 48);
        assert_eq!(xy(&g), want);
        assert!(g.iter().all(|s| s.pos[2] == 1.75));
        // Margin 0.3, by hand: cells 0.25 from an outer wall go (x or y
        // at 0.25 or 3.75), and so do those 0.25 from the inner corner's
        // edges (x = 1.75 above y = 2, y = 1.75 right of x = 2); the cell
        // at (1.75, 1.75) is sqrt(0.125) = 0.354 from the corner: kept.
        // Bottom arm 6 + 6 + 3, top arm 3 x 2: 21.
        let g = grid_on_polygon(&l, &spec(0.5, 0.75, 0.3)).unwrap();
        let kept: Vec<_> = want
            .iter()
            .copied()
            .filter(|p| p.iter().all(|&c| c != 0.25 && c != 3.75))
            .filter(|p| !((p[0] == 1.75 && p[1] > 2.0) || (p[1] == 1.75 && p[0] > 2.0)))
            .collect();
        assert_eq!(kept.len(), 21);
        assert_eq!(xy(&g), kept);
    }

    /// A hole cut by a seam (outline, then in to the hole and round it
    /// the other way, back along the seam) gets no point.
    #[test]
    fn seam_hole_is_outside() {
        let p = [
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [4.0, 4.0, 0.0],
            [0.0, 4.0, 0.0],
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 3.0, 0.0],
            [3.0, 3.0, 0.0],
            [3.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        let g = grid_on_polygon(&p, &spec(1.0, 0.0, 0.0)).unwrap();
        // 16 cells, the 4 of the hole (1.5..2.5 squared) gone.
        assert_eq!(g.len(), 12);
        assert!(xy(&g)
            .iter()
            .all(|q| !(q[0] > 1.0 && q[0] < 3.0 && q[1] > 1.0 && q[1] < 3.0)));
    }

    /// A tilted polygon: axes along its longest edge, the side with +z.
    #[test]
    fn tilted_polygon_faces_up() {
        // A 4 x 2 ramp rising along y at 45 degrees, vertices turning so
        // that Newell's normal points down: the grid faces up anyway.
        let h = 2.0 / 2f64.sqrt();
        let ramp = [[0.0, 0.0, 0.0], [0.0, h, h], [4.0, h, h], [4.0, 0.0, 0.0]];
        let g = grid_on_polygon(&ramp, &spec(1.0, 0.5, 0.0)).unwrap();
        assert_eq!(g.len(), 8);
        let n = [0.0, -(0.5f64.sqrt()), 0.5f64.sqrt()];
        for s in &g {
            assert!(
                (0..3).all(|k| (s.dir[k] - n[k]).abs() < 1e-12),
                "{:?}",
                s.dir
            );
        }
        // Along the 4-long edge (x) at 0.5 .. 3.5; across it at 0.5, 1.5
        // down the slope, each lifted 0.5 along the normal.
        let mut xs: Vec<f64> = g.iter().map(|s| s.pos[0]).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        assert_eq!(xs.len(), 4);
        assert!((xs[0] - 0.5).abs() < 1e-12 && (xs[3] - 3.5).abs() < 1e-12);
        for s in &g {
            let t = (s.pos[1] - 0.5 * n[1]) * 2f64.sqrt();
            assert!((t - 0.5).abs() < 1e-9 || (t - 1.5).abs() < 1e-9, "{t}");
        }
    }

    #[test]
    fn polygons_by_name_modifier_or_material() {
        let text = "void plastic grey 0 0 5 .5 .5 .5 0 0\n\
                    void alias floor_mat grey\n\
                    floor_mat polygon floor_a 0 0 9 0 0 0 1 0 0 1 1 0\n\
                    grey polygon floor_b 0 0 9 0 0 0 1 0 0 1 1 0\n\
                    grey polygon wall 0 0 9 0 0 0 1 0 0 1 0 1\n";
        let s = crate::parse_str(text, std::path::Path::new("t.rad"), &Default::default()).unwrap();
        let names = |n: &str| -> Vec<String> {
            matching_polygons(&s, n)
                .iter()
                .map(|p| p.name.clone())
                .collect()
        };
        assert_eq!(names("floor_a"), ["floor_a"]);
        assert_eq!(names("floor_mat"), ["floor_a"]);
        // The material at the end of the chain: through the alias too.
        assert_eq!(names("grey"), ["floor_a", "floor_b", "wall"]);
        assert!(names("flor").is_empty());
        assert_eq!(
            nearest_polygon_names(&s, "flor_a", 2),
            ["floor_a", "floor_b"]
        );
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn bad_specs() {
        let sq = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
        for s in [
            spec(0.0, 0.8, 0.0),
            spec(-1.0, 0.8, 0.0),
            spec(f64::NAN, 0.8, 0.0),
            spec(f64::INFINITY, 0.8, 0.0),
            spec(1.0, -0.1, 0.0),
            spec(1.0, 0.8, -0.1),
            spec(1.0, 0.8, f64::NAN),
        ] {
            assert!(grid_on_polygon(&sq, &s).is_err(), "{s:?}");
        }
        let line = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert!(grid_on_polygon(&line, &spec(1.0, 0.8, 0.0)).is_err());
        assert!(grid_on_polygon(&sq[..2], &spec(1.0, 0.8, 0.0)).is_err());
    }
}
