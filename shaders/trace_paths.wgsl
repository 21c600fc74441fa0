// requires: bvh_traverse.wgsl shirley_chiu.wgsl pcg.wgsl bsdf_packed.wgsl
//
// trace_paths.wgsl: Monte Carlo contribution tracing on the GPU, the twin of
// daylight-trace's TraceScene::trace (crates/trace/src/tracer.rs). It is
// appended to bvh_traverse.wgsl, shirley_chiu.wgsl and bsdf_packed.wgsl at
// load time (WGSL has no includes; see daylight_gpu::shaders::TRACE_PATHS):
// it calls the traversal's `trace` function with the `nodes` and
// `triangles` bindings 0 and 1, and pbsdf_sample with binding 10 for BSDF
// materials. Bindings 2 and 3 (the traversal kernel's rays and hits) are
// not used by these entry points, nor 10 by sun_coefficients.
//
// Bindings (group 0):
//   4  params     Params           uniform
//   5  shades     array<Shade>     storage, read   one per original triangle
//   6  materials  array<Material>  storage, read   tracer materials
//   7  items      array<Item>      storage, read   one per workgroup
//   8  sky        array<vec4<f32>> storage, read   Reinhart, Klems and
//                                                  window tables (below)
//   9  sums       array<f32>       storage, read_write
//  10  bsdf_words array<u32>       storage, read   BSDF materials (declared
//                                                  in bsdf_packed.wgsl)
//
// Entry points: sun_coefficients (the Cds matrix; see the end of the
// file) and trace_paths, @workgroup_size(64). Workgroup i (i = wid.x +
// wid.y * nwg.x) traces the samples items[i].first .. + count of the
// sender that items[i] carries and adds every path's end into row i of
// `sums` (rows items[i].senders of them, params.rows apart):
// sums[((i * rows + r) * bins + bin) * 3 + c] for the item's sender r,
// with its Kahan compensation at the same index plus items * rows * bins *
// 3; then, at 2 * items * rows * bins * 3 + i, the
// number of rays item i traced (a u32 stored by bitcast). The 64 lanes
// trace 64 paths at a time, each leaving its (bin, weight) record in workgroup memory; after a barrier
// lane l adds, in sample order, the records whose bin is l modulo 64. Each
// bin thus has exactly one writer and a fixed summation order: no atomics
// (WGSL has none for f32), and a run repeats bit for bit. Weights are
// throughputs of unit start weight; the host scales by pi / n (sensors) or
// 1 / n (rays) and sums the rows of a sender in f64.

// 64 bytes.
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

// 32 bytes: what a hit on original triangle i needs.
struct Shade {
    normal: vec3<f32>,  // bytes 0..12   unit plane normal (zero if degenerate)
    material: u32,      // bytes 12..16  index into `materials`
    bin: u32,           // bytes 16..20  receiver bin; NO_BIN none; PASS
                        //               passed through; WINDOW | w window w
    pad0: u32,          // bytes 20..32  padding
    pad1: u32,
    pad2: u32,
}

// 48 bytes. kind: 0 invisible, 1 emitter, 2 black, 3 ward, 4 trans,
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

// 48 bytes. items[0 .. params.items] are work items, one per workgroup;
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
// Distance a new ray starts from the surface it leaves (tracer.rs).
const RAY_EPSILON: f32 = 1e-4;

// ---- Random numbers: the PCG hash (pcg.wgsl, a bijection of u32), keyed
// by (seed, sender, sample) per path, then by dimension. ----

struct Rng {
    key: u32,
    dim: u32,
}

fn rng_new(sender: u32, sample: u32) -> Rng {
    var r: Rng;
    // Nested hashing: within one sender distinct samples get distinct keys
    // (pcg is a bijection).
    r.key = pcg_hash(pcg_hash(pcg_hash(pcg_hash(params.seed_lo) ^ params.seed_hi) ^ sender) ^ sample);
    r.dim = 0u;
    return r;
}

