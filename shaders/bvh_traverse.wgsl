// bvh_traverse.wgsl: closest-hit and any-hit ray traversal of a BVH2 over
// triangles, in the flat layout of daylight-accel's gpu module.
//
// Bindings (group 0):
//   0  nodes      array<Node>  storage, read        node 0 is the root
//   1  triangles  array<Tri>   storage, read        in BVH leaf order
//   2  rays       array<Ray>   storage, read
//   3  hits       array<Hit>   storage, read_write  one per ray
// Entry points: closest_hit, any_hit; @workgroup_size(64). Ray index =
// gid.x + gid.y * 64 * num_workgroups.x, so dispatch
// (min(ceil(n / 64), 65535), ceil(ceil(n / 64) / 65535), 1) workgroups.
//
// The traversal is obvhs's BVH2 stack traversal step for step (nearer child
// first; a leaf is tested as soon as it is met); daylight-accel's
// gpu::emulate is its CPU twin over the same buffers.

// 32 bytes. count == 0: inner node, children nodes[first], nodes[first + 1].
// count > 0: leaf holding triangles[first .. first + count].
struct Node {
    min: vec3<f32>,   // bytes 0..12   bounding box minimum
    count: u32,       // bytes 12..16  triangles in the leaf, 0 if inner
    max: vec3<f32>,   // bytes 16..28  bounding box maximum
    first: u32,       // bytes 28..32  first child or first triangle
}

// 48 bytes.
struct Tri {
    v0: vec3<f32>,    // bytes 0..12
    id: u32,          // bytes 12..16  original triangle index (reported)
    v1: vec3<f32>,    // bytes 16..28
    material: u32,    // bytes 28..32  material primitive (0xffffffff: void)
    v2: vec3<f32>,    // bytes 32..44
    primitive: u32,   // bytes 44..48  surface primitive
}

// 32 bytes. Unbounded rays carry tmax = 3.40282347e38 (f32::MAX).
struct Ray {
    origin: vec3<f32>, // bytes 0..12
    tmin: f32,         // bytes 12..16  nearest accepted distance
    dir: vec3<f32>,    // bytes 16..28  any length; t is in its units
    tmax: f32,         // bytes 28..32  farthest accepted distance
}

// 8 bytes. A miss is t = -1, triangle = 0xffffffff.
struct Hit {
    t: f32,            // bytes 0..4
    triangle: u32,     // bytes 4..8    original triangle index
}

@group(0) @binding(0) var<storage, read> nodes: array<Node>;
@group(0) @binding(1) var<storage, read> triangles: array<Tri>;
@group(0) @binding(2) var<storage, read> rays: array<Ray>;
@group(0) @binding(3) var<storage, read_write> hits: array<Hit>;

const MISS: u32 = 0xffffffffu;
const STACK_SIZE: u32 = 64u;
const FAR: f32 = 3.40282347e38;
const F32_EPSILON: f32 = 1.1920929e-7;
const SIGN_BIT: u32 = 0x80000000u;
// How far a triangle reaches past its edges (crates/accel/src/bvh.rs), in
// barycentric units: scale-free.
const EDGE_TOLERANCE: f32 = 1e-6;

// 1 / x for a component of a unit direction (F32_EPSILON is not a length).
fn safe_inverse(x: f32) -> f32 {
    if abs(x) <= F32_EPSILON {
        let s = select(1.0, -1.0, (bitcast<u32>(x) & SIGN_BIT) != 0u);
        return s / F32_EPSILON;
    }
    return 1.0 / x;
}

fn aabb_t(n: Node, o: vec3<f32>, inv: vec3<f32>) -> f32 {
    let t1 = (n.min - o) * inv;
    let t2 = (n.max - o) * inv;
    let lo3 = min(t1, t2);
    let hi3 = max(t1, t2);
    let lo = max(max(lo3.x, lo3.y), lo3.z);
    let hi = min(min(hi3.x, hi3.y), hi3.z);
    if hi >= lo && hi >= 0.0 {
        return lo;
    }
    return FAR;
}

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return (a.x * b.x + a.y * b.y) + a.z * b.z;
}

