//! Device acquisition: finding an adapter, opening a device, capturing errors.
//!
//! wgpu's default handler panics on an uncaptured error (a WGSL mistake, an
//! out-of-memory); the context installs its own handler that records the
//! first error, and every operation checks it after waiting on the queue.

use std::sync::{Arc, Mutex};

/// An error from the GPU layer.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter could be opened as a device.
    #[error("cannot open a device on adapter {adapter}: {message}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// wgpu's message.
        message: String,
    },
    /// wgpu reported an error while running work.
    #[error("gpu error in {context}: {message}")]
    Runtime {
        /// What was running.
        context: String,
        /// wgpu's message.
        message: String,
    },
}

/// An open device with its queue, adapter description and limits.
#[derive(Clone)]
pub struct GpuContext {
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    pub(crate) limits: wgpu::Limits,
    errors: Arc<Mutex<Option<String>>>,
}

impl GpuContext {
    /// Opens the first Vulkan (or other native) adapter with the limits it
    /// offers. `Ok(None)` when the machine has no adapter at all.
    pub fn request() -> Result<Option<GpuContext>, GpuError> {
        pollster::block_on(async {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends: wgpu::Backends::PRIMARY,
                ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
            });
            let adapter = match instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    ..Default::default()
                })
                .await
            {
                Ok(a) => a,
                Err(_) => return Ok(None),
            };
            let info = adapter.get_info();
            let limits = adapter.limits();
            let (device, queue) = adapter
                .request_device(&wgpu::DeviceDescriptor {
                    label: Some("daylight"),
                    required_features: wgpu::Features::empty(),
                    required_limits: limits.clone(),
                    ..Default::default()
                })
                .await
                .map_err(|e| GpuError::Device {
                    adapter: info.name.clone(),
                    message: e.to_string(),
                })?;
            Ok(Some(GpuContext::from_device(device, queue, info, limits)))
        })
    }

    /// Wraps a device the caller opened itself.
    pub fn from_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        info: wgpu::AdapterInfo,
        limits: wgpu::Limits,
    ) -> GpuContext {
        let errors = Arc::new(Mutex::new(None));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut slot = sink.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert_with(|| e.to_string());
        }));
        GpuContext {
            device,
            queue,
            info,
            limits,
            errors,
        }
    }

    /// For tests: a context if an adapter exists. Without one, `None` (the
    /// caller skips, with a message), unless `DAYLIGHT_REQUIRE_GPU=1`, as
    /// on CI, where a missing adapter is a failure (this panics).
    pub fn for_tests() -> Option<GpuContext> {
        let required = std::env::var("DAYLIGHT_REQUIRE_GPU").is_ok_and(|v| v == "1");
        match GpuContext::request() {
            Ok(Some(c)) => Some(c),
            other => {
                let why = match other {
                    Err(e) => e.to_string(),
                    _ => "no adapter".to_string(),
                };
                assert!(!required, "DAYLIGHT_REQUIRE_GPU=1 but no GPU device: {why}");
                eprintln!("skipping GPU test: {why} (set DAYLIGHT_REQUIRE_GPU=1 to fail instead)");
                None
            }
        }
    }

    /// The adapter's name and backend, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)`.
    pub fn adapter_name(&self) -> String {
        format!("{} ({:?})", self.info.name, self.info.backend)
    }

    /// Whether the adapter is a software rasteriser running on the CPU
    /// (Mesa's llvmpipe/lavapipe, WARP, SwiftShader), as the driver reports
    /// its device type.
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// Waits for all submitted work, then reports any error wgpu raised.
    pub(crate) fn wait(&self, context: &str) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Runtime {
                context: context.to_string(),
                message: e.to_string(),
            })?;
        self.check(context)
    }

    /// Reports (and clears) the first uncaptured error, if any.
    pub(crate) fn check(&self, context: &str) -> Result<(), GpuError> {
        let mut slot = self.errors.lock().unwrap_or_else(|p| p.into_inner());
        match slot.take() {
            Some(message) => Err(GpuError::Runtime {
                context: context.to_string(),
                message,
            }),
            None => Ok(()),
        }
    }
}
