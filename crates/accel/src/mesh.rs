//! Scene records to triangles: polygons triangulated, analytic surfaces
//! (sphere, bubble, cylinder, tube, cone, cup, ring) tessellated.
//!
//! Tessellation is inscribed (vertices on the true surface) with as many
//! segments around as it takes to keep the sagitta (largest gap between a
//! chord and its arc) at or below [`Tessellation::relative_sagitta`] times
//! the circle's radius: the same shape whatever the model's unit (a
//! sagitta in scene units would make a 1 m sphere in millimetres millions
//! of triangles). Every triangle keeps the index of the primitive it came from and
//! of the material that ends its modifier chain; winding follows the
//! surface's outward (front) side, inward for bubble, tube and cup, as
//! Radiance orients them. `source` primitives are distant and have no
//! geometry; they are listed, not triangulated.

use crate::triangulate::triangulate;
use daylight_scene::{Category, Scene};
use std::f64::consts::PI;

/// No material (a `void` modifier chain).
pub const NO_MATERIAL: u32 = u32::MAX;

/// One triangle with where it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// Vertices, counter-clockwise seen from the front, in f64 as the
    /// scene gives them (the BVH and the GPU buffers round them to f32).
    pub v: [[f64; 3]; 3],
    /// Index in `Scene::primitives` of the surface.
    pub primitive: u32,
    /// Index in `Scene::primitives` of its material, or [`NO_MATERIAL`].
    pub material: u32,
}

/// Tessellation settings for curved surfaces.
#[derive(Clone, Copy, Debug)]
pub struct Tessellation {
    /// Largest allowed sagitta as a fraction of the circle's radius (a
    /// length ratio: scale-free).
    pub relative_sagitta: f64,
    /// Fewest segments around a circle.
    pub min_segments: usize,
    /// Most segments around a circle.
    pub max_segments: usize,
}

impl Default for Tessellation {
    /// A sagitta of 1/1000 of the radius (1 mm on a 1 m radius: 71
    /// segments around), 8 to 512 segments.
    fn default() -> Self {
        Tessellation {
            relative_sagitta: 1e-3,
            min_segments: 8,
            max_segments: 512,
        }
    }
}

impl Tessellation {
    /// Segments around a circle of radius `r` (the same for every
    /// radius but zero: the sagitta is relative).
    pub fn segments(&self, r: f64) -> usize {
        let rel = self.relative_sagitta;
        let n = if r == 0.0 || rel >= 1.0 {
            self.min_segments
        } else if rel <= 0.0 {
            self.max_segments
        } else {
            (PI / (1.0 - rel).acos()).ceil() as usize
        };
        n.clamp(self.min_segments, self.max_segments)
    }
}

impl Mesh {
    /// The smallest box holding every triangle: (min, max) corners, `None`
    /// without triangles.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let mut it = self.triangles.iter().flat_map(|t| t.v);
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| {
            (
                [0, 1, 2].map(|k| lo[k].min(p[k])),
                [0, 1, 2].map(|k| hi[k].max(p[k])),
            )
        }))
    }
}

/// The triangles of a scene.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Every triangle.
    pub triangles: Vec<Triangle>,
    /// Surfaces that gave no triangles, with the reason.
    pub skipped: Vec<(usize, &'static str)>,
    /// The exact shape of each tessellated curved surface, by primitive
    /// index, for refining hit distances ([`Shape::intersect`]).
    pub shapes: Vec<(u32, Shape)>,
}

/// The exact form of a curved surface (planar ones are exact as
/// triangles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A sphere (or bubble).
    Sphere {
        /// Centre.
        c: [f64; 3],
        /// Radius.
        r: f64,
    },
    /// A cone frustum between two end circles (cylinder, tube, cone, cup;
    /// open ends).
    Cone {
        /// Centre of the first end.
        p0: [f64; 3],
        /// Centre of the second end.
        p1: [f64; 3],
        /// Radius at p0.
        r0: f64,
        /// Radius at p1.
        r1: f64,
    },
}

