//! daylight-metrics: what people read off an annual simulation.
//!
//! - [`illuminance`]: DA, cDA, UDI, sDA and ASE per sensor and per grid,
//!   with occupancy schedules ([`schedule`]).
//! - [`compliance`]: IES LM-83 sDA with operated blinds, LEED v4.1
//!   Daylight Option 1 points, EN 17037 daylight provision levels.
//! - [`glare`]: evalglare's glare evaluation of a luminance picture
//!   ([`hdr`] reads Radiance pictures), and [`annual`] glare for every
//!   hour of a year straight from a view's coefficient matrix and a sky
//!   matrix, on any product backend (CPU or GPU), without writing pictures.
//! - [`plot`] and [`report`]: false-colour maps, temporal maps, luminance
//!   pictures with legends, and a one-page HTML report.
//!
//! Where definitions differ between tools, the choice made here is stated
//! in the module that owns it: thresholds and their inclusiveness, and
//! how DA / UDI / sDA / ASE compare with honeybee, frads and IES LM-83, in
//! [`illuminance`]; the occupancy default in [`schedule`]; where
//! evalglare 3.06 (what pyradiance 1.3.1 ships, the reference of the
//! tests) differs from its older published source and from the formula of
//! docs/conventions.md, "Glare" (default threshold 2000 cd/m2,
//! luminance-weighted source centroids, background (Ev - Ev_dir) / pi, no
//! low-light correction), in [`glare`].

// MetricsError carries the file, the line and the wrapped matrix or
// scene error by value, so that messages name where a problem is: its Err
// variant is large by design, and errors are rare.
#![allow(clippy::result_large_err)]
#![warn(missing_docs)]

pub mod annual;
pub mod compliance;
pub mod error;
pub mod glare;
pub mod hdr;
pub mod illuminance;
pub mod plot;
pub mod report;
pub mod schedule;
pub mod summary;

pub use error::{ErrorKind, MetricsError, Result};
