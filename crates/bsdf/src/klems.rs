//! Klems angle bases and Klems BSDF matrices.
//!
//! A basis divides the hemisphere into rings of theta (degrees) and each ring
//! into `nphis` equal azimuth patches; patch k of a ring is centred at
//! phi = 2 pi k / n, phi measured from +X toward +Y. Built in: "LBNL/Klems
//! Full" (145 patches), "Half" (73) and "Quarter" (41); files may define
//! their own.
//!
//! Directions here are in the basis's own hemisphere (z >= 0). The mapping
//! between Radiance's world vectors and basis directions belongs to the
//! component that uses the basis ([`crate::bsdf`]): an incident vector has
//! its x and y negated, so that straight-through transmission and mirror
//! reflection keep their patch index.
//!
//! A matrix stores `values[out * ninc + inc]` (WINDOW's "Columns" layout),
//! BSDF values in 1/sr, negatives replaced by 0 as Radiance does.

use std::f64::consts::PI;
use std::path::Path;

use crate::document::{AngleBasisRecord, DataStructure};
use crate::error::{BsdfError, ErrorKind};

/// One ring of a Klems basis.
#[derive(Debug, Clone, PartialEq)]
pub struct Ring {
    /// Lower theta bound, degrees.
    pub theta_lo: f64,
    /// Upper theta bound, degrees.
    pub theta_hi: f64,
    /// Number of azimuth patches.
    pub nphis: usize,
    /// Index of the ring's first patch.
    pub first: usize,
}

/// A Klems angle basis.
#[derive(Debug, Clone, PartialEq)]
pub struct KlemsBasis {
    /// Its name, e.g. "LBNL/Klems Full".
    pub name: String,
    /// Rings from normal incidence out to 90 degrees.
    pub rings: Vec<Ring>,
    len: usize,
}

/// Theta bounds of the rings of the Klems full basis, degrees: the one
/// definition of the basis that the window sampler
/// (`daylight_accel::klems`), the tracers and the packed BSDFs share.
pub const FULL_THETA_BOUNDS: [f64; FULL_RINGS + 1] =
    [0.0, 5.0, 15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0, 90.0];
/// Patches per ring of the Klems full basis.
pub const FULL_PATCHES_PER_RING: [usize; FULL_RINGS] = [1, 8, 16, 20, 24, 24, 24, 16, 12];
/// Rings of the Klems full basis.
pub const FULL_RINGS: usize = 9;
/// Patches of the Klems full basis.
pub const FULL_PATCHES: usize = 145;

const _: () = {
    let mut n = 0;
    let mut r = 0;
    while r < FULL_RINGS {
        n += FULL_PATCHES_PER_RING[r];
        r += 1;
    }
    assert!(n == FULL_PATCHES);
};

const FULL: (&str, &[f64], &[usize]) = (
    "LBNL/Klems Full",
    &FULL_THETA_BOUNDS,
    &FULL_PATCHES_PER_RING,
);
const HALF: (&str, &[f64], &[usize]) = (
    "LBNL/Klems Half",
    &[0., 6.5, 19.5, 32.5, 46.5, 61.5, 76.5, 90.],
    &[1, 8, 12, 16, 20, 12, 4],
);
const QUARTER: (&str, &[f64], &[usize]) = (
    "LBNL/Klems Quarter",
    &[0., 9., 27., 46., 66., 90.],
    &[1, 8, 12, 12, 8],
);

fn fequal(a: f64, b: f64) -> bool {
    let d = if b != 0.0 { a / b - 1.0 } else { a };
    d.abs() <= 1e-6
}

impl KlemsBasis {
    fn from_table(name: &str, bounds: &[f64], nphis: &[usize]) -> Self {
        let mut rings = Vec::new();
        let mut first = 0;
        for (i, &n) in nphis.iter().enumerate() {
            rings.push(Ring {
                theta_lo: bounds[i],
                theta_hi: bounds[i + 1],
                nphis: n,
                first,
            });
            first += n;
        }
        Self {
            name: name.to_string(),
            rings,
            len: first,
        }
    }

