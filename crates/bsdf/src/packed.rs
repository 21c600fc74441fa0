//! BSDFs packed for a path-tracing kernel: every BSDF material of a scene in
//! ONE storage buffer of 32-bit words, each with an importance-sampling
//! table, and a CPU twin of the kernel's sampling.
//!
//! Why one buffer: a default wgpu device allows 8 storage buffers per
//! shader stage and the tracer already uses 7, so the four buffers of
//! [`FlatBsdf`] cannot be bound per material. Floats are stored by bit
//! cast. The WGSL twin is `shaders/bsdf_packed.wgsl`.
//!
//! # Layout (all offsets in words)
//!
//! The buffer starts with [`PREFIX_WORDS`] words shared by all records: the
//! sampling basis (the Klems full basis), per ring `cos(theta_lo)`,
//! `cos(theta_hi)` (f32 bits, from f64; 0 at 90 degrees), patch count and
//! first patch. Then one record per material, starting at the offset the
//! kernel's material table gives; every offset inside a record is relative
//! to its first word, so records are concatenated as they are:
//!
//! | words | what |
//! |---|---|
//! | `0 .. 56` | a [`GpuRecord`]: the [`FlatBsdf`] header and section offsets |
//! | `nodes ..` | tree nodes, 2 words each ([`crate::flat::GpuNode`]) |
//! | `values ..` | tree leaf and Klems values (f32) |
//! | `rings ..` | Klems rings, 4 words each ([`crate::flat::GpuRing`]) |
//! | `table ..` | the sampling table: [`TABLE_BINS`] rows of [`TABLE_BINS`] f32 |
//!
//! # Sampling (the pdfs, precisely)
//!
//! A path arrives from the viewer direction `view` (BSDF frame, away from
//! the surface); the kernel picks the direction `light` the light comes
//! from, anywhere on the sphere, and weights the path by
//! `f(light, view) |cos light| / pdf(light)`, f evaluated in the physical
//! order (light incident). Densities below are per unit projected solid
//! angle, `p = pdf / |cos light|`, so the weight is `f(light, view) / p`.
//!
//! Tensor trees ([`GpuRecord::sampler`] 1) are sampled as the CPU tracer
//! samples them ([`Bsdf::sampler`] with the view as incident vector), so
//! both have the same expectation whatever the data: four strategies in
//! proportion to their hemispherical totals `H` (reflection tree,
//! transmission tree of the view's side or by reciprocity the other's,
//! Lambertian reflection, Lambertian transmission); a tree strategy draws
//! a cell of the tree's 2D slice at the view in proportion to value x
//! area (the kernel walks the slice once, a weighted reservoir, a few
//! hundred cells for real data) and a point uniform in it, a Lambertian
//! one a cosine-weighted direction. With `v(light)` the slice's value at
//! the light (the data's own order) and `lambda` the Lambertian part of the
//! light's side, over the strategies with `H > 0`:
//!
//! `p(light) = (v(light) + lambda) / (H_R + H_T + pi lambda_R + pi lambda_T)`,
//!
//! so that for reciprocal data every sample weighs the view's
//! directional-hemispherical total. Trees deeper than [`MAX_TREE_DEPTH`]
//! branch levels are refused (the kernel's walk has a fixed stack).
//!
//! Klems matrices (sampler 0) use a table. Its bins are Klems full-basis
//! patches on either side, `side * 145 + patch` (side 0 is +Z): the view's
//! bin is the patch of `(v.x, v.y, |v.z|)`, a light's bin the patch of
//! `(-l.x, -l.y, |l.z|)` (Radiance's incident orientation). Row `vb` holds
//! the running sums, normalised to end at exactly 1, of
//! `w(vb, lb) = fK(centre of lb, centre of vb) * omega(lb)`, `omega` the
//! patch's projected solid angle and `fK` the BSDF averaged over Klems
//! full-basis patch pairs: the data themselves when they are in the full
//! basis, else [`Bsdf::to_klems`]. A row of zeros means nothing scatters.
//! With the record's defensive fraction `eps` (0 for full-basis data, whose
//! table is exact, [`DEFENSIVE`] otherwise; 1 for a zero row) the kernel
//! draws, with probability `eps`, a side with probability 1/2 and a
//! cosine-weighted direction on it, else a bin from the row's CDF and a
//! direction uniform in projected solid angle inside it (`cos^2 theta`
//! uniform between the ring's bounds, phi uniform across the patch):
//!
//! `p(light) = (1 - eps) P(lb) / omega(lb) + eps / (2 pi)`,
//!
//! `P(lb)` the row's step at the light's bin. It is positive wherever
//! `f > 0`: with `eps > 0` by the defensive part, with `eps = 0` because
//! the table is then `f` itself on every bin pair. The weight is bounded,
//! at most `2 pi f / eps`; for exact tables it is the row's total for
//! every sample (`sum w(vb, .)`), no variance within a view patch.
//!
//! A direction with no bin (exactly grazing) or `p = 0` (a cell or patch
//! edge where f32 rounding disagrees) scatters nothing.

