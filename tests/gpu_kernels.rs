//! The WGSL kernels of other crates run on the GPU (lavapipe on CI)
//! against their CPU references: BVH traversal (shaders/bvh_traverse.wgsl)
//! against obvhs's traversal.

use std::path::Path;

use daylight::gpu::{Binding, GpuContext, Kernel};
use daylight_accel::gpu::{GpuHit, GpuRay, BVH_TRAVERSE_WGSL, WORKGROUP_SIZE};
use daylight_accel::{mesh_scene, Accel, Quality, Ray, Tessellation};
use daylight_scene::{parse_files, ParseOptions};

/// Deterministic rays from inside and around the demo room.
fn rays(n: usize) -> Vec<Ray> {
    let mut s = 0x2545F4914F6CDD1Du64;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f32 / (1u64 << 53) as f32
    };
    (0..n)
        .map(|_| {
            let o = [-1.0 + 6.0 * u(), -1.0 + 7.0 * u(), -0.5 + 4.0 * u()];
            let z = 2.0 * u() - 1.0;
            let phi = std::f32::consts::TAU * u();
            let r = (1.0 - z * z).sqrt();
            Ray::new(o, [r * phi.cos(), r * phi.sin(), z], 1e-4)
        })
        .collect()
}

#[test]
fn bvh_traversal_on_the_gpu_equals_the_cpu() {
    let Some(ctx) = GpuContext::for_tests() else {
        return;
    };
    let room = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo-room/room.rad");
    let scene = parse_files(&[room], &ParseOptions::default()).unwrap();
    let accel = Accel::build(
        &mesh_scene(&scene, &Tessellation::default()),
        Quality::Medium,
    );
    let flat = accel.flatten().unwrap();
    let rays = rays(20_000);
    let gpu_rays: Vec<GpuRay> = rays.iter().map(GpuRay::from_ray).collect();
    let kernel = Kernel::new(&ctx, "bvh_traverse.wgsl", BVH_TRAVERSE_WGSL, "closest_hit").unwrap();
    let groups = (rays.len() as u32).div_ceil(WORKGROUP_SIZE);
    let out = kernel
        .run(
            &[
                Binding::Input(bytemuck::cast_slice(&flat.nodes)),
                Binding::Input(bytemuck::cast_slice(&flat.triangles)),
                Binding::Input(bytemuck::cast_slice(&gpu_rays)),
                Binding::Output((rays.len() * std::mem::size_of::<GpuHit>()) as u64),
            ],
            [groups, 1, 1],
        )
        .unwrap();
    let hits: &[GpuHit] = bytemuck::cast_slice(&out);
    let (mut same, mut differ) = (0, 0);
    for (r, h) in rays.iter().zip(hits) {
        let cpu = accel.closest_hit(r);
        let gpu = h.to_hit();
        match (cpu, gpu) {
            (None, None) => same += 1,
            (Some(a), Some(b)) if a.triangle == b.triangle => {
                assert!(
                    (a.t - b.t).abs() <= 1e-4 * a.t.max(1e-3),
                    "t {} vs {}",
                    a.t,
                    b.t
                );
                same += 1;
            }
            // Rays through an edge shared by two triangles may pick either.
            (Some(a), Some(b)) if (a.t - b.t).abs() <= 1e-4 * a.t.max(1e-3) => same += 1,
            _ => differ += 1,
        }
    }
    eprintln!(
        "GPU {}: {same} rays agree, {differ} differ",
        ctx.adapter_name()
    );
    assert!(
        differ <= rays.len() / 1000,
        "{differ} of {} rays differ",
        rays.len()
    );
}