    /// The full Klems basis (145 patches).
    pub fn full() -> Self {
        Self::from_table(FULL.0, FULL.1, FULL.2)
    }

    /// The half Klems basis (73 patches).
    pub fn half() -> Self {
        Self::from_table(HALF.0, HALF.1, HALF.2)
    }

    /// The quarter Klems basis (41 patches).
    pub fn quarter() -> Self {
        Self::from_table(QUARTER.0, QUARTER.1, QUARTER.2)
    }

    /// A built-in basis by name (case-insensitive, as Radiance).
    pub fn builtin(name: &str) -> Option<Self> {
        [FULL, HALF, QUARTER]
            .iter()
            .find(|(n, _, _)| n.eq_ignore_ascii_case(name.trim()))
            .map(|(n, b, p)| Self::from_table(n, b, p))
    }

    /// Builds a basis from a file's `<AngleBasis>` definition, checking that
    /// its rings chain (each lower bound is the previous upper bound), start
    /// at 0, stay within 90 degrees and that only the first ring has one
    /// patch. A restated built-in basis must match the built-in one.
    pub fn from_record(file: &Path, rec: &AngleBasisRecord) -> Result<Self, BsdfError> {
        let bad = |offset: u64, msg: String| {
            BsdfError::new(file, "AngleBasisBlock", offset, ErrorKind::BadBasis(msg))
        };
        if rec.blocks.is_empty() {
            return Err(BsdfError::new(
                file,
                "AngleBasis",
                rec.offset,
                ErrorKind::Missing("AngleBasisBlock"),
            ));
        }
        let mut bounds = vec![0.0];
        let mut nphis = Vec::new();
        for (i, b) in rec.blocks.iter().enumerate() {
            let prev = *bounds.last().unwrap_or(&0.0);
            if !(fequal(b.lower_theta, prev) || (i == 0 && b.lower_theta.abs() < 1e-6)) {
                return Err(bad(
                    b.offset,
                    format!(
                        "ring {i} starts at theta {} but the previous ends at {prev}",
                        b.lower_theta
                    ),
                ));
            }
            if !(b.upper_theta > prev && b.upper_theta <= 90.0 + 1e-6) {
                return Err(bad(
                    b.offset,
                    format!("ring {i} has upper theta {} out of order", b.upper_theta),
                ));
            }
            if b.nphis == 1 && i > 0 {
                return Err(bad(b.offset, format!("ring {i} has a single phi")));
            }
            bounds.push(b.upper_theta);
            nphis.push(b.nphis as usize);
        }
        if let Some(builtin) = Self::builtin(&rec.name) {
            let same = builtin.rings.len() == nphis.len()
                && builtin
                    .rings
                    .iter()
                    .zip(&nphis)
                    .zip(bounds.windows(2))
                    .all(|((r, &n), w)| r.nphis == n && fequal(w[1], r.theta_hi));
            if !same {
                return Err(BsdfError::new(
                    file,
                    "AngleBasis",
                    rec.offset,
                    ErrorKind::BadBasis(format!(
                        "definition of {:?} does not match the built-in basis ({} patches, file has {})",
                        builtin.name,
                        builtin.len(),
                        nphis.iter().sum::<usize>()
                    )),
                ));
            }
            return Ok(builtin);
        }
        Ok(Self::from_table(&rec.name, &bounds, &nphis))
    }

    /// Number of patches.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the basis has no patch (never for a valid basis).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The ring holding patch `index`.
    pub fn ring_of(&self, index: usize) -> Option<&Ring> {
        self.rings
            .iter()
            .find(|r| index >= r.first && index < r.first + r.nphis)
    }

