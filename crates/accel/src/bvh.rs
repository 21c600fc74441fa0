//! The BVH over a scene's triangles (obvhs BVH2, PLOC build) with CPU
//! closest-hit and any-hit queries.
//!
//! Triangles are stored in BVH leaf order so that a leaf's triangles are
//! contiguous; each keeps its original index. Rays are f32; a ray hits a
//! triangle from either side (as Radiance, which sees back faces) at
//! distances in `[tmin, tmax]`.

use crate::mesh::{Mesh, Shape, Triangle};
use glam::Vec3A;
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::bvh2::Bvh2;
use obvhs::ray::{Ray as ORay, RayHit};
use obvhs::triangle::Triangle as OTri;
use obvhs::BvhBuildParams;
use std::time::Duration;

/// A ray: origin, direction (need not be unit; `t` is in its units) and
/// the accepted distance range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Origin.
    pub origin: [f32; 3],
    /// Direction.
    pub dir: [f32; 3],
    /// Nearest accepted distance.
    pub tmin: f32,
    /// Farthest accepted distance.
    pub tmax: f32,
}

impl Ray {
    /// A ray from `origin` along `dir`, accepting any positive distance
    /// from `tmin` on.
    pub fn new(origin: [f32; 3], dir: [f32; 3], tmin: f32) -> Ray {
        Ray {
            origin,
            dir,
            tmin,
            tmax: f32::INFINITY,
        }
    }

    pub(crate) fn to_obvhs(self) -> ORay {
        ORay::new(
            Vec3A::from(self.origin),
            Vec3A::from(self.dir),
            self.tmin,
            self.tmax,
        )
    }
}

/// A hit: distance along the ray and the original triangle index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance, in units of the ray direction's length.
    pub t: f32,
    /// Index into the mesh's triangles.
    pub triangle: u32,
}

/// Build effort (obvhs presets).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Quality {
    /// Fastest build, slower traversal.
    Fast,
    /// The default balance.
    #[default]
    Medium,
    /// Slower build, faster traversal.
    High,
}

/// A BVH with its triangles in leaf order.
pub struct Accel {
    pub(crate) bvh: Bvh2,
    /// Triangles in BVH leaf order.
    pub(crate) tris: Vec<OTri>,
    /// Original index of each triangle in leaf order.
    pub(crate) ids: Vec<u32>,
    /// The source triangles, in original order.
    pub triangles: Vec<Triangle>,
    /// Exact shapes of curved surfaces by primitive index.
    shapes: std::collections::HashMap<u32, Shape>,
}

fn otri(t: &Triangle) -> OTri {
    let f = |p: [f64; 3]| Vec3A::new(p[0] as f32, p[1] as f32, p[2] as f32);
    OTri {
        v0: f(t.v[0]),
        v1: f(t.v[1]),
        v2: f(t.v[2]),
    }
}

impl Accel {
    /// Builds the BVH over a mesh's triangles.
    pub fn build(mesh: &Mesh, quality: Quality) -> Accel {
        let tris: Vec<OTri> = mesh.triangles.iter().map(otri).collect();
        let mut params = match quality {
            Quality::Fast => BvhBuildParams::fast_build(),
            Quality::Medium => BvhBuildParams::medium_build(),
            Quality::High => BvhBuildParams::slow_build(),
        };
        // Spatial pre-splits would reference one triangle from several
        // leaves; keep the layout one-to-one for the GPU buffers.
        params.pre_split = false;
        let bvh = if tris.is_empty() {
            Bvh2::default()
        } else {
            build_bvh2_from_tris(&tris, params, &mut Duration::default())
        };
        let ids: Vec<u32> = bvh.primitive_indices.clone();
        let ordered = ids.iter().map(|&i| tris[i as usize]).collect();
        Accel {
            bvh,
            tris: ordered,
            ids,
            triangles: mesh.triangles.clone(),
            shapes: mesh.shapes.iter().copied().collect(),
        }
    }

    /// Number of BVH nodes.
    pub fn node_count(&self) -> usize {
        self.bvh.nodes.len()
    }

