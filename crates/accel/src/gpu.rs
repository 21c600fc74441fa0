//! The flat, GPU-ready BVH layout that `shaders/bvh_traverse.wgsl` walks,
//! and a CPU emulation of that shader over the same buffers.
//!
//! Layout (all little-endian, `#[repr(C)]`, `bytemuck::Pod`, sizes checked
//! at compile time; the WGSL structs `Node`, `Tri`, `Ray` and `Hit` state
//! the same layout, and a CPU test compares each with its twin through
//! naga's layouter):
//!
//! - [`GpuNode`], 32 bytes: a BVH2 node. `count == 0`: an inner node whose
//!   two children are `nodes[first]` and `nodes[first + 1]`. `count > 0`: a
//!   leaf holding `triangles[first .. first + count]`. Node 0 is the root.
//! - [`GpuTriangle`], 48 bytes: vertices in leaf order with the original
//!   triangle index, material and primitive.
//! - [`GpuRay`], 32 bytes: origin, tmin, direction, tmax. Unbounded rays
//!   use `tmax = f32::MAX` (WGSL has no infinity; see [`GpuRay::from_ray`]).
//! - [`GpuHit`], 8 bytes: distance and original triangle index;
//!   `triangle == MISS` (and `t = -1`) for no hit.
//!
//! Bindings of the shader (group 0): 0 nodes (storage, read), 1 triangles
//! (storage, read), 2 rays (storage, read), 3 hits (storage, read_write).
//! Entry points `closest_hit` and `any_hit`, workgroup size 64; ray index
//! = `gid.x + gid.y * 64 * num_workgroups.x`, so more than 65535 * 64
//! rays dispatch as a 2D grid. The traversal is obvhs's BVH2 stack
//! traversal (nearer child first, leaves tested as soon as they are met),
//! step for step, and [`emulate`] is its line-by-line twin.

use crate::bvh::{Accel, Hit, Ray};
use bytemuck::{Pod, Zeroable};

/// The traversal kernel's file under `shaders/`: load it with
/// `daylight_shaders::load` (it requires no other file).
pub const SHADER: &str = "bvh_traverse.wgsl";

/// Traversal stack entries in the shader (`STACK_SIZE` in
/// `shaders/bvh_traverse.wgsl`) and the emulation.
pub const STACK_SIZE: usize = 64;

/// The `triangle` value of a miss (`MISS` in the shader).
pub const MISS: u32 = u32::MAX;

/// Workgroup size of both entry points.
pub const WORKGROUP_SIZE: u32 = 64;

/// "No hit" distance inside the traversal (WGSL has no infinity; `FAR` in
/// the shader).
const FAR: f32 = f32::MAX;

/// A BVH2 node, the twin of `Node` in `shaders/bvh_traverse.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuNode {
    /// Bounding box minimum (bytes 0..12).
    pub min: [f32; 3],
    /// Triangles in the leaf; 0 for an inner node (bytes 12..16).
    pub count: u32,
    /// Bounding box maximum (bytes 16..28).
    pub max: [f32; 3],
    /// First child (inner) or first triangle (leaf) (bytes 28..32).
    pub first: u32,
}

/// A triangle in leaf order, the twin of `Tri` in
/// `shaders/bvh_traverse.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuTriangle {
    /// Vertex 0 (bytes 0..12).
    pub v0: [f32; 3],
    /// Original triangle index, reported in hits (bytes 12..16).
    pub id: u32,
    /// Vertex 1 (bytes 16..28).
    pub v1: [f32; 3],
    /// Material primitive index, `u32::MAX` for void (bytes 28..32).
    pub material: u32,
    /// Vertex 2 (bytes 32..44).
    pub v2: [f32; 3],
    /// Surface primitive index (bytes 44..48).
    pub primitive: u32,
}

/// A ray, the twin of `Ray` in `shaders/bvh_traverse.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuRay {
    /// Origin (bytes 0..12).
    pub origin: [f32; 3],
    /// Nearest accepted distance (bytes 12..16).
    pub tmin: f32,
    /// Direction, any length (bytes 16..28).
    pub dir: [f32; 3],
    /// Farthest accepted distance; `f32::MAX` for none (bytes 28..32).
    pub tmax: f32,
}

/// A hit (or a miss), the twin of `Hit` in `shaders/bvh_traverse.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuHit {
    /// Distance; -1 for a miss (bytes 0..4).
    pub t: f32,
    /// Original triangle index, or [`MISS`] (bytes 4..8).
    pub triangle: u32,
}

