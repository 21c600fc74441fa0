// pcg.wgsl: the PCG hash (Jarzynski and Olano 2020), a bijection of u32,
// shared by the tracer's random numbers (trace_sampling.wgsl) and the packed
// BSDFs' slice reservoir (bsdf_packed.wgsl). WGSL has no includes: the
// loader (daylight_shaders::load) puts it before the files whose
// `// requires:` header names it.

fn pcg_hash(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}
