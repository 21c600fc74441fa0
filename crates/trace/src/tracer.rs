//! The path tracer: senders, receivers and the contribution matrix.

use std::f64::consts::PI;

use daylight_accel::{
    mesh_scene, mesh_scene_at, Accel, Mesh, Quality, Ray, Tessellation, NO_MATERIAL,
};
use daylight_matrix::Matrix;
use daylight_scene::Scene;
use daylight_sky::ReinhartSky;
use glam::DVec3;
use rayon::prelude::*;

use crate::material::{Material, MaterialError};
use crate::rng::{permutation, Sampler, Stratified};
use crate::window::Window;
use daylight_accel::klems::FULL_BASIS_PATCHES;

/// Where paths start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sender {
    /// An irradiance sensor (rcontrib `-I+`): cosine-weighted hemisphere
    /// around `normal`; the row holds irradiance per unit bin radiance.
    Sensor {
        /// Position.
        origin: [f64; 3],
        /// Facing direction (need not be unit).
        normal: [f64; 3],
    },
    /// A radiance ray (a view pixel, rcontrib `-I-`); the row holds
    /// radiance per unit bin radiance.
    Ray {
        /// Origin.
        origin: [f64; 3],
        /// Direction (need not be unit).
        dir: [f64; 3],
    },
}

/// Monte Carlo parameters, with rcontrib's meaning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceParams {
    /// Diffuse scattering events per path (`-ab`).
    pub bounces: u32,
    /// Paths per sender (`-ad` for sensors, `-c` for rays).
    pub samples: u32,
    /// Russian roulette below this path weight (`-lw`).
    pub weight_limit: f64,
    /// Seed of the hashed random numbers.
    pub seed: u64,
    /// Every reflecting surface black (the direct-only matrices); glass
    /// and specular transmission still pass light.
    pub black: bool,
}

impl Default for TraceParams {
    fn default() -> Self {
        TraceParams {
            bounces: 4,
            samples: 1024,
            weight_limit: 1e-4,
            seed: 1,
            black: false,
        }
    }
}

/// What collects the paths: the sky patches (paths that escape),
/// receiver surfaces (by material) and windows (Klems patches), each
/// owning a range of bins.
#[derive(Clone, Debug)]
pub struct Receivers {
    sky: Option<ReinhartSky>,
    /// (material index in the scene, bin) of single-bin receiver surfaces.
    surfaces: Vec<(u32, usize)>,
    /// Windows collecting paths by Klems patch, with their first bin.
    windows: Vec<(Window, usize)>,
    /// Scene primitives that paths pass straight through.
    passing: Vec<u32>,
    bins: usize,
}

impl Receivers {
    /// The sky as a receiver: bin 0 the ground, then the Reinhart MF:n
    /// patches (146 bins at n = 1), as rcontrib bins with reinhartb.cal.
    pub fn sky(sky: ReinhartSky) -> Receivers {
        let bins = sky.len();
        Receivers {
            sky: Some(sky),
            surfaces: Vec::new(),
            windows: Vec::new(),
            passing: Vec::new(),
            bins,
        }
    }

    /// No sky: paths that escape are lost.
    pub fn none() -> Receivers {
        Receivers {
            sky: None,
            surfaces: Vec::new(),
            windows: Vec::new(),
            passing: Vec::new(),
            bins: 0,
        }
    }

    /// Adds surfaces of material `material` (an index into the scene's
    /// primitives, e.g. a glow) as one more bin; returns the bin.
    pub fn with_surface(mut self, material: u32) -> (Receivers, usize) {
        let bin = self.bins;
        self.surfaces.push((material, bin));
        self.bins += 1;
        (self, bin)
    }

    /// Adds a window as 145 bins, one per Klems full-basis patch, as
    /// rfluxmtx bins a receiver with `h=kf`: a path that reaches the
    /// window from its interior side (+Z of its frame) lands in the patch
    /// of the direction back toward where it came from (the BSDF's
    /// outgoing direction); one that reaches it from behind is absorbed.
    /// Returns the first bin.
    pub fn with_window(mut self, window: Window) -> (Receivers, usize) {
        let bin = self.bins;
        self.bins += FULL_BASIS_PATCHES;
        self.windows.push((window, bin));
        (self, bin)
    }

    /// Makes the surfaces of `primitives` invisible to the paths (a
    /// window's own surfaces when it sends the paths).
    pub fn passing(mut self, primitives: &[u32]) -> Receivers {
        self.passing.extend_from_slice(primitives);
        self.passing.sort_unstable();
        self.passing.dedup();
        self
    }

    /// Number of bins (matrix columns).
    pub fn bins(&self) -> usize {
        self.bins
    }

