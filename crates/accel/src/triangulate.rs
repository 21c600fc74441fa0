//! Polygon triangulation: ear clipping in the polygon's plane, for convex
//! and concave polygons and for Radiance's holes.
//!
//! Radiance has no separate hole list: a polygon with a hole runs out to
//! the hole along a seam, around the hole in the opposite sense, and back
//! along the same seam, so seam vertices appear twice. Ear clipping handles
//! such weakly simple polygons when a vertex that coincides with a corner of
//! a candidate ear is not counted as "inside" it; that is the rule here.
//! Output triangles keep the polygon's winding (its Radiance front side).

/// Triangulates a polygon given by its vertices in order; returns index
/// triples into `verts`. Collinear (zero-area) pieces produce no triangle.
pub fn triangulate(verts: &[[f64; 3]]) -> Vec<[usize; 3]> {
    let n = verts.len();
    if n < 3 {
        return Vec::new();
    }
    // Newell normal picks the projection plane.
    let mut nn = [0.0f64; 3];
    for i in 0..n {
        let a = verts[i];
        let b = verts[(i + 1) % n];
        nn[0] += (a[1] - b[1]) * (a[2] + b[2]);
        nn[1] += (a[2] - b[2]) * (a[0] + b[0]);
        nn[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    let ax = (0..3)
        .max_by(|&i, &j| nn[i].abs().total_cmp(&nn[j].abs()))
        .unwrap_or(2);
    if nn[ax] == 0.0 {
        return Vec::new();
    }
    let (u, v) = match ax {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    // Orientation of the projection: positive area means counter-clockwise.
    let sign = nn[ax].signum();
    let p: Vec<[f64; 2]> = verts.iter().map(|q| [q[u], q[v]]).collect();
    let scale = p
        .iter()
        .flat_map(|q| q.iter().map(|c| c.abs()))
        .fold(0.0f64, f64::max)
        .max(1e-300);
    let eps = 1e-14 * scale * scale;
    let cross = |a: usize, b: usize, c: usize| -> f64 {
        ((p[b][0] - p[a][0]) * (p[c][1] - p[a][1]) - (p[b][1] - p[a][1]) * (p[c][0] - p[a][0]))
            * sign
    };
    let same = |a: usize, b: usize| p[a] == p[b];
    let mut idx: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0usize;
    while idx.len() > 3 {
        guard += 1;
        if guard > 4 * n * n + 16 {
            break;
        }
        let m = idx.len();
        let mut clipped = false;
        // Drop zero-area corners first (collinear runs and spikes that
        // double back on themselves cover no area).
        for k in 0..m {
            let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            if cross(a, b, c).abs() <= eps {
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if clipped {
            continue;
        }
        for k in 0..m {
            let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            if cross(a, b, c) <= eps {
                continue;
            }
            let blocked = idx.iter().any(|&q| {
                q != a
                    && q != b
                    && q != c
                    && !same(q, a)
                    && !same(q, b)
                    && !same(q, c)
                    && in_triangle(&p, sign, a, b, c, q)
            });
            if !blocked {
                out.push([a, b, c]);
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            // Not simple (self-intersecting): clip the most convex corner
            // so that the area is still covered as well as it can be.
            let k = (0..m)
                .max_by(|&i, &j| {
                    let f = |k: usize| cross(idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
                    f(i).total_cmp(&f(j))
                })
                .unwrap_or(0);
            let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            if cross(a, b, c) > eps {
                out.push([a, b, c]);
            }
            idx.remove(k);
        }
    }
    if idx.len() == 3 && cross(idx[0], idx[1], idx[2]) > eps {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
}

fn in_triangle(p: &[[f64; 2]], sign: f64, a: usize, b: usize, c: usize, q: usize) -> bool {
    let e = |i: usize, j: usize| {
        ((p[j][0] - p[i][0]) * (p[q][1] - p[i][1]) - (p[j][1] - p[i][1]) * (p[q][0] - p[i][0]))
            * sign
    };
    e(a, b) >= 0.0 && e(b, c) >= 0.0 && e(c, a) >= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(v: &[[f64; 3]], t: &[[usize; 3]]) -> f64 {
        t.iter()
            .map(|&[a, b, c]| {
                let (p, q, r) = (v[a], v[b], v[c]);
                ((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])) / 2.0
            })
            .sum()
    }

    #[test]
    fn convex_and_concave() {
        let sq = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let t = triangulate(&sq);
        assert_eq!(t.len(), 2);
        assert!((area(&sq, &t) - 1.0).abs() < 1e-12);
        // An L shape (concave), area 3.
        let l = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 2.0, 0.0],
            [0.0, 2.0, 0.0],
        ];
        let t = triangulate(&l);
        assert_eq!(t.len(), 4);
        assert!((area(&l, &t) - 3.0).abs() < 1e-12);
        // Clockwise winding keeps its (negative) orientation.
        let cw: Vec<_> = l.iter().rev().cloned().collect();
        let t = triangulate(&cw);
        assert!((area(&cw, &t) + 3.0).abs() < 1e-12);
    }

    #[test]
    fn hole_with_seam() {
        // 4x4 square with a 2x2 hole, joined by a seam from (0,0) to (1,1).
        let v = [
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
        let t = triangulate(&v);
        assert!((area(&v, &t) - 12.0).abs() < 1e-9, "{}", area(&v, &t));
        // No triangle covers the hole's centre.
        for &[a, b, c] in &t {
            let inside = |q: [f64; 2]| {
                let e = |i: [f64; 3], j: [f64; 3]| {
                    (j[0] - i[0]) * (q[1] - i[1]) - (j[1] - i[1]) * (q[0] - i[0])
                };
                e(v[a], v[b]) > 0.0 && e(v[b], v[c]) > 0.0 && e(v[c], v[a]) > 0.0
            };
            assert!(!inside([2.0, 2.0]));
        }
    }

    #[test]
    fn degenerate_gives_nothing() {
        let line = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert!(triangulate(&line).is_empty());
        assert!(triangulate(&line[..2]).is_empty());
    }
}
