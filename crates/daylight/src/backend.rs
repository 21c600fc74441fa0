//! Choosing the backends: the one place where GPU or CPU is picked, for
//! the products ([`select`]) and for the tracer ([`select_trace`]).

use daylight_gpu::{GpuBackend, GpuContext};
use daylight_matrix::{Backend, CpuBackend};
use daylight_trace::{CpuTracer, GpuTracer, TraceBackend};

/// What the user asked for (`--backend auto|gpu|cpu`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Choice {
    /// The GPU when a hardware adapter exists, else the CPU (with a
    /// notice). A software adapter (llvmpipe) counts as none: on the same
    /// cores it is slower than the CPU paths, for the products
    /// (benches/results/pipeline.md, timestep.md) and for tracing
    /// (crates/trace/benches/results/trace.md); `gpu` still uses it.
    #[default]
    Auto,
    /// The GPU, or an error.
    Gpu,
    /// The CPU reference.
    Cpu,
}

impl std::str::FromStr for Choice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Choice::Auto),
            "gpu" => Ok(Choice::Gpu),
            "cpu" => Ok(Choice::Cpu),
            _ => Err(format!("unknown backend {s:?} (expected auto, gpu or cpu)")),
        }
    }
}

/// Why no GPU backend could be made.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// `--backend gpu` on a machine without an adapter.
    #[error("no GPU adapter found (install a Vulkan driver, e.g. mesa-vulkan-drivers, or use --backend cpu)")]
    NoAdapter,
    /// The adapter exists but the device or pipeline failed.
    #[error(transparent)]
    Gpu(#[from] daylight_gpu::GpuError),
    /// The tracing kernel could not be made.
    #[error(transparent)]
    Trace(#[from] daylight_trace::GpuTraceError),
}

/// The device `auto` uses: a hardware adapter, or why there is none (the
/// notice's reason).
fn auto_device() -> Result<GpuContext, String> {
    match GpuContext::request() {
        Ok(Some(ctx)) if ctx.is_software() => Err(format!(
            "only a software GPU adapter ({}), slower than the CPU here",
            ctx.adapter_name()
        )),
        Ok(Some(ctx)) => Ok(ctx),
        Ok(None) => Err("no GPU adapter found".into()),
        Err(e) => Err(format!("GPU unavailable ({e})")),
    }
}

/// The backend for `choice`, and a one-line notice when `auto` fell back
/// to the CPU (the caller prints it).
pub fn select(choice: Choice) -> Result<(Box<dyn Backend>, Option<String>), BackendError> {
    select_with_device(choice).map(|(b, _, notice)| (b, notice))
}

/// A selected backend, the GPU device it runs on (`None` for the CPU) and
/// the fallback notice.
pub type WithDevice = (Box<dyn Backend>, Option<GpuContext>, Option<String>);

/// As [`select`], also handing back the GPU device the backend runs on,
/// for callers that run kernels of their own on the same device, e.g.
/// annual glare's per-hour reductions.
pub fn select_with_device(choice: Choice) -> Result<WithDevice, BackendError> {
    match choice {
        Choice::Cpu => Ok((Box::new(CpuBackend::new()), None, None)),
        Choice::Gpu => {
            let ctx = GpuContext::request()?.ok_or(BackendError::NoAdapter)?;
            Ok((Box::new(GpuBackend::new(ctx.clone())?), Some(ctx), None))
        }
        Choice::Auto => match auto_device() {
            Ok(ctx) => match GpuBackend::new(ctx.clone()) {
                Ok(g) => Ok((Box::new(g), Some(ctx), None)),
                Err(e) => Ok((
                    Box::new(CpuBackend::new()),
                    None,
                    Some(format!("GPU unusable ({e}); using the CPU")),
                )),
            },
            Err(why) => Ok((
                Box::new(CpuBackend::new()),
                None,
                Some(format!("{why}; using the CPU")),
            )),
        },
    }
}

/// The tracer backend for `choice`, and a one-line notice when `auto` fell
/// back to the CPU (the caller prints it).
pub fn select_trace(
    choice: Choice,
) -> Result<(Box<dyn TraceBackend>, Option<String>), BackendError> {
    match choice {
        Choice::Cpu => Ok((Box::new(CpuTracer), None)),
        Choice::Gpu => {
            let ctx = GpuContext::request()?.ok_or(BackendError::NoAdapter)?;
            Ok((Box::new(GpuTracer::new(&ctx)?), None))
        }
        Choice::Auto => match auto_device() {
            Ok(ctx) => match GpuTracer::new(&ctx) {
                Ok(g) => Ok((Box::new(g), None)),
                Err(e) => Ok((
                    Box::new(CpuTracer),
                    Some(format!("GPU unusable ({e}); tracing on the CPU")),
                )),
            },
            Err(why) => Ok((
                Box::new(CpuTracer),
                Some(format!("{why}; tracing on the CPU")),
            )),
        },
    }
}