    fn passes(&self, primitive: u32) -> bool {
        self.passing.binary_search(&primitive).is_ok()
    }

    /// The window bin of a path reaching surface `primitive` along `dir`:
    /// `Some(Some(bin))` collected, `Some(None)` absorbed (from behind),
    /// `None` not a window.
    fn window_bin(&self, primitive: u32, dir: DVec3) -> Option<Option<usize>> {
        let (w, first) = self.windows.iter().find(|(w, _)| w.contains(primitive))?;
        Some(w.patch_of_outgoing(-dir).map(|p| first + p))
    }

    fn sky_bin(&self, d: DVec3) -> Option<usize> {
        self.sky.as_ref().map(|s| s.patch_of(d.to_array()))
    }

    fn surface_bin(&self, material: u32) -> Option<usize> {
        self.surfaces
            .iter()
            .find(|(m, _)| *m == material)
            .map(|(_, b)| *b)
    }
}

/// The scene as the tracers see it: a BVH, each triangle's plane normal
/// and material. Data only: the engines ([`CpuTracer`](crate::CpuTracer),
/// `GpuTracer`) trace it.
pub struct TraceScene {
    pub(crate) accel: Accel,
    pub(crate) normals: Vec<DVec3>,
    /// Material of each triangle (index into `materials`).
    pub(crate) tri_material: Vec<u32>,
    /// The scene's material index of each triangle (for receivers).
    pub(crate) tri_scene_material: Vec<u32>,
    /// The scene's surface (primitive) index of each triangle.
    pub(crate) tri_primitive: Vec<u32>,
    /// The clip bits of each triangle's modifier chain: an antimatter
    /// volume whose mask shares a bit makes the triangle invisible.
    pub(crate) tri_clip: Vec<u32>,
    pub(crate) materials: Vec<Material>,
    /// Each BSDF material's packed record for the GPU tracer (or why it
    /// cannot have one), built on first use (a sampling table takes a
    /// moment) and kept for later calls; indexed as `materials`.
    #[cfg_attr(not(feature = "gpu"), allow(dead_code))]
    pub(crate) packed: Vec<std::sync::OnceLock<PackedRecord>>,
    /// Where the scene's coordinates were moved from: the traced geometry
    /// is the scene's minus `origin` (the centre of its bounds, see
    /// [`TraceScene::recentred`]), and every position that enters the
    /// tracer (a sender's origin, a window's points) is moved by the same
    /// offset, in f64, before it is rounded to f32. Directions and results
    /// do not depend on it.
    pub(crate) origin: DVec3,
    /// The largest magnitude of each coordinate of each triangle's
    /// vertices (as traced): part of what a hit point's rounding error on
    /// it is relative to ([`TraceScene::hit_magnitude`]).
    pub(crate) tri_extent: Vec<DVec3>,
}

/// A BSDF material's packed record for the GPU, or why it has none.
pub(crate) type PackedRecord =
    Result<std::sync::Arc<daylight_bsdf::packed::PackedBsdf>, daylight_bsdf::packed::TooDeep>;

/// A path's antimatter state: the clip bits of the volumes it is inside
/// and how many more front faces than back faces of cut surfaces it has
/// passed through there (Radiance's m_clip.c counts the same along the
/// ray's ancestry to decide whether an exit lies inside a cut object).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Clip {
    mask: u32,
    inside: i32,
}

/// What a hit means once antimatter is accounted for.
pub(crate) enum ClipStep {
    /// Not there for this path: go on in the same direction.
    Pass,
    /// A surface made of this material (index into the tracer's list).
    Surface(u32),
}

impl Clip {
    /// Updates the state for a hit on triangle `tri` along `dir`.
    pub(crate) fn step(&mut self, scene: &TraceScene, tri: usize, dir: DVec3) -> ClipStep {
        let front = scene.normals[tri].dot(dir) < 0.0;
        if scene.tri_clip[tri] & self.mask != 0 {
            self.inside += if front { 1 } else { -1 };
            return ClipStep::Pass;
        }
        let m = scene.tri_material[tri];
        let Material::Antimatter { mask, shade } = scene.materials[m as usize] else {
            return ClipStep::Surface(m);
        };
        if front {
            self.mask |= mask;
            return ClipStep::Pass;
        }
        // Leaving inside a cut object: the exit is that object's surface
        // (the bevel of a hole). What it reflects goes back into the
        // volume, so the cut stays in force, as Radiance's reflected rays
        // keep their parent's clip set.
        if let Some(s) = shade {
            if self.inside > 0 {
                return ClipStep::Surface(s);
            }
        }
        self.mask &= !mask;
        if self.mask == 0 {
            self.inside = 0;
        }
        ClipStep::Pass
    }
}

