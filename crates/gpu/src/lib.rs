//! The GPU side of daylight: wgpu device acquisition and the WGSL kernels.
//!
//! Acquiring a device ([`GpuContext::request`]) is kept apart from running
//! work on it, so tests and embedding applications can hand in their own
//! device ([`GpuContext::from_device`]). Nothing above this crate sees a
//! wgpu type: the product kernel is offered as a
//! [`daylight_matrix::Backend`] ([`GpuBackend`]), tested against the CPU
//! reference.
//!
//! # Accuracy
//!
//! The kernel computes in `f32` (the CPU reference accumulates in `f64`).
//! Each element's `K` terms are summed pairwise over blocks of 16 (see
//! `shaders/matmul.wgsl`), so its error is at most
//! [`GpuBackend::relative_error_bound`]`(K)` times `sum |a_k b_k|`:
//! `(16 + ceil(log2(ceil(K / 16))) + 1) u`, `u = 2^-24`, which is 26 u =
//! 1.6e-6 for `K = 5186` (MF:6 patches or suns) and 27 u for `K = 8760`.
//! Sky and coefficient matrices are non-negative, so `sum |a_k b_k|` is the
//! result itself: the bound is relative to each element, whatever the
//! spread of its terms (1e-3 .. 1e8 in `tests/stability.rs`, which asserts
//! it; measured on lavapipe: 8.5 u on an adversarial sum, 2 u on random
//! terms).

mod context;
pub mod glare;
pub mod kernel;
mod product;

pub use context::{GpuContext, GpuError};
pub use kernel::{Binding, DeviceBuffer, Kernel};
pub use product::GpuBackend;

/// The WGSL sources and their loader ([`shaders::load`]), re-exported
/// from `daylight-shaders` for kernels built on this crate.
pub use daylight_shaders as shaders;
