// Batched product C = A . B of one band of rows and one chunk of hours,
// each component (R, G, B) its own dot product.
//
// Layout (all row-major, the components of an element adjacent, f32):
//   a: rows  x inner x ncomp   (a band of the coefficient matrix)
//   b: inner x cols  x ncomp   (a chunk of hours of the sky matrix)
//   c: rows  x cols  x ncomp   (the product tile, read back by the host)
//
// One invocation computes one (row, hour) element, all its components: on
// lavapipe a simple kernel without workgroup memory ran about 5x faster
// than a 16x16 shared-memory tiled one.
//
// Summation is pairwise over blocks: the BLOCK terms of a block are summed
// in order, and the block sums are added as a balanced binary tree (a
// binary counter: block j merges one level per trailing zero bit of j,
// kept on a small stack of subtree sums; what is left is added smallest
// first). Any term's rounding passes through at most
// BLOCK + ceil(log2(ceil(inner / BLOCK))) + 1 roundings, so
//   |c - exact| <= (BLOCK + ceil(log2(ceil(inner / BLOCK))) + 1) u sum |a b|
// with u = 2^-24 (first order): 26 u = 1.6e-6 of sum |a b| for the 5186
// sky patches or suns, 27 u for 8760 hours (crates/gpu/src/lib.rs
// states it, tests/stability.rs asserts it). The earlier two-level sum
// (blocks of 64 added in order) had 146 u and lost 13% of the sky (measured)
// next to a sun 1e5 times brighter. Kahan summation is avoided on
// purpose: shader compilers may simplify (t - s) - y to zero; a tree of
// additions has no identity to simplify.

struct Params {
    rows: u32,
    inner: u32,
    cols: u32,
    ncomp: u32,
}

const BLOCK: u32 = 16u;
// Levels of the tree of block sums: enough for 2^32 terms.
const LEVELS: u32 = 32u;

@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> a: array<f32>;
@group(0) @binding(2) var<storage, read> b: array<f32>;
@group(0) @binding(3) var<storage, read_write> c: array<f32>;

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let t = gid.x;
    let r = gid.y;
    if (t >= p.cols || r >= p.rows) {
        return;
    }
    for (var comp = 0u; comp < p.ncomp; comp++) {
        var stack: array<f32, LEVELS>;
        var depth = 0u;
        var blocks = 0u;
        var k0 = 0u;
        while (k0 < p.inner) {
            let k1 = min(k0 + BLOCK, p.inner);
            var part = 0.0;
            for (var k = k0; k < k1; k++) {
                part += a[(r * p.inner + k) * p.ncomp + comp] * b[(k * p.cols + t) * p.ncomp + comp];
            }
            // merge with the subtrees of the same size below it
            blocks += 1u;
            var m = blocks;
            while ((m & 1u) == 0u) {
                depth -= 1u;
                part = stack[depth] + part;
                m = m >> 1u;
            }
            stack[depth] = part;
            depth += 1u;
            k0 = k1;
        }
        var total = 0.0;
        while (depth > 0u) {
            depth -= 1u;
            total += stack[depth];
        }
        c[(r * p.cols + t) * p.ncomp + comp] = total;
    }
}