// The next number in [0, 1): 24 random bits.
fn rand(r: ptr<function, Rng>) -> f32 {
    (*r).dim += 1u;
    let h = pcg_hash((*r).key ^ pcg_hash((*r).dim * 0x9E3779B9u));
    return f32(h >> 8u) * (1.0 / 16777216.0);
}

// ---- Geometry helpers, as tracer.rs. ----

fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let l = length(v);
    if l > 0.0 {
        return v / l;
    }
    return vec3<f32>(0.0);
}

fn reflect_about(d: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return d - n * (2.0 * dot(d, n));
}

// Two unit vectors completing unit n to a right-handed frame.
struct Frame {
    a: vec3<f32>,
    b: vec3<f32>,
}

fn frame(n: vec3<f32>) -> Frame {
    var a = vec3<f32>(0.0, 0.0, 1.0);
    if abs(n.x) < 0.6 {
        a = vec3<f32>(1.0, 0.0, 0.0);
    } else if abs(n.y) < 0.6 {
        a = vec3<f32>(0.0, 1.0, 0.0);
    }
    let u = normalize(cross(a, n));
    var f: Frame;
    f.a = u;
    f.b = cross(n, u);
    return f;
}

fn cosine_sample(n: vec3<f32>, u: f32, v: f32) -> vec3<f32> {
    let f = frame(n);
    let r = sqrt(u);
    let phi = 2.0 * PI * v;
    return normalize(f.a * (r * cos(phi)) + f.b * (r * sin(phi)) + n * sqrt(max(1.0 - u, 0.0)));
}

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

// ---- Window receivers: Klems full basis (accel klems.rs, window.rs). ----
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
    let fb = kb + 9u + 145u + 4u * w;
    let d = -dir;
    let l = vec3<f32>(dot(d, sky[fb].xyz), dot(d, sky[fb + 1u].xyz), dot(d, sky[fb + 2u].xyz));
    if l.z <= 0.0 {
        return NO_BIN;
    }
    var ring = 0u;
    loop {
        if ring < 8u && l.z <= sky[kb + ring].x {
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
        let pb = kb + 9u + first;
        if !past_phi(sky[pb + k], l) {
            k = (k + count - 1u) % count;
        } else if past_phi(sky[pb + (k + 1u) % count], l) {
            k = (k + 1u) % count;
        }
    }
    return bitcast<u32>(sky[fb + 3u].x) + first + k;
}

// ---- Scattering, as tracer.rs and material.rs. ----

// Fresnel reflectance and transmittance of a thin pane (Material::glass_rt).
struct GlassRt {
    r: vec3<f32>,
    t: vec3<f32>,
}

fn glass_rt(tn: vec3<f32>, index: f32, cos_in: f32) -> GlassRt {
    let ci = clamp(abs(cos_in), 1e-9, 1.0);
    let n2 = index * index;
    let cos_t = sqrt(1.0 - 1.0 / n2 + ci * ci / n2);
    let r1e = pow((ci - index * cos_t) / (ci + index * cos_t), 2.0);
    let r1m = pow((1.0 / ci - index / cos_t) / (1.0 / ci + index / cos_t), 2.0);
    // pow(0, y) is undefined in WGSL: an opaque pane is handled apart.
    let tc = max(tn, vec3<f32>(0.0));
    let d = select(pow(max(tc, vec3<f32>(1e-30)), vec3<f32>(1.0 / cos_t)), vec3<f32>(0.0), tc <= vec3<f32>(0.0));
    let d2 = d * d;
    var g: GlassRt;
    g.t = 0.5 * (1.0 - r1e) * (1.0 - r1e) * d / (1.0 - r1e * r1e * d2)
        + 0.5 * (1.0 - r1m) * (1.0 - r1m) * d / (1.0 - r1m * r1m * d2);
    g.r = 0.5 * r1e * (1.0 + (1.0 - 2.0 * r1e) * d2) / (1.0 - r1e * r1e * d2)
        + 0.5 * r1m * (1.0 + (1.0 - 2.0 * r1m) * d2) / (1.0 - r1m * r1m * d2);
    return g;
}

