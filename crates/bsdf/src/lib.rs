//! LBNL WINDOW XML BSDFs as Radiance reads them: Klems matrices and tensor
//! trees, evaluation, hemispherical totals, importance sampling, the
//! three-phase transmission matrix, a flat layout for GPU evaluation, and
//! a packed one with sampling tables for the GPU path tracer.
//!
//! # Conventions (Radiance's `bsdf.h`, stated here because this crate owns them)
//!
//! - A BSDF lives in its own right-handed frame: X in the surface plane, Z the
//!   surface normal. Radiance's **front is +Z and faces the interior** of the
//!   room; its back (-Z) faces the exterior. This is the reverse of WINDOW 6,
//!   whose "Front" is the exterior: WINDOW's "Transmission Front" (light from
//!   outside) is Radiance's back-incident transmission, "Reflection Front" is
//!   Radiance's back reflection, and so on. One enum names the sides by
//!   what they are, [`Side::Interior`] and [`Side::Exterior`], whichever
//!   convention a source uses.
//! - Both the incident and the outgoing vectors are unit vectors pointing
//!   **away** from the surface (the incident one toward the light source).
//!   Straight-through transmission of `in` is `-in`.
//! - In Klems matrices (`Columns` layout) values run one row per outgoing
//!   patch and one column per incident patch (`bsdf[o * ninc + i]`); `Rows`
//!   is the transpose. Radiance negates x and y of incident vectors before
//!   finding their patch, so straight-through keeps its index. Negative
//!   values become 0.
//! - BSDF values are in 1/sr; hemispherical totals are fractions of the
//!   incident flux. Only the Visible (photopic) data is used, as in
//!   Radiance 6.0a; other wavelengths are parsed and kept in the
//!   [`Document`].
//!
//! # Use
//!
//! ```no_run
//! let bsdf = daylight_bsdf::Bsdf::load("blinds.xml")?;
//! let f = bsdf.eval([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]);
//! let t = daylight_bsdf::klems_transmission_matrix("blinds.xml")?; // 145 x 145 x 3
//! # Ok::<(), daylight_bsdf::BsdfError>(())
//! ```

#![warn(missing_docs)]

pub mod bsdf;
pub mod document;
pub mod error;
pub mod flat;
pub mod info;
pub mod klems;
pub mod operand;
pub mod packed;
pub mod reciprocity;
pub mod tree;
mod xml;

pub use bsdf::{flags, Bsdf, Component, ComponentKind, Distribution, Peak, Sample, Sampler, Side};
pub use document::{DataStructure, Document, Scattering};
pub use error::{BsdfError, ErrorKind};
pub use klems::{KlemsBasis, KlemsMatrix};
pub use tree::TensorTree;

/// Loads a BSDF file and returns its three-phase transmission matrix T
/// (outgoing room-side Klems patches x incident exterior patches x RGB), as
/// `rmtxop -ff FILE.xml` and dctimestep build it. See
/// [`Bsdf::transmission_matrix`].
pub fn klems_transmission_matrix(
    path: impl AsRef<std::path::Path>,
) -> Result<daylight_matrix::Matrix, BsdfError> {
    Ok(Bsdf::load(path)?.transmission_matrix())
}

/// A unit vector from Radiance's angles in degrees: theta from +Z, phi from
/// +X toward +Y (the convention of pyradiance's `query`).
pub fn direction_from_degrees(theta: f64, phi: f64) -> [f64; 3] {
    let (t, p) = (theta.to_radians(), phi.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}