/// Paths end after this many scattering events of any kind, a guard
/// against mirror cavities (Radiance's `-lr`); the GPU's is `MAX_DEPTH` in
/// `shaders/trace_layout.wgsl`.
pub(crate) const MAX_DEPTH: u32 = 256;
/// How far a new ray's origin is moved off the surface it leaves, relative
/// to the size of the numbers that found the hit point: 2^-17 (64 f32
/// epsilons) times their magnitude across the triangle's plane,
/// `sum_k |n_k| max(|o_k|, |p_k|, |v_k|)` over the axes, for the ray's
/// origin `o`, the hit point `p` and the triangle's vertices `v`
/// ([`TraceScene::hit_magnitude`], [`offset_origin`]; pbrt-v4 bounds the
/// error per axis the same way). A hit point computed in f32 (the BVH's
/// Möller-Trumbore distance `n.(v0 - o) / n.d` from an f32 origin to f32
/// vertices, then `o + t d`) is off its triangle's plane by a few f32
/// epsilons times that magnitude whatever the angle (the distance error
/// grows as 1 / cos, its component across the plane does not), so the
/// margin is about tenfold. It is local: a ray leaving a 100 m ground
/// plane at height 0 moves by what the heights give, not the plane's
/// 100 m, and one leaving a 6 mm pane by micrometres. The bound scales
/// with the model, so millimetres,
/// metres and coordinates recentred from 4e6 m give the same rays (the
/// approach of pbrt-v4's error bounds and of Wächter and Binder, "A Fast
/// and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems
/// ch. 6, in a form that reads the same in WGSL). It replaces an absolute
/// 1e-4 that was below the spacing of f32 coordinates past about 1000
/// units. The GPU's is `OFFSET_RELATIVE` in `shaders/trace_layout.wgsl`.
pub(crate) const OFFSET_RELATIVE: f32 = 1.0 / 131072.0;

/// The origin of a ray leaving a surface at `p` toward the side `n` points
/// to (`n` unit, or any vector that says which way, e.g. a normal minus
/// the arrival direction): `p + n 2^-17 magnitude`, `magnitude` that of
/// the numbers that found `p` ([`TraceScene::hit_magnitude`]). Rays so
/// moved test hits from `t = 0`. The same formula as `offset_origin` in
/// `shaders/trace_layout.wgsl`.
///
/// A ray from a sender's own point (a sensor, a view point, a window's
/// sample point) has no surface to leave but may lie on one: it starts
/// where it is, and hits within the same bound of its origin
/// ([`TraceScene::lies_on`]) are passed through, so that a sensor lying
/// exactly on a desk sees the room above the desk in any unit.
pub(crate) fn offset_origin(p: DVec3, n: DVec3, magnitude: f64) -> DVec3 {
    p + n * (f64::from(OFFSET_RELATIVE) * magnitude)
}

/// `n` (a geometric normal) turned to the side that `dir` goes to.
pub(crate) fn toward(n: DVec3, dir: DVec3) -> DVec3 {
    if n.dot(dir) < 0.0 {
        -n
    } else {
        n
    }
}

/// The side a path scattered at a hit moves off toward ([`offset_origin`]):
/// the normal `n` on the side of the new direction, plus the arrival
/// direction `dir` turned to that side (back along the arriving ray for a
/// reflection, on along it for a transmission). At an edge or a corner the
/// hit point can be on the wrong side of the neighbouring surface by its
/// rounding (a view ray exactly through the edge where a wall meets the
/// ceiling); moving along the normal of the surface hit alone would leave
/// it there, and the reflected path would leave the room. The shader's
/// `leave` is the same.
pub(crate) fn leave(n: DVec3, dir: DVec3, new_dir: DVec3) -> DVec3 {
    let s = toward(n, new_dir);
    s + toward(dir, s)
}

/// The f32 ray from `o` along `dir`, testing hits from `t = 0` (an origin
/// already off its surface, or one in free space).
pub(crate) fn ray(o: DVec3, dir: DVec3) -> Ray {
    Ray::new(o.as_vec3().to_array(), dir.as_vec3().to_array(), 0.0)
}

impl TraceScene {
    /// The tracer's scene of parsed records, triangulated (`tess`) in
    /// coordinates moved (in f64) so that the centre of the triangles'
    /// bounds is the origin, and the BVH built over them: the f32 coordinates
    /// then hold the model's own detail whatever its offset (a model at
    /// 4e6 m, as one in UTM coordinates arrives, traces as the same model
    /// at 0). Senders and windows are given in the scene's coordinates as
    /// ever; the tracer moves them by the same offset ([`TraceScene::origin`]).
    pub fn recentred(
        scene: &Scene,
        tess: &Tessellation,
        quality: Quality,
    ) -> Result<TraceScene, MaterialError> {
        let origin = mesh_scene(scene, tess)
            .bounds()
            .map_or(DVec3::ZERO, |(lo, hi)| {
                (DVec3::from(lo) + DVec3::from(hi)) * 0.5
            });
        let mesh = mesh_scene_at(scene, tess, origin.to_array());
        let accel = Accel::build(&mesh, quality);
        let mut t = TraceScene::new(scene, &mesh, accel)?;
        t.origin = origin;
        Ok(t)
    }

