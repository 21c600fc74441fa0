//! Monte Carlo contribution tracing: from senders (sensor points, view
//! pixels) to the bins of a receiver (sky patches, receiver surfaces), the
//! job of Radiance's rcontrib and rfluxmtx.
//!
//! Every path from a sender adds its throughput (R, G, B) into the bin where
//! it ends: a sky patch when it escapes the scene ([`Receivers::sky`]), or a
//! receiver surface's bin when it reaches one. A row of the resulting matrix
//! is the sender's response to unit radiance from each bin, so that the
//! sender's value under a sky is the row times the sky vector.
//!
//! Conventions shared with Radiance:
//! - `bounces` is rcontrib's `-ab`: the number of diffuse scattering events
//!   on a path. A sensor's own hemisphere sampling is the first (so `-ab 1`
//!   sees the sky directly, as in rcontrib with `-I+`); specular events
//!   (mirror, glass, specular transmission) do not count.
//! - `weight_limit` is `-lw`: below it a path continues by Russian roulette
//!   (unbiased), not by truncation.
//! - Surfaces reflect from both sides; `void` surfaces are invisible.
//! - Random numbers are hashed from (seed, sender, sample, dimension), so a
//!   run repeats exactly for the same seed whatever the thread count.
//!
//! Two engines trace the same paths ([`TraceBackend`]): the CPU reference
//! (rayon, f64, [`CpuTracer`]) and, with the default `gpu` feature, a WGSL
//! kernel (`GpuTracer`, f32, module `gpu`); they agree within Monte Carlo
//! noise, not path for path.

mod backend;
#[cfg(feature = "gpu")]
pub mod gpu;
mod material;
mod rng;
mod sun;
mod tracer;
mod window;

pub use backend::{CpuTracer, TraceBackend, TraceError};
/// Klems full-basis patches: the bins of one window group.
pub use daylight_accel::klems::FULL_BASIS_PATCHES;
#[cfg(feature = "gpu")]
pub use gpu::{GpuTraceError, GpuTracer, TraceStats};
pub use material::{Material, MaterialError};
pub use rng::Sampler;
pub use sun::{
    patch_factors, sun_solid_angle, SunHour, SunMatrixError, WindowSunCoefficients, NO_WINDOW,
    SUN_DIAMETER_DEG,
};
pub use tracer::{Receivers, Sender, TraceParams, TraceScene};
pub use window::{bsdf_windows, window_of_material, Window, WindowError};

mod load;
pub use load::{load_scene, LoadError};