use bytemuck::{Pod, Zeroable};

use crate::bsdf::{Bsdf, Distribution};
use crate::flat::{eval_flat, FlatBsdf, GpuBsdfHeader};
use crate::klems::KlemsBasis;

/// Patches of the sampling basis on one side (the Klems full basis;
/// `PBSDF_PATCHES` in `shaders/bsdf_packed.wgsl`).
pub const TABLE_PATCHES: usize = crate::klems::FULL_PATCHES;
/// Bins of the sampling table per row and rows: both sides
/// (`PBSDF_BINS`).
pub const TABLE_BINS: usize = 2 * TABLE_PATCHES;
/// Rings of the sampling basis.
pub const TABLE_RINGS: usize = crate::klems::FULL_RINGS;
/// Words of the shared prefix: the sampling basis, 4 per ring.
pub const PREFIX_WORDS: usize = 4 * TABLE_RINGS;
/// Defensive fraction of records whose table is only an estimate.
pub const DEFENSIVE: f32 = 0.1;
/// Incident points per patch side for [`Bsdf::to_klems`] when the table is
/// estimated: the table only steers the samples (the weight evaluates the
/// data), so a coarse average suffices and keeps a tensor tree's table
/// under a second.
const ESTIMATE_POINTS: usize = 2;

/// The head of a record, 224 bytes, read by word in
/// `shaders/bsdf_packed.wgsl` (after the header, the `PBSDF_REC_*` offsets).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuRecord {
    /// The evaluation header; its node, value and ring indices count from
    /// this record's sections (bytes 0..192).
    pub header: GpuBsdfHeader,
    /// First word of the nodes (bytes 192..196).
    pub nodes: u32,
    /// First word of the values (bytes 196..200).
    pub values: u32,
    /// First word of the Klems rings (bytes 200..204).
    pub rings: u32,
    /// First word of the sampling table (bytes 204..208).
    pub table: u32,
    /// The defensive fraction `eps` (bytes 208..212).
    pub defensive: f32,
    /// 0: the table sampler; 1: the trees' own slices (bytes 212..216).
    pub sampler: u32,
    /// Padding to 224 bytes, 0 (bytes 216..224).
    pub pad: [u32; 2],
}

const _: () = assert!(std::mem::size_of::<GpuRecord>() == 224);
/// Words of a [`GpuRecord`].
pub const RECORD_WORDS: usize = std::mem::size_of::<GpuRecord>() / 4;

/// Packed data too large for 32-bit word offsets or the binding limit.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("BSDF data of {materials} materials take {bytes} bytes, more than the {limit} byte limit of one GPU buffer")]
pub struct TooLarge {
    /// Materials packed.
    pub materials: usize,
    /// Bytes they need.
    pub bytes: u64,
    /// The limit.
    pub limit: u64,
}

/// Branch levels of a tree the kernel's slice walk can hold (its stack,
/// `PBSDF_STACK` in the shader, has 3 entries per level and one more).
pub const MAX_TREE_DEPTH: usize = 10;

/// A tree deeper than the kernel walks.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("a tensor tree of {depth} branch levels is deeper than the {max} the GPU tracer walks")]
pub struct TooDeep {
    /// Its branch levels.
    pub depth: usize,
    /// [`MAX_TREE_DEPTH`].
    pub max: usize,
}

