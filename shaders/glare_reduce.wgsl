// Per-hour reductions of the luminance pictures V . S for annual glare,
// without writing the pictures: for each hour t of a chunk,
//   out[t] = (Ev, sum omega L, pixels with L > threshold, max L)
// over the evaluated pixels, where L is the luminance (cd/m2) of pixel p:
//   rgb = sum_k V[p, k] S[k, t] (each component its own dot product),
//   L   = 179 (0.265074126 R + 0.670114631 G + 0.064811243 B).
//
// Layout (row-major, f32, components adjacent):
//   v: pixels  x patches x 3   (a band of pixels of the view matrix)
//   s: patches x hours   x 3   (a chunk of hours of the sky matrix)
//   w: pixels  x 2             (cos theta omega, omega; 0 0 for pixels
//                                evalglare does not evaluate)
//   out: hours x 4
//
// One workgroup per hour, 64 invocations striding over the pixels, then a
// tree reduction in workgroup memory. The host adds the bands' partial
// results (sums) and takes their maximum.

struct Params {
    pixels: u32,
    patches: u32,
    hours: u32,
    threshold: f32,
}

@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> v: array<f32>;
@group(0) @binding(2) var<storage, read> s: array<f32>;
@group(0) @binding(3) var<storage, read> w: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read_write> out: array<vec4<f32>>;

const WG: u32 = 64u;
var<workgroup> acc: array<vec4<f32>, 64>;

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let t = wg.x;
    var sum = vec4<f32>(0.0, 0.0, 0.0, 0.0);
    if (t < p.hours) {
        for (var px = li; px < p.pixels; px += WG) {
            let wt = w[px];
            if (wt.y > 0.0) {
                var rgb = vec3<f32>(0.0, 0.0, 0.0);
                for (var k = 0u; k < p.patches; k++) {
                    let vi = (px * p.patches + k) * 3u;
                    let si = (k * p.hours + t) * 3u;
                    rgb += vec3<f32>(v[vi], v[vi + 1u], v[vi + 2u]) * vec3<f32>(s[si], s[si + 1u], s[si + 2u]);
                }
                let lum = 179.0 * (0.265074126 * rgb.x + 0.670114631 * rgb.y + 0.064811243 * rgb.z);
                sum.x += wt.x * lum;
                sum.y += wt.y * lum;
                if (lum > p.threshold) {
                    sum.z += 1.0;
                }
                sum.w = max(sum.w, lum);
            }
        }
    }
    acc[li] = sum;
    workgroupBarrier();
    for (var stride = WG / 2u; stride > 0u; stride /= 2u) {
        if (li < stride) {
            let a = acc[li];
            let b = acc[li + stride];
            acc[li] = vec4<f32>(a.x + b.x, a.y + b.y, a.z + b.z, max(a.w, b.w));
        }
        workgroupBarrier();
    }
    if (li == 0u && t < p.hours) {
        out[t] = acc[0];
    }
}
