//! Window surface sampling for the daylight matrix, as Radiance's
//! genklemsamp: stratified points on a window polygon, and for each patch
//! of the Klems full basis a set of directions inside that patch.
//!
//! Klems full basis (docs/conventions.md, "Klems bases and patch
//! numbering"; its one definition is `daylight_bsdf::klems`, re-exported
//! here): theta bounds 0, 5, 15, 25, 35, 45, 55, 65, 75, 90 degrees with
//! 1, 8, 16, 20, 24, 24, 24, 16, 12 patches per ring (145); patch k of a
//! ring is centred at phi = 2 pi k / n, phi measured from local +X toward
//! local +Y.
//!
//! Local frame: +Z is the sampling side of the window (its polygon normal,
//! or the opposite when [`NormalSide::Against`]), +Y is the up vector made
//! perpendicular to Z (Radiance's `u=+Z`), +X = Y x Z. Directions within a
//! patch are uniform in projected solid angle (cos^2 theta linear, phi
//! linear), so a sample's weight is the patch's projected solid angle
//! divided by the sample count. Points are stratified over the polygon's
//! area; the random numbers are a deterministic hash of (seed, patch,
//! sample), so runs repeat.

use crate::triangulate::triangulate;
use std::f64::consts::PI;

/// The Klems full basis, defined once in `daylight_bsdf::klems`: theta
/// bounds of its rings (degrees), patches per ring, and patches in all.
pub use daylight_bsdf::klems::{
    FULL_PATCHES as FULL_BASIS_PATCHES, FULL_PATCHES_PER_RING as PATCHES_PER_RING,
    FULL_THETA_BOUNDS as THETA_BOUNDS,
};

/// Which side of the polygon the directions leave from, named after the
/// polygon's normal (right-hand rule on its vertex order). Geometry only:
/// which side is the room is the caller's to know (a BSDF's sides are
/// `daylight_bsdf::Side`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalSide {
    /// Along the normal.
    Along,
    /// Against it.
    Against,
}

/// One sample: a point on the window and a direction leaving it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowSample {
    /// Point on the polygon.
    pub origin: [f64; 3],
    /// Unit direction.
    pub dir: [f64; 3],
    /// Klems patch index (0..145).
    pub patch: usize,
}

/// A Klems patch: ring, index in the ring, and bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Patch {
    /// Ring (0..9).
    pub ring: usize,
    /// Patch within the ring.
    pub k: usize,
    /// Lower theta bound, radians.
    pub theta_lo: f64,
    /// Upper theta bound, radians.
    pub theta_hi: f64,
    /// Patches in this ring.
    pub n: usize,
}

impl Patch {
    /// The projected solid angle, pi (cos^2 lo - cos^2 hi) / n.
    pub fn projected_solid_angle(&self) -> f64 {
        PI * (self.theta_lo.cos().powi(2) - self.theta_hi.cos().powi(2)) / self.n as f64
    }
}

/// The patch with full-basis index `i`.
pub fn patch(i: usize) -> Patch {
    let mut first = 0;
    for (ring, &n) in PATCHES_PER_RING.iter().enumerate() {
        if i < first + n {
            return Patch {
                ring,
                k: i - first,
                theta_lo: THETA_BOUNDS[ring].to_radians(),
                theta_hi: THETA_BOUNDS[ring + 1].to_radians(),
                n,
            };
        }
        first += n;
    }
    panic!("klems patch index {i} out of range 0..{FULL_BASIS_PATCHES}");
}

/// The full-basis patch containing local direction (theta, phi), radians.
pub fn patch_of(theta: f64, phi: f64) -> usize {
    let deg = theta.to_degrees();
    let mut first = 0;
    for (ring, &n) in PATCHES_PER_RING.iter().enumerate() {
        if deg < THETA_BOUNDS[ring + 1] || ring == PATCHES_PER_RING.len() - 1 {
            let w = 2.0 * PI / n as f64;
            let k = ((phi + w / 2.0).rem_euclid(2.0 * PI) / w).floor() as usize % n;
            return first + k;
        }
        first += n;
    }
    unreachable!("the last ring takes every theta")
}

/// Deterministic hash to [0, 1) (SplitMix64).
fn hash01(mut x: u64) -> f64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 31;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

fn rnd(seed: u64, patch: usize, j: usize, dim: u64) -> f64 {
    hash01(seed ^ ((patch as u64) << 40) ^ ((j as u64) << 8) ^ dim)
}