impl Shape {
    /// The exact intersection distance along `o + t d` nearest to `guess`
    /// (the distance to the tessellated surface), if the ray meets the
    /// surface at positive distance.
    pub fn intersect(&self, o: V3, d: V3, guess: f64) -> Option<f64> {
        let (a, b, c, check): (f64, f64, f64, Box<dyn Fn(f64) -> bool>) = match *self {
            Shape::Sphere { c: ctr, r } => {
                let w = sub(o, ctr);
                (
                    dot(d, d),
                    2.0 * dot(w, d),
                    dot(w, w) - r * r,
                    Box::new(|_| true),
                )
            }
            Shape::Cone { p0, p1, r0, r1 } => {
                let ax = sub(p1, p0);
                let l = len(ax);
                if l == 0.0 {
                    return None;
                }
                let ax = mul(ax, 1.0 / l);
                let k = (r1 - r0) / l;
                let w = sub(o, p0);
                // |w + t d - ((w + t d).ax) ax|^2 = (r0 + k (w + t d).ax)^2
                let (wa, da) = (dot(w, ax), dot(d, ax));
                let wp = sub(w, mul(ax, wa));
                let dp = sub(d, mul(ax, da));
                let a = dot(dp, dp) - k * k * da * da;
                let b = 2.0 * (dot(wp, dp) - k * da * (r0 + k * wa));
                let c = dot(wp, wp) - (r0 + k * wa).powi(2);
                (
                    a,
                    b,
                    c,
                    Box::new(move |t: f64| {
                        let h = wa + t * da;
                        (-1e-9 * l..=l * (1.0 + 1e-9)).contains(&h)
                    }),
                )
            }
        };
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 || a == 0.0 {
            return None;
        }
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let roots = [q / a, if q != 0.0 { c / q } else { q / a }];
        roots
            .into_iter()
            .filter(|&t| t > 0.0 && check(t))
            .min_by(|x, y| (x - guess).abs().total_cmp(&(y - guess).abs()))
    }
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn mul(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn len(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Two unit vectors perpendicular to unit `n` and to each other, with
/// (u, v, n) right-handed.
fn basis(n: V3) -> (V3, V3) {
    let a = if n[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else if n[1].abs() < 0.6 {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let u = cross(a, n);
    let u = mul(u, 1.0 / len(u));
    (u, cross(n, u))
}

struct Out<'a> {
    tris: &'a mut Vec<Triangle>,
    primitive: u32,
    material: u32,
    flip: bool,
}

impl Out<'_> {
    fn tri(&mut self, a: V3, b: V3, c: V3) {
        let (b, c) = if self.flip { (c, b) } else { (b, c) };
        if len(cross(sub(b, a), sub(c, a))) == 0.0 {
            return;
        }
        self.tris.push(Triangle {
            v: [a, b, c],
            primitive: self.primitive,
            material: self.material,
        });
    }

    fn quad(&mut self, a: V3, b: V3, c: V3, d: V3) {
        self.tri(a, b, c);
        self.tri(a, c, d);
    }
}

/// A band between two circles (centres c0, c1, radii r0, r1, axis from c0
/// to c1), facing outward.
fn band(o: &mut Out<'_>, c0: V3, c1: V3, r0: f64, r1: f64, t: &Tessellation) {
    let axis = sub(c1, c0);
    let l = len(axis);
    if l == 0.0 {
        return;
    }
    let (u, v) = basis(mul(axis, 1.0 / l));
    let n = t.segments(r0.abs().max(r1.abs()));
    let ring = |c: V3, r: f64, k: usize| {
        let a = 2.0 * PI * k as f64 / n as f64;
        add(c, add(mul(u, r * a.cos()), mul(v, r * a.sin())))
    };
    for k in 0..n {
        let (p00, p01) = (ring(c0, r0, k), ring(c0, r0, k + 1));
        let (p10, p11) = (ring(c1, r1, k), ring(c1, r1, k + 1));
        o.quad(p00, p01, p11, p10);
    }
}

/// A ring (annulus) with centre c, unit normal n, radii r0 < r1.
fn annulus(o: &mut Out<'_>, c: V3, n: V3, r0: f64, r1: f64, t: &Tessellation) {
    let (u, v) = basis(n);
    let segs = t.segments(r1);
    let pt = |r: f64, k: usize| {
        let a = 2.0 * PI * k as f64 / segs as f64;
        add(c, add(mul(u, r * a.cos()), mul(v, r * a.sin())))
    };
    for k in 0..segs {
        if r0 <= 0.0 {
            o.tri(c, pt(r1, k), pt(r1, k + 1));
        } else {
            o.quad(pt(r0, k), pt(r1, k), pt(r1, k + 1), pt(r0, k + 1));
        }
    }
}

/// A sphere as a UV sphere, outward.
fn sphere(o: &mut Out<'_>, c: V3, r: f64, t: &Tessellation) {
    let n = t.segments(r);
    let rings = (n / 2).max(2);
    let pt = |i: usize, k: usize| {
        let th = PI * i as f64 / rings as f64;
        let ph = 2.0 * PI * k as f64 / n as f64;
        add(
            c,
            [
                r * th.sin() * ph.cos(),
                r * th.sin() * ph.sin(),
                r * th.cos(),
            ],
        )
    };
    for i in 0..rings {
        for k in 0..n {
            let (a, b, cc, d) = (pt(i, k), pt(i + 1, k), pt(i + 1, k + 1), pt(i, k + 1));
            if i == 0 {
                o.tri(a, b, cc);
            } else if i == rings - 1 {
                o.tri(a, b, d);
            } else {
                o.quad(a, b, cc, d);
            }
        }
    }
}

/// Triangulates every surface of the scene.
pub fn mesh_scene(scene: &Scene, tess: &Tessellation) -> Mesh {
    mesh_scene_at(scene, tess, [0.0; 3])
}

/// As [`mesh_scene`], every position first moved by minus `origin` (in
/// f64): the triangles of the scene recentred on `origin`. Polygons are
/// triangulated in the moved coordinates, so that a model at 4e6 m is cut
/// into the same triangles as the same model at 0 (ear clipping decides on
/// signed areas, whose rounding grows with the coordinates).
pub fn mesh_scene_at(scene: &Scene, tess: &Tessellation, origin: [f64; 3]) -> Mesh {
    let mut m = Mesh::default();
    for (i, p) in scene.primitives.iter().enumerate() {
        if p.category() != Some(Category::Surface) {
            continue;
        }
        let material = scene.material_of(i).map_or(NO_MATERIAL, |m| m as u32);
        let inward = matches!(p.kind.as_str(), "bubble" | "tube" | "cup");
        let before = m.triangles.len();
        let mut o = Out {
            tris: &mut m.triangles,
            primitive: i as u32,
            material,
            flip: inward,
        };
        let r = &p.reals;
        // A position (moved) and a direction (as given).
        let v3 = |k: usize| sub([r[k], r[k + 1], r[k + 2]], origin);
        let d3 = |k: usize| [r[k], r[k + 1], r[k + 2]];
        match p.kind.as_str() {
            "polygon" => {
                let verts: Vec<V3> = p.vertices().map(|v| sub(v, origin)).collect();
                for [a, b, c] in triangulate(&verts) {
                    o.tri(verts[a], verts[b], verts[c]);
                }
            }
            "sphere" | "bubble" if r.len() == 4 => {
                sphere(&mut o, v3(0), r[3], tess);
                m.shapes
                    .push((i as u32, Shape::Sphere { c: v3(0), r: r[3] }));
            }
            "cylinder" | "tube" | "cone" | "cup" if r.len() >= 7 => {
                let (r0, r1) = if r.len() == 8 {
                    (r[6], r[7])
                } else {
                    (r[6], r[6])
                };
                band(&mut o, v3(0), v3(3), r0, r1, tess);
                let shape = Shape::Cone {
                    p0: v3(0),
                    p1: v3(3),
                    r0,
                    r1,
                };
                m.shapes.push((i as u32, shape));
            }
            "ring" if r.len() == 8 => {
                let n = d3(3);
                let l = len(n);
                if l > 0.0 {
                    annulus(
                        &mut o,
                        v3(0),
                        mul(n, 1.0 / l),
                        r[6].min(r[7]),
                        r[6].max(r[7]),
                        tess,
                    );
                }
            }
            "source" => {
                m.skipped.push((i, "distant source (no geometry)"));
                continue;
            }
            _ => {
                m.skipped.push((i, "unsupported surface type"));
                continue;
            }
        }
        if m.triangles.len() == before {
            m.skipped.push((i, "degenerate (zero area)"));
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_meet_sagitta() {
        let t = Tessellation::default();
        // 1 mm at 1 m, as the absolute 1 mm sagitta before it.
        assert_eq!(t.segments(1.0), 71);
        for r in [1e-5, 0.01, 0.1, 1.0, 10.0, 1e4, 1e7] {
            let n = t.segments(r);
            let s = r * (1.0 - (PI / n as f64).cos());
            assert!(s <= t.relative_sagitta * r * 1.000001, "{r} {n} {s}");
            // Scale-free: a sphere in millimetres has the facets of the
            // same sphere in metres.
            assert_eq!(n, t.segments(r * 1000.0));
        }
    }

    #[test]
    fn meshing_at_an_origin_moves_triangles_shapes_and_bounds() {
        let scene = daylight_scene::parse_str(
            "void plastic m 0 0 5 .5 .5 .5 0 0\n\
             m sphere s 0 0 4 1 2 3 0.5\n\
             m polygon p 0 0 9 0 0 0 1 0 0 0 1 0\n",
            std::path::Path::new("t.rad"),
            &Default::default(),
        )
        .unwrap();
        let m = mesh_scene(&scene, &Tessellation::default());
        let (lo, hi) = m.bounds().unwrap();
        let m = mesh_scene_at(&scene, &Tessellation::default(), [4e6, -10.0, -0.25]);
        let (lo2, hi2) = m.bounds().unwrap();
        for k in 0..3 {
            let d = [-4e6, 10.0, 0.25][k];
            assert!((lo2[k] - (lo[k] + d)).abs() < 1e-9, "{k}");
            assert!((hi2[k] - (hi[k] + d)).abs() < 1e-9, "{k}");
        }
        assert!(m.shapes.iter().any(|(_, s)| *s
            == Shape::Sphere {
                c: [1.0 - 4e6, 12.0, 3.25],
                r: 0.5
            }));
    }
}
