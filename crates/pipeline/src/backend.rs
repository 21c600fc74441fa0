//! Choosing the engines: the one place where GPU or CPU is picked, for the
//! products and for the tracer, and the one place that holds the `auto`
//! policy.
//!
//! - `cpu`: the CPU reference.
//! - `gpu`: the GPU, or an error; never a silent fallback.
//! - `auto`: a hardware GPU adapter when there is one, else the CPU with a
//!   one-line notice. A software adapter (llvmpipe) counts as none: on the
//!   same cores it is slower than the CPU paths (benches/results/
//!   pipeline.md, crates/trace/benches/results/trace.md). What the GPU
//!   tracer does not trace (antimatter, a sun disk) then goes to the CPU,
//!   with a notice.
//!
//! [`Engines::open`] opens at most one GPU device per run and shares it
//! between the products, the tracer and whoever else asks for it (annual
//! glare's reductions).

use std::sync::Mutex;

#[cfg(feature = "gpu")]
use daylight_gpu::{GpuBackend, GpuContext};
use daylight_matrix::{Backend, CpuBackend, Matrix};
#[cfg(feature = "gpu")]
use daylight_trace::GpuTracer;
use daylight_trace::{
    CpuTracer, Receivers, Sender, TraceBackend, TraceError, TraceParams, TraceScene, Window,
    WindowSunCoefficients,
};

/// What the user asked for (`--backend auto|gpu|cpu`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Choice {
    /// The GPU when a hardware adapter exists, else the CPU (with a
    /// notice).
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

