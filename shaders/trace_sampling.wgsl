// requires: pcg.wgsl trace_layout.wgsl
//
// trace_sampling.wgsl: the tracer's random numbers, geometry helpers and
// scattering lobes, shared by the path kernel (trace_paths.wgsl) and the
// sun coefficients (trace_sun.wgsl). CPU twins: crates/trace/src/tracer.rs
// and material.rs, as each function says.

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