const _: () = assert!(std::mem::size_of::<GpuNode>() == 32);
const _: () = assert!(std::mem::size_of::<GpuTriangle>() == 48);
const _: () = assert!(std::mem::size_of::<GpuRay>() == 32);
const _: () = assert!(std::mem::size_of::<GpuHit>() == 8);
const _: () = assert!(std::mem::align_of::<GpuNode>() == 4);

impl GpuRay {
    /// The GPU form of a ray; an infinite `tmax` becomes `f32::MAX`.
    pub fn from_ray(r: &Ray) -> GpuRay {
        GpuRay {
            origin: r.origin,
            tmin: r.tmin,
            dir: r.dir,
            tmax: r.tmax.min(f32::MAX),
        }
    }
}

impl GpuHit {
    /// The hit as an `Option`.
    pub fn to_hit(self) -> Option<Hit> {
        (self.triangle != MISS).then_some(Hit {
            t: self.t,
            triangle: self.triangle,
        })
    }
}

/// The buffers the shader reads.
#[derive(Clone, Debug, Default)]
pub struct FlatBvh {
    /// Nodes; node 0 is the root (empty for an empty scene).
    pub nodes: Vec<GpuNode>,
    /// Triangles in leaf order.
    pub triangles: Vec<GpuTriangle>,
}

/// A BVH too deep for the shader's fixed traversal stack.
#[derive(Debug, thiserror::Error)]
#[error("bvh depth {depth} exceeds the shader's traversal stack of {STACK_SIZE}")]
pub struct TooDeep {
    /// The tree's depth.
    pub depth: usize,
}

impl Accel {
    /// The flat buffers for the shader.
    pub fn flatten(&self) -> Result<FlatBvh, TooDeep> {
        let nodes: Vec<GpuNode> = self
            .bvh
            .nodes
            .iter()
            .map(|n| GpuNode {
                min: n.aabb.min.into(),
                count: n.prim_count,
                max: n.aabb.max.into(),
                first: n.first_index,
            })
            .collect();
        let triangles = self
            .tris
            .iter()
            .zip(&self.ids)
            .map(|(t, &id)| {
                let src = &self.triangles[id as usize];
                GpuTriangle {
                    v0: t.v0.into(),
                    id,
                    v1: t.v1.into(),
                    material: src.material,
                    v2: t.v2.into(),
                    primitive: src.primitive,
                }
            })
            .collect();
        let flat = FlatBvh { nodes, triangles };
        let depth = flat.depth();
        if depth > STACK_SIZE {
            return Err(TooDeep { depth });
        }
        Ok(flat)
    }
}

impl FlatBvh {
    /// The depth of the tree (root alone: 1; empty: 0).
    pub fn depth(&self) -> usize {
        if self.nodes.is_empty() {
            return 0;
        }
        let mut best = 0;
        let mut todo = vec![(0usize, 1usize)];
        while let Some((i, d)) = todo.pop() {
            best = best.max(d);
            let n = &self.nodes[i];
            if n.count == 0 {
                todo.push((n.first as usize, d + 1));
                todo.push((n.first as usize + 1, d + 1));
            }
        }
        best
    }
}

// ---- The shader's arithmetic, line for line. ----

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2]
}
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// 1 / x for a component of a unit direction (dimensionless: the epsilon
/// is not a length).
fn safe_inverse(x: f32) -> f32 {
    if x.abs() <= f32::EPSILON {
        let s = if x.to_bits() & 0x8000_0000 != 0 {
            -1.0
        } else {
            1.0
        };
        s / f32::EPSILON
    } else {
        1.0 / x
    }
}

fn aabb_t(n: &GpuNode, o: [f32; 3], inv: [f32; 3]) -> f32 {
    let mut lo = f32::MIN;
    let mut hi = f32::MAX;
    for k in 0..3 {
        let t1 = (n.min[k] - o[k]) * inv[k];
        let t2 = (n.max[k] - o[k]) * inv[k];
        lo = lo.max(t1.min(t2));
        hi = hi.min(t1.max(t2));
    }
    if hi >= lo && hi >= 0.0 {
        lo
    } else {
        FAR
    }
}

fn tri_t(t: &GpuTriangle, o: [f32; 3], d: [f32; 3], tmin: f32, tmax: f32) -> f32 {
    let e1 = sub(t.v0, t.v1);
    let e2 = sub(t.v2, t.v0);
    let n = cross(e1, e2);
    let c = sub(t.v0, o);
    let r = cross(d, c);
    let inv_det = 1.0 / dot(n, d);
    let u = dot(r, e2) * inv_det;
    let v = dot(r, e1) * inv_det;
    let w = 1.0 - u - v;
    if inv_det != 0.0
        && u >= -crate::bvh::EDGE_TOLERANCE
        && v >= -crate::bvh::EDGE_TOLERANCE
        && w >= -crate::bvh::EDGE_TOLERANCE
    {
        let tt = dot(n, c) * inv_det;
        if tt >= tmin && tt <= tmax {
            return tt;
        }
    }
    FAR
}