/// Why no GPU engine could be made.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// `gpu` on a machine without an adapter.
    #[error("no GPU adapter found (install a Vulkan driver, e.g. mesa-vulkan-drivers, or use --backend cpu)")]
    NoAdapter,
    /// `gpu` from a build without the `gpu` feature.
    #[error(
        "this build of daylight has no GPU support (the `gpu` cargo feature); use --backend cpu"
    )]
    NotBuilt,
    /// The adapter exists but the device or pipeline failed.
    #[cfg(feature = "gpu")]
    #[error(transparent)]
    Gpu(#[from] daylight_gpu::GpuError),
    /// The tracing kernel could not be made.
    #[error(transparent)]
    Trace(#[from] TraceError),
}

/// The GPU device of a run, if one was opened: a hardware adapter, or
/// why `auto` has none (its notice's reason).
#[cfg(feature = "gpu")]
struct Device {
    /// The device, any adapter (software ones included).
    ctx: Option<GpuContext>,
    /// Why the device is not for `auto`: none, or a software adapter.
    not_auto: Option<String>,
}

#[cfg(feature = "gpu")]
impl Device {
    fn open() -> Result<Device, BackendError> {
        Ok(match GpuContext::request() {
            Ok(Some(ctx)) if ctx.is_software() => Device {
                not_auto: Some(format!(
                    "only a software GPU adapter ({}), slower than the CPU here",
                    ctx.adapter_name()
                )),
                ctx: Some(ctx),
            },
            Ok(Some(ctx)) => Device {
                ctx: Some(ctx),
                not_auto: None,
            },
            Ok(None) => Device {
                ctx: None,
                not_auto: Some("no GPU adapter found".into()),
            },
            Err(e) => Device {
                ctx: None,
                not_auto: Some(format!("GPU unavailable ({e})")),
            },
        })
    }

    /// The device for `choice`: `Ok(None)` means the CPU (for `auto`, with
    /// the reason in `Err` of the inner result).
    fn for_choice(&self, choice: Choice) -> Result<Result<GpuContext, String>, BackendError> {
        match choice {
            Choice::Cpu => Ok(Err(String::new())),
            Choice::Gpu => self.ctx.clone().map(Ok).ok_or(BackendError::NoAdapter),
            Choice::Auto => Ok(match (&self.ctx, &self.not_auto) {
                (Some(ctx), None) => Ok(ctx.clone()),
                (_, Some(why)) => Err(why.clone()),
                (None, None) => Err("no GPU adapter found".into()),
            }),
        }
    }
}

/// The tracer of a run: the engine `choice` picked, and the `auto`
/// policy for what it does not trace. Itself a [`TraceBackend`], so the
/// callers trace through it as through any engine.
pub struct Tracer {
    engine: Box<dyn TraceBackend>,
    /// `auto`: what the engine does not trace goes to the CPU.
    fallback: bool,
    /// One line per fallback, for the caller to print.
    notices: Mutex<Vec<String>>,
}

impl Tracer {
    /// The CPU reference alone.
    pub fn cpu() -> Tracer {
        Tracer {
            engine: Box::new(CpuTracer),
            fallback: false,
            notices: Mutex::new(Vec::new()),
        }
    }

    /// The notices of the fallbacks since the last call (each once).
    pub fn take_notices(&self) -> Vec<String> {
        std::mem::take(&mut *self.notices.lock().unwrap_or_else(|e| e.into_inner()))
    }

    /// Runs `f` on the engine; under `auto`, what it does not trace runs
    /// on the CPU, with a notice.
    fn attempt<T>(
        &self,
        f: impl Fn(&dyn TraceBackend) -> Result<T, TraceError>,
    ) -> Result<T, TraceError> {
        match f(self.engine.as_ref()) {
            Err(TraceError::Unsupported(why)) if self.fallback => {
                self.notices
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push(format!("{why}; tracing on the CPU"));
                f(&CpuTracer)
            }
            r => r,
        }
    }
}

impl TraceBackend for Tracer {
    fn name(&self) -> String {
        self.engine.name()
    }

    fn trace_from(
        &self,
        scene: &TraceScene,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, TraceError> {
        self.attempt(|e| e.trace_from(scene, first, senders, receivers, params))
    }

    fn trace_window(
        &self,
        scene: &TraceScene,
        window: &Window,
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, TraceError> {
        self.attempt(|e| e.trace_window(scene, window, receivers, params))
    }

    fn sun_coefficients(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
    ) -> Result<Matrix, TraceError> {
        self.attempt(|e| e.sun_coefficients(scene, senders, suns))
    }

    fn sun_coefficients_disk(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
        rays: u32,
    ) -> Result<Matrix, TraceError> {
        self.attempt(|e| e.sun_coefficients_disk(scene, senders, suns, rays))
    }

    fn sun_coefficients_by_patch(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
        params: &TraceParams,
        windows: &[Window],
    ) -> Result<WindowSunCoefficients, TraceError> {
        self.attempt(|e| e.sun_coefficients_by_patch(scene, senders, suns, params, windows))
    }
}

/// The engines of one run: the product backend, the tracer, and the GPU
/// device they share (at most one per run).
pub struct Engines {
    products: Box<dyn Backend>,
    tracer: Tracer,
    #[cfg(feature = "gpu")]
    device: Option<GpuContext>,
    notices: Vec<String>,
}

impl Engines {
    /// The engines for the products' and the tracer's choices. A GPU
    /// device is opened only when one of them may use it, and once.
    pub fn open(products: Choice, tracer: Choice) -> Result<Engines, BackendError> {
        let mut notices = Vec::new();
        #[cfg(feature = "gpu")]
        {
            let device = if products == Choice::Cpu && tracer == Choice::Cpu {
                None
            } else {
                Some(Device::open()?)
            };
            let mut shared: Option<GpuContext> = None;
            let products: Box<dyn Backend> = match device.as_ref() {
                None => Box::new(CpuBackend::new()),
                Some(d) => match d.for_choice(products)? {
                    Ok(ctx) => match GpuBackend::new(ctx.clone()) {
                        Ok(g) => {
                            shared = Some(ctx);
                            Box::new(g)
                        }
                        Err(e) if products == Choice::Auto => {
                            notices.push(format!("GPU unusable ({e}); using the CPU"));
                            Box::new(CpuBackend::new())
                        }
                        Err(e) => return Err(e.into()),
                    },
                    Err(why) => {
                        if products == Choice::Auto {
                            notices.push(format!("{why}; using the CPU"));
                        }
                        Box::new(CpuBackend::new())
                    }
                },
            };
            let engine: Box<dyn TraceBackend> = match device.as_ref() {
                None => Box::new(CpuTracer),
                Some(d) => match d.for_choice(tracer)? {
                    Ok(ctx) => match GpuTracer::new(&ctx) {
                        Ok(g) => {
                            shared.get_or_insert(ctx);
                            Box::new(g)
                        }
                        Err(e) if tracer == Choice::Auto => {
                            notices.push(format!("GPU unusable ({e}); tracing on the CPU"));
                            Box::new(CpuTracer)
                        }
                        Err(e) => return Err(TraceError::from(e).into()),
                    },
                    Err(why) => {
                        if tracer == Choice::Auto {
                            notices.push(format!("{why}; tracing on the CPU"));
                        }
                        Box::new(CpuTracer)
                    }
                },
            };
            Ok(Engines {
                products,
                tracer: Tracer {
                    engine,
                    fallback: tracer == Choice::Auto,
                    notices: Mutex::new(Vec::new()),
                },
                device: shared,
                notices,
            })
        }
        #[cfg(not(feature = "gpu"))]
        {
            for (choice, what) in [(products, "using the CPU"), (tracer, "tracing on the CPU")] {
                match choice {
                    Choice::Gpu => return Err(BackendError::NotBuilt),
                    Choice::Auto => notices.push(format!("built without GPU support; {what}")),
                    Choice::Cpu => {}
                }
            }
            Ok(Engines {
                products: Box::new(CpuBackend::new()),
                tracer: Tracer::cpu(),
                notices,
            })
        }
    }

    /// The product backend.
    pub fn products(&self) -> &dyn Backend {
        self.products.as_ref()
    }

    /// The tracer (with the `auto` policy).
    pub fn tracer(&self) -> &Tracer {
        &self.tracer
    }

    /// The GPU device the engines run on, if any, for callers that run
    /// kernels of their own on it (annual glare's per-hour reductions).
    #[cfg(feature = "gpu")]
    pub fn device(&self) -> Option<&GpuContext> {
        self.device.as_ref()
    }

    /// The one-line notices of the choices `auto` made (each once).
    pub fn take_notices(&mut self) -> Vec<String> {
        let mut n = std::mem::take(&mut self.notices);
        n.extend(self.tracer.take_notices());
        n
    }

    /// The product backend alone.
    pub fn into_products(self) -> Box<dyn Backend> {
        self.products
    }

    /// The tracer alone.
    pub fn into_tracer(self) -> Tracer {
        self.tracer
    }
}

/// The product backend for `choice`, and a one-line notice when `auto`
/// fell back to the CPU (the caller prints it).
pub fn select(choice: Choice) -> Result<(Box<dyn Backend>, Option<String>), BackendError> {
    let mut e = Engines::open(choice, Choice::Cpu)?;
    let notice = e.take_notices().into_iter().next();
    Ok((e.into_products(), notice))
}

/// A selected backend, the GPU device it runs on (`None` for the CPU) and
/// the fallback notice.
#[cfg(feature = "gpu")]
pub type WithDevice = (Box<dyn Backend>, Option<GpuContext>, Option<String>);

/// As [`select`], also handing back the GPU device the backend runs on,
/// for callers that run kernels of their own on the same device, e.g.
/// annual glare's per-hour reductions.
#[cfg(feature = "gpu")]
pub fn select_with_device(choice: Choice) -> Result<WithDevice, BackendError> {
    let mut e = Engines::open(choice, Choice::Cpu)?;
    let notice = e.take_notices().into_iter().next();
    let device = e.device().cloned();
    Ok((e.into_products(), device, notice))
}

/// The tracer for `choice` (with the `auto` policy), and a one-line
/// notice when `auto` chose the CPU (the caller prints it).
pub fn select_trace(choice: Choice) -> Result<(Tracer, Option<String>), BackendError> {
    let mut e = Engines::open(Choice::Cpu, choice)?;
    let notice = e.take_notices().into_iter().next();
    Ok((e.into_tracer(), notice))
}
