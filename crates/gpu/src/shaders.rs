//! The WGSL sources of the project, compiled into the binary.
//!
//! Every shader lives in the top-level `shaders/` folder and is listed here
//! once, by file name, so pipelines are labelled by file and a CPU-only test
//! can validate each of them with naga.

/// The batched RGB product (`shaders/matmul.wgsl`).
pub const MATMUL: Shader = Shader {
    file: "matmul.wgsl",
    source: include_str!("../../../shaders/matmul.wgsl"),
};

/// Per-hour reductions of annual glare (`shaders/glare_reduce.wgsl`).
pub const GLARE_REDUCE: Shader = Shader {
    file: "glare_reduce.wgsl",
    source: include_str!("../../../shaders/glare_reduce.wgsl"),
};

/// Monte Carlo contribution tracing (`shaders/trace_paths.wgsl`), appended
/// to the BVH traversal (`shaders/bvh_traverse.wgsl`) whose `trace`
/// function and bindings 0 and 1 it uses, to the PCG hash
/// (`shaders/pcg.wgsl`) and to the packed BSDFs
/// (`shaders/shirley_chiu.wgsl`, `shaders/bsdf_packed.wgsl`) that it
/// scatters paths with: WGSL has no includes, so the files are
/// concatenated here, at compile time, and validated together.
pub const TRACE_PATHS: Shader = Shader {
    file: "trace_paths.wgsl",
    source: concat!(
        include_str!("../../../shaders/bvh_traverse.wgsl"),
        "\n",
        include_str!("../../../shaders/shirley_chiu.wgsl"),
        "\n",
        include_str!("../../../shaders/pcg.wgsl"),
        "\n",
        include_str!("../../../shaders/bsdf_packed.wgsl"),
        "\n",
        include_str!("../../../shaders/trace_paths.wgsl")
    ),
};

/// A WGSL source and the file it came from.
#[derive(Clone, Copy, Debug)]
pub struct Shader {
    /// File name under `shaders/`, used as the pipeline label.
    pub file: &'static str,
    /// WGSL text.
    pub source: &'static str,
}

/// Every shader this crate runs.
pub const ALL: &[Shader] = &[MATMUL, GLARE_REDUCE, TRACE_PATHS];
