//! Windows as the three-phase method sees them: a group of coplanar
//! polygons with a Klems frame, collecting paths by Klems patch (the V
//! matrix, [`crate::Receivers::with_window`]) or sending paths from each
//! patch out to the sky (the D matrix, [`CpuTracer::trace_window`](crate::CpuTracer::trace_window)), as
//! rfluxmtx does with `h=kf` receivers and `h=-kf` senders.
//!
//! Frame: +Z is the window's interior side (the BSDF's front, Radiance's
//! convention), +Y the up vector made perpendicular to it (rfluxmtx's
//! `u=`), +X = Y x Z. A patch index names a direction in that frame by
//! the Klems full basis (daylight_accel::klems), theta from +Z and phi
//! from +X toward +Y:
//! - for V the direction is the outgoing one, from the window into the
//!   room (the reverse of the path's travel);
//! - for D it is the incident one with Radiance's x, y negation, which
//!   comes to the direction light travels through the window into the room,
//!   so that the path sent outward for patch `i` travels along minus that.
//!   Straight-through light keeps its patch index, so V . T . D chains.

use std::f64::consts::PI;

use daylight_accel::klems::{self, FULL_BASIS_PATCHES};
use daylight_accel::triangulate::triangulate;
use daylight_matrix::Matrix;
use glam::DVec3;
use rayon::prelude::*;

use crate::rng::{permutation, Sampler, Stratified};
use crate::tracer::{bounce_jitter, rows_to_matrix, Receivers, TraceParams, TraceScene};

/// Why a window group is not usable.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum WindowError {
    /// No polygon has area.
    #[error("window {name:?} has no area")]
    NoArea {
        /// The group.
        name: String,
    },
    /// A polygon's vertices do not lie in one plane.
    #[error(
        "window {name:?}: polygon {polygon} is not planar (vertex {vertex} is {distance:.4} \
         from its plane; at most {tolerance:.4} allowed)"
    )]
    NotPlanar {
        /// The group.
        name: String,
        /// The polygon's name.
        polygon: String,
        /// The worst vertex (0-based).
        vertex: usize,
        /// Its distance from the polygon's plane.
        distance: f64,
        /// The allowed distance.
        tolerance: f64,
    },
    /// Polygons of one group face different ways.
    #[error("window {name:?}: polygon {polygon} faces another way than the first (normals {angle:.1} degrees apart)")]
    NotCoplanar {
        /// The group.
        name: String,
        /// The polygon's name.
        polygon: String,
        /// The angle between the normals.
        angle: f64,
    },
    /// The up vector is parallel to the normal.
    #[error("window {name:?}: the up vector {up:?} is parallel to the window's normal")]
    UpParallel {
        /// The group.
        name: String,
        /// The up vector.
        up: [f64; 3],
    },
}

/// A window group: polygons sharing one Klems frame.
#[derive(Clone, Debug)]
pub struct Window {
    name: String,
    /// Scene surfaces (primitive indices) that belong to the window, sorted.
    primitives: Vec<u32>,
    /// Triangles of the polygons and their cumulative area fractions.
    triangles: Vec<[DVec3; 3]>,
    cdf: Vec<f64>,
    area: f64,
    frame: [DVec3; 3],
}

