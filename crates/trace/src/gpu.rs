//! The tracer on the GPU: `shaders/trace_paths.wgsl` (and
//! `shaders/trace_sun.wgsl` for the sun coefficients, both on the layout
//! of `shaders/trace_layout.wgsl`) run through [`daylight_gpu::Kernel`],
//! the twin of [`CpuTracer::trace`](crate::CpuTracer::trace) with the same inputs and the same
//! output [`Matrix`]. The structs and constants shared with the WGSL are
//! this module's `Gpu*` types and bin constants; a CPU-only test compares
//! them with the WGSL through naga's layouter.
//!
//! What runs where:
//! - The host flattens the BVH (`daylight_accel::gpu`), and gives every
//!   original triangle its plane normal, tracer material and receiver bin
//!   ([`GpuShade`]), so a hit needs no search over receivers.
//! - The work is cut into items of [`samples_per_item`] samples of one
//!   sender; one workgroup of 64 lanes traces one item, 64 paths at a
//!   time, each lane one path with its whole state (origin, direction,
//!   throughput, bounces, random stream) in registers. Items are many
//!   (a sender's samples spread over many workgroups, for occupancy) but
//!   long enough that the output row each one reads back (bins x 24
//!   bytes) costs at most about 16 bytes per path, what a per-path record
//!   would cost: 256 paths per item for MF:1, 7808 for MF:6. Senders with
//!   fewer than 64 paths (view pixels at rfluxmtx's `-c 4`) share a
//!   workgroup, each with its own output row.
//!
//! Per-bin accumulation. WGSL has no f32 atomics. Every path ends in at
//! most one bin, so each lane leaves a (bin, weight) record in workgroup
//! memory; after a barrier lane `l` adds, in sample order, the records of
//! the bins congruent to `l` mod 64 into the item's row of the output, with
//! Kahan compensation. One writer per bin and a fixed order: no atomics, no
//! fixed-point rounding, and a run repeats bit for bit on one device. The
//! alternatives were worse here: workgroup-memory accumulators of a whole
//! row do not fit the default 16 KiB for MF:4 and up (2306 bins x 3 x 4
//! bytes), and fixed-point u32 atomics need a scale chosen before the sums
//! are known. The host adds the rows of a sender's items in f64, in item
//! order. A row sums at most 8192 terms: compensated, its f32 error is a
//! few units of 6e-8 relative; even if a driver reassociated the Kahan
//! steps away, 8192 non-negative terms lose at most about 5e-4 relative,
//! far below the Monte Carlo noise of that many paths (about 1%).
//!
//! Chunking: a dispatch holds at most [`PATHS_PER_DISPATCH`] paths (a
//! short dispatch stays under drivers' watchdogs) and an output no larger
//! than the storage-binding budget (128 MiB, lavapipe's and wgpu's default
//! limit). The scene (BVH, shades, materials) is uploaded once per call
//! and stays resident; each dispatch uploads only its items (each carries
//! its sender). A scene whose triangle buffer exceeds the binding
//! limit (about 2.8 million triangles) is refused by the device, as an
//! error.
//!
//! Sky bins: the driver's `asin` and `atan2` only guess the patch; it is
//! decided against boundaries computed in f64 on the host, so directions
//! land in the CPU's patch except within f32 rounding of an edge.
//!
//! Random numbers are the PCG hash keyed by (seed, sender, sample,
//! dimension), not the CPU's 64-bit SplitMix: the GPU agrees with the CPU
//! in distribution, not path for path. f32 throughout.
//!
//! Receivers as the CPU's: the sky, surfaces, windows binned by the Klems
//! patch of the direction back toward the path's origin (the V matrix),
//! and passing surfaces. Senders: sensors, rays, and a window's Klems
//! patches (the D matrix, [`GpuTracer::trace_window`]). The sun
//! coefficients (Cds, [`GpuTracer::sun_coefficients`]) are shadow rays by
//! a second entry point. The D sender's directions use the driver's sin
//! and cos (Vulkan allows an absolute error of about 5e-4), which moves a
//! few paths across a sky patch edge: far below the noise of -c paths per
//! patch.
//!
//! BSDF materials (Klems matrices, tensor trees t3 and t4) scatter paths
//! on the GPU as on the CPU: the same frame, f(light, viewer) evaluated in
//! the physical order, only transmission under the black override, no
//! diffuse bounce used up. The sampling differs (it need only agree in
//! distribution): every scattering BSDF material is packed with a
//! per-view-patch sampling table into one more storage buffer (binding 10;
//! the other bindings leave room for exactly one on a default device),
//! whose layout and pdf `daylight_bsdf::packed` states. Records are built
//! once per scene and material, on first use. Data beyond the binding
//! limit are an error ([`GpuTraceError::BsdfTooLarge`]), not a truncated
//! buffer; a tensor tree deeper than the kernel's walk is
//! [`GpuTraceError::Unsupported`], on which the pipeline traces the unit
//! on the CPU. Still only on the CPU: antimatter (paths carry no clip
//! state here; [`GpuTraceError::Unsupported`] again) and sunlight scattered through BSDF surfaces
//! (`CpuTracer::sun_coefficients_through`, which the pipeline calls
//! itself); the GPU's Cds entry point, like the CPU's
//! `sun_coefficients`, lets BSDF surfaces block the beam.
//!
//! Differences from the CPU kept on purpose: a sensor with a zero normal
//! sends no paths (the CPU's frame of a zero vector is NaN).

