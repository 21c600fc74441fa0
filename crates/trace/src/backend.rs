//! The tracer's engines behind one small trait: the CPU reference (rayon,
//! f64) and the GPU kernel (f32). Callers pick one once (in the daylight
//! crate's `backend::select_trace`) and trace through it; nothing above
//! this sees a GPU type.

use daylight_matrix::Matrix;

use crate::gpu::{GpuTraceError, GpuTracer};
use crate::tracer::{Receivers, Sender, TraceParams, TraceScene};
use crate::window::Window;

/// An engine that traces contribution matrices. Only `name` and
/// `trace_from` are required; the engines agree within Monte Carlo noise
/// and each repeats exactly for a seed.
pub trait TraceBackend {
    /// A name for messages, e.g. `cpu` or `gpu (llvmpipe ... (Vulkan))`.
    fn name(&self) -> String;

    /// As [`TraceScene::trace_from`]: senders `first ..` of a larger set,
    /// keyed by their index in the whole set.
    fn trace_from(
        &self,
        scene: &TraceScene,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError>;

    /// The contribution matrix of `senders` (see [`TraceScene::trace`]).
    fn trace(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError> {
        self.trace_from(scene, 0, senders, receivers, params)
    }

    /// As [`TraceScene::trace_window`] (the D matrix of a window); the
    /// default body is the CPU's.
    fn trace_window(
        &self,
        scene: &TraceScene,
        window: &Window,
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError> {
        Ok(scene.trace_window(window, receivers, params))
    }

    /// As [`TraceScene::sun_coefficients`] (the Cds matrix); the default
    /// body is the CPU's.
    fn sun_coefficients(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
    ) -> Result<Matrix, GpuTraceError> {
        Ok(scene.sun_coefficients(senders, suns))
    }
}

/// The CPU reference ([`TraceScene::trace_from`], rayon over senders).
#[derive(Clone, Copy, Debug, Default)]
pub struct CpuTracer;

impl TraceBackend for CpuTracer {
    fn name(&self) -> String {
        "cpu".into()
    }

    fn trace_from(
        &self,
        scene: &TraceScene,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError> {
        Ok(scene.trace_from(first, senders, receivers, params))
    }
}

impl TraceBackend for GpuTracer {
    fn name(&self) -> String {
        format!("gpu ({})", self.adapter_name())
    }

    fn trace_from(
        &self,
        scene: &TraceScene,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError> {
        GpuTracer::trace_from(self, scene, first, senders, receivers, params)
    }

    fn trace_window(
        &self,
        scene: &TraceScene,
        window: &Window,
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError> {
        GpuTracer::trace_window(self, scene, window, receivers, params)
    }

    fn sun_coefficients(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
    ) -> Result<Matrix, GpuTraceError> {
        GpuTracer::sun_coefficients(self, scene, senders, suns)
    }
}