fn sum3(v: vec3<f32>) -> f32 {
    return v.x + v.y + v.z;
}

fn max3(v: vec3<f32>) -> f32 {
    return max(max(v.x, v.y), v.z);
}

// One of up to four events, with probability proportional to its weight;
// index -1 when all are zero (tracer.rs choose).
struct Choice {
    index: i32,
    p: f32,
}

fn choose(r: ptr<function, Rng>, w: vec4<f32>) -> Choice {
    var c: Choice;
    c.index = -1;
    c.p = 0.0;
    let total = (w.x + w.y) + w.z + w.w;
    if total <= 0.0 {
        return c;
    }
    var x = rand(r) * total;
    for (var i = 0; i < 4; i++) {
        if x < w[i] && w[i] > 0.0 {
            c.index = i;
            c.p = w[i] / total;
            return c;
        }
        x -= w[i];
    }
    // Rounding left x past the end: the last event of positive weight.
    for (var i = 3; i >= 0; i--) {
        if w[i] > 0.0 {
            c.index = i;
            c.p = w[i] / total;
            return c;
        }
    }
    return c;
}

// Ward's isotropic lobe around the mirror direction (tracer.rs
// ward_sample); ok false when the sample leaves below the surface.
struct Lobe {
    dir: vec3<f32>,
    weight: f32,
    ok: bool,
}

fn ward_sample(d: vec3<f32>, n: vec3<f32>, alpha: f32, r: ptr<function, Rng>) -> Lobe {
    var l: Lobe;
    l.ok = false;
    l.weight = 0.0;
    l.dir = d;
    if alpha <= 1e-6 {
        l.dir = reflect_about(d, n);
        l.weight = 1.0;
        l.ok = true;
        return l;
    }
    let f = frame(n);
    let u1 = max(rand(r), 1e-30);
    let phi = 2.0 * PI * rand(r);
    let tan2 = -alpha * alpha * log(u1);
    let cos_h = 1.0 / sqrt(1.0 + tan2);
    let sin_h = sqrt(max(1.0 - cos_h * cos_h, 0.0));
    let h = f.a * (sin_h * cos(phi)) + f.b * (sin_h * sin(phi)) + n * cos_h;
    let i = -d;
    let hi = dot(h, i);
    if hi <= 0.0 {
        return l;
    }
    let o = h * (2.0 * hi) - i;
    let ci = dot(i, n);
    let co = dot(o, n);
    if co <= 0.0 || ci <= 0.0 {
        return l;
    }
    l.dir = o;
    l.weight = hi * cos_h * cos_h * cos_h * sqrt(co / ci);
    l.ok = true;
    return l;
}

// Where a path ended: a bin (NO_BIN: lost), its throughput, and the rays
// it traced.
struct End {
    bin: u32,
    w: vec3<f32>,
    rays: u32,
}