use bytemuck::{Pod, Zeroable};
use std::sync::Arc;

use daylight_accel::gpu::{GpuNode, GpuTriangle, TooDeep};
use daylight_bsdf::packed::{self, PackedBsdf, TooLarge};
use daylight_gpu::{Binding, GpuContext, GpuError, Kernel};
use daylight_matrix::Matrix;
use daylight_sky::ReinhartSky;

use crate::material::Material;
use crate::rng::Stratified;
use crate::tracer::{Receivers, Sender, TraceParams, TraceScene};
use crate::window::Window;

/// Paths one workgroup traces when the receivers have `bins` bins: 1.5 x
/// bins rounded up to a multiple of 64, within 256 ..= 8192.
fn paths_per_item(bins: usize) -> u32 {
    let want = (bins.min(1 << 20) as u32 * 3).div_ceil(2);
    want.next_multiple_of(WORKGROUP).clamp(256, 8192)
}

/// Samples of one sender that one workgroup traces, when each sender has
/// `samples` paths and the receivers `bins` bins: `paths_per_item`, or
/// all of them when fewer (and below 64 one workgroup traces several
/// senders). It depends on nothing else, so tracing senders apart or in
/// other chunks gives the same bits.
pub fn samples_per_item(samples: u32, bins: usize) -> u32 {
    paths_per_item(bins).min(samples.max(1))
}

/// Most paths in one dispatch.
pub const PATHS_PER_DISPATCH: u64 = 1 << 20;

/// Lanes per workgroup (the `@workgroup_size` of `trace_paths` and
/// `sun_coefficients`).
const WORKGROUP: u32 = 64;

/// The path kernel's file under `shaders/` (entry point `trace_paths`).
const PATHS_SHADER: &str = "trace_paths.wgsl";
/// The sun coefficients' file under `shaders/` (entry point
/// `sun_coefficients`).
const SUN_SHADER: &str = "trace_sun.wgsl";

/// Largest output of one dispatch, in bytes: wgpu's default (and
/// lavapipe's) storage binding limit.
const DEFAULT_BUDGET: u64 = 128 << 20;

/// Most workgroups along one dispatch dimension (wgpu's default limit).
const MAX_GROUPS: u64 = 65535;

/// A bin value meaning "no receiver" (`NO_BIN` in
/// `shaders/trace_layout.wgsl`).
const NO_BIN: u32 = u32::MAX;
/// A shade bin: the triangle is passed straight through (`PASS` in
/// `shaders/trace_layout.wgsl`).
const PASS: u32 = u32::MAX - 1;
/// A shade bin flag: a window receiver, index in the low bits (`WINDOW`
/// in `shaders/trace_layout.wgsl`).
const WINDOW: u32 = 1 << 31;

/// Uniform parameters, the twin of `Params` in `shaders/trace_layout.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
struct GpuParams {
    /// Low half of the seed (bytes 0..4).
    seed_lo: u32,
    /// High half of the seed (bytes 4..8).
    seed_hi: u32,
    /// Paths per sender in the whole run (bytes 8..12).
    samples: u32,
    /// Matrix columns (bytes 12..16).
    bins: u32,
    /// Diffuse events per path (bytes 16..20).
    bounces: u32,
    /// Reinhart MF:n of the sky receiver, 0 for none (bytes 20..24).
    sky_n: u32,
    /// 1 for the all-black override (bytes 24..28).
    black: u32,
    /// Russian roulette threshold (bytes 28..32).
    weight_limit: f32,
    /// Sensor stratification columns (bytes 32..36).
    nu: u32,
    /// Sensor stratification rows (bytes 36..40).
    nv: u32,
    /// Workgroups in the dispatch (bytes 40..44).
    items: u32,
    /// 0 for an empty scene (bytes 44..48).
    geometry: u32,
    /// Output rows per work item, one per sender it covers (bytes 48..52).
    rows: u32,
    /// First entry of the Klems tables in `sky` (bytes 52..56).
    klems_base: u32,
    /// First entry of the sending window's table in `sky` (bytes 56..60).
    window_base: u32,
    /// Padding to 64 bytes (bytes 60..64).
    pad: u32,
}

/// What a hit on one original triangle needs, the twin of `Shade` in
/// `shaders/trace_layout.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuShade {
    /// Unit plane normal, zero for a degenerate triangle (bytes 0..12).
    pub normal: [f32; 3],
    /// Index into the material table (bytes 12..16).
    pub material: u32,
    /// Receiver bin, `u32::MAX` for none (bytes 16..20).
    pub bin: u32,
    /// The largest magnitude of each coordinate of the triangle's
    /// vertices, which ray offsets from it are relative to
    /// (`TraceScene::hit_magnitude`; bytes 20..32).
    pub extent: [f32; 3],
}

