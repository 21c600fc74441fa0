//! The GPU side of daylight: wgpu device acquisition and the WGSL kernels.
//!
//! Acquiring a device ([`GpuContext::request`]) is kept apart from running
//! work on it, so tests and embedding applications can hand in their own
//! device ([`GpuContext::from_device`]). Nothing above this crate sees a
//! wgpu type: the product kernel is offered as a
//! [`daylight_matrix::Backend`] ([`GpuBackend`]), tested against the CPU
//! reference.

mod context;
pub mod kernel;
mod product;
pub mod shaders;

pub use context::{GpuContext, GpuError};
pub use kernel::{Binding, DeviceBuffer, Kernel};
pub use product::GpuBackend;
