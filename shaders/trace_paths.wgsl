// requires: bvh_traverse.wgsl bsdf_packed.wgsl trace_layout.wgsl trace_sampling.wgsl trace_receivers.wgsl
//
// trace_paths.wgsl: Monte Carlo contribution tracing on the GPU, the twin of
// daylight-trace's TraceScene::trace (crates/trace/src/tracer.rs): the path
// kernel. Its layout (structs, bindings, constants) is trace_layout.wgsl's,
// its random numbers and scattering trace_sampling.wgsl's and its sky and
// window bins trace_receivers.wgsl's; it calls the traversal's `trace`
// (bvh_traverse.wgsl) and pbsdf_sample (bsdf_packed.wgsl, binding 10) for
// BSDF materials. The host side is daylight-trace's GpuTracer
// (crates/trace/src/gpu.rs).
//
// Entry point trace_paths, @workgroup_size(64) (gpu.rs WORKGROUP; the sun
// coefficients are trace_sun.wgsl's). Workgroup i (i = wid.x +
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

// Where a path ended: a bin (NO_BIN: lost), its throughput, and the rays
// it traced.
struct End {
    bin: u32,
    w: vec3<f32>,
    rays: u32,
}

// Follows one path of unit start weight from a sender's point (tracer.rs
// TraceScene::path): surfaces the point lies on are passed (lies_on).
fn follow(origin0: vec3<f32>, dir0: vec3<f32>, diffuse0: u32, r: ptr<function, Rng>) -> End {
    var end: End;
    end.bin = NO_BIN;
    end.w = vec3<f32>(0.0);
    end.rays = 0u;
    var origin = origin0;
    var off = vec3<f32>(0.0);
    var magnitude = 0.0;
    var start = true;
    var dir = dir0;
    var w = vec3<f32>(1.0);
    var diffuse_events = diffuse0;
    let black = params.black != 0u;
    for (var depth = 0u; depth < MAX_DEPTH; depth++) {
        if any(off != vec3<f32>(0.0)) {
            origin = offset_origin(origin, off, magnitude);
        }
        var ray: Ray;
        ray.origin = origin;
        ray.tmin = 0.0;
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
        magnitude = hit_magnitude(shade, origin, pos);
        if start && lies_on(shade.normal, hit.t, dir, magnitude) {
            // A surface the sender lies on: not seen.
            origin = pos;
            off = toward(shade.normal, dir);
            continue;
        }
        start = false;
        if shade.bin == PASS {
            // A sending window's own surface: straight on, nothing else.
            origin = pos;
            off = toward(shade.normal, dir);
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
        off = leave(shade.normal, dir, new_dir);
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