// Follows one path of unit start weight (tracer.rs TraceScene::path).
fn follow(origin0: vec3<f32>, dir0: vec3<f32>, diffuse0: u32, r: ptr<function, Rng>) -> End {
    var end: End;
    end.bin = NO_BIN;
    end.w = vec3<f32>(0.0);
    end.rays = 0u;
    var origin = origin0;
    var dir = dir0;
    var w = vec3<f32>(1.0);
    var diffuse_events = diffuse0;
    let black = params.black != 0u;
    for (var depth = 0u; depth < MAX_DEPTH; depth++) {
        var ray: Ray;
        ray.origin = origin;
        ray.tmin = RAY_EPSILON;
        ray.dir = dir;
        ray.tmax = FAR;
        var hit: Hit;
        hit.t = -1.0;
        hit.triangle = MISS;
        if params.geometry != 0u {
            hit = trace(ray, false);
        }
        end.rays += 1u;
        if hit.triangle == MISS {
            if params.sky_n > 0u {
                end.bin = sky_bin(dir);
                end.w = w;
            }
            return end;
        }
        let shade = shades[hit.triangle];
        let pos = origin + dir * hit.t;
        if shade.bin == PASS {
            // A sending window's own surface: straight on, nothing else.
            origin = pos;
            continue;
        }
        if shade.bin != NO_BIN {
            if (shade.bin & WINDOW) != 0u {
                end.bin = window_bin(shade.bin & ~WINDOW, dir);
            } else {
                end.bin = shade.bin;
            }
            end.w = w;
            return end;
        }
        var n = shade.normal;
        if dot(n, dir) > 0.0 {
            n = -n; // face the incoming path
        }
        let m = materials[shade.material];
        var new_dir = dir;
        var factor = vec3<f32>(1.0);
        var diffuse = false;
        switch m.kind {
            case 0u: {
                // Invisible: straight on.
            }
            case 3u: {
                // Ward: diffuse or the specular lobe.
                if black {
                    return end;
                }
                let c = choose(r, vec4<f32>(sum3(m.c0), sum3(m.c1), 0.0, 0.0));
                if c.index == 0 {
                    let u = rand(r);
                    let v = rand(r);
                    new_dir = cosine_sample(n, u, v);
                    factor = m.c0 / c.p;
                    diffuse = true;
                } else if c.index == 1 {
                    let lobe = ward_sample(dir, n, m.p0, r);
                    if !lobe.ok {
                        return end;
                    }
                    new_dir = lobe.dir;
                    factor = m.c1 * lobe.weight / c.p;
                } else {
                    return end;
                }
            }
            case 4u: {
                // Trans: diffuse, specular, diffuse or straight transmission.
                var d = m.c0;
                var s = m.p0;
                if black {
                    d = vec3<f32>(0.0);
                    s = 0.0;
                }
                let c = choose(r, vec4<f32>(sum3(d), 3.0 * s, sum3(m.c1), sum3(m.c2)));
                if c.index == 0 {
                    let u = rand(r);
                    let v = rand(r);
                    new_dir = cosine_sample(n, u, v);
                    factor = d / c.p;
                    diffuse = true;
                } else if c.index == 1 {
                    new_dir = reflect_about(dir, n);
                    factor = vec3<f32>(s / c.p);
                } else if c.index == 2 {
                    let u = rand(r);
                    let v = rand(r);
                    new_dir = cosine_sample(-n, u, v);
                    factor = m.c1 / c.p;
                    diffuse = true;
                } else if c.index == 3 {
                    factor = m.c2 / c.p;
                } else {
                    return end;
                }
            }
            case 5u: {
                // Glass: through or reflected (black keeps it transparent).
                let g = glass_rt(m.c0, m.p0, -dot(dir, n));
                var pr = sum3(g.r);
                var pt = sum3(g.t);
                if black {
                    pr = 0.0;
                    pt = 1.0;
                }
                if pr + pt <= 0.0 {
                    return end;
                }
                if rand(r) * (pr + pt) < pt {
                    factor = g.t * (pr + pt) / pt;
                } else {
                    new_dir = reflect_about(dir, n);
                    factor = g.r * (pr + pt) / pr;
                }
            }
            case 6u: {
                if black {
                    return end;
                }
                new_dir = reflect_about(dir, n);
                factor = m.c0;
            }
            case 7u: {
                // BSDF (tracer.rs, Material::Bsdf): its frame is +Z the
                // plane normal as the triangle is wound (Radiance's front,
                // not the side the path comes from), +Y the up vector made
                // perpendicular, +X = Y x Z.
                let z = shade.normal;
                let y = normalize_or_zero(m.c0 - z * dot(m.c0, z));
                if all(z == vec3<f32>(0.0)) || all(y == vec3<f32>(0.0)) {
                    return end;
                }
                let x = cross(y, z);
                // The path arrives from the viewer's side; the light comes
                // from the side it goes on to, and f is evaluated in that
                // physical order (pbsdf_sample).
                let v = -dir;
                let view = vec3<f32>(dot(v, x), dot(v, y), dot(v, z));
                let u = vec4<f32>(rand(r), rand(r), rand(r), rand(r));
                let s = pbsdf_sample(m.data, view, u);
                // Under the black override only transmission passes.
                if !s.ok || (black && s.light.z * view.z > 0.0) {
                    return end;
                }
                new_dir = x * s.light.x + y * s.light.y + z * s.light.z;
                factor = vec3<f32>(s.weight);
            }
            default: {
                // Emitter and black: the path ends, in no bin.
                return end;
            }
        }
        if diffuse {
            diffuse_events += 1u;
            if diffuse_events > params.bounces {
                return end;
            }
        }
        w *= factor;
        // Russian roulette below the weight limit: unbiased.
        let rel = max3(w);
        if rel < params.weight_limit {
            let survive = rel / params.weight_limit;
            if rand(r) >= survive {
                return end;
            }
            w /= survive;
        }
        origin = pos;
        dir = new_dir;
    }
    return end;
}