fn tri_t(t: Tri, o: vec3<f32>, d: vec3<f32>, tmin: f32, tmax: f32) -> f32 {
    let e1 = t.v0 - t.v1;
    let e2 = t.v2 - t.v0;
    let n = cross(e1, e2);
    let c = t.v0 - o;
    let r = cross(d, c);
    let inv_det = 1.0 / dot3(n, d);
    let u = dot3(r, e2) * inv_det;
    let v = dot3(r, e1) * inv_det;
    let w = 1.0 - u - v;
    // Each triangle reaches EDGE_TOLERANCE (barycentric) past its edges,
    // as the CPU's: a ray through an edge shared by two triangles hits at
    // least one of them despite f32 rounding.
    if inv_det != 0.0 && u >= -EDGE_TOLERANCE && v >= -EDGE_TOLERANCE && w >= -EDGE_TOLERANCE {
        let tt = dot3(n, c) * inv_det;
        if tt >= tmin && tt <= tmax {
            return tt;
        }
    }
    return FAR;
}

// State of one traversal, shared by the leaf test.
struct State {
    tmax: f32,
    best: u32,
    stop: bool,
}

fn test_leaf(n: Node, ray: Ray, any: bool, s: ptr<function, State>) {
    for (var k = n.first; k < n.first + n.count; k++) {
        let t = tri_t(triangles[k], ray.origin, ray.dir, ray.tmin, (*s).tmax);
        if t < (*s).tmax {
            (*s).tmax = t;
            (*s).best = k;
            if any {
                (*s).stop = true;
                return;
            }
        }
    }
}

fn trace(ray: Ray, any: bool) -> Hit {
    var miss: Hit;
    miss.t = -1.0;
    miss.triangle = MISS;
    if arrayLength(&nodes) == 0u {
        return miss;
    }
    let o = ray.origin;
    let inv = vec3<f32>(safe_inverse(ray.dir.x), safe_inverse(ray.dir.y), safe_inverse(ray.dir.z));
    var s: State;
    s.tmax = ray.tmax;
    s.best = MISS;
    s.stop = false;
    let root = nodes[0];
    if aabb_t(root, o, inv) >= s.tmax {
        return miss;
    }
    if root.count > 0u {
        test_leaf(root, ray, any, &s);
    } else {
        var stack: array<u32, 64>;
        var sp = 0u;
        var cur = root.first;
        loop {
            var li = cur;
            var ri = cur + 1u;
            var lt = aabb_t(nodes[li], o, inv);
            var rt = aabb_t(nodes[ri], o, inv);
            if lt > rt {
                let tt = lt;
                lt = rt;
                rt = tt;
                let ti = li;
                li = ri;
                ri = ti;
            }
            let ln = nodes[li];
            let rn = nodes[ri];
            var go_left = lt < s.tmax;
            if go_left && ln.count > 0u {
                test_leaf(ln, ray, any, &s);
                if s.stop {
                    break;
                }
                go_left = false;
            }
            var go_right = rt < s.tmax;
            if go_right && rn.count > 0u {
                test_leaf(rn, ray, any, &s);
                if s.stop {
                    break;
                }
                go_right = false;
            }
            if go_left && go_right {
                cur = ln.first;
                if sp < STACK_SIZE {
                    stack[sp] = rn.first;
                    sp += 1u;
                }
            } else if go_left {
                cur = ln.first;
            } else if go_right {
                cur = rn.first;
            } else if sp == 0u {
                break;
            } else {
                sp -= 1u;
                cur = stack[sp];
            }
        }
    }
    if s.best == MISS {
        return miss;
    }
    var h: Hit;
    h.t = s.tmax;
    h.triangle = triangles[s.best].id;
    return h;
}

fn ray_index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * 64u * nwg.x;
}

@compute @workgroup_size(64)
fn closest_hit(@builtin(global_invocation_id) gid: vec3<u32>,
               @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = ray_index(gid, nwg);
    if i >= arrayLength(&rays) {
        return;
    }
    hits[i] = trace(rays[i], false);
}

@compute @workgroup_size(64)
fn any_hit(@builtin(global_invocation_id) gid: vec3<u32>,
           @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = ray_index(gid, nwg);
    if i >= arrayLength(&rays) {
        return;
    }
    hits[i] = trace(rays[i], true);
}