    /// The offset subtracted from the scene's coordinates before tracing
    /// (zero for a scene built by [`TraceScene::new`]).
    pub fn origin(&self) -> [f64; 3] {
        self.origin.to_array()
    }

    /// A position of the scene in the traced geometry's coordinates.
    pub(crate) fn local(&self, p: [f64; 3]) -> DVec3 {
        DVec3::from(p) - self.origin
    }

    /// The size that the rounding error of hit point `p` on triangle `tri`
    /// across its plane, found by a ray from `o`, is relative to:
    /// `sum_k |n_k| m_k` with `m_k = max(|o_k|, |p_k|, |v_k|)`, and at
    /// least 2^-10 `max_k m_k` ([`OFFSET_RELATIVE`]; the shader's
    /// `hit_magnitude`). The floor keeps the offset off zero where the sum
    /// is exactly zero (a plane y = 0 with every y exactly 0: there f32
    /// finds t = 0 exactly, and a ray not moved would hit it again).
    pub(crate) fn hit_magnitude(&self, tri: usize, o: DVec3, p: DVec3) -> f64 {
        let m = o.abs().max(p.abs()).max(self.tri_extent[tri]);
        self.normals[tri].abs().dot(m).max(m.max_element() / 1024.0)
    }

    /// Whether the origin of a ray that hit triangle `tri` at distance
    /// `t` along unit `dir` lies on that triangle's plane within the
    /// rounding bound `magnitude` gives ([`offset_origin`]): a sender's
    /// point on a surface (the shader's `lies_on`).
    pub(crate) fn lies_on(&self, tri: usize, t: f32, dir: DVec3, magnitude: f64) -> bool {
        f64::from(t) * self.normals[tri].dot(dir).abs() <= f64::from(OFFSET_RELATIVE) * magnitude
    }

