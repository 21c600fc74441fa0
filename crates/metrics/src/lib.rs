//! daylight-metrics: what people read off an annual simulation.
//!
//! - [`illuminance`]: DA, cDA, UDI, sDA and ASE per sensor and per grid,
//!   with occupancy schedules ([`schedule`]).
//! - [`glare`]: evalglare's glare evaluation of a luminance picture
//!   ([`hdr`] reads Radiance pictures), and [`annual`] glare for every
//!   hour of a year straight from a view's coefficient matrix and a sky
//!   matrix, on any product backend (CPU or GPU), without writing pictures.
//! - [`plot`] and [`report`]: false-colour maps, temporal maps, luminance
//!   pictures with legends, and a one-page HTML report.
#![warn(missing_docs)]

pub mod annual;
pub mod error;
pub mod glare;
pub mod hdr;
pub mod illuminance;
pub mod plot;
pub mod report;
pub mod schedule;

pub use error::{ErrorKind, MetricsError, Result};