impl Window {
    /// A window from named polygons (scene primitive index, name,
    /// vertices). The first polygon's normal (right-hand rule) is the
    /// interior side; every polygon must be planar (within 0.1% of its
    /// size) and face the same way (within 1 degree).
    pub fn new(
        name: &str,
        polygons: &[(u32, String, Vec<[f64; 3]>)],
        up: [f64; 3],
    ) -> Result<Window, WindowError> {
        let mut triangles = Vec::new();
        let mut areas = Vec::new();
        let mut normal: Option<DVec3> = None;
        for (_, pname, verts) in polygons {
            let v: Vec<DVec3> = verts.iter().map(|&p| DVec3::from(p)).collect();
            let n = newell(&v);
            if n.length() == 0.0 {
                continue;
            }
            let nu = n.normalize();
            let c = v.iter().copied().sum::<DVec3>() / v.len() as f64;
            let size = v.iter().map(|p| (*p - c).length()).fold(0.0, f64::max);
            // Relative to the polygon's size (scale-free); a polygon of
            // size 0 has no area and was skipped above.
            let tolerance = 1e-3 * size;
            if let Some((k, d)) = v
                .iter()
                .map(|p| (*p - c).dot(nu).abs())
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(&b.1))
            {
                if d > tolerance {
                    return Err(WindowError::NotPlanar {
                        name: name.into(),
                        polygon: pname.clone(),
                        vertex: k,
                        distance: d,
                        tolerance,
                    });
                }
            }
            match normal {
                None => normal = Some(nu),
                Some(n0) => {
                    let angle = n0.dot(nu).clamp(-1.0, 1.0).acos().to_degrees();
                    if angle > 1.0 {
                        return Err(WindowError::NotCoplanar {
                            name: name.into(),
                            polygon: pname.clone(),
                            angle,
                        });
                    }
                }
            }
            for [a, b, c] in triangulate(verts) {
                let t = [v[a], v[b], v[c]];
                let area = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length();
                if area > 0.0 {
                    triangles.push(t);
                    areas.push(area);
                }
            }
        }
        let area: f64 = areas.iter().sum();
        let Some(z) = normal.filter(|_| area > 0.0) else {
            return Err(WindowError::NoArea { name: name.into() });
        };
        let upv = DVec3::from(up);
        let y = (upv - z * upv.dot(z)).normalize_or_zero();
        if y == DVec3::ZERO || upv.cross(z).length() < 1e-6 * upv.length() {
            return Err(WindowError::UpParallel {
                name: name.into(),
                up,
            });
        }
        let mut acc = 0.0;
        let cdf = areas
            .iter()
            .map(|a| {
                acc += a / area;
                acc
            })
            .collect();
        let mut primitives: Vec<u32> = polygons.iter().map(|p| p.0).collect();
        primitives.sort_unstable();
        primitives.dedup();
        Ok(Window {
            name: name.into(),
            primitives,
            triangles,
            cdf,
            area,
            frame: [y.cross(z), y, z],
        })
    }

    /// The same window under another name.
    pub fn renamed(mut self, name: &str) -> Window {
        self.name = name.into();
        self
    }

    /// The group's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The scene surfaces of the window (sorted primitive indices).
    pub fn primitives(&self) -> &[u32] {
        &self.primitives
    }

    /// Total area.
    pub fn area(&self) -> f64 {
        self.area
    }

    /// The frame (X, Y, Z), Z the interior side.
    pub fn frame(&self) -> [[f64; 3]; 3] {
        self.frame.map(|v| v.to_array())
    }

    pub(crate) fn contains(&self, primitive: u32) -> bool {
        self.primitives.binary_search(&primitive).is_ok()
    }

    fn local(&self, d: DVec3) -> DVec3 {
        DVec3::new(
            d.dot(self.frame[0]),
            d.dot(self.frame[1]),
            d.dot(self.frame[2]),
        )
    }

    /// The Klems patch of a direction on the interior side (`None` for
    /// the exterior side).
    pub(crate) fn patch_of_outgoing(&self, d: DVec3) -> Option<usize> {
        let l = self.local(d);
        if l.z <= 0.0 {
            return None;
        }
        let theta = l.z.min(1.0).acos();
        Some(klems::patch_of(theta, l.y.atan2(l.x)))
    }

    /// The triangles and their cumulative area fractions, for the GPU's
    /// copy of [`Window::point`].
    #[cfg_attr(not(feature = "gpu"), allow(dead_code))]
    pub(crate) fn sampling(&self) -> (&[[DVec3; 3]], &[f64]) {
        (&self.triangles, &self.cdf)
    }

    /// A point on the window from two uniform numbers (area-uniform).
    fn point(&self, u: f64, v: f64) -> DVec3 {
        let k = self.cdf.partition_point(|&c| c < u).min(self.cdf.len() - 1);
        let lo = if k == 0 { 0.0 } else { self.cdf[k - 1] };
        let u1 = ((u - lo) / (self.cdf[k] - lo)).clamp(0.0, 1.0);
        let [a, b, c] = self.triangles[k];
        let su = u1.sqrt();
        a * (1.0 - su) + b * (su * (1.0 - v)) + c * (su * v)
    }
}

