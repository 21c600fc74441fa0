//! A flat, GPU-ready copy of a [`Bsdf`] and a CPU walk of the same buffers.
//!
//! The shaders read these sections from one packed record per BSDF
//! ([`crate::packed`], `shaders/bsdf_packed.wgsl`, which the path tracer
//! and the evaluation kernel `shaders/bsdf_eval.wgsl` share). Four
//! sections, all plain 32-bit words:
//!
//! - `header`: one [`GpuBsdfHeader`] (uniform or storage).
//! - `nodes`: tree nodes, two `u32` each ([`GpuNode`]). A branch's children
//!   are 2^ndim consecutive nodes starting at `first`; a leaf grid's values
//!   start at `first` in `values` (2^(ndim * log2) of them, last coordinate
//!   fastest).
//! - `values`: `f32` tree leaf values and Klems matrix values
//!   (`out * ninc + inc`), with the Lambertian part already subtracted.
//! - `rings`: Klems basis rings ([`GpuRing`]), each basis a run of rings.
//!
//! [`eval_flat`] walks these sections in `f32` exactly as the shader does, so
//! the GPU result can be checked against it bit for bit, and it can be
//! checked against [`Bsdf::eval`] (the `f64` tree walk) on a CPU-only
//! machine. The two differ only on cell boundaries, where `f32` rounding
//! may pick the neighbouring cell.

use bytemuck::{Pod, Zeroable};

use crate::bsdf::{Bsdf, Component, Distribution, Side};
use crate::document::Scattering;
use crate::klems::KlemsBasis;
use crate::tree::Node;

/// Component kinds in [`GpuComponent::kind`] (`PBSDF_KIND_*` in
/// `shaders/bsdf_packed.wgsl`).
pub mod kind {
    /// No data (Lambertian part only, possibly zero).
    pub const NONE: u32 = 0;
    /// Isotropic tensor tree.
    pub const TREE3: u32 = 3;
    /// Anisotropic tensor tree.
    pub const TREE4: u32 = 4;
    /// Klems matrix.
    pub const KLEMS: u32 = 5;
}

/// Component slots in [`GpuBsdfHeader::components`], by incident
/// [`Side`].
pub mod slot {
    /// Reflection, incident from the interior (+Z, Radiance's front).
    pub const REFLECT_INTERIOR: usize = 0;
    /// Reflection, incident from the exterior (-Z, Radiance's back).
    pub const REFLECT_EXTERIOR: usize = 1;
    /// Transmission, incident from the interior (+Z).
    pub const TRANSMIT_INTERIOR: usize = 2;
    /// Transmission, incident from the exterior (-Z).
    pub const TRANSMIT_EXTERIOR: usize = 3;
}

/// One component: 48 bytes, read by word in `shaders/bsdf_packed.wgsl`
/// (`PBSDF_COMPONENT_WORDS` words at the `PBSDF_C_*` offsets, `kind`
/// first).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuComponent {
    /// [`kind`] constant.
    pub kind: u32,
    /// Trees: index of the root in `nodes`. Klems: first value in `values`.
    pub first: u32,
    /// Klems: first ring of the incident basis in `rings`.
    pub inc_ring: u32,
    /// Klems: number of rings of the incident basis.
    pub inc_nrings: u32,
    /// Klems: first ring of the outgoing basis.
    pub out_ring: u32,
    /// Klems: number of rings of the outgoing basis.
    pub out_nrings: u32,
    /// Klems: number of incident patches (the row stride).
    pub ninc: u32,
    /// Lambertian BSDF value (1/sr) added to every lookup of this slot.
    pub lambertian: f32,
    /// 1 when the data describes light incident from the interior (+Z), 0
    /// from the exterior. A transmission slot filled by reciprocity holds the other
    /// side's data, and the pair is swapped before the lookup.
    pub incident_interior: u32,
    /// Padding to 48 bytes (always 0).
    pub pad: [u32; 3],
}

/// The header: 4 components, 192 bytes, the first words of a record in
/// `shaders/bsdf_packed.wgsl`.
/// A slot with `kind == NONE` for transmission falls back on the other
/// transmission slot (reciprocity), as in [`Bsdf::eval`]; the builder
/// already copies it there, so the shader never has to.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuBsdfHeader {
    /// Indexed by [`slot`] constants.
    pub components: [GpuComponent; 4],
}

