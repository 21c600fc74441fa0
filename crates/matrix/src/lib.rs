//! Matrices of RGB coefficients, Radiance matrix files, and the hourly products.
//!
//! Every quantity daylight computes in bulk is a matrix whose elements have
//! `ncomp` components (three for R, G, B; one after a conversion to
//! illuminance), stored row-major with the components of an element adjacent:
//! `data[(row * cols + col) * ncomp + comp]`. Storage is `f32`, as Radiance's
//! `COLOR`; every product accumulates in `f64`.
//!
//! Conventions shared with Radiance (see docs/conventions.md, "Matrix
//! files" and "Units"): sky matrices have one row per patch (row 0 the
//! ground) and one column per time step; coefficient matrices have one row
//! per sensor or pixel. Luminance and illuminance are
//! `179 (0.265 R + 0.670 G + 0.065 B)`.

mod error;
pub mod io;
mod matrix;

pub use error::{ErrorKind, MatrixError, NonFinite, SizeMismatch};
pub use io::{Format, Header};
pub use matrix::{Matrix, LUMINOUS_EFFICACY, RGB_TO_Y};
pub mod product;
pub mod sun;
pub mod timestep;

pub use product::{
    chain_order, check_chain, multiply_chain_into, Backend, BandSink, CollectSink, CpuBackend,
    FnSink, ProductPlan,
};
pub use sun::{SunColumn, SunSky};
