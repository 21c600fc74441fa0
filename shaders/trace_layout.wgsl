// trace_layout.wgsl: what the tracer's kernels (trace_paths.wgsl, the path
// kernel, and trace_sun.wgsl, the sun coefficients) share with the host:
// the structs it uploads, their bindings and the constants both sides
// use. The Rust twins are in daylight-trace's gpu module
// (crates/trace/src/gpu.rs): Params is GpuParams, Shade GpuShade,
// Material GpuMaterial and Item GpuItem, each `#[repr(C)]` with the same
// size and member offsets; NO_BIN, PASS and WINDOW are gpu.rs's,
// MAX_DEPTH and OFFSET_RELATIVE tracer.rs's, KLEMS_RINGS and KLEMS_PATCHES the
// Klems full basis (daylight_bsdf::klems). A CPU test (gpu.rs,
// `layouts_and_constants_match_the_wgsl`) compares them all through
// naga's layouter.
//
// The kernels are appended to bvh_traverse.wgsl (WGSL has no includes;
// daylight_shaders::load resolves the `// requires:` headers): they call
// the traversal's `trace` function with its `nodes` and `triangles`
// bindings 0 and 1. Bindings 2 and 3 (the traversal kernel's rays and
// hits) are not used by the tracer's entry points.
//
// Bindings (group 0):
//   4  params     Params           uniform
//   5  shades     array<Shade>     storage, read   one per original triangle
//   6  materials  array<Material>  storage, read   tracer materials
//   7  items      array<Item>      storage, read   one per workgroup
//   8  sky        array<vec4<f32>> storage, read   Reinhart, Klems and
//                                                  window tables
//                                                  (trace_receivers.wgsl)
//   9  sums       array<f32>       storage, read_write
//  10  bsdf_words array<u32>       storage, read   BSDF materials (declared
//                                                  in bsdf_packed.wgsl;
//                                                  trace_paths only)

// 64 bytes; Rust twin GpuParams.
struct Params {
    seed_lo: u32,       // bytes 0..4    low half of the 64-bit seed
    seed_hi: u32,       // bytes 4..8    high half
    samples: u32,       // bytes 8..12   paths per sender in the whole run
    bins: u32,          // bytes 12..16  matrix columns
    bounces: u32,       // bytes 16..20  diffuse events per path (-ab)
    sky_n: u32,         // bytes 20..24  Reinhart MF:n; 0: no sky receiver
    black: u32,         // bytes 24..28  1: the all-black override
    weight_limit: f32,  // bytes 28..32  Russian roulette below it (-lw)
    nu: u32,            // bytes 32..36  sensor stratification columns
    nv: u32,            // bytes 36..40  and rows
    items: u32,         // bytes 40..44  workgroups (rows of `sums`)
    geometry: u32,      // bytes 44..48  0: an empty scene (bindings 0, 1
                        //               and 5 then hold one unused element,
                        //               as bindings cannot be empty)
    rows: u32,          // bytes 48..52  output rows per work item
    klems_base: u32,    // bytes 52..56  first Klems entry in `sky`
    window_base: u32,   // bytes 56..60  first sending-window entry in `sky`
    pad0: u32,          // bytes 60..64  padding
}

// 32 bytes: what a hit on original triangle i needs; Rust twin GpuShade.
struct Shade {
    normal: vec3<f32>,  // bytes 0..12   unit plane normal (zero if degenerate)
    material: u32,      // bytes 12..16  index into `materials`
    bin: u32,           // bytes 16..20  receiver bin; NO_BIN none; PASS
                        //               passed through; WINDOW | w window w
    extent: array<f32, 3>, // bytes 20..32  largest magnitude of each vertex
                        //               coordinate (hit_magnitude)
}

// 48 bytes; Rust twin GpuMaterial (gpu_material writes it). kind: 0 invisible, 1 emitter, 2 black, 3 ward, 4 trans,
// 5 glass, 6 mirror, 7 BSDF. Ward: c0 diffuse, c1 specular, p0 roughness.
// Trans: c0 diffuse, c1 diffuse transmission, c2 specular transmission, p0
// specular. Glass: c0 tn, p0 index. Mirror: c0 colour. BSDF: c0 the up
// vector, data the first word of its record in bsdf_words.
struct Material {
    c0: vec3<f32>,      // bytes 0..12
    kind: u32,          // bytes 12..16
    c1: vec3<f32>,      // bytes 16..28
    p0: f32,            // bytes 28..32
    c2: vec3<f32>,      // bytes 32..44
    data: u32,          // bytes 44..48  BSDF: record offset; else unused
}