/// A tree node: 8 bytes, a `vec2<u32>` in `shaders/bsdf_packed.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuNode {
    /// `BRANCH` (0xffff_ffff) for a branch, else the leaf's log2 resolution.
    pub log2: u32,
    /// First child (branch) or first value (leaf).
    pub first: u32,
}

/// [`GpuNode::log2`] of a branch (`PBSDF_BRANCH` in
/// `shaders/bsdf_packed.wgsl`).
pub const BRANCH: u32 = 0xffff_ffff;

/// A Klems ring: 16 bytes, read by word in `shaders/bsdf_packed.wgsl`
/// (`PBSDF_RING_WORDS` words at the `PBSDF_RING_*` offsets, `theta_hi`
/// first).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuRing {
    /// Upper theta bound, degrees.
    pub theta_hi: f32,
    /// Number of azimuth patches.
    pub nphis: u32,
    /// Index of the ring's first patch.
    pub first: u32,
    /// Padding to 16 bytes (always 0).
    pub pad: u32,
}

/// A query for the compute entry point: 32 bytes, the twin of `GpuQuery`
/// in `shaders/bsdf_eval.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuQuery {
    /// Incident direction (unit, away from the surface), w unused (0).
    pub inc: [f32; 4],
    /// Outgoing direction (unit, away from the surface), w unused (0).
    pub out: [f32; 4],
}

/// Dispatch parameters: 16 bytes, the twin of `GpuParams` in
/// `shaders/bsdf_eval.wgsl` (uniform).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuParams {
    /// Number of queries; invocations at or past it do nothing.
    pub count: u32,
    /// The first word of the BSDF's record in the packed buffer
    /// ([`binding::WORDS`], [`crate::packed::pack`]'s offset).
    pub base: u32,
    /// Padding (always 0).
    pub pad: [u32; 2],
}

const _: () = assert!(std::mem::size_of::<GpuComponent>() == 48);
const _: () = assert!(std::mem::size_of::<GpuBsdfHeader>() == 192);
const _: () = assert!(std::mem::size_of::<GpuNode>() == 8);
const _: () = assert!(std::mem::size_of::<GpuRing>() == 16);
const _: () = assert!(std::mem::size_of::<GpuQuery>() == 32);
const _: () = assert!(std::mem::size_of::<GpuParams>() == 16);

/// Workgroup size of `eval_main` in `shaders/bsdf_eval.wgsl`.
pub const WORKGROUP_SIZE: u32 = 64;

/// Bindings of `shaders/bsdf_eval.wgsl`, all in group 0 (the ones between
/// are unused: the words buffer has the tracer's binding number).
pub mod binding {
    /// `var<uniform> params: GpuParams`.
    pub const PARAMS: u32 = 0;
    /// `var<storage, read> queries: array<GpuQuery>`.
    pub const QUERIES: u32 = 5;
    /// `var<storage, read_write> results: array<f32>`.
    pub const RESULTS: u32 = 6;
    /// `var<storage, read> bsdf_words: array<u32>`: the packed BSDF
    /// records ([`crate::packed`]), as the path tracer binds them.
    pub const WORDS: u32 = 10;
}

/// The evaluation shader's file under `shaders/`, entry point
/// `eval_main`: load it with `daylight_shaders::load`, which puts the
/// Shirley-Chiu map, the PCG hash and the packed evaluation it calls
/// before it (the tracer's own: `shaders/shirley_chiu.wgsl`,
/// `shaders/pcg.wgsl`, `shaders/bsdf_packed.wgsl`), as its
/// `// requires:` header says.
pub const SHADER: &str = "bsdf_eval.wgsl";

/// The flat buffers of one BSDF.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatBsdf {
    /// The header: the record's first 48 words.
    pub header: GpuBsdfHeader,
    /// Tree nodes (at least one entry: WGSL arrays cannot be empty).
    pub nodes: Vec<GpuNode>,
    /// Tree leaf and Klems values (at least one entry).
    pub values: Vec<f32>,
    /// Klems rings (at least one entry).
    pub rings: Vec<GpuRing>,
}

