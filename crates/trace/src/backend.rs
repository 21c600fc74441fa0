//! The tracer's two engines behind one type: the CPU reference (rayon) and
//! the GPU kernel. Callers pick one once ([`TraceBackend`]) and trace
//! through it; nothing above this sees a GPU type.

use daylight_matrix::Matrix;

use crate::gpu::{GpuTraceError, GpuTracer};
use crate::tracer::{Receivers, Sender, TraceParams, TraceScene};

/// Where paths are traced.
pub enum TraceBackend {
    /// The CPU reference ([`TraceScene::trace_from`]).
    Cpu,
    /// The GPU kernel ([`GpuTracer::trace_from`]), boxed: it holds a
    /// device and pipeline handles.
    Gpu(Box<GpuTracer>),
}

impl TraceBackend {
    /// A name for messages, e.g. `cpu` or `gpu (llvmpipe ... (Vulkan))`.
    pub fn name(&self) -> String {
        match self {
            TraceBackend::Cpu => "cpu".into(),
            TraceBackend::Gpu(g) => format!("gpu ({})", g.adapter_name()),
        }
    }

    /// The contribution matrix of `senders` (see [`TraceScene::trace`]).
    pub fn trace(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError> {
        self.trace_from(scene, 0, senders, receivers, params)
    }

    /// As [`TraceScene::trace_from`]: senders `first ..` of a larger set.
    pub fn trace_from(
        &self,
        scene: &TraceScene,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, GpuTraceError> {
        match self {
            TraceBackend::Cpu => Ok(scene.trace_from(first, senders, receivers, params)),
            TraceBackend::Gpu(g) => g.trace_from(scene, first, senders, receivers, params),
        }
    }
}
