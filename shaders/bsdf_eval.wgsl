// requires: shirley_chiu.wgsl
//
// bsdf_eval.wgsl: evaluate a BSDF (Klems matrix or tensor tree, as Radiance
// 6.0a does) for a batch of direction pairs.
//
// CPU twin: daylight_bsdf::flat::eval_flat (crates/bsdf/src/flat.rs), which
// walks the same buffers statement for statement; the Rust structs there are
// #[repr(C)], bytemuck::Pod and size-checked against the layouts below.
//
// Conventions (Radiance): +Z is the BSDF's front (the room side); both vectors
// are unit and point away from the surface; straight through is -in.
//
// disk_to_square comes from shirley_chiu.wgsl, prepended at load time
// (SHADER_SOURCE).
//
// Dispatch: ceil(params.count / 64) workgroups of eval_main; results[k] is
// f(queries[k].inc, queries[k].out) in 1/sr.

// 48 bytes. One of the four components (slots: 0 reflection from the front,
// 1 reflection from the back, 2 transmission from the front, 3 from the back).
struct GpuComponent {
    kind: u32,           // 0 none, 3 tree (3 coordinates), 4 tree (4), 5 Klems
    first: u32,          // trees: root index in nodes; Klems: first value
    inc_ring: u32,       // Klems: first ring of the incident basis in rings
    inc_nrings: u32,     // Klems: number of rings of the incident basis
    out_ring: u32,       // Klems: first ring of the outgoing basis
    out_nrings: u32,     // Klems: number of rings of the outgoing basis
    ninc: u32,           // Klems: incident patches (row stride of the matrix)
    lambertian: f32,     // Lambertian BSDF (1/sr) added to every lookup
    incident_front: u32, // 1: data for light from +Z; 0: from -Z
    pad0: u32,           // padding, 0
    pad1: u32,           // padding, 0
    pad2: u32,           // padding, 0
}

// 192 bytes.
struct GpuBsdfHeader {
    components: array<GpuComponent, 4>,
}

// 16 bytes. A Klems ring: patches first .. first + nphis - 1, theta below
// theta_hi degrees (and at or above the previous ring's theta_hi).
struct GpuRing {
    theta_hi: f32,
    nphis: u32,
    first: u32,
    pad: u32,
}

// 32 bytes. w components unused.
struct GpuQuery {
    inc: vec4<f32>,
    out: vec4<f32>,
}

// 16 bytes.
struct GpuParams {
    count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

const KIND_NONE: u32 = 0u;
const KIND_TREE3: u32 = 3u;
const KIND_KLEMS: u32 = 5u;
const BRANCH: u32 = 0xffffffffu;

@group(0) @binding(0) var<uniform> params: GpuParams;
@group(0) @binding(1) var<storage, read> header: GpuBsdfHeader;
// x: BRANCH or the leaf's log2 resolution; y: first child or first value
@group(0) @binding(2) var<storage, read> nodes: array<vec2<u32>>;
@group(0) @binding(3) var<storage, read> values: array<f32>;
@group(0) @binding(4) var<storage, read> rings: array<GpuRing>;
@group(0) @binding(5) var<storage, read> queries: array<GpuQuery>;
@group(0) @binding(6) var<storage, read_write> results: array<f32>;

// Tree lookup: child bit i set when coordinate i >= 0.5; leaf grids vary
// the last coordinate fastest; no interpolation.
fn tree_lookup(root: u32, ndim: u32, pos: vec4<f32>) -> f32 {
    var p = pos;
    var node = nodes[root];
    var depth = 0u;
    loop {
        if (node.x != BRANCH || depth >= 64u) {
            break;
        }
        var n = 0u;
        for (var i = 0u; i < ndim; i = i + 1u) {
            let s = 2.0 * p[i];
            let t = select(0u, 1u, s >= 1.0);
            n = n | (t << i);
            p[i] = s - f32(t);
        }
        node = nodes[node.y + n];
        depth = depth + 1u;
    }
    let res = 1u << node.x;
    var n = 0u;
    var t = 0u;
    for (var j = 0u; j < ndim; j = j + 1u) {
        let i = ndim - 1u - j;
        let k = min(u32(f32(res) * p[i]), res - 1u);
        n = n + (k << t);
        t = t + node.x;
    }
    return values[node.y + n];
}

// Klems patch of a basis-hemisphere direction (z >= 0), or 0xffffffff.
fn klems_patch(ring0: u32, nrings: u32, v: vec3<f32>) -> u32 {
    if (!(v.z >= 0.0)) {
        return 0xffffffffu;
    }
    let pol = degrees(acos(min(v.z, 1.0)));
    var azi = degrees(atan2(v.y, v.x));
    if (azi < 0.0) {
        azi = azi + 360.0;
    }
    for (var r = 0u; r < nrings; r = r + 1u) {
        let ring = rings[ring0 + r];
        if (pol < ring.theta_hi) {
            var k = u32(azi / 360.0 * f32(ring.nphis) + 0.5);
            if (k >= ring.nphis) {
                k = 0u;
            }
            return ring.first + k;
        }
    }
    return 0xffffffffu;
}

fn eval_bsdf(inc: vec3<f32>, out: vec3<f32>) -> f32 {
    let fi = inc.z > 0.0;
    let fo = out.z > 0.0;
    var s = 0u;
    if (fi && fo) {
        s = 0u;
    } else if (!fi && !fo) {
        s = 1u;
    } else if (fi) {
        s = 2u;
    } else {
        s = 3u;
    }
    let c = header.components[s];
    var value = c.lambertian;
    if (c.kind == KIND_NONE) {
        return value;
    }
    // a transmission slot filled by reciprocity swaps the pair
    var i = inc;
    var o = out;
    if (s >= 2u && (c.incident_front == 1u) != fi) {
        i = out;
        o = inc;
    }
    if (c.kind == KIND_KLEMS) {
        let ii = klems_patch(c.inc_ring, c.inc_nrings, vec3<f32>(-i.x, -i.y, abs(i.z)));
        let oo = klems_patch(c.out_ring, c.out_nrings, vec3<f32>(o.x, o.y, abs(o.z)));
        if (ii != 0xffffffffu && oo != 0xffffffffu) {
            value = value + values[c.first + oo * c.ninc + ii];
        }
        return value;
    }
    var pos: vec4<f32>;
    var ndim = 4u;
    if (c.kind == KIND_TREE3) {
        ndim = 3u;
        let angle = -atan2(-i.y, -i.x);
        let sn = sin(angle);
        let cs = cos(angle);
        let sq = disk_to_square(o.x * cs - o.y * sn, o.y * cs + o.x * sn);
        pos = vec4<f32>((0.5 - 1e-6) - 0.5 * sqrt(i.x * i.x + i.y * i.y), sq.x, sq.y, 0.0);
    } else {
        let a = disk_to_square(-i.x, -i.y);
        let b = disk_to_square(o.x, o.y);
        pos = vec4<f32>(a.x, a.y, b.x, b.y);
    }
    return value + tree_lookup(c.first, ndim, pos);
}

@compute @workgroup_size(64)
fn eval_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if (k >= params.count) {
        return;
    }
    let q = queries[k];
    results[k] = eval_bsdf(q.inc.xyz, q.out.xyz);
}
