// requires: bvh_traverse.wgsl trace_layout.wgsl trace_sampling.wgsl
//
// trace_sun.wgsl: the tracer's second entry point, the sun coefficients
// (Cds), on the layout of trace_layout.wgsl.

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