impl FlatBsdf {
    /// Flattens a BSDF.
    pub fn new(bsdf: &Bsdf) -> Self {
        let mut f = FlatBsdf {
            header: GpuBsdfHeader::zeroed(),
            nodes: Vec::new(),
            values: Vec::new(),
            rings: Vec::new(),
        };
        let slots = [
            (Scattering::Reflection, Side::Interior),
            (Scattering::Reflection, Side::Exterior),
            (Scattering::Transmission, Side::Interior),
            (Scattering::Transmission, Side::Exterior),
        ];
        let mut done: Vec<(*const Component, GpuComponent)> = Vec::new();
        for (k, (sc, side)) in slots.into_iter().enumerate() {
            let other = side.other();
            let comp = bsdf.component(sc, side).or_else(|| {
                (sc == Scattering::Transmission)
                    .then(|| bsdf.component(sc, other))
                    .flatten()
            });
            let mut g = GpuComponent::zeroed();
            g.lambertian = bsdf.lambertian(sc, side) as f32;
            if let Some(c) = comp {
                g.incident_interior = (c.kind.incident == Side::Interior) as u32;
                if let Some((_, prev)) = done.iter().find(|(p, _)| std::ptr::eq(*p, c)) {
                    g = GpuComponent {
                        lambertian: g.lambertian,
                        ..*prev
                    };
                } else {
                    f.push_component(c, &mut g);
                    done.push((c as *const Component, g));
                }
            }
            f.header.components[k] = g;
        }
        if f.nodes.is_empty() {
            f.nodes.push(GpuNode::zeroed());
        }
        if f.values.is_empty() {
            f.values.push(0.0);
        }
        if f.rings.is_empty() {
            f.rings.push(GpuRing::zeroed());
        }
        f
    }

    fn push_component(&mut self, c: &Component, g: &mut GpuComponent) {
        match &c.dist {
            Distribution::Tree(t) => {
                g.kind = if t.ndim == 3 {
                    kind::TREE3
                } else {
                    kind::TREE4
                };
                g.first = self.nodes.len() as u32;
                self.nodes.push(GpuNode::zeroed());
                let mut queue = vec![(g.first as usize, &t.root)];
                // breadth-first: each branch's children are laid out together
                while let Some((at, node)) = queue.pop() {
                    match node {
                        Node::Branch(children) => {
                            let first = self.nodes.len();
                            self.nodes[at] = GpuNode {
                                log2: BRANCH,
                                first: first as u32,
                            };
                            for (i, ch) in children.iter().enumerate() {
                                self.nodes.push(GpuNode::zeroed());
                                queue.push((first + i, ch));
                            }
                        }
                        Node::Grid { log2, values } => {
                            self.nodes[at] = GpuNode {
                                log2: *log2,
                                first: self.values.len() as u32,
                            };
                            self.values.extend_from_slice(values);
                        }
                    }
                }
            }
            Distribution::Klems(m) => {
                g.kind = kind::KLEMS;
                g.first = self.values.len() as u32;
                self.values.extend_from_slice(&m.values);
                g.ninc = m.incident.len() as u32;
                (g.inc_ring, g.inc_nrings) = self.push_basis(&m.incident);
                (g.out_ring, g.out_nrings) = self.push_basis(&m.outgoing);
            }
        }
    }

    fn push_basis(&mut self, b: &KlemsBasis) -> (u32, u32) {
        let start = self.rings.len() as u32;
        for r in &b.rings {
            self.rings.push(GpuRing {
                theta_hi: r.theta_hi as f32,
                nphis: r.nphis as u32,
                first: r.first as u32,
                pad: 0,
            });
        }
        (start, b.rings.len() as u32)
    }

    /// Total size of the buffers in bytes.
    pub fn byte_size(&self) -> usize {
        std::mem::size_of::<GpuBsdfHeader>()
            + self.nodes.len() * 8
            + self.values.len() * 4
            + self.rings.len() * 16
    }
}

// ---- the CPU twin of pbsdf_eval (shaders/bsdf_packed.wgsl), statement for statement ----

const FRAC_PI_4_F: f32 = std::f32::consts::FRAC_PI_4;
const PI_F: f32 = std::f32::consts::PI;

fn disk_to_square_f(x: f32, y: f32) -> [f32; 2] {
    let r = (x * x + y * y).sqrt();
    let mut phi = y.atan2(x);
    if phi < -FRAC_PI_4_F {
        phi += 2.0 * PI_F;
    }
    let (a, b);
    if phi < FRAC_PI_4_F {
        a = r;
        b = phi * a / FRAC_PI_4_F;
    } else if phi < 3.0 * FRAC_PI_4_F {
        b = r;
        a = -(phi - PI_F / 2.0) * b / FRAC_PI_4_F;
    } else if phi < 5.0 * FRAC_PI_4_F {
        a = -r;
        b = (phi - PI_F) * a / FRAC_PI_4_F;
    } else {
        b = -r;
        a = -(phi - 3.0 * PI_F / 2.0) * b / FRAC_PI_4_F;
    }
    [(a + 1.0) * 0.5, (b + 1.0) * 0.5]
}

