// requires: shirley_chiu.wgsl pcg.wgsl
//
// bsdf_packed.wgsl: BSDF materials for the path tracer (trace_paths.wgsl),
// evaluated and importance-sampled from ONE storage buffer of u32 words
// (floats by bitcast): the tracer's other bindings leave room for only one
// more storage buffer per stage on a default device. Layout, sampling and
// its pdf are stated in daylight_bsdf::packed (crates/bsdf/src/packed.rs),
// whose PackedBsdf::sample is the CPU twin of pbsdf_sample; the evaluation's
// CPU twin is daylight_bsdf::flat::eval_flat, and bsdf_eval.wgsl runs
// pbsdf_eval itself for the test that compares the two. Names carry the pbsdf_ /
// PBSDF_ prefix: the file is concatenated with bsdf-free shaders that
// have their own PI, nodes and so on.
//
// Binding (group 0):
//   10  bsdf_words  array<u32>  storage, read
//       words 0 .. 36: the sampling basis (Klems full), per ring
//       cos(theta_lo), cos(theta_hi) (f32 bits), patch count, first patch;
//       then records, each starting where a material's `data` points:
//       words 0 .. 48 the four 12-word components (daylight_bsdf::flat::
//       GpuComponent; tree and ring indices count within the record's
//       sections), 48 nodes, 49 values, 50 rings, 51 table (first words,
//       relative to the record), 52 the defensive fraction (f32 bits),
//       53 the sampler (0 the table, 1 the trees' own slices), 54 .. 56
//       padding.

@group(0) @binding(10) var<storage, read> bsdf_words: array<u32>;

const PBSDF_NONE: u32 = 0xffffffffu;
const PBSDF_KIND_NONE: u32 = 0u;
const PBSDF_KIND_TREE3: u32 = 3u;
const PBSDF_KIND_KLEMS: u32 = 5u;
const PBSDF_BRANCH: u32 = 0xffffffffu;
const PBSDF_PATCHES: u32 = 145u;
const PBSDF_BINS: u32 = 290u;
const PBSDF_PI: f32 = 3.14159265358979;

// Word offsets within a record (the Rust twins, whose field offsets a CPU
// test compares with these: daylight_bsdf::packed::GpuRecord for the
// head, daylight_bsdf::flat::GpuComponent for a component and
// daylight_bsdf::flat::GpuRing for a Klems ring). The record starts with
// the four components, PBSDF_COMPONENT_WORDS each, then the section
// offsets; a component's kind is its word 0, a ring's theta_hi its word 0.
const PBSDF_COMPONENT_WORDS: u32 = 12u;
const PBSDF_C_FIRST: u32 = 1u;
const PBSDF_C_INC_RING: u32 = 2u;
const PBSDF_C_INC_NRINGS: u32 = 3u;
const PBSDF_C_OUT_RING: u32 = 4u;
const PBSDF_C_OUT_NRINGS: u32 = 5u;
const PBSDF_C_NINC: u32 = 6u;
const PBSDF_C_LAMBERTIAN: u32 = 7u;
const PBSDF_C_INCIDENT_INTERIOR: u32 = 8u;
const PBSDF_REC_NODES: u32 = 48u;
const PBSDF_REC_VALUES: u32 = 49u;
const PBSDF_REC_RINGS: u32 = 50u;
const PBSDF_REC_TABLE: u32 = 51u;
const PBSDF_REC_DEFENSIVE: u32 = 52u;
const PBSDF_REC_SAMPLER: u32 = 53u;
const PBSDF_RING_WORDS: u32 = 4u;
const PBSDF_RING_NPHIS: u32 = 1u;
const PBSDF_RING_FIRST: u32 = 2u;

fn pbsdf_f32(i: u32) -> f32 {
    return bitcast<f32>(bsdf_words[i]);
}

// ---- Evaluation (CPU twin daylight_bsdf::flat::eval_flat). ----