    /// Builds the tracer's scene from parsed records and their triangles,
    /// in their own coordinates (no offset: see [`TraceScene::recentred`]).
    /// Every material used by a triangle must be one the tracer supports.
    pub fn new(scene: &Scene, mesh: &Mesh, accel: Accel) -> Result<TraceScene, MaterialError> {
        let mut materials = vec![Material::Invisible];
        let mut index_of = std::collections::HashMap::new();
        let mut tri_material = Vec::with_capacity(mesh.triangles.len());
        let mut normals = Vec::with_capacity(mesh.triangles.len());
        let mut clip_bits = ClipBits::default();
        for t in &mesh.triangles {
            let m = if t.material == NO_MATERIAL {
                0
            } else {
                material_index(
                    scene,
                    t.material as usize,
                    &mut materials,
                    &mut index_of,
                    &mut clip_bits,
                )?
            };
            tri_material.push(m);
            let v = t.v.map(DVec3::from);
            normals.push((v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero());
        }
        let tri_clip = mesh
            .triangles
            .iter()
            .map(|t| clip_bits.of_chain(scene, t.primitive as usize))
            .collect();
        let tri_extent: Vec<DVec3> = accel
            .triangles
            .iter()
            .map(|t| {
                t.v.iter()
                    .fold(DVec3::ZERO, |m, &v| m.max(DVec3::from(v).abs()))
            })
            .collect();
        Ok(TraceScene {
            origin: DVec3::ZERO,
            tri_extent,
            packed: materials.iter().map(|_| Default::default()).collect(),
            accel,
            normals,
            tri_material,
            tri_scene_material: mesh.triangles.iter().map(|t| t.material).collect(),
            tri_primitive: mesh.triangles.iter().map(|t| t.primitive).collect(),
            tri_clip,
            materials,
        })
    }

    /// The contribution matrix: one row per sender, one column per bin,
    /// R, G, B.
    pub(crate) fn trace(
        &self,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Matrix {
        self.trace_from(0, senders, receivers, params)
    }

    /// As [`CpuTracer::trace`](crate::CpuTracer::trace) for senders `first ..` of a larger set: the
    /// random numbers are keyed by the sender's index in the whole set, so
    /// tracing in pieces (for progress, or spread over machines) gives the
    /// same rows as tracing at once.
    pub(crate) fn trace_from(
        &self,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Matrix {
        let rows: Vec<Vec<f64>> = senders
            .par_iter()
            .enumerate()
            .map(|(i, s)| self.trace_sender((first + i) as u64, s, receivers, params))
            .collect();
        rows_to_matrix(&rows, receivers.bins())
    }

    fn trace_sender(&self, index: u64, s: &Sender, rec: &Receivers, p: &TraceParams) -> Vec<f64> {
        let mut acc = vec![0f64; rec.bins() * 3];
        let n = p.samples.max(1);
        // Sensors stratify their hemisphere on a jittered grid of `nu x nv`
        // cells in (sin^2 of zenith angle, azimuth), about square: sky
        // patches span similar ranges of both. Every sample falls in its
        // own cell; the few beyond the grid are placed at random.
        let grid = Stratified::new(n);
        // A sensor without a direction measures nothing (a zero row, as
        // the GPU tracer gives), instead of NaN directions.
        if let Sender::Sensor { normal, .. } = *s {
            if DVec3::from(normal).normalize_or_zero() == DVec3::ZERO {
                return acc;
            }
        }
        // The first diffuse reflection of every sample is stratified over
        // the sender's samples too, as Radiance stratifies its ambient
        // divisions: few paths find a small opening off a diffuse surface,
        // and a grid makes their number nearly fixed.
        let bounce = permutation(n, p.seed, index, 0);
        for k in 0..n {
            let mut rng = Sampler::new(p.seed, index, k as u64);
            let first_bounce =
                grid.sample(bounce[k as usize], &mut bounce_jitter(p.seed, index, k));
            let (origin, dir, weight, diffuse_events) = match *s {
                Sender::Sensor { origin, normal } => {
                    let nrm = DVec3::from(normal).normalize_or_zero();
                    let (u, v) = grid.sample(k, &mut rng);
                    (
                        self.local(origin),
                        cosine_sample(nrm, u, v),
                        PI / n as f64,
                        1,
                    )
                }
                Sender::Ray { origin, dir } => (
                    self.local(origin),
                    DVec3::from(dir).normalize_or_zero(),
                    1.0 / n as f64,
                    0,
                ),
            };
            if dir == DVec3::ZERO {
                continue;
            }
            self.path(
                origin,
                dir,
                DVec3::splat(weight),
                diffuse_events,
                Some(first_bounce),
                rec,
                p,
                &mut rng,
                &mut acc,
            );
        }
        acc
    }

    /// Follows one path from a sender's point `origin` (in the traced
    /// geometry's coordinates), adding its throughput to the bin where it
    /// ends. `first_bounce`, if given, is the pair of uniform numbers its
    /// first diffuse reflection or transmission uses (a stratified cell).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn path(
        &self,
        mut origin: DVec3,
        mut dir: DVec3,
        mut w: DVec3,
        mut diffuse_events: u32,
        mut first_bounce: Option<(f64, f64)>,
        rec: &Receivers,
        p: &TraceParams,
        rng: &mut Sampler,
        acc: &mut [f64],
    ) {
        let start_weight = w.max_element();
        let mut clip = Clip::default();
        // Where the ray leaves from: nothing, from the sender's point.
        let (mut off, mut magnitude) = (DVec3::ZERO, 0.0);
        let mut start = true;
        for _ in 0..MAX_DEPTH {
            if off != DVec3::ZERO {
                origin = offset_origin(origin, off, magnitude);
            }
            let Some(hit) = self.accel.closest_hit(&ray(origin, dir)) else {
                if let Some(b) = rec.sky_bin(dir) {
                    add(acc, b, w);
                }
                return;
            };
            let tri = hit.triangle as usize;
            let pos = origin + dir * hit.t as f64;
            magnitude = self.hit_magnitude(tri, origin, pos);
            // A surface the sender lies on: not seen.
            if start && self.lies_on(tri, hit.t, dir, magnitude) {
                origin = pos;
                off = toward(self.normals[tri], dir);
                continue;
            }
            start = false;
            let ClipStep::Surface(material) = clip.step(self, tri, dir) else {
                origin = pos;
                off = toward(self.normals[tri], dir);
                continue;
            };
            let prim = self.tri_primitive[tri];
            if rec.passes(prim) {
                origin = pos;
                off = toward(self.normals[tri], dir);
                continue;
            }
            if let Some(bin) = rec.window_bin(prim, dir) {
                if let Some(b) = bin {
                    add(acc, b, w);
                }
                return;
            }
            let scene_mat = self.tri_scene_material[tri];
            if let Some(b) = rec.surface_bin(scene_mat) {
                add(acc, b, w);
                return;
            }
            let geometric = self.normals[tri];
            let mut n = geometric;
            if n.dot(dir) > 0.0 {
                n = -n; // face the incoming path
            }
            let mat = &self.materials[material as usize];
            let black = p.black;
            // Each arm picks one scattering event, updating (dir, w); a
            // diffuse one consumes a bounce.
            let (new_dir, factor, diffuse) = match mat {
                Material::Invisible | Material::Antimatter { .. } => (dir, DVec3::ONE, false),
                Material::Emitter | Material::Black => return,
                Material::Mirror { color } => {
                    if black {
                        return;
                    }
                    (reflect(dir, n), DVec3::from(*color), false)
                }
                Material::Glass { tn, index } => {
                    let (r, t) = Material::glass_rt(*tn, *index, -dir.dot(n));
                    let (r, t) = (DVec3::from(r), DVec3::from(t));
                    let (pr, pt) = if black {
                        (0.0, 1.0)
                    } else {
                        (r.element_sum(), t.element_sum())
                    };
                    if pr + pt <= 0.0 {
                        return;
                    }
                    if rng.uniform() * (pr + pt) < pt {
                        (dir, t * (pr + pt) / pt, false)
                    } else {
                        (reflect(dir, n), r * (pr + pt) / pr, false)
                    }
                }
                Material::Ward {
                    diffuse,
                    specular,
                    roughness,
                } => {
                    if black {
                        return;
                    }
                    let (d, s) = (DVec3::from(*diffuse), DVec3::from(*specular));
                    match choose(rng, &[d.element_sum(), s.element_sum()]) {
                        Some((0, pr)) => {
                            let (u, v) = diffuse_numbers(&mut first_bounce, rng);
                            (cosine_sample(n, u, v), d / pr, true)
                        }
                        Some((_, pr)) => match ward_sample(dir, n, *roughness, rng) {
                            Some((o, f)) => (o, s * f / pr, false),
                            None => return,
                        },
                        None => return,
                    }
                }
                Material::Bsdf { bsdf, up, .. } => {
                    let Some(f) = BsdfFrame::new(geometric, DVec3::from(*up)) else {
                        return;
                    };
                    // The path arrives from the viewer's side; the light
                    // comes from the side it goes on to. Sampling uses the
                    // viewer direction as Radiance's m_bsdf.c does, but
                    // the weight evaluates f(light, viewer) in the physical
                    // order, so data that are not reciprocal (front and
                    // back transmission measured apart) are used as given.
                    let view = f.to_local(-dir);
                    let u = [rng.uniform(), rng.uniform(), rng.uniform()];
                    let Some(s) = bsdf.sample(view.to_array(), u) else {
                        return;
                    };
                    let light = DVec3::from(s.dir);
                    // Under the black override only transmission passes.
                    if s.pdf <= 0.0 || (black && light.z * view.z > 0.0) {
                        return;
                    }
                    let g = bsdf.eval(s.dir, view.to_array()) * light.z.abs() / s.pdf;
                    (f.to_world(light), DVec3::splat(g), false)
                }
                Material::Trans {
                    diffuse,
                    specular,
                    diffuse_trans,
                    specular_trans,
                } => {
                    let (d, dt, st) = (
                        DVec3::from(*diffuse),
                        DVec3::from(*diffuse_trans),
                        DVec3::from(*specular_trans),
                    );
                    let s = if black { 0.0 } else { *specular };
                    let d = if black { DVec3::ZERO } else { d };
                    match choose(
                        rng,
                        &[d.element_sum(), 3.0 * s, dt.element_sum(), st.element_sum()],
                    ) {
                        Some((0, pr)) => {
                            let (u, v) = diffuse_numbers(&mut first_bounce, rng);
                            (cosine_sample(n, u, v), d / pr, true)
                        }
                        Some((1, pr)) => (reflect(dir, n), DVec3::splat(s) / pr, false),
                        Some((2, pr)) => {
                            let (u, v) = diffuse_numbers(&mut first_bounce, rng);
                            (cosine_sample(-n, u, v), dt / pr, true)
                        }
                        Some((_, pr)) => (dir, st / pr, false),
                        None => return,
                    }
                }
            };
            if diffuse {
                diffuse_events += 1;
                if diffuse_events > p.bounces {
                    return;
                }
            }
            w *= factor;
            // Russian roulette below the weight limit: unbiased.
            let rel = w.max_element() / start_weight;
            if rel < p.weight_limit {
                let survive = rel / p.weight_limit;
                if rng.uniform() >= survive {
                    return;
                }
                w /= survive;
            }
            origin = pos;
            off = leave(geometric, dir, new_dir);
            dir = new_dir;
        }
    }
}

/// The tracer's index of scene material `mi`, converting it on first use.
/// An antimatter record's modifier names are resolved here, each cut
/// modifier given a clip bit, its first modifier's material converted too.
fn material_index(
    scene: &Scene,
    mi: usize,
    materials: &mut Vec<Material>,
    index_of: &mut std::collections::HashMap<usize, u32>,
    clip_bits: &mut ClipBits,
) -> Result<u32, MaterialError> {
    if let Some(&i) = index_of.get(&mi) {
        return Ok(i);
    }
    let p = &scene.primitives[mi];
    let mat = if p.kind == "antimatter" {
        let err = |message: String| MaterialError {
            location: p.location.to_string(),
            kind: p.kind.clone(),
            name: p.name.clone(),
            message,
        };
        let mut mask = 0;
        let mut first = None;
        for (k, name) in p.strings.iter().enumerate() {
            if name == "void" {
                continue;
            }
            // Radiance binds each name to the last modifier of that name
            // defined before the antimatter (lastmod).
            let Some(target) = (0..mi).rev().find(|&j| {
                scene.primitives[j].name == *name
                    && scene.primitives[j]
                        .category()
                        .is_some_and(|c| c.is_modifier())
            }) else {
                return Err(err(format!("modifier {name:?} is not defined before it")));
            };
            mask |= clip_bits.bit(target).ok_or_else(|| {
                err(format!(
                    "cuts more than {} distinct modifiers in the scene",
                    u32::BITS
                ))
            })?;
            if k == 0 {
                first = Some(target);
            }
        }
        let shade = match first.and_then(|f| chain_material(scene, f)) {
            Some(sm) if sm != mi => {
                Some(material_index(scene, sm, materials, index_of, clip_bits)?)
            }
            _ => None,
        };
        Material::Antimatter { mask, shade }
    } else {
        Material::from_primitive(p)?
    };
    materials.push(mat);
    let i = (materials.len() - 1) as u32;
    index_of.insert(mi, i);
    Ok(i)
}

/// The material ending the modifier chain that starts at modifier `m`
/// itself (aliases followed, patterns skipped).
fn chain_material(scene: &Scene, m: usize) -> Option<usize> {
    let p = &scene.primitives[m];
    match p.category() {
        Some(daylight_scene::Category::Material) => Some(m),
        Some(daylight_scene::Category::Alias) => scene
            .alias_target(m)
            .or(p.modifier_ref)
            .and_then(|t| chain_material(scene, t)),
        _ => p.modifier_ref.and_then(|t| chain_material(scene, t)),
    }
}

/// One bit per modifier that some antimatter cuts.
#[derive(Default)]
struct ClipBits {
    modifiers: Vec<usize>,
}

impl ClipBits {
    /// The bit of scene modifier `m` (assigned on first use), `None` once
    /// all 32 are taken.
    fn bit(&mut self, m: usize) -> Option<u32> {
        let k = match self.modifiers.iter().position(|&x| x == m) {
            Some(k) => k,
            None => {
                if self.modifiers.len() == u32::BITS as usize {
                    return None;
                }
                self.modifiers.push(m);
                self.modifiers.len() - 1
            }
        };
        Some(1 << k)
    }

    /// The bits of every cut modifier in the chain of surface `prim`.
    fn of_chain(&self, scene: &Scene, prim: usize) -> u32 {
        if self.modifiers.is_empty() {
            return 0;
        }
        let mut bits = 0;
        let mut cur = scene.primitives[prim].modifier_ref;
        for _ in 0..scene.primitives.len() {
            let Some(m) = cur else { break };
            if let Some(k) = self.modifiers.iter().position(|&x| x == m) {
                bits |= 1 << k;
            }
            let p = &scene.primitives[m];
            cur = if p.category() == Some(daylight_scene::Category::Alias) {
                scene.alias_target(m).or(p.modifier_ref)
            } else {
                p.modifier_ref
            };
        }
        bits
    }
}

// Read access for the GPU backend (gpu.rs), which builds its buffers from
// the same receivers.
#[cfg_attr(not(feature = "gpu"), allow(dead_code))]
impl Receivers {
    pub(crate) fn sky_layout(&self) -> Option<&ReinhartSky> {
        self.sky.as_ref()
    }
    pub(crate) fn bin_of_surface(&self, material: u32) -> Option<usize> {
        self.surface_bin(material)
    }
    pub(crate) fn window_list(&self) -> &[(Window, usize)] {
        &self.windows
    }
    pub(crate) fn is_passing(&self, primitive: u32) -> bool {
        self.passes(primitive)
    }
}

/// A BSDF surface's frame: +Z its normal, +Y the up vector made
/// perpendicular, +X = Y x Z (Radiance's BSDF material).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BsdfFrame {
    x: DVec3,
    y: DVec3,
    z: DVec3,
}

impl BsdfFrame {
    /// `None` when the up vector is parallel to the normal.
    pub(crate) fn new(normal: DVec3, up: DVec3) -> Option<BsdfFrame> {
        let z = normal.normalize_or_zero();
        let y = (up - z * up.dot(z)).normalize_or_zero();
        if z == DVec3::ZERO || y == DVec3::ZERO {
            return None;
        }
        Some(BsdfFrame {
            x: y.cross(z),
            y,
            z,
        })
    }

