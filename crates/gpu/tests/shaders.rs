//! Every WGSL file under shaders/ parses and validates with naga (CPU only),
//! and so does every source the crate compiles (`shaders::ALL`), including
//! those assembled from several files.
//!
//! A file whose first line is `// requires: a.wgsl b.wgsl` is a fragment
//! that uses other files' functions and bindings (WGSL has no includes): it
//! is validated appended to them, in that order, as it is compiled.

fn validate(name: &str, src: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    module
}

#[test]
fn every_shader_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            let mut src = std::fs::read_to_string(&path).unwrap();
            if let Some(rest) = src
                .lines()
                .next()
                .and_then(|l| l.strip_prefix("// requires: "))
            {
                // In the order listed, as the loader concatenates them.
                let mut base = String::new();
                for file in rest.split_whitespace() {
                    base += &std::fs::read_to_string(dir.join(file)).unwrap();
                    base += "\n";
                }
                src = format!("{base}{src}");
            }
            validate(&path.display().to_string(), &src);
            n += 1;
        }
    }
    assert!(n >= daylight_gpu::shaders::ALL.len(), "found {n} shaders");
}

#[test]
fn every_compiled_source_validates() {
    for s in daylight_gpu::shaders::ALL {
        validate(s.file, s.source);
    }
    // The tracer's source really is the traversal plus the tracing kernel.
    let module = validate("trace_paths", daylight_gpu::shaders::TRACE_PATHS.source);
    let names: Vec<&str> = module
        .entry_points
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(
        names,
        ["closest_hit", "any_hit", "trace_paths", "sun_coefficients"]
    );
}
