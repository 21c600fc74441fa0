// requires: shirley_chiu.wgsl pcg.wgsl bsdf_packed.wgsl
//
// bsdf_eval.wgsl: evaluate a BSDF (Klems matrix or tensor tree, as Radiance
// 6.0a does) for a batch of direction pairs, with the tracer's own
// evaluation (pbsdf_eval of bsdf_packed.wgsl, on the packed record at
// params.base of bsdf_words, binding 10), so that the test comparing this
// kernel with the CPU checks the code the path tracer runs.
//
// CPU twin: daylight_bsdf::flat::eval_flat (crates/bsdf/src/flat.rs), which
// walks the same data statement for statement; the packed record holds the
// FlatBsdf sections (daylight_bsdf::packed states the layout).
//
// Conventions (Radiance): +Z is the BSDF's front (the room side); both vectors
// are unit and point away from the surface; straight through is -in.
//
// Dispatch: ceil(params.count / 64) workgroups of eval_main; results[k] is
// f(queries[k].inc, queries[k].out) in 1/sr.

// 32 bytes. w components unused.
struct GpuQuery {
    inc: vec4<f32>,
    out: vec4<f32>,
}

// 16 bytes.
struct GpuParams {
    count: u32,
    base: u32,           // the record's first word in bsdf_words
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> params: GpuParams;
@group(0) @binding(5) var<storage, read> queries: array<GpuQuery>;
@group(0) @binding(6) var<storage, read_write> results: array<f32>;

@compute @workgroup_size(64)
fn eval_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if (k >= params.count) {
        return;
    }
    let q = queries[k];
    results[k] = pbsdf_eval(params.base, q.inc.xyz, q.out.xyz);
}
