//! The WGSL kernels of other crates run on the GPU (lavapipe on CI)
//! against their CPU references: BVH traversal (shaders/bvh_traverse.wgsl)
//! against obvhs's traversal.

use daylight::gpu::{Binding, Kernel};
use daylight_accel::gpu::{GpuHit, GpuRay, SHADER, WORKGROUP_SIZE};
use daylight_accel::{mesh_scene, Accel, Quality, Ray, Tessellation};
use daylight_scene::{parse_files, ParseOptions};

/// A deterministic xorshift stream of uniform numbers in [0, 1).
fn uniform(seed: u64) -> impl FnMut() -> f32 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f32 / (1u64 << 53) as f32
    }
}

/// Deterministic rays from inside and around the demo room.
fn rays(n: usize) -> Vec<Ray> {
    let mut u = uniform(0x2545F4914F6CDD1D);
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
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
        return;
    };
    let room = daylight_testkit::demo_room().join("room.rad");
    let scene = parse_files(&[room], &ParseOptions::default()).unwrap();
    let accel = Accel::build(
        &mesh_scene(&scene, &Tessellation::default()),
        Quality::Medium,
    );
    let flat = accel.flatten().unwrap();
    let rays = rays(20_000);
    let gpu_rays: Vec<GpuRay> = rays.iter().map(GpuRay::from_ray).collect();
    let kernel = Kernel::load(&ctx, SHADER, "closest_hit").unwrap();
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

#[test]
fn bsdf_evaluation_on_the_gpu_equals_the_cpu() {
    use daylight_bsdf::flat::{eval_flat, GpuParams, GpuQuery, SHADER, WORKGROUP_SIZE};
    use daylight_bsdf::packed::{pack, PackedBsdf};
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
        return;
    };
    let kernel = Kernel::load(&ctx, SHADER, "eval_main").unwrap();
    let dir = daylight_testkit::Fixtures::Bsdf.dir();
    let mut files = 0;
    for name in [
        "blinds30.xml",
        "blinds_20deg_t45_tensortree4.xml",
        "sawtooth_klems_genBSDF.xml",
        "simple_tensor_d2_trans.xml",
        "simple_tensor_d3_t3_refl.xml",
        "simple_tensor_spot_trans.xml",
        "testBSDF_tensortree_t3.xml",
    ] {
        let bsdf = daylight_bsdf::Bsdf::load(dir.join(name)).unwrap();
        // The shader evaluates the packed record, as the path tracer does.
        let packed = PackedBsdf::new(&bsdf).unwrap();
        let (words, offsets) = pack(&[&packed], 128 << 20).unwrap();
        let flat = &packed.flat;
        // Directions on both sides, grazing ones included.
        let mut u = uniform(0x9E3779B97F4A7C15);
        let mut dir3 = |side: f32| {
            let z = side * (0.001 + 0.999 * u());
            let phi = std::f32::consts::TAU * u();
            let r = (1.0 - z * z).max(0.0).sqrt();
            [r * phi.cos(), r * phi.sin(), z]
        };
        let queries: Vec<GpuQuery> = (0..4096)
            .map(|i| {
                let a = dir3(if i % 2 == 0 { 1.0 } else { -1.0 });
                let b = dir3(if i % 3 == 0 { 1.0 } else { -1.0 });
                GpuQuery {
                    inc: [a[0], a[1], a[2], 0.0],
                    out: [b[0], b[1], b[2], 0.0],
                }
            })
            .collect();
        let params = GpuParams {
            count: queries.len() as u32,
            base: offsets[0],
            pad: [0; 2],
        };
        // Bindings by number (flat::binding); 1 to 4 and 7 to 9 unused.
        let out = kernel
            .run(
                &[
                    Binding::Uniform(bytemuck::bytes_of(&params)),
                    Binding::Unused,
                    Binding::Unused,
                    Binding::Unused,
                    Binding::Unused,
                    Binding::Input(bytemuck::cast_slice(&queries)),
                    Binding::Output((queries.len() * 4) as u64),
                    Binding::Unused,
                    Binding::Unused,
                    Binding::Unused,
                    Binding::Input(bytemuck::cast_slice(&words)),
                ],
                [(queries.len() as u32).div_ceil(WORKGROUP_SIZE), 1, 1],
            )
            .unwrap();
        let gpu: &[f32] = bytemuck::cast_slice(&out);
        let nonzero = gpu.iter().filter(|v| **v > 0.0).count();
        assert!(
            nonzero > queries.len() / 100,
            "{name}: only {nonzero} non-zero values"
        );
        let mut differ = 0;
        for (q, g) in queries.iter().zip(gpu) {
            let inc = [q.inc[0], q.inc[1], q.inc[2]];
            let outd = [q.out[0], q.out[1], q.out[2]];
            let c = eval_flat(flat, inc, outd);
            if (c - g).abs() > 1e-4 * c.abs().max(1e-6) {
                differ += 1;
            }
        }
        // Directions within rounding of a cell or patch edge may fall on
        // either side in the shader's arithmetic.
        assert!(
            differ <= queries.len() / 500,
            "{name}: {differ} of {} values differ",
            queries.len()
        );
        files += 1;
    }
    assert_eq!(files, 7);
}