// A point on the sending window from two uniform numbers, area-uniform
// (window.rs Window::point). Its table at sky[params.window_base]: frame
// rows X, Y, Z, then x = the triangle count (u32 bits), then 3 entries
// per triangle, its vertices, the first with its cumulative area fraction
// in w.
fn window_point(u: f32, v: f32) -> vec3<f32> {
    let wb = params.window_base;
    let ntri = bitcast<u32>(sky[wb + 3u].x);
    var k = 0u;
    loop {
        if k + 1u < ntri && sky[wb + 4u + 3u * k].w < u {
            k += 1u;
        } else {
            break;
        }
    }
    var lo = 0.0;
    if k > 0u {
        lo = sky[wb + 4u + 3u * (k - 1u)].w;
    }
    let t = wb + 4u + 3u * k;
    let u1 = clamp((u - lo) / (sky[t].w - lo), 0.0, 1.0);
    let su = sqrt(u1);
    return sky[t].xyz * (1.0 - su) + sky[t + 1u].xyz * (su * (1.0 - v)) + sky[t + 2u].xyz * (su * v);
}

// Sample k of the item's sender: its first direction, then the path.
fn sample_path(s: Item, k: u32) -> End {
    var r = rng_new(s.sender, k);
    var end: End;
    end.bin = NO_BIN;
    end.w = vec3<f32>(0.0);
    end.rays = 0u;
    var dir: vec3<f32>;
    var diffuse = 0u;
    if s.kind == 0u {
        // Sensors stratify their hemisphere on a jittered nu x nv grid in
        // (sin^2 zenith, azimuth), as tracer.rs trace_sender.
        let nrm = normalize_or_zero(s.dir);
        if all(nrm == vec3<f32>(0.0)) {
            return end;
        }
        let nu = params.nu;
        let nv = params.nv;
        var u: f32;
        var v: f32;
        if k < nu * nv {
            u = (f32(k % nu) + rand(&r)) / f32(nu);
            v = (f32(k / nu) + rand(&r)) / f32(nv);
        } else {
            u = rand(&r);
            v = rand(&r);
        }
        dir = cosine_sample(nrm, u, v);
        diffuse = 1u;
    } else if s.kind == 2u {
        // A Klems patch of the sending window: stratified in (cos^2
        // theta, phi) as the sensors, a point on the window, and the path
        // against the light's way into the room (window.rs trace_window).
        let nu = params.nu;
        let nv = params.nv;
        var a: f32;
        var b: f32;
        if k < nu * nv {
            a = (f32(k % nu) + rand(&r)) / f32(nu);
            b = (f32(k / nu) + rand(&r)) / f32(nv);
        } else {
            a = rand(&r);
            b = rand(&r);
        }
        let c2 = s.origin.x - a * (s.origin.x - s.origin.y);
        let ct = sqrt(max(c2, 0.0));
        let st = sqrt(max(1.0 - c2, 0.0));
        var phi = s.origin.z + s.dir.x * b;
        // Keep the angle where the driver's sin and cos are accurate.
        if phi > PI {
            phi -= 2.0 * PI;
        }
        let wb = params.window_base;
        let travel = sky[wb].xyz * (st * cos(phi)) + sky[wb + 1u].xyz * (st * sin(phi)) + sky[wb + 2u].xyz * ct;
        let u = rand(&r);
        let v = rand(&r);
        return follow(window_point(u, v), -travel, 0u, &r);
    } else {
        dir = normalize_or_zero(s.dir);
    }
    if all(dir == vec3<f32>(0.0)) {
        return end;
    }
    return follow(s.origin, dir, diffuse, &r);
}

