//! The first diffuse surface a ray meets, for the point-in-time sun's
//! next-event estimation at a second surface: the scene's own triangles
//! and materials (the tracer's [`Material`] of each), a BVH over them in
//! the tracer's recentred coordinates, and a walk through glass,
//! invisible surfaces and mirrors as the tracer's sun coefficients walk
//! them. Used only in scenes without BSDF, trans or antimatter materials.

use daylight_accel::{mesh_scene_at, Accel, Quality, Ray, Tessellation, NO_MATERIAL};
use daylight_scene::Scene;
use daylight_trace::Material;

/// A scene's surfaces for finding diffuse hits.
pub(crate) struct SunProbe {
    accel: Accel,
    /// Per triangle: the geometric unit normal and its material (index
    /// into `materials`, or `None` for void).
    normals: Vec<[f64; 3]>,
    tri_material: Vec<Option<usize>>,
    materials: Vec<Material>,
    origin: [f64; 3],
    /// The distance a ray's start moves off the surface it leaves.
    eps: f64,
}

/// Where a ray first meets a diffuse surface.
pub(crate) struct DiffuseHit {
    /// The point, in scene coordinates, moved off the surface toward the
    /// side the ray came from.
    pub point: [f64; 3],
    /// The surface normal facing that side.
    pub normal: [f64; 3],
    /// Diffuse reflectance times what the specular surfaces on the way
    /// passed (R, G, B).
    pub reflectance: [f64; 3],
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl SunProbe {
    /// The probe of `scene`, recentred on `origin` (the tracer's).
    pub fn new(scene: &Scene, origin: [f64; 3]) -> Option<SunProbe> {
        let mesh = mesh_scene_at(scene, &Tessellation::default(), origin);
        let accel = Accel::build(&mesh, Quality::Medium);
        let mut materials = Vec::new();
        let mut index: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
        let mut tri_material = Vec::with_capacity(mesh.triangles.len());
        let mut normals = Vec::with_capacity(mesh.triangles.len());
        for t in &mesh.triangles {
            let v = t.v;
            let e1 = [v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]];
            let e2 = [v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]];
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let l = dot(n, n).sqrt();
            normals.push(if l > 0.0 {
                n.map(|c| c / l)
            } else {
                [0.0, 0.0, 1.0]
            });
            if t.material == NO_MATERIAL {
                tri_material.push(None);
                continue;
            }
            let m = match index.get(&t.material) {
                Some(&m) => m,
                None => {
                    let mat =
                        Material::from_primitive(&scene.primitives[t.material as usize]).ok()?;
                    materials.push(mat);
                    index.insert(t.material, materials.len() - 1);
                    materials.len() - 1
                }
            };
            tri_material.push(Some(m));
        }
        let extent = mesh.bounds().map_or(1.0, |(lo, hi)| {
            (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max)
        });
        Some(SunProbe {
            accel,
            normals,
            tri_material,
            materials,
            origin,
            eps: 1e-6 * extent.max(f64::MIN_POSITIVE),
        })
    }

    /// Where a ray from `from` along `dir` leaves the scene through
    /// glass, void and illum surfaces and off mirrors: the direction it
    /// leaves in and what those surfaces passed (R, G, B); `None` when it
    /// meets anything else.
    pub fn escape(&self, from: [f64; 3], dir: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        match self.walk(from, dir) {
            Walk::Escaped(d, w) => Some((d, w)),
            _ => None,
        }
    }

    /// The first diffuse surface along `dir` from `from` (scene
    /// coordinates), through glass (its Fresnel transmittance), void and
    /// illum surfaces and off mirrors; `None` when the ray leaves the
    /// scene or ends on an emitter.
    pub fn diffuse_hit(&self, from: [f64; 3], dir: [f64; 3]) -> Option<DiffuseHit> {
        match self.walk(from, dir) {
            Walk::Diffuse(h) => Some(h),
            _ => None,
        }
    }

    fn walk(&self, from: [f64; 3], dir: [f64; 3]) -> Walk {
        let l = dot(dir, dir).sqrt();
        if l == 0.0 || !l.is_finite() {
            return Walk::Stopped;
        }
        let mut d = dir.map(|c| c / l);
        let mut o = [0, 1, 2].map(|k| from[k] - self.origin[k]);
        let mut w = [1.0f64; 3];
        let mut tmin = self.eps;
        for _ in 0..64 {
            let ray = Ray::new(o.map(|c| c as f32), d.map(|c| c as f32), tmin as f32);
            let Some(hit) = self.accel.closest_hit(&ray) else {
                return Walk::Escaped(d, w);
            };
            let t = self.accel.refine_t(&hit, o, d).max(tmin);
            let p = [0, 1, 2].map(|k| o[k] + d[k] * t);
            let tri = hit.triangle as usize;
            let mut n = self.normals[tri];
            if dot(n, d) > 0.0 {
                n = n.map(|c| -c);
            }
            let next_through = [0, 1, 2].map(|k| p[k] - n[k] * self.eps);
            let Some(m) = self.tri_material[tri] else {
                o = next_through;
                tmin = 0.0;
                continue;
            };
            match &self.materials[m] {
                Material::Invisible => {
                    o = next_through;
                }
                Material::Glass { tn, index } => {
                    let (_, tr) = Material::glass_rt(*tn, *index, -dot(d, n));
                    for k in 0..3 {
                        w[k] *= tr[k];
                    }
                    o = next_through;
                }
                Material::Mirror { color } => {
                    for k in 0..3 {
                        w[k] *= color[k];
                    }
                    let c = 2.0 * dot(d, n);
                    d = [0, 1, 2].map(|k| d[k] - n[k] * c);
                    o = [0, 1, 2].map(|k| p[k] + n[k] * self.eps);
                }
                Material::Ward { diffuse, .. } | Material::Trans { diffuse, .. } => {
                    return Walk::Diffuse(DiffuseHit {
                        point: [0, 1, 2].map(|k| p[k] + n[k] * self.eps + self.origin[k]),
                        normal: n,
                        reflectance: [0, 1, 2].map(|k| w[k] * diffuse[k]),
                    });
                }
                _ => return Walk::Stopped,
            }
            tmin = 0.0;
        }
        Walk::Stopped
    }
}

enum Walk {
    Escaped([f64; 3], [f64; 3]),
    Diffuse(DiffuseHit),
    Stopped,
}
