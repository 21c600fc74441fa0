//! The flat GPU layout: the CPU walk of the flat buffers (the shader's
//! twin) against the f64 tree walk, and the WGSL validated with naga.

use crate::common::*;
use daylight_bsdf::flat::{eval_flat, FlatBsdf, SHADER};
use daylight_bsdf::{direction_from_degrees, Bsdf};

fn f32v(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

#[test]
fn flat_evaluation_equals_tree_walk_on_every_file() {
    for name in all_xml() {
        let bsdf = Bsdf::load(fixture(Bsdf, &format!("{name}.xml"))).unwrap();
        let flat = FlatBsdf::new(&bsdf);
        let rows = read_table(&format!("{name}.query.txt"));
        let mut boundary = 0;
        for (k, r) in rows.iter().enumerate() {
            let (inc, out) = (
                direction_from_degrees(r[0], r[1]),
                direction_from_degrees(r[2], r[3]),
            );
            let want = bsdf.eval(inc, out);
            let got = eval_flat(&flat, f32v(inc), f32v(out)) as f64;
            if (got - want).abs() <= 1e-5 * want.abs().max(1e-6) {
                continue;
            }
            // f32 rounding may pick the neighbouring cell on a boundary:
            // accept only when a nearby f64 evaluation gives the same value
            let mut found = false;
            for combo in 0..81 {
                let mut p = r.clone();
                let mut c = combo;
                for a in p.iter_mut().take(4) {
                    *a += [-1e-4, 0.0, 1e-4][c % 3];
                    c /= 3;
                }
                let v = bsdf.eval(
                    direction_from_degrees(p[0], p[1]),
                    direction_from_degrees(p[2], p[3]),
                );
                if (got - v).abs() <= 1e-5 * v.abs().max(1e-6) {
                    found = true;
                    break;
                }
            }
            assert!(found, "{name}: {r:?} flat {got} tree {want}");
            // rows 7500.. were built on boundaries; the random ones rarely are
            if k < 7500 {
                boundary += 1;
            }
        }
        assert!(
            boundary <= 75,
            "{name}: {boundary} boundary cases in 7500 random pairs"
        );
    }
}

#[test]
fn flat_layout_is_compact_and_consistent() {
    let bsdf = Bsdf::load(fixture(Bsdf, "blinds_20deg_t45_tensortree4.xml")).unwrap();
    let flat = FlatBsdf::new(&bsdf);
    let (nodes, values): (usize, usize) = bsdf
        .components
        .iter()
        .map(|c| match &c.dist {
            daylight_bsdf::Distribution::Tree(t) => t.counts(),
            _ => (0, 0),
        })
        .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    assert_eq!(flat.nodes.len(), nodes);
    assert_eq!(flat.values.len(), values);
    // the front-incident transmission slot and the back one share data
    let h = flat.header.components;
    assert_eq!(h[2].first, h[3].first);
    assert_eq!((h[2].incident_interior, h[3].incident_interior), (1, 1));
    let bytes: &[u8] = bytemuck::bytes_of(&flat.header);
    assert_eq!(bytes.len(), 192);
}

#[test]
fn shader_parses_and_validates_with_naga() {
    let shader = daylight_shaders::load(SHADER).expect("the shader and its requirements");
    let module = naga::front::wgsl::parse_str(shader.source()).expect("wgsl parses");
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .expect("wgsl validates");
    let ep = module
        .entry_points
        .iter()
        .find(|e| e.name == "eval_main")
        .expect("entry point eval_main");
    assert_eq!(ep.stage, naga::ShaderStage::Compute);
    assert_eq!(
        ep.workgroup_size,
        [daylight_bsdf::flat::WORKGROUP_SIZE, 1, 1]
    );
    // the struct sizes the shader sees equal the Rust ones
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let mut checked = 0;
    for (_, ty) in module.types.iter() {
        let want = match ty.name.as_deref() {
            Some("GpuQuery") => std::mem::size_of::<daylight_bsdf::flat::GpuQuery>(),
            Some("GpuParams") => std::mem::size_of::<daylight_bsdf::flat::GpuParams>(),
            _ => continue,
        };
        assert_eq!(
            ty.inner.size(module.to_ctx()) as usize,
            want,
            "{:?}",
            ty.name
        );
        checked += 1;
    }
    assert_eq!(checked, 2, "GpuQuery and GpuParams declared in the shader");
}