var<workgroup> rec_bin: array<u32, 64>;
var<workgroup> rec_row: array<u32, 64>;
var<workgroup> rec_w: array<vec3<f32>, 64>;
var<workgroup> rec_rays: array<u32, 64>;

fn kahan_add(i: u32, comp_base: u32, x: f32) {
    let c = sums[comp_base + i];
    let y = x - c;
    let s = sums[i];
    let t = s + y;
    sums[comp_base + i] = (t - s) - y;
    sums[i] = t;
}

@compute @workgroup_size(64)
fn trace_paths(@builtin(local_invocation_index) lid: u32,
               @builtin(workgroup_id) wid: vec3<u32>,
               @builtin(num_workgroups) nwg: vec3<u32>) {
    let wi = wid.x + wid.y * nwg.x;
    if wi >= params.items {
        return;
    }
    let item = items[wi];
    let comp_base = params.items * params.rows * params.bins * 3u;
    var rays = 0u; // lane 0's count of the item's rays
    for (var base = 0u; base < item.count; base += 64u) {
        var e: End;
        e.bin = NO_BIN;
        e.w = vec3<f32>(0.0);
        e.rays = 0u;
        var r = 0u;
        if base + lid < item.count {
            let q = item.first + base + lid;
            r = q / params.samples;
            e = sample_path(items[item.sender + r], q % params.samples);
        }
        rec_bin[lid] = e.bin;
        rec_row[lid] = r;
        rec_w[lid] = e.w;
        rec_rays[lid] = e.rays;
        workgroupBarrier();
        if lid == 0u {
            for (var j = 0u; j < 64u; j++) {
                rays += rec_rays[j];
            }
        }
        // Lane lid owns the bins congruent to it modulo 64: one writer per
        // bin, records added in sample order.
        for (var j = 0u; j < 64u; j++) {
            let b = rec_bin[j];
            if b != NO_BIN && b % 64u == lid {
                let w = rec_w[j];
                let at = ((wi * params.rows + rec_row[j]) * params.bins + b) * 3u;
                kahan_add(at, comp_base, w.x);
                kahan_add(at + 1u, comp_base, w.y);
                kahan_add(at + 2u, comp_base, w.z);
            }
        }
        workgroupBarrier();
    }
    if lid == 0u {
        sums[2u * comp_base + wi] = bitcast<f32>(rays);
    }
}

// ---- Sun coefficients (Cds; the CPU twin is trace/src/sun.rs) ----
//
// Entry point sun_coefficients, @workgroup_size(64): invocation i = gid.x +
// gid.y * 64 * nwg.x is the pair (sender i / bins, sun i % bins), bins being
// the number of suns. items[0 .. params.items] are the senders (origin,
// kind, dir); sky[j].xyz is the unit direction toward sun j, and sky[j].w
// the disk's solid angle. Each pair has its own output element,
// sums[i * 3 + c]: no accumulation. A sensor receives at its origin with
// its normal; a view ray follows glass, mirrors and invisible surfaces to
// the first diffuse one and takes its diffuse reflectance over pi. The
// shadow ray passes invisible surfaces, glass (Fresnel transmittance) and
// trans (straight-through part); anything else blocks.

struct Receiving {
    pos: vec3<f32>,
    normal: vec3<f32>,
    factor: vec3<f32>,
    // The direction a view ray arrived in (zero for a sensor).
    arrived: vec3<f32>,
    ok: bool,
}

