//! The tracer's engines behind one trait: the CPU reference (rayon, f64,
//! [`CpuTracer`]) and, with the `gpu` feature, the WGSL kernel (f32,
//! `GpuTracer`). Every entry point is required: an engine that cannot
//! trace something answers [`TraceError::Unsupported`], and the caller
//! decides what to do (the pipeline's `auto` policy falls back to the
//! CPU; a user who asked for the GPU gets the error). Callers pick an
//! engine once and trace through it; nothing above this sees a GPU type.

use daylight_matrix::Matrix;

use crate::sun::WindowSunCoefficients;
use crate::tracer::{Receivers, Sender, TraceParams, TraceScene};
use crate::window::Window;

/// Why an engine did not trace: the same type whichever engine it is.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// Something this engine does not trace (another engine does), e.g.
    /// antimatter or a sun disk on the GPU. The message says what.
    #[error("{0}")]
    Unsupported(String),
    /// The engine failed (a GPU device lost, a buffer too large).
    #[error("{engine}: {source}")]
    Engine {
        /// The engine's name.
        engine: String,
        /// What failed.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// An engine that traces contribution matrices. The engines agree within
/// Monte Carlo noise and each repeats exactly for a seed.
pub trait TraceBackend {
    /// A name for messages, e.g. `cpu` or `gpu (llvmpipe ... (Vulkan))`.
    fn name(&self) -> String;

    /// Senders `first ..` of a larger set, keyed by their index in the
    /// whole set (a sender's random numbers depend on that index only):
    /// one row per sender, one column per receiver bin.
    fn trace_from(
        &self,
        scene: &TraceScene,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, TraceError>;

    /// The contribution matrix of `senders`: [`TraceBackend::trace_from`]
    /// from index 0.
    fn trace(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, TraceError> {
        self.trace_from(scene, 0, senders, receivers, params)
    }

    /// The daylight matrix D of a window: one row per incident Klems
    /// patch of its outside, one column per receiver bin.
    fn trace_window(
        &self,
        scene: &TraceScene,
        window: &Window,
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, TraceError>;

    /// Sun coefficients Cds: the direct light of a unit sun in each
    /// direction of `suns` (toward the sun; a zero direction gives a zero
    /// column) at each sender, one shadow ray per sun centre.
    fn sun_coefficients(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
    ) -> Result<Matrix, TraceError>;

    /// As [`TraceBackend::sun_coefficients`], each sun's 0.533-degree disk
    /// sampled by `rays` stratified shadow rays, so that an edge across
    /// the disk lets through the part seen.
    fn sun_coefficients_disk(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
        rays: u32,
    ) -> Result<Matrix, TraceError>;

    /// Sun coefficients with the light that BSDF surfaces scatter kept per
    /// Klems patch of each of `windows`, so that any BSDF or shading state
    /// can be applied later (the five-phase sun term).
    fn sun_coefficients_by_patch(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
        params: &TraceParams,
        windows: &[Window],
    ) -> Result<WindowSunCoefficients, TraceError>;
}

/// The CPU reference: rayon over senders, f64 geometry. It traces
/// everything, so its own methods return the matrices directly; through
/// [`TraceBackend`] the same calls answer `Ok`. The scene it traces is
/// data ([`TraceScene`]): the engine is this type, as `GpuTracer` is the
/// GPU's.
#[derive(Clone, Copy, Debug, Default)]
pub struct CpuTracer;

impl CpuTracer {
    /// The contribution matrix of `senders`: one row per sender, one column
    /// per receiver bin, R, G, B.
    pub fn trace(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Matrix {
        scene.trace(senders, receivers, params)
    }

    /// As [`CpuTracer::trace`] for senders `first ..` of a larger set: the
    /// random numbers are keyed by the sender's index in the whole set, so
    /// tracing in pieces (for progress, or spread over machines) gives the
    /// same rows as tracing at once.
    pub fn trace_from(
        &self,
        scene: &TraceScene,
        first: usize,
        senders: &[Sender],
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Matrix {
        scene.trace_from(first, senders, receivers, params)
    }

    /// The daylight matrix D of a window: one row per Klems patch of the
    /// exterior (incident) side, one column per receiver bin; each row is
    /// the mean radiance arriving from outside per unit bin radiance
    /// (rfluxmtx `-c`). The window's own surfaces are invisible to its
    /// paths.
    pub fn trace_window(
        &self,
        scene: &TraceScene,
        window: &Window,
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Matrix {
        scene.trace_window(window, receivers, params)
    }

    /// The sun coefficients of `senders` for suns in directions `suns`
    /// (unit vectors toward each sun): one row per sender, one column per
    /// sun, RGB, per unit sun radiance, one shadow ray per sun centre.
    pub fn sun_coefficients(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
    ) -> Matrix {
        scene.sun_coefficients(senders, suns)
    }

    /// As [`CpuTracer::sun_coefficients`], each sun a 0.533-degree disk
    /// sampled by `rays` stratified shadow rays (the jitter hashed from
    /// the sender and sun, so a run repeats): where an edge cuts the disk
    /// the coefficient is the part seen. `rays` 1 is the centre ray.
    pub fn sun_coefficients_disk(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
        rays: u32,
    ) -> Matrix {
        scene.sun_coefficients_disk(senders, suns, rays)
    }

    /// As [`CpuTracer::sun_coefficients`], and sunlight scattered by BSDF
    /// surfaces: `params.samples` (at most 8192) hemisphere samples per
    /// sensor find them. Without BSDF materials this is
    /// `sun_coefficients`.
    pub fn sun_coefficients_through(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
        params: &TraceParams,
    ) -> Matrix {
        scene.sun_coefficients_through(senders, suns, params)
    }

    /// Sun coefficients with the light that a BSDF surface of one of
    /// `windows` scatters toward the sender kept per window and outgoing
    /// Klems patch, without that BSDF, so that any BSDF or shading state
    /// can be applied later (the five-phase sun term).
    pub fn sun_coefficients_by_patch(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
        params: &TraceParams,
        windows: &[Window],
    ) -> WindowSunCoefficients {
        scene.sun_coefficients_by_patch(senders, suns, params, windows)
    }
}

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
    ) -> Result<Matrix, TraceError> {
        Ok(scene.trace_from(first, senders, receivers, params))
    }

    fn trace_window(
        &self,
        scene: &TraceScene,
        window: &Window,
        receivers: &Receivers,
        params: &TraceParams,
    ) -> Result<Matrix, TraceError> {
        Ok(scene.trace_window(window, receivers, params))
    }

    fn sun_coefficients(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
    ) -> Result<Matrix, TraceError> {
        Ok(scene.sun_coefficients(senders, suns))
    }

    fn sun_coefficients_disk(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
        rays: u32,
    ) -> Result<Matrix, TraceError> {
        Ok(scene.sun_coefficients_disk(senders, suns, rays))
    }

    fn sun_coefficients_by_patch(
        &self,
        scene: &TraceScene,
        senders: &[Sender],
        suns: &[[f64; 3]],
        params: &TraceParams,
        windows: &[Window],
    ) -> Result<WindowSunCoefficients, TraceError> {
        Ok(scene.sun_coefficients_by_patch(senders, suns, params, windows))
    }
}

#[cfg(feature = "gpu")]
mod gpu_engine {
    use super::*;
    use crate::gpu::{GpuTraceError, GpuTracer};

    impl From<GpuTraceError> for TraceError {
        fn from(e: GpuTraceError) -> TraceError {
            match e {
                GpuTraceError::Unsupported(why) => {
                    TraceError::Unsupported(format!("not supported by the GPU tracer yet: {why}"))
                }
                e => TraceError::Engine {
                    engine: "gpu".into(),
                    source: Box::new(e),
                },
            }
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
        ) -> Result<Matrix, TraceError> {
            Ok(GpuTracer::trace_from(
                self, scene, first, senders, receivers, params,
            )?)
        }

        fn trace_window(
            &self,
            scene: &TraceScene,
            window: &Window,
            receivers: &Receivers,
            params: &TraceParams,
        ) -> Result<Matrix, TraceError> {
            Ok(GpuTracer::trace_window(
                self, scene, window, receivers, params,
            )?)
        }

        fn sun_coefficients(
            &self,
            scene: &TraceScene,
            senders: &[Sender],
            suns: &[[f64; 3]],
        ) -> Result<Matrix, TraceError> {
            Ok(GpuTracer::sun_coefficients(self, scene, senders, suns)?)
        }

        fn sun_coefficients_disk(
            &self,
            _: &TraceScene,
            _: &[Sender],
            _: &[[f64; 3]],
            rays: u32,
        ) -> Result<Matrix, TraceError> {
            Err(TraceError::Unsupported(format!(
                "the GPU tracer samples no sun disk: {rays} rays per sun traces on the CPU only"
            )))
        }

        fn sun_coefficients_by_patch(
            &self,
            _: &TraceScene,
            _: &[Sender],
            _: &[[f64; 3]],
            _: &TraceParams,
            _: &[Window],
        ) -> Result<WindowSunCoefficients, TraceError> {
            Err(TraceError::Unsupported(
                "the GPU tracer scatters no sunlight through BSDF surfaces: \
                 the five-phase sun term traces on the CPU only"
                    .into(),
            ))
        }
    }
}