type V3 = [f64; 3];
fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn unit(a: V3) -> Option<V3> {
    let l = dot(a, a).sqrt();
    (l > 0.0).then(|| a.map(|c| c / l))
}

/// Why a window cannot be sampled.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum SampleError {
    /// The polygon has no area.
    #[error("window polygon has zero area")]
    ZeroArea,
    /// The up vector is parallel to the window normal.
    #[error("up vector is parallel to the window normal")]
    UpParallel,
}

/// The window's local frame (X, Y, Z) for a side and an up vector.
pub fn frame(verts: &[V3], side: NormalSide, up: V3) -> Result<[V3; 3], SampleError> {
    let mut n = [0.0; 3];
    for i in 0..verts.len() {
        let a = verts[i];
        let b = verts[(i + 1) % verts.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    let mut z = unit(n).ok_or(SampleError::ZeroArea)?;
    if side == NormalSide::Against {
        z = z.map(|c| -c);
    }
    let y = unit(sub(up, z.map(|c| c * dot(up, z)))).ok_or(SampleError::UpParallel)?;
    // Directions only (z is a unit normal, `up` a direction whose length
    // the user picks): no length in scene units.
    if dot(cross(up, z), cross(up, z)) < 1e-12 {
        return Err(SampleError::UpParallel);
    }
    let x = cross(y, z);
    Ok([x, y, z])
}

/// `per_patch` samples for every patch of the Klems full basis (patch
/// order, then sample order) on the window polygon `verts`.
pub fn sample_window(
    verts: &[V3],
    side: NormalSide,
    up: V3,
    per_patch: usize,
    seed: u64,
) -> Result<Vec<WindowSample>, SampleError> {
    let [fx, fy, fz] = frame(verts, side, up)?;
    let tris = triangulate(verts);
    let areas: Vec<f64> = tris
        .iter()
        .map(|&[a, b, c]| {
            let n = cross(sub(verts[b], verts[a]), sub(verts[c], verts[a]));
            0.5 * dot(n, n).sqrt()
        })
        .collect();
    let total: f64 = areas.iter().sum();
    if total <= 0.0 {
        return Err(SampleError::ZeroArea);
    }
    let mut out = Vec::with_capacity(FULL_BASIS_PATCHES * per_patch);
    for pi in 0..FULL_BASIS_PATCHES {
        let p = patch(pi);
        let (c2lo, c2hi) = (p.theta_lo.cos().powi(2), p.theta_hi.cos().powi(2));
        let w = 2.0 * PI / p.n as f64;
        for j in 0..per_patch {
            // Stratified in area (first coordinate) and in projected solid
            // angle (cos^2 theta); the strata of the two are shuffled
            // against each other by a hashed permutation-free offset.
            let s = (j as f64 + rnd(seed, pi, j, 1)) / per_patch as f64;
            let jd = (j * 7919 + pi) % per_patch.max(1);
            let sd = (jd as f64 + rnd(seed, pi, j, 2)) / per_patch as f64;
            // Pick the triangle by area CDF and reuse the remainder.
            let mut acc = 0.0;
            let mut ti = tris.len() - 1;
            let mut u1 = 0.0;
            for (k, a) in areas.iter().enumerate() {
                let next = acc + a / total;
                if s < next || k == tris.len() - 1 {
                    ti = k;
                    u1 = ((s - acc) / (next - acc)).clamp(0.0, 1.0);
                    break;
                }
                acc = next;
            }
            let u2 = rnd(seed, pi, j, 3);
            let [a, b, c] = tris[ti];
            let su = u1.sqrt();
            let (ba, ca) = (1.0 - su, su * (1.0 - u2));
            let cb = su * u2;
            let origin = [0, 1, 2].map(|k| ba * verts[a][k] + ca * verts[b][k] + cb * verts[c][k]);
            // Direction uniform in projected solid angle within the patch.
            let c2 = c2lo - sd * (c2lo - c2hi);
            let ct = c2.max(0.0).sqrt();
            let st = (1.0 - c2).max(0.0).sqrt();
            let phi = if p.n == 1 {
                2.0 * PI * rnd(seed, pi, j, 4)
            } else {
                w * p.k as f64 + (rnd(seed, pi, j, 4) - 0.5) * w
            };
            let (lx, ly) = (st * phi.cos(), st * phi.sin());
            let dir = [0, 1, 2].map(|k| lx * fx[k] + ly * fy[k] + ct * fz[k]);
            out.push(WindowSample {
                origin,
                dir,
                patch: pi,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patches_are_the_bsdf_crates_full_basis() {
        let full = daylight_bsdf::KlemsBasis::full();
        assert_eq!(full.len(), FULL_BASIS_PATCHES);
        for i in 0..FULL_BASIS_PATCHES {
            let (p, r) = (patch(i), full.ring_of(i).unwrap());
            assert_eq!((p.n, p.k), (r.nphis, i - r.first));
            assert_eq!(p.theta_lo, r.theta_lo.to_radians());
            assert_eq!(p.theta_hi, r.theta_hi.to_radians());
        }
    }

    #[test]
    fn basis_is_full_klems() {
        assert_eq!(PATCHES_PER_RING.iter().sum::<usize>(), FULL_BASIS_PATCHES);
        let total: f64 = (0..FULL_BASIS_PATCHES)
            .map(|i| patch(i).projected_solid_angle())
            .sum();
        assert!((total - PI).abs() < 1e-12);
        assert_eq!(patch_of(0.01, 0.0), 0);
        assert_eq!(patch_of(10f64.to_radians(), 0.0), 1);
        assert_eq!(patch_of(10f64.to_radians(), PI / 2.0), 3);
        assert_eq!(patch_of(89f64.to_radians(), -0.01), 144 - 11);
    }

    #[test]
    fn samples_fall_in_their_patches_and_on_the_window() {
        // A south-facing window (normal -Y), 2 m wide, 1.5 m high.
        let w = [
            [0.0, 0.0, 1.0],
            [2.0, 0.0, 1.0],
            [2.0, 0.0, 2.5],
            [0.0, 0.0, 2.5],
        ];
        let [fx, fy, fz] = frame(&w, NormalSide::Along, [0.0, 0.0, 1.0]).unwrap();
        assert!((fz[1] + 1.0).abs() < 1e-12, "{fz:?}");
        assert!((fy[2] - 1.0).abs() < 1e-12);
        let s = sample_window(&w, NormalSide::Along, [0.0, 0.0, 1.0], 16, 7).unwrap();
        assert_eq!(s.len(), 145 * 16);
        let mut cos2 = vec![0.0; 145];
        for x in &s {
            assert!(x.origin[1].abs() < 1e-12);
            assert!((0.0..=2.0).contains(&x.origin[0]) && (1.0..=2.5).contains(&x.origin[2]));
            let l = [dot(x.dir, fx), dot(x.dir, fy), dot(x.dir, fz)];
            let theta = l[2].clamp(-1.0, 1.0).acos();
            let phi = l[1].atan2(l[0]);
            assert_eq!(patch_of(theta, phi), x.patch);
            cos2[x.patch] += l[2] * l[2] / 16.0;
        }
        // Stratified in cos^2 theta: the mean sits mid-patch.
        for (i, c) in cos2.iter().enumerate() {
            let p = patch(i);
            let mid = 0.5 * (p.theta_lo.cos().powi(2) + p.theta_hi.cos().powi(2));
            let width = p.theta_lo.cos().powi(2) - p.theta_hi.cos().powi(2);
            assert!((c - mid).abs() < 0.1 * width + 1e-12, "patch {i}");
        }
        // Points cover the window: the mean is near its centre.
        let mx = s.iter().map(|x| x.origin[0]).sum::<f64>() / s.len() as f64;
        let mz = s.iter().map(|x| x.origin[2]).sum::<f64>() / s.len() as f64;
        assert!(
            (mx - 1.0).abs() < 0.02 && (mz - 1.75).abs() < 0.02,
            "{mx} {mz}"
        );
        // Same seed, same samples; the back side mirrors the normal.
        assert_eq!(
            s,
            sample_window(&w, NormalSide::Along, [0.0, 0.0, 1.0], 16, 7).unwrap()
        );
        let b = sample_window(&w, NormalSide::Against, [0.0, 0.0, 1.0], 1, 7).unwrap();
        assert!(b.iter().all(|x| x.dir[1] > 0.0));
        assert_eq!(
            sample_window(&w[..2], NormalSide::Along, [0.0, 0.0, 1.0], 1, 0),
            Err(SampleError::ZeroArea)
        );
        assert_eq!(
            sample_window(&w, NormalSide::Along, [0.0, 1.0, 0.0], 1, 0),
            Err(SampleError::UpParallel)
        );
    }
}
