//! daylight: annual, climate-based daylight simulation, as a library.
//!
//! This crate is the facade other Rust tools depend on: it re-exports the
//! engine's crates and holds what ties them together. Today that is the
//! matrix layer (Radiance matrix files, the hourly products) and the one
//! place that picks a product backend ([`backend::select`]).
//!
//! ```
//! use daylight::matrix::{Backend, Matrix};
//! let dc = Matrix::from_fn(2, 3, |r, c| [r as f32, c as f32, 1.0]);
//! let sky = Matrix::from_fn(3, 4, |_, t| [t as f32; 3]);
//! let (backend, _notice) = daylight::backend::select(daylight::backend::Choice::Cpu).unwrap();
//! let e = backend.multiply(&dc, &sky).unwrap();
//! assert_eq!(e.shape(), "2x4");
//! ```

pub mod backend;
pub mod bench;
pub mod images;
pub mod project;

pub use project::Project;

/// Matrices, Radiance matrix files and the CPU products.
pub use daylight_matrix as matrix;

/// The GPU device and kernels (wgpu).
pub use daylight_gpu as gpu;
