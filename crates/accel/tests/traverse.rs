//! Differential tests of the BVH: obvhs traversal against brute force, the
//! flat-buffer emulation of the WGSL kernel against obvhs (hit for hit),
//! and the WGSL itself validated by naga.

use daylight_accel::gpu::{emulate, GpuNode, GpuRay, MISS, SHADER};
use daylight_accel::{Accel, Mesh, Quality, Ray, Triangle};

/// Deterministic hash to [0, 1).
fn h(x: u64) -> f32 {
    hd(x) as f32
}

/// Deterministic hash to [0, 1), f64.
fn hd(mut x: u64) -> f64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 31;
    (x >> 40) as f64 / (1u64 << 24) as f64
}

/// A soup of `n` random small triangles in a 10 m cube, plus a big floor.
fn soup(n: usize, seed: u64) -> Mesh {
    let mut tris = Vec::new();
    for i in 0..n as u64 {
        let c = [0u64, 1, 2].map(|k| 10.0 * hd(seed ^ (i * 16 + k)));
        let v = [0u64, 1, 2].map(|j| {
            [0u64, 1, 2].map(|k| c[k as usize] + hd(seed ^ (i * 16 + 3 + 3 * j + k)) - 0.5)
        });
        tris.push(Triangle {
            v,
            primitive: i as u32,
            material: 0,
        });
    }
    tris.push(Triangle {
        v: [[-5.0, -5.0, 0.0], [15.0, -5.0, 0.0], [15.0, 15.0, 0.0]],
        primitive: n as u32,
        material: 1,
    });
    Mesh {
        triangles: tris,
        skipped: Vec::new(),
        shapes: Vec::new(),
    }
}

fn rays(n: usize, seed: u64) -> Vec<Ray> {
    (0..n as u64)
        .map(|i| {
            let o = [0u64, 1, 2].map(|k| 12.0 * h(seed ^ (i * 8 + k)) - 1.0);
            let z = 2.0 * h(seed ^ (i * 8 + 3)) - 1.0;
            let p = std::f32::consts::TAU * h(seed ^ (i * 8 + 4));
            let s = (1.0 - z * z).max(0.0).sqrt();
            let mut d = [s * p.cos(), s * p.sin(), z];
            // Some rays along the axes, to exercise zero direction components.
            if i % 17 == 0 {
                d = [0.0, 0.0, -1.0];
            } else if i % 19 == 0 {
                d = [1.0, 0.0, 0.0];
            }
            Ray::new(o, d, 0.0)
        })
        .collect()
}

#[test]
fn bvh_matches_brute_force() {
    for q in [Quality::Fast, Quality::Medium, Quality::High] {
        let accel = Accel::build(&soup(3000, 11), q);
        let mut hits = 0;
        for r in rays(3000, 5) {
            let a = accel.closest_hit(&r);
            let b = accel.closest_hit_brute(&r);
            match (a, b) {
                (Some(a), Some(b)) => {
                    assert_eq!(a.t, b.t, "{r:?}");
                    hits += 1;
                }
                (None, None) => {}
                _ => panic!("{q:?}: {r:?}: {a:?} vs {b:?}"),
            }
            assert_eq!(accel.any_hit(&r), b.is_some());
            // A ray stopped short of the hit sees nothing.
            if let Some(b) = b {
                let short = Ray {
                    tmax: b.t * 0.999,
                    ..r
                };
                assert!(accel.closest_hit(&short).is_none_or(|x| x.t <= short.tmax));
                assert_eq!(
                    accel.any_hit(&short),
                    accel.closest_hit_brute(&short).is_some()
                );
            }
        }
        assert!(hits > 1000, "{hits}");
    }
}