/// One BSDF ready to pack, with its sampler's data.
#[derive(Debug, Clone, PartialEq)]
pub struct PackedBsdf {
    /// The evaluation data.
    pub flat: FlatBsdf,
    /// Tensor trees: sampled from their own slices, with no table.
    pub trees: bool,
    /// Otherwise the table: row-major running sums, [`TABLE_BINS`] x
    /// [`TABLE_BINS`].
    pub table: Vec<f32>,
    /// The table's defensive fraction.
    pub defensive: f32,
}

/// One ring of the sampling basis.
#[derive(Debug, Clone, Copy)]
struct TableRing {
    cos_lo: f32,
    cos_hi: f32,
    n: u32,
    first: u32,
}

fn table_rings() -> [TableRing; TABLE_RINGS] {
    let b = KlemsBasis::full();
    std::array::from_fn(|r| {
        let ring = &b.rings[r];
        let c = |deg: f64| {
            if deg >= 90.0 {
                0.0
            } else {
                deg.to_radians().cos() as f32
            }
        };
        TableRing {
            cos_lo: c(ring.theta_lo),
            cos_hi: c(ring.theta_hi),
            n: ring.nphis as u32,
            first: ring.first as u32,
        }
    })
}

/// The shared prefix of the buffer (the sampling basis).
pub fn prefix_words() -> Vec<u32> {
    table_rings()
        .iter()
        .flat_map(|r| [r.cos_lo.to_bits(), r.cos_hi.to_bits(), r.n, r.first])
        .collect()
}

/// Whether a basis is the Klems full basis (whatever its name).
fn is_full(b: &KlemsBasis) -> bool {
    let f = KlemsBasis::full();
    b.rings.len() == f.rings.len()
        && b.rings.iter().zip(&f.rings).all(|(a, c)| {
            a.nphis == c.nphis && a.theta_lo == c.theta_lo && a.theta_hi == c.theta_hi
        })
}

/// The centre of table bin `b`, as a view (`light` false) or a light
/// direction: the inverse of [`table_bin`] at the patch centre.
fn bin_centre(basis: &KlemsBasis, b: usize, light: bool) -> [f64; 3] {
    let side = if b < TABLE_PATCHES { 1.0 } else { -1.0 };
    let d = basis
        .direction(b % TABLE_PATCHES, [0.5, 0.5])
        .expect("a full-basis patch");
    let s = if light { -1.0 } else { 1.0 };
    [s * d[0], s * d[1], side * d[2]]
}

impl PackedBsdf {
    /// Flattens `bsdf` and builds its sampler's data (module docs); a
    /// tree deeper than [`MAX_TREE_DEPTH`] is an error.
    pub fn new(bsdf: &Bsdf) -> Result<PackedBsdf, TooDeep> {
        let flat = FlatBsdf::new(bsdf);
        let trees = bsdf
            .components
            .iter()
            .all(|c| matches!(c.dist, Distribution::Tree(_)));
        if trees {
            let depth = tree_depth(&flat);
            if depth > MAX_TREE_DEPTH {
                return Err(TooDeep {
                    depth,
                    max: MAX_TREE_DEPTH,
                });
            }
            return Ok(PackedBsdf {
                flat,
                trees,
                table: Vec::new(),
                defensive: 0.0,
            });
        }
        let full = KlemsBasis::full();
        let exact = bsdf.components.iter().all(|c| match &c.dist {
            Distribution::Klems(m) => is_full(&m.incident) && is_full(&m.outgoing),
            Distribution::Tree(_) => false,
        });
        let estimate;
        let (source, defensive) = if exact {
            (bsdf, 0.0)
        } else {
            estimate = bsdf.to_klems(&full, ESTIMATE_POINTS);
            (&estimate, DEFENSIVE)
        };
        let omega: Vec<f64> = (0..TABLE_PATCHES)
            .map(|p| full.projected_solid_angle(p))
            .collect();
        let lights: Vec<[f64; 3]> = (0..TABLE_BINS)
            .map(|b| bin_centre(&full, b, true))
            .collect();
        let mut table = Vec::with_capacity(TABLE_BINS * TABLE_BINS);
        for vb in 0..TABLE_BINS {
            let view = bin_centre(&full, vb, false);
            let w: Vec<f64> = (0..TABLE_BINS)
                .map(|lb| source.eval(lights[lb], view).max(0.0) * omega[lb % TABLE_PATCHES])
                .collect();
            let total: f64 = w.iter().sum();
            let mut run = 0.0;
            for (lb, x) in w.iter().enumerate() {
                run += x;
                table.push(if total.is_nan() || total <= 0.0 {
                    0.0
                } else if lb + 1 == TABLE_BINS {
                    // Exactly 1, so that a uniform number below 1 always
                    // finds a bin.
                    1.0
                } else {
                    (run / total).min(1.0) as f32
                });
            }
        }
        Ok(PackedBsdf {
            flat,
            trees,
            table,
            defensive,
        })
    }

