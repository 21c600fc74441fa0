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
    // The magnitude its shadow rays' offset is relative to.
    magnitude: f32,
    ok: bool,
}

fn receiving_point(s: Item) -> Receiving {
    var r: Receiving;
    r.ok = false;
    r.pos = s.origin;
    r.normal = normalize_or_zero(s.dir);
    r.factor = vec3<f32>(1.0);
    r.arrived = vec3<f32>(0.0);
    r.magnitude = 0.0;
    if s.kind == 0u {
        r.ok = true;
        return r;
    }
    var d = normalize_or_zero(s.dir);
    var o = s.origin;
    var start = true;
    var w = vec3<f32>(1.0);
    if params.geometry == 0u || all(d == vec3<f32>(0.0)) {
        return r;
    }
    for (var depth = 0u; depth < MAX_DEPTH; depth++) {
        var ray: Ray;
        ray.origin = o;
        ray.tmin = 0.0;
        ray.dir = d;
        ray.tmax = FAR;
        let hit = trace(ray, false);
        if hit.triangle == MISS {
            return r;
        }
        let shade = shades[hit.triangle];
        let pos = o + d * hit.t;
        let magnitude = hit_magnitude(shade, o, pos);
        var n = shade.normal;
        if dot(n, d) > 0.0 {
            n = -n;
        }
        if start && lies_on(n, hit.t, d, magnitude) {
            // The surface the view point lies on (sun.rs receiving_point).
            o = offset_origin(pos, -n, magnitude);
            continue;
        }
        start = false;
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
                r.magnitude = magnitude;
                r.ok = true;
                return r;
            }
            default: {
                return r;
            }
        }
        // Through (n faces the arrival side) or, off a mirror, back
        // (sun.rs receiving_point).
        o = offset_origin(pos, toward(n, d), magnitude);
    }
    return r;
}

// From a point already moved off its surface (offset_origin), or from a
// sender's point (sender: surfaces it lies on are passed).
fn transmittance(point: vec3<f32>, dir: vec3<f32>, sender: bool) -> vec3<f32> {
    var o = point;
    var start = sender;
    var tau = vec3<f32>(1.0);
    if params.geometry == 0u {
        return tau;
    }
    for (var depth = 0u; depth < MAX_DEPTH; depth++) {
        var ray: Ray;
        ray.origin = o;
        ray.tmin = 0.0;
        ray.dir = dir;
        ray.tmax = FAR;
        let hit = trace(ray, false);
        if hit.triangle == MISS {
            return tau;
        }
        let shade = shades[hit.triangle];
        let pos = o + dir * hit.t;
        let magnitude = hit_magnitude(shade, o, pos);
        let next = offset_origin(pos, toward(shade.normal, dir), magnitude);
        if start && lies_on(shade.normal, hit.t, dir, magnitude) {
            o = next;
            continue;
        }
        start = false;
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
        o = next;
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
    // Shadow rays start at a sensor's point (not seeing the surface it lies
    // on); a surface point's leave toward the side and the eye it is seen
    // from (the normal minus the arrival direction, as the CPU's sun.rs):
    // from a wall-ceiling edge, the normal alone could start behind the
    // neighbouring surface.
    let sensor = all(rp.arrived == vec3<f32>(0.0));
    var start = rp.pos;
    if !sensor {
        start = offset_origin(rp.pos, rp.normal - rp.arrived, rp.magnitude);
    }
    if rp.ok && c > 0.0 {
        v = rp.factor * transmittance(start, sun.xyz, sensor) * (c * sun.w);
    }
    sums[i * 3u] = v.x;
    sums[i * 3u + 1u] = v.y;
    sums[i * 3u + 2u] = v.z;
}