    pub(crate) fn to_local(self, v: DVec3) -> DVec3 {
        DVec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }

    pub(crate) fn to_world(self, v: DVec3) -> DVec3 {
        self.x * v.x + self.y * v.y + self.z * v.z
    }
}

/// Rows of f64 sums into an f32 matrix of `bins` columns, RGB.
pub(crate) fn rows_to_matrix(rows: &[Vec<f64>], bins: usize) -> Matrix {
    let mut m = Matrix::zeros(rows.len(), bins, 3);
    for (r, row) in rows.iter().enumerate() {
        for (dst, &v) in m.row_mut(r).iter_mut().zip(row) {
            *dst = v as f32;
        }
    }
    m
}

pub(crate) fn add(acc: &mut [f64], bin: usize, w: DVec3) {
    acc[bin * 3] += w.x;
    acc[bin * 3 + 1] += w.y;
    acc[bin * 3 + 2] += w.z;
}

/// The stream that jitters a sample's first-bounce cell: its own, so that
/// the path's other numbers are those it would have without the cell.
pub(crate) fn bounce_jitter(seed: u64, sender: u64, sample: u32) -> Sampler {
    Sampler::new(seed ^ 0x2545f4914f6cdd1d, sender, sample as u64)
}

/// The two numbers of a diffuse scattering: the path's stratified pair the
/// first time, fresh ones after.
fn diffuse_numbers(first: &mut Option<(f64, f64)>, rng: &mut Sampler) -> (f64, f64) {
    first
        .take()
        .unwrap_or_else(|| (rng.uniform(), rng.uniform()))
}

/// Picks one of several events with probability proportional to its
/// weight; returns its index and probability (`None` if all are zero).
fn choose(rng: &mut Sampler, weights: &[f64]) -> Option<(usize, f64)> {
    let total: f64 = weights.iter().sum();
    if total <= 0.0 {
        return None;
    }
    let mut x = rng.uniform() * total;
    for (i, &w) in weights.iter().enumerate() {
        if x < w && w > 0.0 {
            return Some((i, w / total));
        }
        x -= w;
    }
    let last = weights.iter().rposition(|&w| w > 0.0)?;
    Some((last, weights[last] / total))
}

/// Two unit vectors completing `n` to a right-handed frame.
fn frame(n: DVec3) -> (DVec3, DVec3) {
    let a = if n.x.abs() < 0.6 {
        DVec3::X
    } else if n.y.abs() < 0.6 {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let u = a.cross(n).normalize();
    (u, n.cross(u))
}

/// A cosine-weighted direction around unit `n` from two uniform numbers.
pub(crate) fn cosine_sample(n: DVec3, u: f64, v: f64) -> DVec3 {
    let (a, b) = frame(n);
    let r = u.sqrt();
    let phi = 2.0 * PI * v;
    (a * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u).max(0.0).sqrt()).normalize()
}

fn reflect(d: DVec3, n: DVec3) -> DVec3 {
    d - n * (2.0 * d.dot(n))
}

/// Samples Ward's isotropic lobe around the mirror direction; returns the
/// outgoing direction and the weight (BRDF x cosine / pdf, without the
/// specular reflectance). Roughness 0 is a mirror.
fn ward_sample(d: DVec3, n: DVec3, alpha: f64, rng: &mut Sampler) -> Option<(DVec3, f64)> {
    if alpha <= 1e-6 {
        return Some((reflect(d, n), 1.0));
    }
    let (a, b) = frame(n);
    let u1 = rng.uniform().max(1e-300);
    let phi = 2.0 * PI * rng.uniform();
    let tan2 = -alpha * alpha * u1.ln();
    let cos_h = 1.0 / (1.0 + tan2).sqrt();
    let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
    let h = a * (sin_h * phi.cos()) + b * (sin_h * phi.sin()) + n * cos_h;
    let i = -d;
    let hi = h.dot(i);
    if hi <= 0.0 {
        return None;
    }
    let o = h * (2.0 * hi) - i;
    let (ci, co) = (i.dot(n), o.dot(n));
    if co <= 0.0 || ci <= 0.0 {
        return None;
    }
    // f cos_o / pdf(o), with pdf(h) = exp(-tan^2/a^2) / (pi a^2 cos^3 h)
    // and pdf(o) = pdf(h) / (4 h.i): the exponentials cancel.
    Some((o, hi * cos_h.powi(3) * (co / ci).sqrt()))
}