    /// The record's words, offsets relative to its first word.
    pub fn words(&self) -> Result<Vec<u32>, TooLarge> {
        let f = &self.flat;
        let nodes = RECORD_WORDS;
        let values = nodes + 2 * f.nodes.len();
        let rings = values + f.values.len();
        let table = rings + 4 * f.rings.len();
        let end = table + self.table.len();
        let too_large = || TooLarge {
            materials: 1,
            bytes: end as u64 * 4,
            limit: u32::MAX as u64,
        };
        let off = |x: usize| u32::try_from(x).map_err(|_| too_large());
        let head = GpuRecord {
            header: f.header,
            nodes: off(nodes)?,
            values: off(values)?,
            rings: off(rings)?,
            table: off(table)?,
            defensive: self.defensive,
            sampler: self.trees as u32,
            pad: [0; 2],
        };
        off(end)?;
        let mut w = Vec::with_capacity(end);
        w.extend_from_slice(bytemuck::cast_slice(&[head]));
        w.extend_from_slice(bytemuck::cast_slice(&f.nodes));
        w.extend(f.values.iter().map(|v| v.to_bits()));
        w.extend_from_slice(bytemuck::cast_slice(&f.rings));
        w.extend(self.table.iter().map(|v| v.to_bits()));
        debug_assert_eq!(w.len(), end);
        Ok(w)
    }

    /// Samples the light direction for a path arriving from `view` (unit,
    /// BSDF frame) from four uniform numbers, as the kernel's
    /// `pbsdf_table_sample` does (module docs): the direction and the
    /// weight `f(light, view) |cos| / pdf`, or None when nothing scatters
    /// and for tree records (whose sampler is [`Bsdf::sampler`]'s, which
    /// `pbsdf_tree_sample` follows).
    pub fn sample(&self, view: [f32; 3], u: [f32; 4]) -> Option<([f32; 3], f32)> {
        if self.trees {
            return None;
        }
        let rings = table_rings();
        let vb = table_bin(&rings, view, false)?;
        let row = &self.table[vb * TABLE_BINS..(vb + 1) * TABLE_BINS];
        let has = row[TABLE_BINS - 1] > 0.0;
        let eps = if has { self.defensive } else { 1.0 };
        let light = if u[0] < eps {
            let z = if u[1] < 0.5 { 1.0 } else { -1.0 } * (1.0 - u[2]).max(0.0).sqrt();
            let r = u[2].sqrt();
            let phi = 2.0 * std::f32::consts::PI * u[3];
            [r * phi.cos(), r * phi.sin(), z]
        } else {
            let j = row.partition_point(|&c| c <= u[1]).min(TABLE_BINS - 1);
            let (side, patch) = (j / TABLE_PATCHES, (j % TABLE_PATCHES) as u32);
            let ring = rings
                .iter()
                .find(|r| patch < r.first + r.n)
                .expect("a patch of the basis");
            let k = (patch - ring.first) as f32;
            let (a, b) = (ring.cos_lo * ring.cos_lo, ring.cos_hi * ring.cos_hi);
            let c2 = a + (b - a) * u[2];
            let ct = c2.max(0.0).sqrt();
            let st = (1.0 - c2).max(0.0).sqrt();
            let phi = if ring.n == 1 {
                2.0 * std::f32::consts::PI * u[3]
            } else {
                2.0 * std::f32::consts::PI * (k + u[3] - 0.5) / ring.n as f32
            };
            let z = if side == 0 { ct } else { -ct };
            [-(st * phi.cos()), -(st * phi.sin()), z]
        };
        let lb = table_bin(&rings, light, true)?;
        let step = row[lb] - if lb > 0 { row[lb - 1] } else { 0.0 };
        let ring = rings
            .iter()
            .find(|r| ((lb % TABLE_PATCHES) as u32) < r.first + r.n)
            .expect("a patch of the basis");
        let omega = std::f32::consts::PI * (ring.cos_lo * ring.cos_lo - ring.cos_hi * ring.cos_hi)
            / ring.n as f32;
        let tabled = if has { (1.0 - eps) * step / omega } else { 0.0 };
        let p = tabled + eps / (2.0 * std::f32::consts::PI);
        // Also catches NaN.
        if p.is_nan() || p <= 0.0 {
            return None;
        }
        Some((light, eval_flat(&self.flat, light, view) / p))
    }
}