fn tree_lookup_f(f: &FlatBsdf, root: u32, ndim: usize, pos: [f32; 4]) -> f32 {
    let mut p = pos;
    let mut node = f.nodes[root as usize];
    let mut depth = 0;
    while node.log2 == BRANCH && depth < 64 {
        let mut n = 0u32;
        for (i, pi) in p.iter_mut().enumerate().take(ndim) {
            let s = 2.0 * *pi;
            let t = (s >= 1.0) as u32;
            n |= t << i;
            *pi = s - t as f32;
        }
        node = f.nodes[(node.first + n) as usize];
        depth += 1;
    }
    let res = 1u32 << node.log2;
    let mut n = 0u32;
    let mut t = 0u32;
    for i in (0..ndim).rev() {
        let k = ((res as f32 * p[i]) as u32).min(res - 1);
        n += k << t;
        t += node.log2;
    }
    f.values[(node.first + n) as usize]
}

fn klems_patch_f(f: &FlatBsdf, ring0: u32, nrings: u32, v: [f32; 3]) -> Option<u32> {
    if v[2].is_nan() || v[2] < 0.0 {
        return None;
    }
    let pol = v[2].min(1.0).acos().to_degrees();
    let mut azi = v[1].atan2(v[0]).to_degrees();
    if azi < 0.0 {
        azi += 360.0;
    }
    for r in 0..nrings {
        let ring = f.rings[(ring0 + r) as usize];
        if pol < ring.theta_hi {
            let mut k = (azi / 360.0 * ring.nphis as f32 + 0.5) as u32;
            if k >= ring.nphis {
                k = 0;
            }
            return Some(ring.first + k);
        }
    }
    None
}

/// Evaluates the BSDF from the flat buffers in `f32`, as the shader's
/// `eval_main` does for one query.
pub fn eval_flat(f: &FlatBsdf, inc: [f32; 3], out: [f32; 3]) -> f32 {
    let fi = inc[2] > 0.0;
    let fo = out[2] > 0.0;
    let s = match (fi, fo) {
        (true, true) => slot::REFLECT_INTERIOR,
        (false, false) => slot::REFLECT_EXTERIOR,
        (true, false) => slot::TRANSMIT_INTERIOR,
        (false, true) => slot::TRANSMIT_EXTERIOR,
    };
    let c = f.header.components[s];
    let mut value = c.lambertian;
    if c.kind == kind::NONE {
        return value;
    }
    // Orient the pair: transmission data describes light arriving on its
    // own incident side; a slot filled by reciprocity swaps the vectors.
    let (mut i, mut o) = (inc, out);
    if s >= slot::TRANSMIT_INTERIOR && (c.incident_interior == 1) != fi {
        std::mem::swap(&mut i, &mut o);
    }
    if c.kind == kind::KLEMS {
        let ii = klems_patch_f(f, c.inc_ring, c.inc_nrings, [-i[0], -i[1], i[2].abs()]);
        let oo = klems_patch_f(f, c.out_ring, c.out_nrings, [o[0], o[1], o[2].abs()]);
        if let (Some(ii), Some(oo)) = (ii, oo) {
            value += f.values[(c.first + oo * c.ninc + ii) as usize];
        }
        return value;
    }
    let pos = if c.kind == kind::TREE3 {
        let angle = -(-i[1]).atan2(-i[0]);
        let (sn, cs) = angle.sin_cos();
        let r = [o[0] * cs - o[1] * sn, o[1] * cs + o[0] * sn];
        let sq = disk_to_square_f(r[0], r[1]);
        [
            (0.5 - 1e-6) - 0.5 * (i[0] * i[0] + i[1] * i[1]).sqrt(),
            sq[0],
            sq[1],
            0.0,
        ]
    } else {
        let a = disk_to_square_f(-i[0], -i[1]);
        let b = disk_to_square_f(o[0], o[1]);
        [a[0], a[1], b[0], b[1]]
    };
    let ndim = if c.kind == kind::TREE3 { 3 } else { 4 };
    value + tree_lookup_f(f, c.first, ndim, pos)
}