fn receiving_point(s: Item) -> Receiving {
    var r: Receiving;
    r.ok = false;
    r.pos = s.origin;
    r.normal = normalize_or_zero(s.dir);
    r.factor = vec3<f32>(1.0);
    r.arrived = vec3<f32>(0.0);
    if s.kind == 0u {
        r.ok = true;
        return r;
    }
    var o = s.origin;
    var d = normalize_or_zero(s.dir);
    var w = vec3<f32>(1.0);
    if params.geometry == 0u || all(d == vec3<f32>(0.0)) {
        return r;
    }
    for (var depth = 0u; depth < MAX_DEPTH; depth++) {
        var ray: Ray;
        ray.origin = o;
        ray.tmin = RAY_EPSILON;
        ray.dir = d;
        ray.tmax = FAR;
        let hit = trace(ray, false);
        if hit.triangle == MISS {
            return r;
        }
        let shade = shades[hit.triangle];
        let pos = o + d * hit.t;
        var n = shade.normal;
        if dot(n, d) > 0.0 {
            n = -n;
        }
        let m = materials[shade.material];
        switch m.kind {
            case 0u: {}
            case 5u: {
                w *= glass_rt(m.c0, m.p0, -dot(d, n)).t;
            }
            case 6u: {
                w *= m.c0;
                d = reflect_about(d, n);
            }
            case 3u, 4u: {
                r.pos = pos;
                r.normal = n;
                r.factor = w * m.c0 / PI;
                r.arrived = d;
                r.ok = true;
                return r;
            }
            default: {
                return r;
            }
        }
        o = pos;
    }
    return r;
}

fn transmittance(point: vec3<f32>, dir: vec3<f32>, first_tmin: f32) -> vec3<f32> {
    var o = point;
    var tau = vec3<f32>(1.0);
    if params.geometry == 0u {
        return tau;
    }
    var tmin = first_tmin;
    for (var depth = 0u; depth < MAX_DEPTH; depth++) {
        var ray: Ray;
        ray.origin = o;
        ray.tmin = tmin;
        tmin = RAY_EPSILON;
        ray.dir = dir;
        ray.tmax = FAR;
        let hit = trace(ray, false);
        if hit.triangle == MISS {
            return tau;
        }
        let shade = shades[hit.triangle];
        let m = materials[shade.material];
        switch m.kind {
            case 0u: {}
            case 5u: {
                tau *= glass_rt(m.c0, m.p0, abs(dot(dir, shade.normal))).t;
            }
            case 4u: {
                tau *= m.c2;
            }
            default: {
                return vec3<f32>(0.0);
            }
        }
        if max3(tau) <= 0.0 {
            return vec3<f32>(0.0);
        }
        o += dir * hit.t;
    }
    return vec3<f32>(0.0);
}

@compute @workgroup_size(64)
fn sun_coefficients(@builtin(global_invocation_id) gid: vec3<u32>,
                    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * 64u * nwg.x;
    if i >= params.items * params.bins {
        return;
    }
    let item = items[i / params.bins];
    let rp = receiving_point(item);
    var v = vec3<f32>(0.0);
    let sun = sky[i % params.bins];
    let c = dot(rp.normal, sun.xyz);
    // A surface point's shadow rays start off the surface, toward the
    // side and the eye it is seen from, and test from a sixteenth of
    // RAY_EPSILON (as the CPU's sun.rs): from a wall-ceiling edge itself
    // they would skip the neighbouring surface and let the sun in.
    var start = rp.pos;
    var tmin = RAY_EPSILON;
    if any(rp.arrived != vec3<f32>(0.0)) {
        start = rp.pos + (rp.normal - rp.arrived) * RAY_EPSILON;
        tmin = RAY_EPSILON / 16.0;
    }
    if rp.ok && c > 0.0 {
        v = rp.factor * transmittance(start, sun.xyz, tmin) * (c * sun.w);
    }
    sums[i * 3u] = v.x;
    sums[i * 3u + 1u] = v.y;
    sums[i * 3u + 2u] = v.z;
}
