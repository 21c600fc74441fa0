//! Polygon triangulation in the polygon's plane, for convex and concave
//! polygons and for Radiance's holes.
//!
//! Radiance has no separate hole list: a polygon with a hole runs out to
//! the hole along a seam, around the hole in the opposite sense, and back
//! along the same seam, so seam vertices appear twice. Output triangles
//! keep the polygon's winding (its Radiance front side).
//!
//! Two methods, by size:
//!
//! - Below [`LARGE_POLYGON`] vertices, ear clipping (quadratic or worse in
//!   the vertex count, but the triangles every existing result was made
//!   with). It handles weakly simple polygons when a vertex that coincides
//!   with a corner of a candidate ear is not counted as "inside" it.
//! - From [`LARGE_POLYGON`] vertices on, a constrained Delaunay
//!   triangulation (the `spade` crate, O(n log n)) of the polygon's edges,
//!   keeping the triangles inside by the even-odd rule. A seam's two
//!   passes cancel out, so holes come out as holes. Where that cannot be
//!   trusted (edges that cross: a self-intersecting polygon; a covered area
//!   that differs from the polygon's), ear clipping does the work instead.

use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::collections::HashMap;

/// Polygons with at least this many vertices are triangulated by a
/// constrained Delaunay triangulation in O(n log n); smaller ones by ear
/// clipping.
pub const LARGE_POLYGON: usize = 64;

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
    if n >= LARGE_POLYGON {
        if let Some(t) = delaunay(&p, sign) {
            return t;
        }
    }
    ear_clip(&p, sign, eps)
}