// 48 bytes; Rust twin GpuItem. items[0 .. params.items] are work items, one per workgroup;
// the entries after them are the dispatch's senders. A work item traces
// paths first .. first + count of its senders' samples taken in order
// (path q is sample q % samples of sender q / samples, counted from the
// item's first sender): a slice of one sender's samples, or all samples of
// `senders` senders, each with its own output row. Sender kind 0: a sensor
// facing `dir`; kind 1: a radiance ray along `dir`; kind 2: a Klems patch
// of the sending window (the D matrix): origin = (cos^2 of its lower and
// upper theta, its first phi), dir.x = its phi width.
struct Item {
    origin: vec3<f32>,  // bytes 0..12   sender: origin
    kind: u32,          // bytes 12..16  sender: kind
    dir: vec3<f32>,     // bytes 16..28  sender: direction, any length
    sender: u32,        // bytes 28..32  sender: global index (random key);
                        //               work item: entry of its first sender
    first: u32,         // bytes 32..36  work item: first path
    count: u32,         // bytes 36..40  work item: paths
    senders: u32,       // bytes 40..44  work item: senders covered
    pad: u32,           // bytes 44..48
}

@group(0) @binding(4) var<uniform> params: Params;
@group(0) @binding(5) var<storage, read> shades: array<Shade>;
@group(0) @binding(6) var<storage, read> materials: array<Material>;
@group(0) @binding(7) var<storage, read> items: array<Item>;
@group(0) @binding(8) var<storage, read> sky: array<vec4<f32>>;
@group(0) @binding(9) var<storage, read_write> sums: array<f32>;

const NO_BIN: u32 = 0xffffffffu;
const PASS: u32 = 0xfffffffeu;
const WINDOW: u32 = 0x80000000u;
const PI: f32 = 3.14159265358979;
// Paths end after this many events of any kind (tracer.rs MAX_DEPTH).
const MAX_DEPTH: u32 = 256u;
// How far a new ray's origin moves off the surface it leaves, relative to
// the magnitudes that found the hit point (tracer.rs OFFSET_RELATIVE, which
// says why): 2^-17.
const OFFSET_RELATIVE: f32 = 7.62939453125e-6;

// The origin of a ray leaving a surface at p toward the side n points to:
// p + n 2^-17 magnitude, as tracer.rs offset_origin. Rays so moved test hits
// from t = 0.
fn offset_origin(p: vec3<f32>, n: vec3<f32>, magnitude: f32) -> vec3<f32> {
    return p + n * (OFFSET_RELATIVE * magnitude);
}

// The size the rounding error of hit point p on the triangle of `s` across
// its plane, found by a ray from o, is relative to: sum_k |n_k| m_k with
// m_k = max(|o_k|, |p_k|, |v_k|), at least 2^-10 max_k m_k (tracer.rs
// TraceScene::hit_magnitude, which says why).
fn hit_magnitude(s: Shade, o: vec3<f32>, p: vec3<f32>) -> f32 {
    let e = vec3<f32>(s.extent[0], s.extent[1], s.extent[2]);
    let m = max(max(abs(o), abs(p)), e);
    return max(dot(abs(s.normal), m), max(max(m.x, m.y), m.z) / 1024.0);
}

// Whether the origin of a ray that hit a triangle of normal n at distance t
// along unit dir lies on its plane within the bound `magnitude` gives: a
// sender's point on a surface, whose hits there are passed through
// (tracer.rs TraceScene::lies_on).
fn lies_on(n: vec3<f32>, t: f32, dir: vec3<f32>, magnitude: f32) -> bool {
    return t * abs(dot(n, dir)) <= OFFSET_RELATIVE * magnitude;
}

// n (a geometric normal) turned to the side that dir goes to.
fn toward(n: vec3<f32>, dir: vec3<f32>) -> vec3<f32> {
    return select(n, -n, dot(n, dir) < 0.0);
}

// The side a path scattered at a hit moves off toward: the normal on the
// side of new_dir plus the arrival direction turned to that side, so that
// at an edge or corner the new origin is inside the neighbouring surface
// too (tracer.rs leave, which says why).
fn leave(n: vec3<f32>, dir: vec3<f32>, new_dir: vec3<f32>) -> vec3<f32> {
    let s = toward(n, new_dir);
    return s + toward(dir, s);
}
// The Klems full basis of the window receivers and senders: rings and
// patches (daylight_bsdf::klems::FULL_RINGS, FULL_PATCHES).
const KLEMS_RINGS: u32 = 9u;
const KLEMS_PATCHES: u32 = 145u;