#[test]
fn emulation_matches_obvhs_hit_for_hit() {
    for n in [0, 1, 2, 7, 5000] {
        let mesh = if n == 0 {
            Mesh::default()
        } else {
            soup(n - 1, 3)
        };
        let accel = Accel::build(&mesh, Quality::Medium);
        let flat = accel.flatten().unwrap();
        for r in rays(4000, 9) {
            let g = GpuRay::from_ray(&r);
            let e = emulate(&flat, &g, false);
            let o = accel.closest_hit(&r);
            match o {
                Some(o) => {
                    assert_eq!(e.triangle, o.triangle, "n={n} {r:?}");
                    assert_eq!(e.t.to_bits(), o.t.to_bits(), "n={n} {r:?}");
                }
                None => assert_eq!(e.triangle, MISS, "n={n} {r:?}"),
            }
            let any = emulate(&flat, &g, true);
            assert_eq!(any.triangle != MISS, accel.any_hit(&r), "n={n}");
        }
    }
}

#[test]
fn flat_layout_is_consistent() {
    let accel = Accel::build(&soup(1000, 1), Quality::Medium);
    let flat = accel.flatten().unwrap();
    assert_eq!(flat.triangles.len(), 1001);
    let mut seen = vec![false; 1001];
    for t in &flat.triangles {
        assert!(!std::mem::replace(&mut seen[t.id as usize], true));
        assert_eq!(t.v0, accel.triangles[t.id as usize].v[0].map(|c| c as f32));
    }
    // Every leaf's triangles lie inside its box.
    for n in &flat.nodes {
        if n.count > 0 {
            for t in &flat.triangles[n.first as usize..(n.first + n.count) as usize] {
                for v in [t.v0, t.v1, t.v2] {
                    assert!((0..3).all(|k| v[k] >= n.min[k] && v[k] <= n.max[k]));
                }
            }
        }
    }
    let bytes: &[u8] = bytemuck::cast_slice::<GpuNode, u8>(&flat.nodes);
    assert_eq!(bytes.len(), 32 * flat.nodes.len());
    assert!(flat.depth() <= daylight_accel::gpu::STACK_SIZE);
}

#[test]
fn wgsl_validates_with_naga() {
    let shader = daylight_shaders::load(SHADER).unwrap();
    let src = shader.source();
    let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| {
        panic!("{}", e.emit_to_string(src));
    });
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
    let _ = info;
    let names: Vec<&str> = module
        .entry_points
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(names, ["closest_hit", "any_hit"]);
    for ep in &module.entry_points {
        assert_eq!(ep.workgroup_size, [64, 1, 1]);
    }
    // The WGSL structs have the Rust sizes.
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    for (handle, ty) in module.types.iter() {
        let want = match ty.name.as_deref() {
            Some("Node") => 32,
            Some("Tri") => 48,
            Some("Ray") => 32,
            Some("Hit") => 8,
            _ => continue,
        };
        assert_eq!(layouter[handle].size, want, "{:?}", ty.name);
    }
}

/// A ray through the edge two triangles share hits one of them, on the
/// CPU and in the shader's emulation (obvhs's own test misses both when a
/// barycentric coordinate comes out as -0.0).
#[test]
fn rays_through_a_shared_edge_hit() {
    let quad = |z: f64| {
        let (a, b, c, d) = (
            [-50.0, -50.0, z],
            [50.0, -50.0, z],
            [50.0, 50.0, z],
            [-50.0, 50.0, z],
        );
        [
            Triangle {
                v: [a, b, c],
                primitive: 0,
                material: 0,
            },
            Triangle {
                v: [a, c, d],
                primitive: 0,
                material: 0,
            },
        ]
    };
    let mesh = Mesh {
        triangles: quad(1.0).to_vec(),
        ..Mesh::default()
    };
    let accel = Accel::build(&mesh, Quality::Medium);
    let flat = accel.flatten().unwrap();
    for (o, d) in [
        ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([10.0, 10.0, 0.0], [0.0, 0.0, 1.0]),
        ([-3.0, -3.0, 2.0], [0.0, 0.0, -1.0]),
        ([-49.0, -49.0, 0.0], [0.0, 0.0, 1.0]),
    ] {
        let ray = Ray::new(o, d, 1e-4);
        let hit = accel.closest_hit(&ray);
        assert!(hit.is_some(), "CPU missed {o:?} {d:?}");
        assert!((hit.unwrap().t - 1.0).abs() < 1e-6);
        let g = emulate(&flat, &GpuRay::from_ray(&ray), false);
        assert_ne!(g.triangle, MISS, "emulated shader missed {o:?} {d:?}");
    }
}
