//! Every WGSL file under shaders/ parses and validates with naga (CPU
//! only), each assembled as it is compiled: by the one loader
//! (`daylight_gpu::shaders::load`), the file after everything its
//! `// requires:` headers name.

use daylight_gpu::shaders;

fn validate(s: &shaders::Shader) -> naga::Module {
    let src = s.source();
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{}: {}", s.label(), e.emit_to_string(src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}: {}", s.label(), e.emit_to_string(src)));
    module
}

fn entry_points(file: &str) -> Vec<String> {
    let module = validate(shaders::load(file).unwrap());
    module.entry_points.into_iter().map(|e| e.name).collect()
}

#[test]
fn every_shader_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    let on_disk = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            let p = e.as_ref().unwrap().path();
            p.extension().is_some_and(|e| e == "wgsl")
        })
        .count();
    let mut n = 0;
    for file in shaders::files() {
        validate(shaders::load(file).unwrap_or_else(|e| panic!("{file}: {e}")));
        n += 1;
    }
    assert_eq!(n, on_disk, "every file of shaders/ is embedded");
}

#[test]
fn the_kernels_have_their_entry_points() {
    // The tracer's two modules: the traversal's entry points come along.
    assert_eq!(
        entry_points("trace_paths.wgsl"),
        ["closest_hit", "any_hit", "trace_paths"]
    );
    assert_eq!(
        entry_points("trace_sun.wgsl"),
        ["closest_hit", "any_hit", "sun_coefficients"]
    );
    assert_eq!(
        entry_points("bvh_traverse.wgsl"),
        ["closest_hit", "any_hit"]
    );
    assert_eq!(entry_points("bsdf_eval.wgsl"), ["eval_main"]);
    assert_eq!(entry_points("matmul.wgsl"), ["main"]);
    assert_eq!(entry_points("glare_reduce.wgsl"), ["main"]);
}