    /// The patch holding a direction of the basis hemisphere (z > 0), as
    /// Radiance's `ab_getndx`: theta from acos(z), phi from atan2(y, x), the
    /// ring with lo <= theta < hi, the patch nearest in phi. None for
    /// z <= 0 (theta 90 degrees or more) or a non-finite vector.
    pub fn patch(&self, v: [f64; 3]) -> Option<usize> {
        if !((0.0..=1.0).contains(&v[2]) && v[0].is_finite() && v[1].is_finite()) {
            return None;
        }
        let pol = v[2].acos().to_degrees();
        let mut azi = v[1].atan2(v[0]).to_degrees();
        if azi < 0.0 {
            azi += 360.0;
        }
        let ring = self.rings.iter().find(|r| pol < r.theta_hi)?;
        let mut k = ((1.0 / 360.0) * azi * ring.nphis as f64 + 0.5) as usize;
        if k >= ring.nphis {
            k = 0;
        }
        Some(ring.first + k)
    }

    /// A direction inside patch `index` for the unit square point `u`,
    /// uniform in projected solid angle (cos^2 theta uniform between the ring
    /// bounds, phi uniform across the patch). `u = [0.5, 0.5]` is near the
    /// patch centre.
    pub fn direction(&self, index: usize, u: [f64; 2]) -> Option<[f64; 3]> {
        let ring = self.ring_of(index)?;
        let k = (index - ring.first) as f64;
        let (c0, c1) = (
            ring.theta_lo.to_radians().cos(),
            ring.theta_hi.to_radians().cos(),
        );
        let cos2 = c0 * c0 + (c1 * c1 - c0 * c0) * u[0];
        let cos_t = cos2.max(0.0).sqrt();
        let sin_t = (1.0 - cos2).max(0.0).sqrt();
        let phi = if ring.nphis == 1 {
            2.0 * PI * u[1]
        } else {
            2.0 * PI * (k + u[1] - 0.5) / ring.nphis as f64
        };
        Some([sin_t * phi.cos(), sin_t * phi.sin(), cos_t])
    }

    /// The patch centre direction used for representative evaluations
    /// (theta at the middle of the ring, phi at the patch centre; the
    /// normal for the first ring when it has a single patch).
    pub fn center(&self, index: usize) -> Option<[f64; 3]> {
        let ring = self.ring_of(index)?;
        let theta = if ring.nphis == 1 && ring.theta_lo == 0.0 {
            0.0
        } else {
            0.5 * (ring.theta_lo + ring.theta_hi)
        }
        .to_radians();
        let phi = 2.0 * PI * (index - ring.first) as f64 / ring.nphis as f64;
        Some([
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        ])
    }

    /// Projected solid angle of patch `index`:
    /// pi (cos^2 lo - cos^2 hi) / nphis (Radiance's `ab_getohm`).
    pub fn projected_solid_angle(&self, index: usize) -> f64 {
        let Some(ring) = self.ring_of(index) else {
            return 0.0;
        };
        let c1 = ring.theta_hi.to_radians().cos();
        if ring.nphis == 1 {
            return PI * (1.0 - c1 * c1);
        }
        let c0 = ring.theta_lo.to_radians().cos();
        PI * (c0 * c0 - c1 * c1) / ring.nphis as f64
    }

    /// The patch reached by rotating patch `index` half a turn in phi:
    /// Radiance's reciprocity index map for one basis.
    pub fn half_turn(&self, index: usize) -> usize {
        match self.ring_of(index) {
            Some(r) => r.first + (index - r.first + r.nphis / 2) % r.nphis,
            None => index,
        }
    }
}

/// A Klems BSDF matrix, `values[out * ninc + inc]` in 1/sr.
#[derive(Debug, Clone, PartialEq)]
pub struct KlemsMatrix {
    /// Basis of the incident direction (columns).
    pub incident: KlemsBasis,
    /// Basis of the outgoing direction (rows).
    pub outgoing: KlemsBasis,
    /// BSDF values, one row per outgoing patch.
    pub values: Vec<f32>,
}