/// The most branch levels below any tree root of `flat`.
fn tree_depth(flat: &FlatBsdf) -> usize {
    use crate::flat::{kind, BRANCH};
    let mut max = 0;
    for c in &flat.header.components {
        if c.kind != kind::TREE3 && c.kind != kind::TREE4 {
            continue;
        }
        let mut todo = vec![(c.first as usize, 0usize)];
        while let Some((n, d)) = todo.pop() {
            let node = flat.nodes[n];
            if node.log2 == BRANCH {
                let children = if c.kind == kind::TREE3 { 8 } else { 16 };
                todo.extend((0..children).map(|i| (node.first as usize + i, d + 1)));
            } else {
                max = max.max(d);
            }
        }
    }
    max
}

/// The table bin of a view (`light` false) or light direction, as the
/// kernel's `pbsdf_bin`; None exactly at grazing or for NaN.
fn table_bin(rings: &[TableRing; TABLE_RINGS], v: [f32; 3], light: bool) -> Option<usize> {
    let z = v[2].abs();
    if z.is_nan() || z <= 0.0 {
        return None;
    }
    let (x, y) = if light { (-v[0], -v[1]) } else { (v[0], v[1]) };
    let ring = rings.iter().find(|r| z > r.cos_hi).unwrap_or(&rings[8]);
    let mut phi = y.atan2(x);
    if phi < 0.0 {
        phi += 2.0 * std::f32::consts::PI;
    }
    let k = ((phi / (2.0 * std::f32::consts::PI) * ring.n as f32 + 0.5) as u32) % ring.n;
    let side = if v[2] > 0.0 { 0 } else { TABLE_PATCHES };
    Some(side + (ring.first + k) as usize)
}

/// All records in one buffer after the shared prefix, with each record's
/// first word; an error when the whole exceeds `limit` bytes (the device's
/// storage binding limit), never a truncated buffer.
pub fn pack(records: &[&PackedBsdf], limit: u64) -> Result<(Vec<u32>, Vec<u32>), TooLarge> {
    let err = |bytes: u64| TooLarge {
        materials: records.len(),
        bytes,
        limit,
    };
    let parts = records
        .iter()
        .map(|r| r.words())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| err(e.bytes))?;
    let total = PREFIX_WORDS as u64 + parts.iter().map(|p| p.len() as u64).sum::<u64>();
    if total * 4 > limit || total > u32::MAX as u64 {
        return Err(err(total * 4));
    }
    let mut words = prefix_words();
    let mut offsets = Vec::with_capacity(records.len());
    for p in parts {
        // Fits: the total was checked against u32 above.
        offsets.push(words.len() as u32);
        words.extend_from_slice(&p);
    }
    Ok((words, offsets))
}

#[cfg(test)]
mod tests {
    //! The layouts and constants shared with `shaders/bsdf_packed.wgsl` and
    //! `shaders/bsdf_eval.wgsl`, as naga lays them out; no GPU needed.

    use super::*;
    use crate::flat::{self, binding, kind, GpuComponent, GpuParams, GpuQuery, GpuRing};
    use daylight_shaders::layout::{assert_twins, Wgsl};
    use daylight_shaders::rust_layout;
    use std::mem::{offset_of, size_of};