    /// The nearest hit along the ray, if any.
    pub fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        let r = ray.to_obvhs();
        let mut hit = RayHit::none();
        if self
            .bvh
            .ray_traverse(r, &mut hit, |r, k| intersect(&self.tris[k], r))
        {
            Some(Hit {
                t: hit.t,
                triangle: self.ids[hit.primitive_id as usize],
            })
        } else {
            None
        }
    }

    /// Whether anything lies along the ray within `[tmin, tmax]`.
    pub fn any_hit(&self, ray: &Ray) -> bool {
        let r = ray.to_obvhs();
        !self
            .bvh
            .ray_traverse_miss(r, |r, k| intersect(&self.tris[k], r))
    }

    /// The distance to a hit recomputed in f64 for a ray given in f64: the
    /// f32 traversal picks the triangle, and this removes the error of
    /// rounding the ray and the vertices to f32 (large at grazing angles:
    /// a position error of one f32 ulp becomes ulp / cos(incidence) in
    /// distance) and, for curved surfaces, the tessellation error (the
    /// exact surface is intersected, nearest root to the facet's).
    pub fn refine_t(&self, hit: &Hit, origin: [f64; 3], dir: [f64; 3]) -> f64 {
        let tri = &self.triangles[hit.triangle as usize];
        let v = tri.v;
        let e1 = [v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]];
        let e2 = [v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]];
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let dn = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2];
        let c = [
            v[0][0] - origin[0],
            v[0][1] - origin[1],
            v[0][2] - origin[2],
        ];
        let mut t = (n[0] * c[0] + n[1] * c[1] + n[2] * c[2]) / dn;
        if !t.is_finite() {
            t = f64::from(hit.t);
        }
        match self.shapes.get(&tri.primitive) {
            Some(s) => s.intersect(origin, dir, t).unwrap_or(t),
            None => t,
        }
    }

    /// The nearest hit by testing every triangle (the reference for tests).
    pub fn closest_hit_brute(&self, ray: &Ray) -> Option<Hit> {
        let r = ray.to_obvhs();
        let mut best: Option<Hit> = None;
        for (k, t) in self.tris.iter().enumerate() {
            let d = t.intersect(&r);
            if d.is_finite() && best.is_none_or(|b| d < b.t) {
                best = Some(Hit {
                    t: d,
                    triangle: self.ids[k],
                });
            }
        }
        best
    }
}

/// How far, in barycentric units, a triangle reaches past its edges: a few
/// f32 roundings of the coordinates (about 1e-7 each), a few micrometres
/// on a metre-sized polygon. Barycentric coordinates are ratios of
/// lengths, so this does not depend on the model's unit or size.
pub(crate) const EDGE_TOLERANCE: f32 = 1e-6;

/// Möller-Trumbore as obvhs's `Triangle::intersect`, with one change: the
/// edges are inclusive. obvhs tests the barycentric sign bits, so a ray
/// through an edge shared by two triangles, where a coordinate comes out as
/// -0.0, misses both (a zenith ray through the diagonal of a square roof
/// went through it). `>= 0.0` counts -0.0 as on the edge and rejects NaN.
/// That is not enough in f32: the two triangles of a shared edge compute
/// its barycentric coordinate from different vertices, and a ray exactly
/// through the edge can come out at -1e-8 in both (a sensor on a 0.5 m
/// grid saw a 45-degree sun through the edge between the office window
/// and its wall). Each triangle therefore reaches [`EDGE_TOLERANCE`] past
/// its edges: a closest-hit query may find both, never neither.
fn intersect(t: &OTri, ray: &ORay) -> f32 {
    let e1 = t.v0 - t.v1;
    let e2 = t.v2 - t.v0;
    let n = e1.cross(e2);
    let c = t.v0 - ray.origin;
    let r = ray.direction.cross(c);
    let inv_det = 1.0 / n.dot(ray.direction);
    let u = r.dot(e2) * inv_det;
    let v = r.dot(e1) * inv_det;
    let w = 1.0 - u - v;
    if inv_det != 0.0 && u >= -EDGE_TOLERANCE && v >= -EDGE_TOLERANCE && w >= -EDGE_TOLERANCE {
        let t = n.dot(c) * inv_det;
        if t >= ray.tmin && t <= ray.tmax {
            return t;
        }
    }
    f32::INFINITY
}