impl KlemsMatrix {
    /// BSDF value for an incident and an outgoing patch.
    pub fn value(&self, inc: usize, out: usize) -> f32 {
        self.values[out * self.incident.len() + inc]
    }

    /// Parses the text of `<ScatteringData>` for the given bases. Numbers are
    /// separated by white space and optional commas, as Radiance reads them;
    /// negatives become 0. `offset` is the byte offset of the text in the
    /// file, so errors point at the bad number.
    pub fn parse(
        file: &Path,
        text: &str,
        offset: u64,
        structure: DataStructure,
        incident: KlemsBasis,
        outgoing: KlemsBasis,
    ) -> Result<Self, BsdfError> {
        let (ninc, nout) = (incident.len(), outgoing.len());
        let Some(expected) = ninc.checked_mul(nout) else {
            return Err(BsdfError::new(
                file,
                "ScatteringData",
                offset,
                ErrorKind::BadBasis(format!("{ninc} x {nout} patches is too many")),
            ));
        };
        // every value takes at least two bytes, so a short text cannot hold
        // them: do not reserve memory the text could never fill
        let mut raw = Vec::with_capacity(expected.min(text.len() / 2 + 1));
        let mut end = 0;
        for (pos, tok) in tokens(text) {
            if raw.len() == expected {
                return Err(BsdfError::new(
                    file,
                    "ScatteringData",
                    offset + pos as u64,
                    ErrorKind::TooManyValues { expected },
                ));
            }
            let v: f64 = tok.parse().map_err(|_| {
                BsdfError::new(
                    file,
                    "ScatteringData",
                    offset + pos as u64,
                    ErrorKind::BadNumber(tok.chars().take(40).collect()),
                )
            })?;
            // the values are kept as f32: 1e39 would become infinite
            if !v.is_finite() || !(v as f32).is_finite() {
                return Err(BsdfError::new(
                    file,
                    "ScatteringData",
                    offset + pos as u64,
                    ErrorKind::BadNumber(tok.to_string()),
                ));
            }
            raw.push(v.max(0.0) as f32);
            end = pos + tok.len();
        }
        if raw.len() < expected {
            return Err(BsdfError::new(
                file,
                "ScatteringData",
                offset + end as u64,
                ErrorKind::TooFewValues {
                    expected,
                    found: raw.len(),
                },
            ));
        }
        let values = match structure {
            DataStructure::Rows => {
                let mut v = vec![0.0; expected];
                for i in 0..ninc {
                    for o in 0..nout {
                        v[o * ninc + i] = raw[i * nout + o];
                    }
                }
                v
            }
            _ => raw,
        };
        Ok(Self {
            incident,
            outgoing,
            values,
        })
    }

    /// Directional-hemispherical total for incident patch `inc`:
    /// sum over outgoing patches of value times projected solid angle.
    pub fn hemispherical(&self, inc: usize) -> f64 {
        (0..self.outgoing.len())
            .map(|o| self.value(inc, o) as f64 * self.outgoing.projected_solid_angle(o))
            .sum()
    }

    /// Smallest value (the part Radiance separates as Lambertian).
    pub fn min_value(&self) -> f32 {
        self.values.iter().copied().fold(f32::INFINITY, f32::min)
    }
}

/// Splits scattering data into number tokens with their byte positions;
/// separators are white space and commas.
pub(crate) fn tokens(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let bytes = text.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < bytes.len() && (bytes[i].is_ascii_whitespace() || bytes[i] == b',') {
            i += 1;
        }
        if i >= bytes.len() {
            return None;
        }
        let start = i;
        while i < bytes.len() && !(bytes[i].is_ascii_whitespace() || bytes[i] == b',') {
            i += 1;
        }
        Some((start, &text[start..i]))
    })
}