    fn words(bytes: usize) -> u32 {
        assert_eq!(bytes % 4, 0);
        (bytes / 4) as u32
    }

    #[test]
    fn record_words_and_constants_match_the_wgsl() {
        let w = Wgsl::load("bsdf_packed.wgsl");
        assert_eq!(
            w.u32("PBSDF_COMPONENT_WORDS"),
            words(size_of::<GpuComponent>())
        );
        assert_eq!(offset_of!(GpuComponent, kind), 0);
        for (name, at) in [
            ("PBSDF_C_FIRST", offset_of!(GpuComponent, first)),
            ("PBSDF_C_INC_RING", offset_of!(GpuComponent, inc_ring)),
            ("PBSDF_C_INC_NRINGS", offset_of!(GpuComponent, inc_nrings)),
            ("PBSDF_C_OUT_RING", offset_of!(GpuComponent, out_ring)),
            ("PBSDF_C_OUT_NRINGS", offset_of!(GpuComponent, out_nrings)),
            ("PBSDF_C_NINC", offset_of!(GpuComponent, ninc)),
            ("PBSDF_C_LAMBERTIAN", offset_of!(GpuComponent, lambertian)),
            (
                "PBSDF_C_INCIDENT_INTERIOR",
                offset_of!(GpuComponent, incident_interior),
            ),
            ("PBSDF_REC_NODES", offset_of!(GpuRecord, nodes)),
            ("PBSDF_REC_VALUES", offset_of!(GpuRecord, values)),
            ("PBSDF_REC_RINGS", offset_of!(GpuRecord, rings)),
            ("PBSDF_REC_TABLE", offset_of!(GpuRecord, table)),
            ("PBSDF_REC_DEFENSIVE", offset_of!(GpuRecord, defensive)),
            ("PBSDF_REC_SAMPLER", offset_of!(GpuRecord, sampler)),
            ("PBSDF_RING_NPHIS", offset_of!(GpuRing, nphis)),
            ("PBSDF_RING_FIRST", offset_of!(GpuRing, first)),
        ] {
            assert_eq!(w.u32(name), words(at), "{name}");
        }
        assert_eq!(offset_of!(GpuRecord, header), 0);
        assert_eq!(offset_of!(GpuRing, theta_hi), 0);
        assert_eq!(w.u32("PBSDF_RING_WORDS"), words(size_of::<GpuRing>()));
        assert_eq!(w.u32("PBSDF_KIND_NONE"), kind::NONE);
        assert_eq!(w.u32("PBSDF_KIND_TREE3"), kind::TREE3);
        assert_eq!(w.u32("PBSDF_KIND_KLEMS"), kind::KLEMS);
        assert_eq!(w.u32("PBSDF_BRANCH"), flat::BRANCH);
        assert_eq!(w.u32("PBSDF_PATCHES") as usize, TABLE_PATCHES);
        assert_eq!(w.u32("PBSDF_BINS") as usize, TABLE_BINS);
        assert_eq!(PREFIX_WORDS, 4 * TABLE_RINGS);
        // The slice walk's stack holds 3 entries per branch level and one
        // more.
        assert!(3 * MAX_TREE_DEPTH < w.u32("PBSDF_STACK") as usize);
        assert_eq!(w.binding("bsdf_words"), Some((0, binding::WORDS)));
    }

    #[test]
    fn the_evaluation_kernel_matches_the_wgsl() {
        let w = Wgsl::load(flat::SHADER);
        let query = rust_layout!(GpuQuery { inc, out });
        assert_twins(&w.layout("GpuQuery"), &query);
        let params = rust_layout!(GpuParams { count, base, pad });
        assert_twins(&w.layout("GpuParams"), &params);
        assert_eq!(
            w.workgroup_size("eval_main"),
            Some([flat::WORKGROUP_SIZE, 1, 1])
        );
        assert_eq!(w.binding("params"), Some((0, binding::PARAMS)));
        assert_eq!(w.binding("queries"), Some((0, binding::QUERIES)));
        assert_eq!(w.binding("results"), Some((0, binding::RESULTS)));
        assert_eq!(w.binding("bsdf_words"), Some((0, binding::WORDS)));
    }
}