/// Runs the shader's traversal on the CPU over the flat buffers: the
/// nearest hit (`any == false`) or the first hit found (`any == true`).
pub fn emulate(flat: &FlatBvh, ray: &GpuRay, any: bool) -> GpuHit {
    let miss = GpuHit {
        t: -1.0,
        triangle: MISS,
    };
    if flat.nodes.is_empty() {
        return miss;
    }
    let o = ray.origin;
    let d = ray.dir;
    let inv = [safe_inverse(d[0]), safe_inverse(d[1]), safe_inverse(d[2])];
    let mut tmax = ray.tmax;
    let mut best = MISS;
    let mut done = false;
    // Tests a leaf's triangles; returns false to stop (any-hit found one).
    let leaf = |n: &GpuNode, tmax: &mut f32, best: &mut u32| -> bool {
        for k in n.first..n.first + n.count {
            let t = tri_t(&flat.triangles[k as usize], o, d, ray.tmin, *tmax);
            if t < *tmax {
                *tmax = t;
                *best = k;
                if any {
                    return false;
                }
            }
        }
        true
    };
    let root = &flat.nodes[0];
    if aabb_t(root, o, inv) >= tmax {
        return miss;
    }
    if root.count > 0 {
        leaf(root, &mut tmax, &mut best);
    } else {
        let mut stack = [0u32; STACK_SIZE];
        let mut sp = 0usize;
        let mut cur = root.first;
        while !done {
            let mut li = cur as usize;
            let mut ri = cur as usize + 1;
            let mut lt = aabb_t(&flat.nodes[li], o, inv);
            let mut rt = aabb_t(&flat.nodes[ri], o, inv);
            if lt > rt {
                std::mem::swap(&mut lt, &mut rt);
                std::mem::swap(&mut li, &mut ri);
            }
            let (ln, rn) = (flat.nodes[li], flat.nodes[ri]);
            let mut go_left = lt < tmax;
            if go_left && ln.count > 0 {
                if !leaf(&ln, &mut tmax, &mut best) {
                    break;
                }
                go_left = false;
            }
            let mut go_right = rt < tmax;
            if go_right && rn.count > 0 {
                if !leaf(&rn, &mut tmax, &mut best) {
                    break;
                }
                go_right = false;
            }
            if go_left && go_right {
                cur = ln.first;
                if sp < STACK_SIZE {
                    stack[sp] = rn.first;
                    sp += 1;
                }
            } else if go_left {
                cur = ln.first;
            } else if go_right {
                cur = rn.first;
            } else if sp == 0 {
                done = true;
            } else {
                sp -= 1;
                cur = stack[sp];
            }
        }
    }
    if best == MISS {
        miss
    } else {
        GpuHit {
            t: tmax,
            triangle: flat.triangles[best as usize].id,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use daylight_shaders::layout::{assert_twins, Wgsl};
    use daylight_shaders::rust_layout;

    /// The structs and constants shared with `shaders/bvh_traverse.wgsl`,
    /// as naga lays them out; no GPU needed.
    #[test]
    fn layouts_and_constants_match_the_wgsl() {
        let w = Wgsl::load(SHADER);
        let node = rust_layout!(GpuNode {
            min,
            count,
            max,
            first
        });
        assert_twins(&w.layout("Node"), &node);
        let tri = rust_layout!(GpuTriangle {
            v0,
            id,
            v1,
            material,
            v2,
            primitive,
        });
        assert_twins(&w.layout("Tri"), &tri);
        let ray = rust_layout!(GpuRay {
            origin,
            tmin,
            dir,
            tmax
        });
        assert_twins(&w.layout("Ray"), &ray);
        assert_twins(&w.layout("Hit"), &rust_layout!(GpuHit { t, triangle }));
        assert_eq!(w.u32("MISS"), MISS);
        assert_eq!(w.u32("STACK_SIZE") as usize, STACK_SIZE);
        assert_eq!(w.f32("FAR"), FAR);
        assert_eq!(w.f32("F32_EPSILON"), f32::EPSILON);
        assert_eq!(w.f32("EDGE_TOLERANCE"), crate::bvh::EDGE_TOLERANCE);
        for entry in ["closest_hit", "any_hit"] {
            assert_eq!(w.workgroup_size(entry), Some([WORKGROUP_SIZE, 1, 1]));
        }
        for (var, binding) in [("nodes", 0), ("triangles", 1), ("rays", 2), ("hits", 3)] {
            assert_eq!(w.binding(var), Some((0, binding)), "{var}");
        }
    }
}
