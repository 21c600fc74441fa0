//! The path tracer: senders, receivers and the contribution matrix.

use std::f64::consts::PI;

use daylight_accel::{Accel, Mesh, Ray, NO_MATERIAL};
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
/// Distance a new ray starts from the surface it leaves (scene units); the
/// GPU's is `RAY_EPSILON` in `shaders/trace_layout.wgsl`.
pub(crate) const RAY_EPSILON: f32 = 1e-4;

impl TraceScene {
    /// Builds the tracer's scene from parsed records and their triangles.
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
        Ok(TraceScene {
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
                        DVec3::from(origin),
                        cosine_sample(nrm, u, v),
                        PI / n as f64,
                        1,
                    )
                }
                Sender::Ray { origin, dir } => (
                    DVec3::from(origin),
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

    /// Follows one path, adding its throughput to the bin where it ends.
    /// `first_bounce`, if given, is the pair of uniform numbers its first
    /// diffuse reflection or transmission uses (a stratified cell).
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
        for _ in 0..MAX_DEPTH {
            let ray = Ray::new(
                origin.as_vec3().to_array(),
                dir.as_vec3().to_array(),
                RAY_EPSILON,
            );
            let Some(hit) = self.accel.closest_hit(&ray) else {
                if let Some(b) = rec.sky_bin(dir) {
                    add(acc, b, w);
                }
                return;
            };
            let tri = hit.triangle as usize;
            let pos = origin + dir * hit.t as f64;
            let ClipStep::Surface(material) = clip.step(self, tri, dir) else {
                origin = pos;
                continue;
            };
            let prim = self.tri_primitive[tri];
            if rec.passes(prim) {
                origin = pos;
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