/// Newell's normal (twice the area vector).
fn newell(v: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for i in 0..v.len() {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n
}

impl TraceScene {
    /// The daylight matrix D of a window: one row per Klems patch of the
    /// exterior (incident) side, one column per receiver bin. Each row
    /// sends `params.samples` paths from points spread over the window,
    /// in directions stratified uniformly in projected solid angle within
    /// the patch, and averages them, so a row is the mean radiance arriving
    /// from outside per unit bin radiance (rfluxmtx `-c`). The window's
    /// own surfaces are invisible to these paths.
    pub(crate) fn trace_window(
        &self,
        window: &Window,
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Matrix {
        let rec = receivers.clone().passing(window.primitives());
        let n = params.samples.max(1);
        let grid = Stratified::new(n);
        let rows: Vec<Vec<f64>> = (0..FULL_BASIS_PATCHES)
            .into_par_iter()
            .map(|pi| {
                let p = klems::patch(pi);
                let (c2lo, c2hi) = (p.theta_lo.cos().powi(2), p.theta_hi.cos().powi(2));
                let width = 2.0 * PI / p.n as f64;
                let mut acc = vec![0f64; rec.bins() * 3];
                // The points on the window and the first diffuse
                // reflection are stratified over the patch's samples as
                // well, each by its own permutation of the grid's cells
                // (see TraceScene::trace_sender).
                let place = permutation(n, params.seed, pi as u64, 1);
                let bounce = permutation(n, params.seed, pi as u64, 0);
                for k in 0..n {
                    let mut rng = Sampler::new(params.seed, pi as u64, k as u64);
                    let (a, b) = grid.sample(k, &mut rng);
                    let first_bounce = grid.sample(
                        bounce[k as usize],
                        &mut bounce_jitter(params.seed, pi as u64, k),
                    );
                    let c2 = c2lo - a * (c2lo - c2hi);
                    let (ct, st) = (c2.max(0.0).sqrt(), (1.0 - c2).max(0.0).sqrt());
                    let phi = if p.n == 1 {
                        2.0 * PI * b
                    } else {
                        width * (p.k as f64 + b - 0.5)
                    };
                    let f = &window.frame;
                    // The direction light travels into the room; the
                    // path goes the other way.
                    let travel = f[0] * (st * phi.cos()) + f[1] * (st * phi.sin()) + f[2] * ct;
                    let (pu, pv) = grid.sample(place[k as usize], &mut rng);
                    let origin = self.local(window.point(pu, pv).to_array());
                    self.path(
                        origin,
                        -travel,
                        DVec3::splat(1.0 / n as f64),
                        0,
                        Some(first_bounce),
                        &rec,
                        params,
                        &mut rng,
                        &mut acc,
                    );
                }
                acc
            })
            .collect();
        rows_to_matrix(&rows, rec.bins())
    }
}

/// The window groups of a scene: one per BSDF material, holding every
/// polygon made of it, with the material's up vector. A group's name is
/// the material's.
pub fn bsdf_windows(scene: &daylight_scene::Scene) -> Result<Vec<Window>, WindowError> {
    let mut out = Vec::new();
    for (mi, m) in scene.primitives.iter().enumerate() {
        if m.kind != "BSDF" && m.kind != "aBSDF" {
            continue;
        }
        let up = m
            .strings
            .get(2..5)
            .and_then(|s| {
                let v: Vec<f64> = s.iter().filter_map(|x| x.parse().ok()).collect();
                (v.len() == 3).then(|| [v[0], v[1], v[2]])
            })
            .unwrap_or([0.0, 0.0, 1.0]);
        if let Some(w) = material_window(scene, mi, up)? {
            out.push(w);
        }
    }
    Ok(out)
}

/// The window group of every polygon made of material `name` (any
/// material: glass, a glow, a BSDF), with up vector `up`; `None` when the
/// scene has no such material or it covers no polygon.
pub fn window_of_material(
    scene: &daylight_scene::Scene,
    name: &str,
    up: [f64; 3],
) -> Result<Option<Window>, WindowError> {
    let Some(mi) = scene
        .primitives
        .iter()
        .rposition(|p| p.name == name && p.category() == Some(daylight_scene::Category::Material))
    else {
        return Ok(None);
    };
    material_window(scene, mi, up)
}

fn material_window(
    scene: &daylight_scene::Scene,
    mi: usize,
    up: [f64; 3],
) -> Result<Option<Window>, WindowError> {
    let polys: Vec<(u32, String, Vec<[f64; 3]>)> = scene
        .primitives
        .iter()
        .enumerate()
        .filter(|(_, p)| p.kind == "polygon" && p.modifier_ref == Some(mi))
        .map(|(i, p)| (i as u32, p.name.clone(), p.vertices().collect()))
        .collect();
    if polys.is_empty() {
        return Ok(None);
    }
    Window::new(&scene.primitives[mi].name, &polys, up).map(Some)
}