/// A tracer material, the twin of `Material` in
/// `shaders/trace_layout.wgsl` (its comment lists the kinds).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuMaterial {
    /// Ward/trans diffuse, glass tn, mirror colour, BSDF up vector (bytes
    /// 0..12).
    pub c0: [f32; 3],
    /// 0 invisible, 1 emitter, 2 black, 3 ward, 4 trans, 5 glass, 6
    /// mirror, 7 BSDF (bytes 12..16).
    pub kind: u32,
    /// Ward specular, trans diffuse transmission (bytes 16..28).
    pub c1: [f32; 3],
    /// Ward roughness, trans specular, glass index (bytes 28..32).
    pub p0: f32,
    /// Trans specular transmission (bytes 32..44).
    pub c2: [f32; 3],
    /// BSDF: the first word of its record in the packed BSDF buffer; else
    /// unused (bytes 44..48).
    pub data: u32,
}

/// An entry of the work buffer, the twin of `Item` in
/// `shaders/trace_layout.wgsl`: the first `items`
/// entries are work items (one per workgroup), the rest the dispatch's
/// senders.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
struct GpuItem {
    /// Sender: origin (bytes 0..12).
    origin: [f32; 3],
    /// Sender: 0 sensor, 1 ray (bytes 12..16).
    kind: u32,
    /// Sender: normal or direction (bytes 16..28).
    dir: [f32; 3],
    /// Sender: global index, the random key. Work item: the entry of its
    /// first sender (bytes 28..32).
    sender: u32,
    /// Work item: first path, counted over its senders' samples in order
    /// (bytes 32..36).
    first: u32,
    /// Work item: paths (bytes 36..40).
    count: u32,
    /// Work item: senders it covers (bytes 40..44).
    senders: u32,
    /// Padding (bytes 44..48).
    pad: u32,
}

const _: () = assert!(std::mem::size_of::<GpuParams>() == 64);
const _: () = assert!(std::mem::size_of::<GpuShade>() == 32);
const _: () = assert!(std::mem::size_of::<GpuMaterial>() == 48);
const _: () = assert!(std::mem::size_of::<GpuItem>() == 48);

/// Why a GPU trace failed.
#[derive(Debug, thiserror::Error)]
pub enum GpuTraceError {
    /// The device or kernel failed.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// The BVH is deeper than the shader's traversal stack.
    #[error(transparent)]
    TooDeep(#[from] TooDeep),
    /// Something the kernel does not trace (the CPU does): a tensor tree
    /// deeper than its walk holds (`daylight_bsdf::packed::MAX_TREE_DEPTH`
    /// branch levels; measured data stay far below).
    #[error("not supported by the GPU tracer yet: {0}")]
    Unsupported(String),
    /// The scene's BSDF data do not fit one GPU buffer.
    #[error(transparent)]
    BsdfTooLarge(#[from] TooLarge),
    /// One output row does not fit the buffer budget.
    #[error("{bins} bins per row do not fit a {budget} byte GPU buffer")]
    TooManyBins {
        /// Bins requested.
        bins: usize,
        /// The buffer budget in bytes.
        budget: u64,
    },
}

/// What a GPU trace did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraceStats {
    /// Paths traced (senders x samples).
    pub paths: u64,
    /// Rays cast (BVH traversals), counted by the kernel.
    pub rays: u64,
    /// Dispatches submitted.
    pub dispatches: u64,
}

/// The compiled tracing kernels on one device, reusable across calls.
pub struct GpuTracer {
    kernel: Kernel,
    sun_kernel: Kernel,
    adapter: String,
    budget: u64,
    paths_per_dispatch: u64,
}

impl GpuTracer {
    /// Compiles the kernel on `ctx`'s device.
    pub fn new(ctx: &GpuContext) -> Result<GpuTracer, GpuTraceError> {
        let kernel = Kernel::load(ctx, PATHS_SHADER, "trace_paths")?;
        let sun_kernel = Kernel::load(ctx, SUN_SHADER, "sun_coefficients")?;
        Ok(GpuTracer {
            kernel,
            sun_kernel,
            adapter: ctx.adapter_name(),
            budget: DEFAULT_BUDGET,
            paths_per_dispatch: PATHS_PER_DISPATCH,
        })
    }

    /// The same tracer with smaller dispatches: outputs of at most `bytes`
    /// and at most `paths` paths (tests use this to exercise chunking;
    /// results do not depend on it).
    pub fn with_limits(mut self, bytes: u64, paths: u64) -> GpuTracer {
        self.budget = bytes.min(DEFAULT_BUDGET);
        self.paths_per_dispatch = paths.max(1);
        self
    }

    /// The adapter the kernel runs on.
    pub fn adapter_name(&self) -> &str {
        &self.adapter
    }

