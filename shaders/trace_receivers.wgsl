// requires: trace_layout.wgsl
//
// trace_receivers.wgsl: the bins of the tracer's receivers that need a
// search, the sky (Reinhart patches) and windows (Klems patches), decided
// against tables the host computes in f64 and uploads in binding 8 (`sky`;
// daylight-trace's gpu.rs, sky_table and window_table, writes them).

// ---- The sky receiver: Reinhart MF:n, bin 0 the ground (patches.rs). ----
//
// The driver's asin and atan2 may be off by thousands of ulps (Vulkan's
// precision rules), which moves directions near a patch edge into the
// neighbour. So they only guess; the patch is then decided exactly against
// boundaries the host computed in f64 (`sky`):
//   sky[b], b = 0 ..= 7n: x = sin of band b's lower altitude, y and z the
//     band's first patch and patch count (u32 bits); band 7n is the zenith;
//   sky[7n + 1 + p], p a patch below the zenith: x, y = sin and cos of its
//     lower azimuth boundary (azimuth from +Y toward +X).

// r sin(azimuth of (x, y) - boundary): >= 0 at or past the boundary.
fn past(e: vec4<f32>, d: vec3<f32>) -> bool {
    return e.y * d.x - e.x * d.y >= 0.0;
}

fn sky_bin(d: vec3<f32>) -> u32 {
    let n = params.sky_n;
    let len = length(d);
    if !(len > 0.0) || d.z < 0.0 {
        return 0u;
    }
    let z = clamp(d.z / len, -1.0, 1.0);
    let top = 7u * n;
    let alpha = (PI / 2.0) / (7.0 * f32(n) + 0.5);
    var b = min(u32(max(floor(asin(z) / alpha), 0.0)), top);
    loop {
        if b < top && z >= sky[b + 1u].x {
            b += 1u;
        } else if b > 0u && z < sky[b].x {
            b -= 1u;
        } else {
            break;
        }
    }
    if b == top {
        return 144u * n * n + 1u; // the zenith
    }
    let start = bitcast<u32>(sky[b].y);
    let count = bitcast<u32>(sky[b].z);
    var az = atan2(d.x, d.y);
    if az < 0.0 {
        az += 2.0 * PI;
    }
    var j = u32(floor(az * f32(count) / (2.0 * PI) + 0.5)) % count;
    let base = top + 1u + start;
    if !past(sky[base + j], d) {
        j = (j + count - 1u) % count;
    } else if past(sky[base + (j + 1u) % count], d) {
        j = (j + 1u) % count;
    }
    return start + j;
}

// ---- Window receivers: Klems full basis (daylight_bsdf::klems, window.rs). ----
//
// From sky[params.klems_base] on: 9 rings (x = cos of the ring's upper
// theta bound, y and z its first patch and count as u32 bits), then the
// 145 patches' lower phi boundaries (x, y = cos, sin; phi from local +X
// toward +Y), then per window 4 entries: its frame rows X, Y, Z (Z the
// interior side) and x = its first bin (u32 bits). As for the sky, theta
// is decided against f64 cosines and phi against f64 boundary vectors.

// r sin(phi of (x, y) - boundary): >= 0 at or past the boundary.
fn past_phi(e: vec4<f32>, l: vec3<f32>) -> bool {
    return e.x * l.y - e.y * l.x >= 0.0;
}

// The bin of a path reaching window w along `dir`, NO_BIN when it comes
// from behind (absorbed).
fn window_bin(w: u32, dir: vec3<f32>) -> u32 {
    let kb = params.klems_base;
    let fb = kb + KLEMS_RINGS + KLEMS_PATCHES + 4u * w;
    let d = -dir;
    let l = vec3<f32>(dot(d, sky[fb].xyz), dot(d, sky[fb + 1u].xyz), dot(d, sky[fb + 2u].xyz));
    if l.z <= 0.0 {
        return NO_BIN;
    }
    var ring = 0u;
    loop {
        if ring < KLEMS_RINGS - 1u && l.z <= sky[kb + ring].x {
            ring += 1u;
        } else {
            break;
        }
    }
    let first = bitcast<u32>(sky[kb + ring].y);
    let count = bitcast<u32>(sky[kb + ring].z);
    var phi = atan2(l.y, l.x);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let wd = 2.0 * PI / f32(count);
    var k = u32(floor((phi + wd / 2.0) / wd)) % count;
    if count > 1u {
        let pb = kb + KLEMS_RINGS + first;
        if !past_phi(sky[pb + k], l) {
            k = (k + count - 1u) % count;
        } else if past_phi(sky[pb + (k + 1u) % count], l) {
            k = (k + 1u) % count;
        }
    }
    return bitcast<u32>(sky[fb + 3u].x) + first + k;
}
