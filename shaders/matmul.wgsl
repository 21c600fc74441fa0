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
// Summation is blocked: partial sums of BLOCK terms are added into the
// total, so the rounding error grows as (BLOCK + inner / BLOCK) ulps rather
// than inner ulps (K = 5186 sky patches). Kahan summation is avoided on
// purpose: shader compilers may simplify (t - s) - y to zero.

struct Params {
    rows: u32,
    inner: u32,
    cols: u32,
    ncomp: u32,
}

const BLOCK: u32 = 64u;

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
        var total = 0.0;
        var k0 = 0u;
        while (k0 < p.inner) {
            let k1 = min(k0 + BLOCK, p.inner);
            var part = 0.0;
            for (var k = k0; k < k1; k++) {
                part += a[(r * p.inner + k) * p.ncomp + comp] * b[(k * p.cols + t) * p.ncomp + comp];
            }
            total += part;
            k0 = k1;
        }
        c[(r * p.cols + t) * p.ncomp + comp] = total;
    }
}