// A tree lookup in the record at `base`; `root` counts nodes.
fn pbsdf_tree_lookup(base: u32, root: u32, ndim: u32, pos: vec4<f32>) -> f32 {
    let nodes = base + bsdf_words[base + PBSDF_REC_NODES];
    let values = base + bsdf_words[base + PBSDF_REC_VALUES];
    var p = pos;
    var node = vec2<u32>(bsdf_words[nodes + 2u * root], bsdf_words[nodes + 2u * root + 1u]);
    var depth = 0u;
    loop {
        if (node.x != PBSDF_BRANCH || depth >= 64u) {
            break;
        }
        var n = 0u;
        for (var i = 0u; i < ndim; i = i + 1u) {
            let s = 2.0 * p[i];
            let t = select(0u, 1u, s >= 1.0);
            n = n | (t << i);
            p[i] = s - f32(t);
        }
        let at = nodes + 2u * (node.y + n);
        node = vec2<u32>(bsdf_words[at], bsdf_words[at + 1u]);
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
    return pbsdf_f32(values + node.y + n);
}

// The Klems patch of a basis-hemisphere direction, or PBSDF_NONE; rings
// are 4 words each (theta_hi degrees, count, first patch, padding).
fn pbsdf_klems_patch(base: u32, ring0: u32, nrings: u32, v: vec3<f32>) -> u32 {
    if (!(v.z >= 0.0)) {
        return PBSDF_NONE;
    }
    let rings = base + bsdf_words[base + PBSDF_REC_RINGS];
    let pol = degrees(acos(min(v.z, 1.0)));
    var azi = degrees(atan2(v.y, v.x));
    if (azi < 0.0) {
        azi = azi + 360.0;
    }
    for (var r = 0u; r < nrings; r = r + 1u) {
        let at = rings + PBSDF_RING_WORDS * (ring0 + r);
        let nphis = bsdf_words[at + PBSDF_RING_NPHIS];
        if (pol < pbsdf_f32(at)) {
            var k = u32(azi / 360.0 * f32(nphis) + 0.5);
            if (k >= nphis) {
                k = 0u;
            }
            return bsdf_words[at + PBSDF_RING_FIRST] + k;
        }
    }
    return PBSDF_NONE;
}

// f(inc, out) in 1/sr of the record at `base`, both unit and away from the
// surface in the BSDF frame (+Z Radiance's front).
fn pbsdf_eval(base: u32, inc: vec3<f32>, out: vec3<f32>) -> f32 {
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
    let c = base + PBSDF_COMPONENT_WORDS * s;
    let kind = bsdf_words[c];
    let first = bsdf_words[c + PBSDF_C_FIRST];
    var value = pbsdf_f32(c + PBSDF_C_LAMBERTIAN);
    if (kind == PBSDF_KIND_NONE) {
        return value;
    }
    // a transmission slot filled by reciprocity swaps the pair
    var i = inc;
    var o = out;
    if (s >= 2u && (bsdf_words[c + PBSDF_C_INCIDENT_INTERIOR] == 1u) != fi) {
        i = out;
        o = inc;
    }
    if (kind == PBSDF_KIND_KLEMS) {
        let ii = pbsdf_klems_patch(base, bsdf_words[c + PBSDF_C_INC_RING], bsdf_words[c + PBSDF_C_INC_NRINGS], vec3<f32>(-i.x, -i.y, abs(i.z)));
        let oo = pbsdf_klems_patch(base, bsdf_words[c + PBSDF_C_OUT_RING], bsdf_words[c + PBSDF_C_OUT_NRINGS], vec3<f32>(o.x, o.y, abs(o.z)));
        if (ii != PBSDF_NONE && oo != PBSDF_NONE) {
            let values = base + bsdf_words[base + PBSDF_REC_VALUES];
            value = value + pbsdf_f32(values + first + oo * bsdf_words[c + PBSDF_C_NINC] + ii);
        }
        return value;
    }
    return value + pbsdf_tree_value(base, kind, first, i, o);
}

// The tree value of component data (kind, root) for the pair (i, o) in the
// data's own order.
fn pbsdf_tree_value(base: u32, kind: u32, root: u32, i: vec3<f32>, o: vec3<f32>) -> f32 {
    var pos: vec4<f32>;
    var ndim = 4u;
    if (kind == PBSDF_KIND_TREE3) {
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
    return pbsdf_tree_lookup(base, root, ndim, pos);
}

// ---- Sampling (daylight_bsdf::packed states the pdfs). ----

// The light direction for a path arriving from `view`, and its weight
// f(light, view) |cos light| / pdf(light): the record's table sampler or,
// for tensor trees, their own slices.
fn pbsdf_sample(base: u32, view: vec3<f32>, u: vec4<f32>) -> PbsdfSample {
    if (bsdf_words[base + PBSDF_REC_SAMPLER] == 1u) {
        return pbsdf_tree_sample(base, view, u);
    }
    return pbsdf_table_sample(base, view, u);
}

// The ring of the sampling basis holding patch p (0 .. 144).
fn pbsdf_ring_of(p: u32) -> u32 {
    var r = 0u;
    loop {
        if (r < 8u && p >= bsdf_words[4u * (r + 1u) + 3u]) {
            r = r + 1u;
        } else {
            break;
        }
    }
    return r;
}

// The table bin of a view direction (light false: the patch of (x, y, |z|))
// or a light direction (the patch of (-x, -y, |z|)), side 0 for z > 0;
// PBSDF_NONE at exactly grazing or for NaN.
fn pbsdf_bin(v: vec3<f32>, light: bool) -> u32 {
    let z = abs(v.z);
    if (!(z > 0.0)) {
        return PBSDF_NONE;
    }
    var x = v.x;
    var y = v.y;
    if (light) {
        x = -x;
        y = -y;
    }
    var r = 0u;
    loop {
        if (r < 8u && !(z > pbsdf_f32(4u * r + 1u))) {
            r = r + 1u;
        } else {
            break;
        }
    }
    let n = bsdf_words[4u * r + 2u];
    var phi = atan2(y, x);
    if (phi < 0.0) {
        phi = phi + 2.0 * PBSDF_PI;
    }
    let k = u32(phi / (2.0 * PBSDF_PI) * f32(n) + 0.5) % n;
    return select(PBSDF_PATCHES, 0u, v.z > 0.0) + bsdf_words[4u * r + 3u] + k;
}

struct PbsdfSample {
    light: vec3<f32>,   // where the light comes from (BSDF frame, unit)
    weight: f32,        // f(light, view) |cos light| / pdf(light)
    ok: bool,           // false: nothing scatters (the path ends)
}

// The sample of `light` drawn with density p per unit projected solid
// angle: weight f(light, view) / p, none where p is not positive.
fn pbsdf_weighted(base: u32, view: vec3<f32>, light: vec3<f32>, p: f32) -> PbsdfSample {
    var s: PbsdfSample;
    s.ok = false;
    s.weight = 0.0;
    s.light = view;
    if (!(p > 0.0)) {
        return s;
    }
    s.light = light;
    s.weight = pbsdf_eval(base, light, view) / p;
    s.ok = true;
    return s;
}

// The light direction for a path arriving from `view` (BSDF frame, unit,
// away from the surface) from four uniform numbers: with probability eps a
// cosine-weighted direction on a side drawn 1/2 each, else a table bin
// from the view's row and a direction uniform in projected solid angle
// within it. Density per unit projected solid angle
//   p = (1 - eps) P(bin) / omega(bin) + eps / (2 pi),
// so the weight f |cos| / (p |cos|) is f / p (daylight_bsdf::packed).
fn pbsdf_table_sample(base: u32, view: vec3<f32>, u: vec4<f32>) -> PbsdfSample {
    var s: PbsdfSample;
    s.ok = false;
    s.weight = 0.0;
    s.light = view;
    let vb = pbsdf_bin(view, false);
    if (vb == PBSDF_NONE) {
        return s;
    }
    let row = base + bsdf_words[base + PBSDF_REC_TABLE] + vb * PBSDF_BINS;
    let has = pbsdf_f32(row + PBSDF_BINS - 1u) > 0.0;
    var eps = 1.0;
    if (has) {
        eps = pbsdf_f32(base + PBSDF_REC_DEFENSIVE);
    }
    var light: vec3<f32>;
    if (u.x < eps) {
        var side = -1.0;
        if (u.y < 0.5) {
            side = 1.0;
        }
        let r = sqrt(u.z);
        let phi = 2.0 * PBSDF_PI * u.w;
        light = vec3<f32>(r * cos(phi), r * sin(phi), side * sqrt(max(1.0 - u.z, 0.0)));
    } else {
        // The first bin whose running sum exceeds u.y: never a bin of zero
        // weight, and the last sum is exactly 1 > u.y.
        var lo = 0u;
        var hi = PBSDF_BINS - 1u;
        loop {
            if (lo >= hi) {
                break;
            }
            let mid = (lo + hi) / 2u;
            if (pbsdf_f32(row + mid) <= u.y) {
                lo = mid + 1u;
            } else {
                hi = mid;
            }
        }
        let lp = lo % PBSDF_PATCHES;
        let r = pbsdf_ring_of(lp);
        let n = bsdf_words[4u * r + 2u];
        let k = f32(lp - bsdf_words[4u * r + 3u]);
        let clo = pbsdf_f32(4u * r);
        let chi = pbsdf_f32(4u * r + 1u);
        let c2 = clo * clo + (chi * chi - clo * clo) * u.z;
        let ct = sqrt(max(c2, 0.0));
        let st = sqrt(max(1.0 - c2, 0.0));
        var phi = 2.0 * PBSDF_PI * u.w;
        if (n > 1u) {
            phi = 2.0 * PBSDF_PI * (k + u.w - 0.5) / f32(n);
        }
        // Keep the angle where the driver's sin and cos are accurate.
        if (phi > PBSDF_PI) {
            phi = phi - 2.0 * PBSDF_PI;
        }
        var z = ct;
        if (lo >= PBSDF_PATCHES) {
            z = -ct;
        }
        light = vec3<f32>(-(st * cos(phi)), -(st * sin(phi)), z);
    }
    // The density is that of the direction's own bin, whichever branch drew it.
    let lb = pbsdf_bin(light, true);
    if (lb == PBSDF_NONE) {
        return s;
    }
    var step = pbsdf_f32(row + lb);
    if (lb > 0u) {
        step = step - pbsdf_f32(row + lb - 1u);
    }
    let r = pbsdf_ring_of(lb % PBSDF_PATCHES);
    let clo = pbsdf_f32(4u * r);
    let chi = pbsdf_f32(4u * r + 1u);
    let omega = PBSDF_PI * (clo * clo - chi * chi) / f32(bsdf_words[4u * r + 2u]);
    var p = eps / (2.0 * PBSDF_PI);
    if (has) {
        p = p + (1.0 - eps) * step / omega;
    }
    return pbsdf_weighted(base, view, light, p);
}

// ---- Tree sampling: Bsdf::sampler(view) of the CPU (crates/bsdf/src/
// bsdf.rs), over the same strategies with the same pdf, so the GPU's paths
// have the CPU's expectation whatever the data (reciprocal or not). ----


// One tree component's slice for a view: its total sum of value x cell
// area (the hemispherical total over pi) and one cell drawn in proportion
// to value x area (weighted reservoir sampling in one pass), as its lower
// corner and width in the free coordinates. ok false on a stack overflow
// (never for a packed tree: see PBSDF_STACK).
struct PbsdfSlice {
    total: f32,
    corner: vec2<f32>,
    size: f32,
    ok: bool,
}

// Entries of the slice walk's stack: each branch level adds 3, so trees of
// up to 10 branch levels (cells of 1/1024) fit; daylight_bsdf::packed
// refuses deeper ones when it packs them (MAX_TREE_DEPTH).
const PBSDF_STACK: u32 = 32u;

// The slice of the tree (kind, root) at `fixed` (the fixed coordinates in
// their dimensions, the others ignored): reverse false fixes the first
// ndim - 2 dimensions (the incident ones) and frees the last two; true
// (4D trees only) fixes the last two and frees the first two.
fn pbsdf_slice(base: u32, kind: u32, root: u32, fixed: vec4<f32>, reverse: bool, key: u32) -> PbsdfSlice {
    var out: PbsdfSlice;
    out.total = 0.0;
    out.corner = vec2<f32>(0.0);
    out.size = 0.0;
    out.ok = true;
    var ndim = 4u;
    if (kind == PBSDF_KIND_TREE3) {
        ndim = 3u;
    }
    var f0 = ndim - 2u;
    if (reverse) {
        f0 = 0u;
    }
    let f1 = f0 + 1u;
    let nodes = base + bsdf_words[base + PBSDF_REC_NODES];
    let values = base + bsdf_words[base + PBSDF_REC_VALUES];
    var st_node: array<u32, PBSDF_STACK>;
    var st_p: array<vec4<f32>, PBSDF_STACK>;
    var st_c: array<vec3<f32>, PBSDF_STACK>; // free corner x, y and width
    var top = 1u;
    st_node[0] = root;
    st_p[0] = fixed;
    st_c[0] = vec3<f32>(0.0, 0.0, 1.0);
    var seen = 0u;
    loop {
        if (top == 0u) {
            break;
        }
        top = top - 1u;
        let at = nodes + 2u * st_node[top];
        let log2 = bsdf_words[at];
        let first = bsdf_words[at + 1u];
        var p = st_p[top];
        let c = st_c[top];
        if (log2 == PBSDF_BRANCH) {
            // The fixed coordinates choose their child bits, as a lookup;
            // the two free ones take all four combinations.
            var bits = 0u;
            for (var i = 0u; i < ndim; i = i + 1u) {
                if (i != f0 && i != f1) {
                    let s = 2.0 * p[i];
                    let t = select(0u, 1u, s >= 1.0);
                    bits = bits | (t << i);
                    p[i] = s - f32(t);
                }
            }
            if (top + 4u > PBSDF_STACK) {
                out.ok = false;
                return out;
            }
            let half = 0.5 * c.z;
            for (var q = 0u; q < 4u; q = q + 1u) {
                let a = q & 1u;
                let b = q >> 1u;
                st_node[top] = first + (bits | (a << f0) | (b << f1));
                st_p[top] = p;
                st_c[top] = vec3<f32>(c.x + f32(a) * half, c.y + f32(b) * half, half);
                top = top + 1u;
            }
        } else {
            let res = 1u << log2;
            let cell = c.z / f32(res);
            // The leaf index with the free coordinates at 0 (last
            // dimension fastest), then each free cell's.
            var n0 = 0u;
            var t = 0u;
            for (var j = 0u; j < ndim; j = j + 1u) {
                let i = ndim - 1u - j;
                if (i != f0 && i != f1) {
                    let k = min(u32(f32(res) * p[i]), res - 1u);
                    n0 = n0 + (k << t);
                }
                t = t + log2;
            }
            let s0 = log2 * (ndim - 1u - f0);
            let s1 = log2 * (ndim - 1u - f1);
            for (var a = 0u; a < res; a = a + 1u) {
                for (var b = 0u; b < res; b = b + 1u) {
                    let v = pbsdf_f32(values + first + n0 + (a << s0) + (b << s1));
                    let w = max(v, 0.0) * cell * cell;
                    if (w > 0.0) {
                        out.total = out.total + w;
                        seen = seen + 1u;
                        // Kept with probability w / (running total): the
                        // survivor is drawn in proportion to w.
                        let h = pcg_hash(key ^ pcg_hash(seen * 0x9E3779B9u));
                        let x = f32(h >> 8u) * (1.0 / 16777216.0);
                        if (x * out.total < w) {
                            out.corner = vec2<f32>(c.x + f32(a) * cell, c.y + f32(b) * cell);
                            out.size = cell;
                        }
                    }
                }
            }
        }
    }
    return out;
}

// A Shirley-Chiu square point as a direction on the side of sign `side`.
fn pbsdf_square_dir(sx: f32, sy: f32, side: f32) -> vec3<f32> {
    let d = square_to_disk(sx, sy);
    let z = sqrt(max(1.0 - d.x * d.x - d.y * d.y, 0.0));
    return vec3<f32>(d.x, d.y, z * side);
}

// Rotated about +Z by `angle`.
fn pbsdf_spin(v: vec3<f32>, angle: f32) -> vec3<f32> {
    let s = sin(angle);
    let c = cos(angle);
    return vec3<f32>(v.x * c - v.y * s, v.y * c + v.x * s, v.z);
}

// The non-diffuse strategy of one slot for the view (Component::
// hemispherical and Bsdf::component_cdf): the slice, empty where the CPU
// has none (no tree; a reversed or past-grazing isotropic one).
fn pbsdf_strategy(base: u32, slot: u32, view: vec3<f32>, key: u32) -> PbsdfSlice {
    var none: PbsdfSlice;
    none.total = 0.0;
    none.corner = vec2<f32>(0.0);
    none.size = 0.0;
    none.ok = true;
    let c = base + PBSDF_COMPONENT_WORDS * slot;
    let kind = bsdf_words[c];
    if (kind != PBSDF_KIND_TREE3 && kind != 4u) {
        return none;
    }
    let reverse = slot >= 2u && (bsdf_words[c + PBSDF_C_INCIDENT_INTERIOR] == 1u) != (view.z > 0.0);
    var fixed: vec4<f32>;
    if (kind == PBSDF_KIND_TREE3) {
        let r = (0.5 - 1e-6) - 0.5 * sqrt(view.x * view.x + view.y * view.y);
        if (reverse || r < 0.0) {
            return none;
        }
        fixed = vec4<f32>(r, 0.0, 0.0, 0.0);
    } else if (reverse) {
        let q = disk_to_square(view.x, view.y);
        fixed = vec4<f32>(0.0, 0.0, q.x, q.y);
    } else {
        let q = disk_to_square(-view.x, -view.y);
        fixed = vec4<f32>(q.x, q.y, 0.0, 0.0);
    }
    return pbsdf_slice(base, kind, bsdf_words[c + PBSDF_C_FIRST], fixed, reverse, key);
}

// Tensor trees: the CPU's Sampler::sample and Sampler::pdf for inc = view.
// Strategies in proportion to their hemispherical totals (over pi):
// reflection tree, transmission tree (the view's slot, reciprocity filled,
// reversed when the data are for the other side), Lambertian reflection
// and transmission. A tree strategy draws a slice cell in proportion to
// value x area and a point uniform in it (uniform in projected solid
// angle: the square-to-disk map preserves area); a Lambertian one a
// cosine-weighted direction. Density per unit projected solid angle, over
// the strategies on the light's side with a positive total:
//   p(light) = (value(view, light) [tree strategy] + lambertian) / total,
// value in the component's own order, total = the sum of the four totals.
// Weight f(light, view) / p(light), f in the physical order.
fn pbsdf_tree_sample(base: u32, view: vec3<f32>, u: vec4<f32>) -> PbsdfSample {
    var s: PbsdfSample;
    s.ok = false;
    s.weight = 0.0;
    s.light = view;
    if (!(abs(view.z) > 0.0)) {
        return s;
    }
    let front = view.z > 0.0;
    var side = -1.0;
    var rs = 1u;
    var ts = 3u;
    if (front) {
        side = 1.0;
        rs = 0u;
        ts = 2u;
    }
    let key = pcg_hash(bitcast<u32>(u.y));
    let rt = pbsdf_strategy(base, rs, view, key);
    let tt = pbsdf_strategy(base, ts, view, key ^ 0x5bd1e995u);
    if (!rt.ok || !tt.ok) {
        return s;
    }
    let lr = pbsdf_f32(base + PBSDF_COMPONENT_WORDS * rs + PBSDF_C_LAMBERTIAN);
    let lt = pbsdf_f32(base + PBSDF_COMPONENT_WORDS * ts + PBSDF_C_LAMBERTIAN);
    let w = vec4<f32>(rt.total, tt.total, lr, lt);
    let total = (w.x + w.y) + (w.z + w.w);
    if (!(total > 0.0)) {
        return s;
    }
    // The strategy: the first whose running sum exceeds u.x * total (a
    // zero one is never taken).
    var pick = 3u;
    var x = u.x * total;
    for (var k = 0u; k < 4u; k = k + 1u) {
        if (x < w[k] && w[k] > 0.0) {
            pick = k;
            break;
        }
        x = x - w[k];
    }
    if (!(w[pick] > 0.0)) {
        for (var k = 3; k >= 0; k = k - 1) {
            if (w[k] > 0.0) {
                pick = u32(k);
                break;
            }
        }
    }
    var light: vec3<f32>;
    if (pick == 0u || pick == 1u) {
        var cell = rt;
        var out_side = side;
        if (pick == 1u) {
            cell = tt;
            out_side = -side;
        }
        var corner = cell.corner;
        let c = base + PBSDF_COMPONENT_WORDS * select(rs, ts, pick == 1u);
        let reverse = pick == 1u && (bsdf_words[c + PBSDF_C_INCIDENT_INTERIOR] == 1u) != front;
        if (reverse) {
            // Free incident coordinates of (-x, -y): point-symmetric.
            corner = vec2<f32>(1.0) - corner - vec2<f32>(cell.size);
        }
        light = pbsdf_square_dir(corner.x + u.z * cell.size, corner.y + u.w * cell.size, out_side);
        if (bsdf_words[c] == PBSDF_KIND_TREE3) {
            light = pbsdf_spin(light, atan2(-view.y, -view.x));
        }
    } else if (pick == 2u) {
        light = pbsdf_square_dir(u.z, u.w, side);
    } else {
        light = pbsdf_square_dir(u.z, u.w, -side);
    }
    light = normalize(light);
    if (!(abs(light.z) > 0.0)) {
        return s;
    }
    // The density of the mixture at the light, whatever branch drew it.
    let same = (light.z > 0.0) == front;
    var p = 0.0;
    if (same) {
        if (rt.total > 0.0) {
            let c = base + PBSDF_COMPONENT_WORDS * rs;
            p = p + pbsdf_tree_value(base, bsdf_words[c], bsdf_words[c + PBSDF_C_FIRST], view, light);
        }
        if (lr > 0.0) {
            p = p + lr;
        }
    } else {
        if (tt.total > 0.0) {
            let c = base + PBSDF_COMPONENT_WORDS * ts;
            if ((bsdf_words[c + PBSDF_C_INCIDENT_INTERIOR] == 1u) != front) {
                p = p + pbsdf_tree_value(base, bsdf_words[c], bsdf_words[c + PBSDF_C_FIRST], light, view);
            } else {
                p = p + pbsdf_tree_value(base, bsdf_words[c], bsdf_words[c + PBSDF_C_FIRST], view, light);
            }
        }
        if (lt > 0.0) {
            p = p + lt;
        }
    }
    // Hemispherical totals are pi times the slices' sums: the densities
    // per unit projected solid angle are value / (pi total).
    p = p / (PBSDF_PI * total);
    return pbsdf_weighted(base, view, light, p);
}