    /// As [`CpuTracer::trace_from`](crate::CpuTracer::trace_from), on the GPU.
    pub fn trace_from(
        &self,
        scene: &TraceScene,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError> {
        Ok(self
            .trace_counted(scene, first, senders, receivers, params)?
            .0)
    }

    /// As [`GpuTracer::trace_from`], with the kernel's counts of what it did.
    pub fn trace_counted(
        &self,
        scene: &TraceScene,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<(Matrix, TraceStats), GpuTraceError> {
        let n = params.samples.max(1);
        let entries: Vec<(GpuItem, f64)> = senders
            .iter()
            .enumerate()
            .map(|(s, x)| {
                // Paths carry unit start weight: the estimator's scale.
                let (origin, dir, kind, scale) = match *x {
                    Sender::Sensor { origin, normal } => {
                        (origin, normal, 0, std::f64::consts::PI / n as f64)
                    }
                    Sender::Ray { origin, dir } => (origin, dir, 1, 1.0 / n as f64),
                };
                let e = GpuItem {
                    origin: f3(&scene.local(origin).to_array()),
                    kind,
                    dir: f3(&dir),
                    sender: (first + s) as u32,
                    ..GpuItem::default()
                };
                (e, scale)
            })
            .collect();
        self.run_paths(scene, &entries, receivers, params, &[])
    }

    /// As [`CpuTracer::trace_window`](crate::CpuTracer::trace_window) (the D matrix of `window`), on the
    /// GPU: one row per Klems patch, paths from points spread over the
    /// window in directions stratified within the patch, the window's own
    /// surfaces passed through. The random numbers are keyed by the patch.
    pub fn trace_window(
        &self,
        scene: &TraceScene,
        window: &Window,
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError> {
        use daylight_accel::klems;
        let rec = receivers.clone().passing(window.primitives());
        let n = params.samples.max(1);
        let entries: Vec<(GpuItem, f64)> = (0..klems::FULL_BASIS_PATCHES)
            .map(|pi| {
                let p = klems::patch(pi);
                let width = 2.0 * std::f64::consts::PI / p.n as f64;
                let phi0 = if p.n == 1 {
                    0.0
                } else {
                    width * (p.k as f64 - 0.5)
                };
                let e = GpuItem {
                    origin: [
                        p.theta_lo.cos().powi(2) as f32,
                        p.theta_hi.cos().powi(2) as f32,
                        phi0 as f32,
                    ],
                    kind: 2,
                    dir: [width as f32, 0.0, 0.0],
                    sender: pi as u32,
                    ..GpuItem::default()
                };
                (e, 1.0 / n as f64)
            })
            .collect();
        // The window's frame rows, its triangle count, then each triangle's
        // vertices (the first with its cumulative area fraction in w).
        let f = window.frame();
        let mut table: Vec<[f32; 4]> = f
            .iter()
            .map(|r| [r[0] as f32, r[1] as f32, r[2] as f32, 0.0])
            .collect();
        let (tris, cdf) = window.sampling();
        table.push([f32::from_bits(tris.len() as u32), 0.0, 0.0, 0.0]);
        for (t, &c) in tris.iter().zip(cdf) {
            for (i, v) in t.iter().enumerate() {
                let w = if i == 0 { c as f32 } else { 0.0 };
                let v = scene.local(v.to_array());
                table.push([v.x as f32, v.y as f32, v.z as f32, w]);
            }
        }
        Ok(self.run_paths(scene, &entries, &rec, params, &table)?.0)
    }

    /// Traces every (sender entry, scale): the entries' `sender` fields are
    /// their random keys; `window` is the sending window's table, if any.
    fn run_paths(
        &self,
        scene: &TraceScene,
        senders: &[(GpuItem, f64)],
        receivers: &Receivers,
        params: &TraceParams,
        window: &[[f32; 4]],
    ) -> Result<(Matrix, TraceStats), GpuTraceError> {
        let bins = receivers.bins();
        let mut out = Matrix::zeros(senders.len(), bins, 3);
        let mut stats = TraceStats::default();
        if bins == 0 || senders.is_empty() {
            return Ok((out, stats));
        }
        // Sums and compensations of one sender, and the item's ray count.
        if (bins * 3 * 4 * 2 + 4) as u64 > self.budget {
            return Err(GpuTraceError::TooManyBins {
                bins,
                budget: self.budget,
            });
        }
        let mut flat = scene.accel.flatten()?;
        if bins >= WINDOW as usize {
            return Err(GpuTraceError::TooManyBins {
                bins,
                budget: self.budget,
            });
        }
        no_antimatter(scene)?;
        let mut shades = shades(scene, receivers);
        // Bindings cannot be empty: an empty scene gets one element the
        // shader never reads (`geometry` tells it so).
        let geometry = !flat.nodes.is_empty() as u32;
        if geometry == 0 {
            flat.nodes.push(GpuNode::default());
            flat.triangles.push(GpuTriangle::default());
            shades.push(GpuShade::default());
        }
        let mut materials: Vec<GpuMaterial> = scene.materials.iter().map(gpu_material).collect();
        let bsdf_words = bsdf_buffer(scene, &shades, &mut materials)?;
        // The scene goes to the device once for all dispatches of the call.
        let k = &self.kernel;
        let bsdfs = k.upload("trace bsdfs", bytemuck::cast_slice(&bsdf_words));
        let nodes = k.upload("trace nodes", bytemuck::cast_slice(&flat.nodes));
        let triangles = k.upload("trace triangles", bytemuck::cast_slice(&flat.triangles));
        let shades = k.upload("trace shades", bytemuck::cast_slice(&shades));
        let materials = k.upload("trace materials", bytemuck::cast_slice(&materials));
        let sky_n = receivers.sky_layout().map_or(0, |s| s.subdivision() as u32);
        // One table buffer: the sky's, then the Klems and window tables.
        let mut tables = receivers.sky_layout().map_or(vec![[0.0; 4]], sky_table);
        let klems_base = tables.len() as u32;
        tables.extend(window_table(receivers));
        let window_base = tables.len() as u32;
        tables.extend_from_slice(window);
        let sky = k.upload("trace tables", bytemuck::cast_slice(&tables));
        let n = params.samples.max(1);
        let Stratified { nu, nv } = Stratified::new(n);
        // Work items: `per_item` samples of one sender; when a sender has
        // fewer than 64 (a view with a few paths per pixel), `rows` whole
        // senders, each with its own output row, so that the 64 lanes are
        // busy. Each sender's row is read back in any case: packing more
        // would not read back less.
        let per_item = samples_per_item(n, bins);
        let sender_bytes = (bins * 3 * 4 * 2) as u64;
        let rows = ((WORKGROUP / n) as u64)
            .min(self.budget.saturating_sub(4) / sender_bytes)
            .max(1) as usize;
        // (first sender, first path, paths, senders) of every item.
        let work: Vec<(usize, u32, u32, usize)> = if rows == 1 {
            let slices = n.div_ceil(per_item);
            (0..senders.len())
                .flat_map(|s| {
                    (0..slices).map(move |i| (s, i * per_item, per_item.min(n - i * per_item), 1))
                })
                .collect()
        } else {
            (0..senders.len())
                .step_by(rows)
                .map(|s| {
                    let m = rows.min(senders.len() - s);
                    (s, 0, m as u32 * n, m)
                })
                .collect()
        };
        let item_bytes = rows as u64 * sender_bytes + 4;
        let max_items = (self.budget / item_bytes)
            .min(MAX_GROUPS)
            .min((self.paths_per_dispatch / (rows as u64 * per_item as u64)).max(1))
            .max(1) as usize;
        let mut acc = vec![0f64; senders.len() * bins * 3];
        let mut i0 = 0;
        while i0 < work.len() {
            let i1 = (i0 + max_items).min(work.len());
            let chunk = &work[i0..i1];
            let s_lo = chunk[0].0;
            let s_hi = chunk[chunk.len() - 1].0 + chunk[chunk.len() - 1].3;
            let mut entries: Vec<GpuItem> = chunk
                .iter()
                .map(|&(s, k0, count, m)| GpuItem {
                    sender: (chunk.len() + s - s_lo) as u32,
                    first: k0,
                    count,
                    senders: m as u32,
                    ..GpuItem::default()
                })
                .collect();
            entries.extend(senders[s_lo..s_hi].iter().map(|(e, _)| *e));
            let p = GpuParams {
                seed_lo: params.seed as u32,
                seed_hi: (params.seed >> 32) as u32,
                samples: n,
                bins: bins as u32,
                bounces: params.bounces,
                sky_n,
                black: params.black as u32,
                weight_limit: params.weight_limit as f32,
                nu,
                nv,
                items: chunk.len() as u32,
                geometry,
                rows: rows as u32,
                klems_base,
                window_base,
                pad: 0,
            };
            let half = chunk.len() * rows * bins * 3;
            let bytes = self.kernel.run(
                &[
                    Binding::Resident(&nodes),
                    Binding::Resident(&triangles),
                    Binding::Unused,
                    Binding::Unused,
                    Binding::Uniform(bytemuck::bytes_of(&p)),
                    Binding::Resident(&shades),
                    Binding::Resident(&materials),
                    Binding::Input(bytemuck::cast_slice(&entries)),
                    Binding::Resident(&sky),
                    Binding::Output(((2 * half + chunk.len()) * 4) as u64),
                    Binding::Resident(&bsdfs),
                ],
                [chunk.len() as u32, 1, 1],
            )?;
            // The readback is bytes of no particular alignment: copy out.
            let sums: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
            let (sum, rest) = sums.split_at(half);
            let (comp, rays) = rest.split_at(half);
            stats.dispatches += 1;
            stats.rays += rays.iter().map(|r| r.to_bits() as u64).sum::<u64>();
            stats.paths += chunk.iter().map(|w| w.2 as u64).sum::<u64>();
            let w = bins * 3;
            for (j, &(s0, _, _, m)) in chunk.iter().enumerate() {
                for r in 0..m {
                    let s = s0 + r;
                    let row = (j * rows + r) * w..(j * rows + r + 1) * w;
                    let dst = &mut acc[s * w..(s + 1) * w];
                    for ((d, &v), &c) in dst.iter_mut().zip(&sum[row.clone()]).zip(&comp[row]) {
                        *d += v as f64 - c as f64;
                    }
                }
            }
            i0 = i1;
        }
        for (r, &(_, scale)) in senders.iter().enumerate() {
            for (d, &v) in out
                .row_mut(r)
                .iter_mut()
                .zip(&acc[r * bins * 3..(r + 1) * bins * 3])
            {
                *d = (v * scale) as f32;
            }
        }
        Ok((out, stats))
    }
}

impl GpuTracer {
    /// As [`CpuTracer::sun_coefficients`](crate::CpuTracer::sun_coefficients), on the GPU: one invocation per
    /// (sender, sun) pair, each writing its own element. Deterministic; it
    /// differs from the CPU by f32 rounding, and where a shadow ray grazes
    /// a triangle edge.
    pub fn sun_coefficients(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
    ) -> Result<Matrix, GpuTraceError> {
        let mut out = Matrix::zeros(senders.len(), suns.len(), 3);
        if senders.is_empty() || suns.is_empty() {
            return Ok(out);
        }
        no_antimatter(scene)?;
        let row_bytes = (suns.len() * 3 * 4) as u64;
        if row_bytes > self.budget {
            return Err(GpuTraceError::TooManyBins {
                bins: suns.len(),
                budget: self.budget,
            });
        }
        let mut flat = scene.accel.flatten()?;
        let mut shades: Vec<GpuShade> = (0..scene.normals.len())
            .map(|i| GpuShade {
                normal: scene.normals[i].as_vec3().to_array(),
                material: scene.tri_material[i],
                bin: NO_BIN,
                extent: scene.tri_extent[i].as_vec3().to_array(),
            })
            .collect();
        let geometry = !flat.nodes.is_empty() as u32;
        if geometry == 0 {
            flat.nodes.push(GpuNode::default());
            flat.triangles.push(GpuTriangle::default());
            shades.push(GpuShade::default());
        }
        let materials: Vec<GpuMaterial> = scene.materials.iter().map(gpu_material).collect();
        let k = &self.sun_kernel;
        let nodes = k.upload("sun nodes", bytemuck::cast_slice(&flat.nodes));
        let triangles = k.upload("sun triangles", bytemuck::cast_slice(&flat.triangles));
        let shades = k.upload("sun shades", bytemuck::cast_slice(&shades));
        let materials = k.upload("sun materials", bytemuck::cast_slice(&materials));
        let omega = crate::sun::sun_solid_angle(crate::sun::SUN_DIAMETER_DEG) as f32;
        let table: Vec<[f32; 4]> = suns
            .iter()
            .map(|&s| {
                let d = glam::DVec3::from(s).normalize_or_zero().as_vec3();
                [d.x, d.y, d.z, omega]
            })
            .collect();
        let suns_buf = k.upload("sun directions", bytemuck::cast_slice(&table));
        // Senders per dispatch: the output within budget, the invocations
        // within the dispatch grid.
        let per = ((self.budget / row_bytes) as usize)
            .min((MAX_GROUPS as usize * MAX_GROUPS as usize * WORKGROUP as usize) / suns.len())
            .min(((self.paths_per_dispatch * 4) as usize / suns.len()).max(1))
            .max(1);
        for (c, chunk) in senders.chunks(per).enumerate() {
            let entries: Vec<GpuItem> = chunk
                .iter()
                .map(|s| {
                    let (origin, dir, kind) = match *s {
                        Sender::Sensor { origin, normal } => (origin, normal, 0),
                        Sender::Ray { origin, dir } => (origin, dir, 1),
                    };
                    GpuItem {
                        origin: f3(&scene.local(origin).to_array()),
                        kind,
                        dir: f3(&dir),
                        ..GpuItem::default()
                    }
                })
                .collect();
            let p = GpuParams {
                bins: suns.len() as u32,
                items: chunk.len() as u32,
                geometry,
                ..GpuParams::default()
            };
            let pairs = (chunk.len() * suns.len()) as u32;
            let groups = pairs.div_ceil(WORKGROUP);
            let gx = groups.min(MAX_GROUPS as u32);
            let bytes = k.run(
                &[
                    Binding::Resident(&nodes),
                    Binding::Resident(&triangles),
                    Binding::Unused,
                    Binding::Unused,
                    Binding::Uniform(bytemuck::bytes_of(&p)),
                    Binding::Resident(&shades),
                    Binding::Resident(&materials),
                    Binding::Input(bytemuck::cast_slice(&entries)),
                    Binding::Resident(&suns_buf),
                    Binding::Output(pairs as u64 * 12),
                ],
                [gx, groups.div_ceil(gx), 1],
            )?;
            let vals: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
            let w = suns.len() * 3;
            for (r, row) in vals.chunks_exact(w).enumerate() {
                out.row_mut(c * per + r).copy_from_slice(row);
            }
        }
        Ok(out)
    }
}

/// The normal, material and receiver of every original triangle, in the
/// CPU's order of precedence: passing, window, receiver surface.
fn shades(scene: &TraceScene, rec: &Receivers) -> Vec<GpuShade> {
    let windows = rec.window_list();
    (0..scene.normals.len())
        .map(|i| {
            let prim = scene.tri_primitive[i];
            let bin = if rec.is_passing(prim) {
                PASS
            } else if let Some(w) = windows.iter().position(|(w, _)| w.contains(prim)) {
                WINDOW | w as u32
            } else if let Some(b) = rec.bin_of_surface(scene.tri_scene_material[i]) {
                b as u32
            } else {
                NO_BIN
            };
            GpuShade {
                normal: scene.normals[i].as_vec3().to_array(),
                material: scene.tri_material[i],
                bin,
                extent: scene.tri_extent[i].as_vec3().to_array(),
            }
        })
        .collect()
}

/// Refuses scenes with antimatter: the kernel's paths carry no clip state
/// yet, so the CPU traces them.
fn no_antimatter(scene: &TraceScene) -> Result<(), GpuTraceError> {
    if scene
        .materials
        .iter()
        .any(|m| matches!(m, Material::Antimatter { .. }))
    {
        return Err(GpuTraceError::Unsupported(
            "antimatter (paths that cut through surfaces)".into(),
        ));
    }
    Ok(())
}

/// The packed BSDF buffer (`daylight_bsdf::packed`) of the BSDF materials
/// that some triangle scatters paths with (not those only met as
/// receivers or passed through: their tables would cost time for
/// nothing), each record's offset written into its material. Without any
/// the buffer is the shared prefix alone (bindings cannot be empty).
fn bsdf_buffer(
    scene: &TraceScene,
    shades: &[GpuShade],
    materials: &mut [GpuMaterial],
) -> Result<Vec<u32>, GpuTraceError> {
    let mut used = vec![false; scene.materials.len()];
    for s in shades.iter().filter(|s| s.bin == NO_BIN) {
        used[s.material as usize] = true;
    }
    let mut which = Vec::new();
    let mut records: Vec<Arc<PackedBsdf>> = Vec::new();
    for (i, m) in scene.materials.iter().enumerate() {
        if let (Material::Bsdf { bsdf, file, .. }, true) = (m, used[i]) {
            let r = scene.packed[i].get_or_init(|| PackedBsdf::new(bsdf).map(Arc::new));
            // Beyond the kernel's tree walk: the CPU traces it.
            let r = r
                .as_ref()
                .map_err(|e| GpuTraceError::Unsupported(format!("{e} ({})", file.display())))?;
            which.push(i);
            records.push(r.clone());
        }
    }
    let refs: Vec<&PackedBsdf> = records.iter().map(|r| r.as_ref()).collect();
    let (words, offsets) = packed::pack(&refs, DEFAULT_BUDGET)?;
    for (i, off) in which.into_iter().zip(offsets) {
        materials[i].data = off;
    }
    Ok(words)
}

/// The shader's Klems and window tables (trace_receivers.wgsl states the
/// layout): ring cosines with first patch and count, each patch's lower
/// phi boundary as (cos, sin), then each window's frame rows and first bin.
fn window_table(rec: &Receivers) -> Vec<[f32; 4]> {
    use daylight_accel::klems::{PATCHES_PER_RING, THETA_BOUNDS};
    let mut t = Vec::new();
    let mut first = 0;
    for (r, &n) in PATCHES_PER_RING.iter().enumerate() {
        t.push([
            THETA_BOUNDS[r + 1].to_radians().cos() as f32,
            f32::from_bits(first as u32),
            f32::from_bits(n as u32),
            0.0,
        ]);
        first += n;
    }
    for &n in &PATCHES_PER_RING {
        for k in 0..n {
            let lo = 2.0 * std::f64::consts::PI * (k as f64 - 0.5) / n as f64;
            t.push([lo.cos() as f32, lo.sin() as f32, 0.0, 0.0]);
        }
    }
    for (w, bin) in rec.window_list() {
        let f = w.frame();
        for row in f {
            t.push([row[0] as f32, row[1] as f32, row[2] as f32, 0.0]);
        }
        t.push([f32::from_bits(*bin as u32), 0.0, 0.0, 0.0]);
    }
    t
}

fn f3(v: &[f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// The shader's form of a material.
pub fn gpu_material(m: &Material) -> GpuMaterial {
    let z = GpuMaterial::default();
    match m {
        Material::Invisible => GpuMaterial { kind: 0, ..z },
        Material::Emitter => GpuMaterial { kind: 1, ..z },
        Material::Black => GpuMaterial { kind: 2, ..z },
        Material::Ward {
            diffuse,
            specular,
            roughness,
        } => GpuMaterial {
            kind: 3,
            c0: f3(diffuse),
            c1: f3(specular),
            p0: *roughness as f32,
            ..z
        },
        Material::Trans {
            diffuse,
            specular,
            diffuse_trans,
            specular_trans,
        } => GpuMaterial {
            kind: 4,
            c0: f3(diffuse),
            c1: f3(diffuse_trans),
            c2: f3(specular_trans),
            p0: *specular as f32,
            ..z
        },
        Material::Glass { tn, index } => GpuMaterial {
            kind: 5,
            c0: f3(tn),
            p0: *index as f32,
            ..z
        },
        Material::Mirror { color } => GpuMaterial {
            kind: 6,
            c0: f3(color),
            ..z
        },
        // Its record offset (`data`) is filled in by `bsdf_buffer`. The
        // sun kernel reads kind 7 as blocking, as the CPU's Cds does.
        Material::Bsdf { up, .. } => GpuMaterial {
            kind: 7,
            c0: f3(up),
            ..z
        },
        // Never reached: scenes with antimatter are refused (`no_antimatter`).
        Material::Antimatter { .. } => GpuMaterial { kind: 0, ..z },
    }
}

/// The shader's Reinhart tables (trace_receivers.wgsl states the layout):
/// band lower-altitude sines with first patch and count, then each patch's
/// lower azimuth boundary as (sin, cos), all from f64.
fn sky_table(sky: &ReinhartSky) -> Vec<[f32; 4]> {
    let bands = sky.band_count();
    let alpha = sky.band_height();
    let mut t: Vec<[f32; 4]> = (0..bands)
        .map(|b| {
            let r = sky.band(b);
            [
                (alpha * b as f64).sin() as f32,
                f32::from_bits(r.start as u32),
                f32::from_bits(r.len() as u32),
                0.0,
            ]
        })
        .collect();
    t.resize(bands + sky.len(), [0.0; 4]);
    for b in 0..bands - 1 {
        let r = sky.band(b);
        let count = r.len() as f64;
        for (j, p) in r.enumerate() {
            let lo = 2.0 * std::f64::consts::PI * (j as f64 - 0.5) / count;
            t[bands + p] = [lo.sin() as f32, lo.cos() as f32, 0.0, 0.0];
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_material_has_its_kind() {
        let kinds: Vec<u32> = [
            Material::Invisible,
            Material::Emitter,
            Material::Black,
            Material::Ward {
                diffuse: [0.5; 3],
                specular: [0.0; 3],
                roughness: 0.0,
            },
            Material::Trans {
                diffuse: [0.1; 3],
                specular: 0.0,
                diffuse_trans: [0.2; 3],
                specular_trans: [0.3; 3],
            },
            Material::Glass {
                tn: [0.96; 3],
                index: 1.52,
            },
            Material::Mirror { color: [0.9; 3] },
        ]
        .iter()
        .map(|m| gpu_material(m).kind)
        .collect();
        assert_eq!(kinds, [0, 1, 2, 3, 4, 5, 6]);
        // BSDF materials (kind 7) are covered by tests/gpu.rs: building
        // one needs a loaded file.
    }

    /// The structs and constants this module shares with
    /// `shaders/trace_layout.wgsl`, as naga lays them out, in both modules
    /// that include it; no GPU needed.
    #[test]
    fn layouts_and_constants_match_the_wgsl() {
        use daylight_shaders::layout::{assert_twins, Wgsl};
        use daylight_shaders::rust_layout;
        let params = rust_layout!(GpuParams {
            seed_lo,
            seed_hi,
            samples,
            bins,
            bounces,
            sky_n,
            black,
            weight_limit,
            nu,
            nv,
            items,
            geometry,
            rows,
            klems_base,
            window_base,
            pad,
        });
        let shade = rust_layout!(GpuShade {
            normal,
            material,
            bin,
            extent
        });
        let material = rust_layout!(GpuMaterial {
            c0,
            kind,
            c1,
            p0,
            c2,
            data
        });
        let item = rust_layout!(GpuItem {
            origin,
            kind,
            dir,
            sender,
            first,
            count,
            senders,
            pad,
        });
        for (file, entry) in [
            (PATHS_SHADER, "trace_paths"),
            (SUN_SHADER, "sun_coefficients"),
        ] {
            let w = Wgsl::load(file);
            assert_twins(&w.layout("Params"), &params);
            assert_twins(&w.layout("Shade"), &shade);
            assert_twins(&w.layout("Material"), &material);
            assert_twins(&w.layout("Item"), &item);
            assert_eq!(w.u32("NO_BIN"), NO_BIN);
            assert_eq!(w.u32("PASS"), PASS);
            assert_eq!(w.u32("WINDOW"), WINDOW);
            assert_eq!(w.u32("MAX_DEPTH"), crate::tracer::MAX_DEPTH);
            assert_eq!(w.f32("OFFSET_RELATIVE"), crate::tracer::OFFSET_RELATIVE);
            assert_eq!(
                w.u32("KLEMS_RINGS") as usize,
                daylight_bsdf::klems::FULL_RINGS
            );
            assert_eq!(
                w.u32("KLEMS_PATCHES") as usize,
                daylight_bsdf::klems::FULL_PATCHES
            );
            assert_eq!(w.workgroup_size(entry), Some([WORKGROUP, 1, 1]));
            // The binding numbers `run_paths` and `sun_coefficients` pass.
            for (var, binding) in [
                ("nodes", 0),
                ("triangles", 1),
                ("params", 4),
                ("shades", 5),
                ("materials", 6),
                ("items", 7),
                ("sky", 8),
                ("sums", 9),
            ] {
                assert_eq!(w.binding(var), Some((0, binding)), "{file} {var}");
            }
        }
        // The packed BSDFs' binding, after the tracer's ten.
        let w = Wgsl::load(PATHS_SHADER);
        assert_eq!(
            w.binding("bsdf_words"),
            Some((0, daylight_bsdf::flat::binding::WORDS))
        );
    }
}