/// Ear clipping of the projected polygon `p` (`sign`: its orientation).
fn ear_clip(p: &[[f64; 2]], sign: f64, eps: f64) -> Vec<[usize; 3]> {
    let n = p.len();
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
                    && in_triangle(p, sign, a, b, c, q)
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

/// The triangles of the projected polygon `p` (`sign`: its orientation)
/// from a constrained Delaunay triangulation of its edges, inside by the
/// even-odd rule; `None` where that cannot be trusted (crossing edges, a
/// coordinate spade refuses, a covered area unlike the polygon's).
fn delaunay(p: &[[f64; 2]], sign: f64) -> Option<Vec<[usize; 3]>> {
    let n = p.len();
    // Coincident vertices (seams) become one; `first[u]` is the first
    // polygon vertex at unique point `u`.
    let mut at: HashMap<[u64; 2], usize> = HashMap::with_capacity(n);
    let mut first = Vec::with_capacity(n);
    let mut points = Vec::with_capacity(n);
    let unique: Vec<usize> = (0..n)
        .map(|i| {
            // +0.0 and -0.0 are one point
            let key = p[i].map(|c| (c + 0.0).to_bits());
            *at.entry(key).or_insert_with(|| {
                first.push(i);
                points.push(Point2::new(p[i][0], p[i][1]));
                first.len() - 1
            })
        })
        .collect();
    if points.len() < 3 {
        return None;
    }
    // Edges passed an even number of times (both passes of a seam)
    // bound nothing; the rest are the boundary.
    let mut count: HashMap<[usize; 2], usize> = HashMap::with_capacity(n);
    for i in 0..n {
        let (a, b) = (unique[i], unique[(i + 1) % n]);
        if a != b {
            *count.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    let mut edges: Vec<[usize; 2]> = count
        .into_iter()
        .filter(|&(_, k)| k % 2 == 1)
        .map(|(e, _)| e)
        .collect();
    edges.sort_unstable(); // the same triangles on every run
                           // Inserted one by one in a biased randomized insertion order (BRIO:
                           // shuffled, then rounds doubling in size, each in Morton order, so
                           // that each point lands near the last): expected O(n log n). spade's
                           // bulk loader (a sweep around the centroid) takes seconds for points
                           // along a curve, as a polygon's are, and a plain Morton order starts
                           // with long runs of collinear points, which spade inserts in linear
                           // time each.
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for q in &points {
        lo = [lo[0].min(q.x), lo[1].min(q.y)];
        hi = [hi[0].max(q.x), hi[1].max(q.y)];
    }
    let morton = |q: &Point2<f64>| -> u64 {
        let cell = |c: f64, k: usize| {
            let t = (c - lo[k]) / (hi[k] - lo[k]).max(f64::MIN_POSITIVE);
            (t.clamp(0.0, 1.0) * 65535.0) as u64
        };
        let (x, y) = (cell(q.x, 0), cell(q.y, 1));
        (0..16).fold(0, |m, b| {
            m | (((x >> b) & 1) << (2 * b)) | (((y >> b) & 1) << (2 * b + 1))
        })
    };
    let key: Vec<u64> = points.iter().map(morton).collect();
    let m = points.len();
    let mut order: Vec<usize> = (0..m).collect();
    let mut x = 0x9E37_79B9_7F4A_7C15u64; // a fixed seed: the same triangles every run
    for i in (1..m).rev() {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        order.swap(i, (x % (i as u64 + 1)) as usize);
    }
    let (mut start, mut size) = (0, 64);
    while start < m {
        let end = (start + size).min(m);
        order[start..end].sort_by_key(|&u| key[u]);
        start = end;
        size *= 2;
    }
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::new();
    let mut handle = vec![None; points.len()];
    // `back[vertex index]`: the unique point it is
    let mut back = vec![0; points.len()];
    for &u in &order {
        let h = cdt.insert(points[u]).ok()?;
        if h.index() >= back.len() {
            return None;
        }
        back[h.index()] = u;
        handle[u] = Some(h);
    }
    if cdt.num_vertices() != points.len() {
        return None;
    }
    for [a, b] in edges {
        let (Some(a), Some(b)) = (handle[a], handle[b]) else {
            return None;
        };
        // empty: the edge crosses one added before (self-intersection)
        if cdt.try_add_constraint(a, b).is_empty() {
            return None;
        }
    }
    // Even-odd flood fill from the outside: crossing a boundary edge
    // switches between outside and inside.
    let mut inside: Vec<Option<bool>> = vec![None; cdt.num_all_faces()];
    let mut todo = Vec::new();
    for f in cdt.inner_faces() {
        for e in f.adjacent_edges() {
            if e.rev().face().is_outer() {
                let flip = cdt.is_constraint_edge(e.as_undirected().fix());
                if inside[f.fix().index()].is_none() {
                    inside[f.fix().index()] = Some(flip);
                    todo.push(f.fix());
                }
            }
        }
    }
    while let Some(h) = todo.pop() {
        let here = inside[h.index()].unwrap_or(false);
        for e in cdt.face(h).adjacent_edges() {
            let Some(g) = e.rev().face().as_inner() else {
                continue;
            };
            let flip = cdt.is_constraint_edge(e.as_undirected().fix());
            if inside[g.fix().index()].is_none() {
                inside[g.fix().index()] = Some(here ^ flip);
                todo.push(g.fix());
            }
        }
    }
    let mut out = Vec::with_capacity(n);
    let mut covered = 0.0;
    for f in cdt.inner_faces() {
        if inside[f.fix().index()] != Some(true) {
            continue;
        }
        let [a, b, c] = f.vertices().map(|v| first[back[v.fix().index()]]);
        covered += twice_area(p, a, b, c);
        // spade's faces turn counter-clockwise; keep the polygon's sense
        out.push(if sign > 0.0 { [a, b, c] } else { [a, c, b] });
    }
    // The even-odd region of a weakly simple polygon is the polygon: its
    // area is the polygon's. Otherwise (edges overlapping along a line,
    // spikes) the triangles are not trusted.
    let area: f64 = (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
        .abs();
    let tol = 1e-9 * area.max(f64::MIN_POSITIVE);
    if (covered - area).abs() > tol {
        return None;
    }
    Some(out)
}

/// Twice the (counter-clockwise positive) area of triangle `a b c` of `p`.
fn twice_area(p: &[[f64; 2]], a: usize, b: usize, c: usize) -> f64 {
    (p[b][0] - p[a][0]) * (p[c][1] - p[a][1]) - (p[b][1] - p[a][1]) * (p[c][0] - p[a][0])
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

    /// A star of `n` vertices (`n` even), radii alternating 1 and `r`:
    /// concave everywhere, area `n/2 r sin(2 pi / n)`.
    fn star(n: usize, r: f64) -> (Vec<[f64; 3]>, f64) {
        let v = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                let q = if k % 2 == 0 { 1.0 } else { r };
                [q * a.cos(), q * a.sin(), 0.0]
            })
            .collect();
        let area = n as f64 / 2.0 * r * (std::f64::consts::TAU / n as f64).sin();
        (v, area)
    }

    #[test]
    fn a_200000_vertex_polygon_triangulates_with_its_area() {
        // ear clipping took over 30 s here (quadratic); see LARGE_POLYGON
        let (v, want) = star(200_000, 0.9);
        let t = triangulate(&v);
        assert_eq!(t.len(), v.len() - 2);
        let got = area(&v, &t);
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        // every triangle keeps the polygon's (counter-clockwise) sense
        assert!(t.iter().all(|&tri| area(&v, &[tri]) > 0.0));
        // and clockwise stays clockwise
        let cw: Vec<_> = v.iter().rev().cloned().collect();
        let t = triangulate(&cw);
        assert_eq!(t.len(), v.len() - 2);
        assert!(t.iter().all(|&tri| area(&cw, &[tri]) < 0.0));
        // a comb: 50,000 teeth of 4 vertices on a spine
        let teeth = 50_000;
        let mut comb = vec![[teeth as f64, -1.0, 0.0], [teeth as f64, 0.0, 0.0]];
        for k in (0..teeth).rev() {
            let x = k as f64;
            comb.extend([
                [x + 0.75, 0.0, 0.0],
                [x + 0.75, 10.0, 0.0],
                [x + 0.25, 10.0, 0.0],
                [x + 0.25, 0.0, 0.0],
            ]);
        }
        comb.push([0.0, 0.0, 0.0]);
        comb.push([0.0, -1.0, 0.0]);
        let t = triangulate(&comb);
        let want = teeth as f64 * (1.0 + 0.5 * 10.0);
        let got = area(&comb, &t);
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        assert_eq!(t.len(), comb.len() - 2);
    }

    #[test]
    fn a_large_polygon_with_a_hole_keeps_the_hole() {
        // 200-gon of radius 4 with a 200-gon hole of radius 2, joined by a seam
        let n = 200;
        let ring = |r: f64, ccw: bool| -> Vec<[f64; 3]> {
            (0..=n)
                .map(|k| {
                    let k = if ccw { k } else { n - k };
                    let a = std::f64::consts::TAU * (k % n) as f64 / n as f64;
                    [r * a.cos(), r * a.sin(), 1.0]
                })
                .collect()
        };
        let mut v = ring(4.0, true);
        v.extend(ring(2.0, false));
        let t = triangulate(&v);
        let polygon = |r: f64| n as f64 / 2.0 * r * r * (std::f64::consts::TAU / n as f64).sin();
        let want = polygon(4.0) - polygon(2.0);
        let got = area(&v, &t);
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        for &[a, b, c] in &t {
            let e = |i: [f64; 3], j: [f64; 3], q: [f64; 2]| {
                (j[0] - i[0]) * (q[1] - i[1]) - (j[1] - i[1]) * (q[0] - i[0])
            };
            let q = [0.3, 0.2];
            assert!(!(e(v[a], v[b], q) > 0.0 && e(v[b], v[c], q) > 0.0 && e(v[c], v[a], q) > 0.0));
        }
    }

    #[test]
    fn a_genprism_cap_triangulates_with_its_area() {
        // sawtooth.rad's caps: 203 vertices, rounded corners (genprism -r)
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scene/tests/fixtures/expanded/sawtooth.rad"
        );
        let scene =
            daylight_scene::parse_files(&[path], &daylight_scene::ParseOptions::default()).unwrap();
        let caps: Vec<Vec<[f64; 3]>> = scene
            .primitives
            .iter()
            .filter(|p| p.kind == "polygon" && p.reals.len() / 3 >= LARGE_POLYGON)
            .map(|p| p.vertices().collect())
            .collect();
        assert_eq!(caps.len(), 2);
        let cross = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
            let (u, w) = (
                [0, 1, 2].map(|k| b[k] - a[k]),
                [0, 1, 2].map(|k| c[k] - a[k]),
            );
            [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ]
        };
        for v in &caps {
            // Newell's normal: twice the polygon's vector area
            let mut nn = [0.0; 3];
            for i in 0..v.len() {
                let c = cross([0.0; 3], v[i], v[(i + 1) % v.len()]);
                (0..3).for_each(|k| nn[k] += c[k]);
            }
            let len = |x: [f64; 3]| (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
            let want = len(nn) / 2.0;
            let t = triangulate(v);
            // every triangle faces the polygon's way; together they cover it
            let mut got = 0.0;
            for &[a, b, c] in &t {
                let tn = cross(v[a], v[b], v[c]);
                assert!((0..3).map(|k| tn[k] * nn[k]).sum::<f64>() > 0.0);
                got += len(tn) / 2.0;
            }
            assert!(
                want > 0.0 && (got - want).abs() < 1e-9 * want,
                "{got} vs {want}"
            );
            // made by the Delaunay path, not the ear-clipping fallback
            let ax = (0..3)
                .max_by(|&i, &j| nn[i].abs().total_cmp(&nn[j].abs()))
                .unwrap();
            let (pu, pv) = [(1, 2), (2, 0), (0, 1)][ax];
            let p: Vec<[f64; 2]> = v.iter().map(|q| [q[pu], q[pv]]).collect();
            assert!(delaunay(&p, nn[ax].signum()).is_some());
        }
    }

    #[test]
    fn small_polygons_keep_the_ear_clipping_triangles() {
        // below LARGE_POLYGON the triangles are those ear clipping makes
        let (v, _) = star(LARGE_POLYGON - 2, 0.5);
        let p: Vec<[f64; 2]> = v.iter().map(|q| [q[0], q[1]]).collect();
        assert_eq!(triangulate(&v), ear_clip(&p, 1.0, 1e-14));
        // a large self-intersecting polygon falls back to ear clipping
        let mut bow: Vec<[f64; 3]> = (0..100)
            .map(|k| [k as f64 / 99.0, (k % 2) as f64 * 0.01, 0.0])
            .collect();
        // (1, 0) -> (0, 1) crosses (2, 2) -> (0, 0): a lopsided bow tie
        bow.extend([[0.0, 1.0, 0.0], [2.0, 2.0, 0.0]]);
        let t = triangulate(&bow);
        assert!(!t.is_empty());
    }

    #[test]
    fn degenerate_gives_nothing() {
        let line = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert!(triangulate(&line).is_empty());
        assert!(triangulate(&line[..2]).is_empty());
    }
}
