//! Sun coefficients (the five-phase Cds matrix): the direct light of each
//! sun disk at each sender, as rcontrib computes it with the suns as light
//! sources, `-ab 1` in a black room and `-dj 0` (one shadow ray to the
//! disk's centre).
//!
//! - A sensor gets `cos(theta) * omega * tau` per unit sun radiance, theta
//!   the angle between its normal and the sun, omega the disk's solid
//!   angle, tau the transmittance along the shadow ray.
//! - A view ray follows specular surfaces (glass, mirrors, invisible ones)
//!   to the first other surface and gets that surface's diffuse
//!   reflectance over pi times the same (the sun patch it sees); the disk
//!   itself, seen directly, is left out (it fills no pixel at view
//!   resolutions).
//! - Along a shadow ray glass transmits by its Fresnel transmittance at
//!   that angle and `trans` by its straight-through part; anything else
//!   blocks.
//! - Through a BSDF window ([`CpuTracer::sun_coefficients_through`](crate::CpuTracer::sun_coefficients_through)) the
//!   sun is scattered: a sensor samples its hemisphere, and where a
//!   sample sees a BSDF surface, every sun adds `f(sun, view) cos omega`
//!   times the shadow ray's transmittance from that point, as Radiance's
//!   direct calculation through a BSDF material does; a pixel that sees a
//!   BSDF surface gets the same without sampling.
//!
//! - Kept per window patch ([`CpuTracer::sun_coefficients_by_patch`](crate::CpuTracer::sun_coefficients_by_patch)):
//!   where a sample meets a BSDF surface of a window group, the BSDF is
//!   left out and the rest (`w tau |cos| omega`) is binned by the Klems
//!   patch the light leaves toward the sender (V's bin), so that any BSDF,
//!   or an hourly choice among shading states, is applied afterwards
//!   ([`WindowSunCoefficients::apply`]) without tracing again: a BSDF-only
//!   change re-uses Cds. For a Klems BSDF this is the same integral as
//!   tracing through it (f is constant over an outgoing patch); a tensor
//!   tree's value is averaged over each outgoing patch. A sensor samples
//!   each patch's cone of directions toward the window on its own
//!   (uniform in solid angle, `samples / 145` each), so no sample's weight
//!   depends on which patch it happens to land in: for the office's blinds
//!   this is 8x less error than cosine-weighted samples at 2048 per sensor
//!   (tests/three_phase.rs), the hemisphere being sampled only for BSDF
//!   surfaces of no window.
//!
//! The units match the five-phase sun sky matrix (gendaymtx `-5 0.533`),
//! which divides each sun's radiance by the same disk solid angle.

use std::f64::consts::PI;

use daylight_bsdf::Bsdf;
use daylight_matrix::Matrix;
use glam::DVec3;
use rayon::prelude::*;

use crate::material::Material;
use crate::rng::{Sampler, Stratified};
use crate::tracer::{
    cosine_sample, offset_origin, ray, rows_to_matrix, toward, BsdfFrame, Clip, ClipStep, Sender,
    TraceParams, TraceScene, MAX_DEPTH,
};
use crate::window::Window;
use daylight_accel::klems::{self, FULL_BASIS_PATCHES};
use std::collections::BTreeMap;

/// The sun's apparent diameter in degrees (gendaymtx `-5 0.533`).
pub const SUN_DIAMETER_DEG: f64 = 0.533;

/// The solid angle of a sun disk of `diameter_deg`, pi (d pi / 360)^2, as
/// gendaymtx divides by it.
pub fn sun_solid_angle(diameter_deg: f64) -> f64 {
    PI * (diameter_deg * PI / 360.0).powi(2)
}

impl TraceScene {
    /// Whether any surface has a BSDF material.
    pub fn has_bsdf(&self) -> bool {
        self.materials
            .iter()
            .any(|m| matches!(m, Material::Bsdf { .. }))
    }

    /// As [`CpuTracer::sun_coefficients`](crate::CpuTracer::sun_coefficients), and sunlight scattered by BSDF
    /// surfaces: `params.samples` (at most 8192) hemisphere samples per
    /// sensor find them. Without BSDF materials this is
    /// `sun_coefficients`.
    pub(crate) fn sun_coefficients_through(
        &self,
        senders: &[Sender],
        suns: &[[f64; 3]],
        params: &TraceParams,
    ) -> Matrix {
        let mut m = self.sun_coefficients(senders, suns);
        if !self.has_bsdf() {
            return m;
        }
        let split = self.scattered_sun(senders, suns, params, &[]);
        for (r, (row, _)) in split.iter().enumerate() {
            for (dst, &v) in m.row_mut(r).iter_mut().zip(row) {
                *dst += v as f32;
            }
        }
        m
    }

    /// As [`CpuTracer::sun_coefficients_through`](crate::CpuTracer::sun_coefficients_through), but the light that a
    /// BSDF surface of one of `windows` scatters toward the sender is kept
    /// without the BSDF, per window and outgoing Klems patch (see the
    /// module doc); light scattered by other BSDF surfaces is included as
    /// `sun_coefficients_through` does. The windows' own BSDF materials are
    /// never evaluated.
    pub(crate) fn sun_coefficients_by_patch(
        &self,
        senders: &[Sender],
        suns: &[[f64; 3]],
        params: &TraceParams,
        windows: &[Window],
    ) -> WindowSunCoefficients {
        let direct = self.sun_coefficients(senders, suns);
        let split = if self.has_bsdf() {
            self.scattered_sun(senders, suns, params, windows)
        } else {
            vec![(Vec::new(), BTreeMap::new()); senders.len()]
        };
        let mut rows = Vec::new();
        let mut data: Vec<f32> = Vec::new();
        for (r, (row, bins)) in split.iter().enumerate() {
            rows.push([r as u32, NO_WINDOW, 0]);
            let d = direct.row(r);
            if row.is_empty() {
                data.extend_from_slice(d);
            } else {
                data.extend(d.iter().zip(row).map(|(&a, &b)| (a as f64 + b) as f32));
            }
            for (&(w, p), g) in bins {
                rows.push([r as u32, w, p]);
                data.extend(g.iter().map(|&v| v as f32));
            }
        }
        let mut values = Matrix::zeros(rows.len(), suns.len(), 3);
        values.data_mut().copy_from_slice(&data);
        WindowSunCoefficients { rows, values }
    }

    /// The sunlight scattered by BSDF surfaces toward each sender: the
    /// coefficients of surfaces outside `windows` (RGB per sun, empty when
    /// none), and the unweighted light of each (window, patch) bin.
    fn scattered_sun(
        &self,
        senders: &[Sender],
        suns: &[[f64; 3]],
        params: &TraceParams,
        windows: &[Window],
    ) -> Vec<SenderSun> {
        let omega = sun_solid_angle(SUN_DIAMETER_DEG);
        let suns: Vec<DVec3> = suns
            .iter()
            .map(|&s| DVec3::from(s).normalize_or_zero())
            .collect();
        let n = params.samples.clamp(1, 8192);
        // Do BSDF surfaces outside the windows exist (found by the
        // cosine-weighted samples)? The windows' own light is sampled
        // patch by patch.
        let others = self
            .tri_material
            .iter()
            .zip(&self.tri_primitive)
            .any(|(&m, &p)| {
                matches!(self.materials[m as usize], Material::Bsdf { .. })
                    && !windows.iter().any(|w| w.contains(p))
            });
        let per_patch = n.div_ceil(FULL_BASIS_PATCHES as u32).max(1);
        senders
            .par_iter()
            .enumerate()
            .map(|(i, s)| {
                let mut acc = SunAccumulator {
                    suns: &suns,
                    windows,
                    mode: Mode::Others,
                    row: Vec::new(),
                    bins: BTreeMap::new(),
                };
                match *s {
                    Sender::Sensor { origin, normal } => {
                        let nrm = DVec3::from(normal).normalize_or_zero();
                        let origin = self.local(origin);
                        if others || windows.is_empty() {
                            let grid = Stratified::new(n);
                            for k in 0..n {
                                let mut rng =
                                    Sampler::new(params.seed ^ 0x5u64, i as u64, k as u64);
                                let (u, v) = grid.sample(k, &mut rng);
                                let d = cosine_sample(nrm, u, v);
                                self.bsdf_sun(origin, d, PI / n as f64 * omega, &mut acc);
                            }
                        }
                        // Each window patch's cone of directions, sampled
                        // uniformly in solid angle: no sample's weight
                        // depends on which patch it lands in.
                        let grid = Stratified::new(per_patch);
                        for (wi, win) in windows.iter().enumerate() {
                            let [fx, fy, fz] = win.frame().map(DVec3::from);
                            for p in 0..FULL_BASIS_PATCHES {
                                let pa = klems::patch(p);
                                let (c0, c1) = (pa.theta_lo.cos(), pa.theta_hi.cos());
                                let w = 2.0 * PI / pa.n as f64;
                                let solid = w * (c0 - c1);
                                acc.mode = Mode::Patch(wi as u32, p as u32);
                                for k in 0..per_patch {
                                    let id =
                                        ((wi * FULL_BASIS_PATCHES + p) as u64) << 32 | k as u64;
                                    let mut rng = Sampler::new(params.seed ^ 0x6u64, i as u64, id);
                                    let (u, v) = grid.sample(k, &mut rng);
                                    let ct = c0 - u * (c0 - c1);
                                    let st = (1.0 - ct * ct).max(0.0).sqrt();
                                    let phi = (pa.k as f64 - 0.5 + v) * w;
                                    // Toward the window: the reverse of the
                                    // light's direction out of patch p.
                                    let d =
                                        -(fx * (st * phi.cos()) + fy * (st * phi.sin()) + fz * ct);
                                    let c = d.dot(nrm);
                                    if c > 0.0 {
                                        let scale = c * solid / per_patch as f64 * omega;
                                        self.bsdf_sun(origin, d, scale, &mut acc);
                                    }
                                }
                            }
                        }
                    }
                    Sender::Ray { origin, dir } => {
                        let d = DVec3::from(dir).normalize_or_zero();
                        if d != DVec3::ZERO {
                            acc.mode = Mode::Any;
                            self.bsdf_sun(self.local(origin), d, omega, &mut acc);
                        }
                    }
                }
                (acc.row, acc.bins)
            })
            .collect()
    }

    /// Follows a view direction through specular surfaces; where it meets
    /// a BSDF surface, adds every sun's scattered light times `scale` to
    /// `acc` (unweighted, per patch, for the surfaces of its windows).
    /// `origin` is a sender's point (surfaces it lies on are not seen).
    fn bsdf_sun(&self, origin: DVec3, dir: DVec3, scale: f64, acc: &mut SunAccumulator) {
        let (mut o, mut w) = (origin, DVec3::ONE);
        let mut clip = Clip::default();
        let mut start = true;
        for _ in 0..MAX_DEPTH {
            let Some(hit) = self.accel.closest_hit(&ray(o, dir)) else {
                return;
            };
            let tri = hit.triangle as usize;
            let pos = o + dir * hit.t as f64;
            let geometric = self.normals[tri];
            let magnitude = self.hit_magnitude(tri, o, pos);
            let next = offset_origin(pos, toward(geometric, dir), magnitude);
            if std::mem::take(&mut start) && self.lies_on(tri, hit.t, dir, magnitude) {
                o = next;
                start = true;
                continue;
            }
            let ClipStep::Surface(material) = clip.step(self, tri, dir) else {
                o = next;
                continue;
            };
            match &self.materials[material as usize] {
                Material::Invisible | Material::Antimatter { .. } => {}
                Material::Glass { tn, index } => {
                    let (_, t) = Material::glass_rt(*tn, *index, dir.dot(geometric).abs());
                    w *= DVec3::from(t);
                }
                Material::Bsdf { bsdf, up, .. } => {
                    let prim = self.tri_primitive[tri];
                    let window = acc.windows.iter().position(|win| win.contains(prim));
                    let bin = match (acc.mode, window) {
                        // A window's light is counted by its patch samples.
                        (Mode::Others, Some(_)) => return,
                        (Mode::Patch(wi, p), Some(hit)) if hit == wi as usize => Some((wi, p)),
                        (Mode::Patch(..), _) => return,
                        (_, Some(wi)) => acc.windows[wi]
                            .patch_of_outgoing(-dir)
                            .map(|p| (wi as u32, p as u32)),
                        (_, None) => None,
                    };
                    if let Some(bin) = bin {
                        let nsuns = acc.suns.len();
                        let g = acc.bins.entry(bin).or_insert_with(|| vec![0.0; nsuns * 3]);
                        for (j, &sun) in acc.suns.iter().enumerate() {
                            let c = sun.dot(geometric).abs();
                            if c == 0.0 || sun == DVec3::ZERO {
                                continue;
                            }
                            let tau = self.transmittance(pos, geometric, magnitude, sun);
                            let v = w * tau * (c * scale);
                            g[j * 3] += v.x;
                            g[j * 3 + 1] += v.y;
                            g[j * 3 + 2] += v.z;
                        }
                        return;
                    }
                    let Some(f) = BsdfFrame::new(geometric, DVec3::from(*up)) else {
                        return;
                    };
                    let view = f.to_local(-dir);
                    if acc.row.is_empty() {
                        acc.row = vec![0.0; acc.suns.len() * 3];
                    }
                    for (j, &sun) in acc.suns.iter().enumerate() {
                        let inc = f.to_local(sun);
                        if inc.z == 0.0 || sun == DVec3::ZERO {
                            continue;
                        }
                        let v = bsdf.eval(inc.to_array(), view.to_array());
                        if v <= 0.0 {
                            continue;
                        }
                        let tau = self.transmittance(pos, geometric, magnitude, sun);
                        let c = w * tau * (v * inc.z.abs() * scale);
                        acc.row[j * 3] += c.x;
                        acc.row[j * 3 + 1] += c.y;
                        acc.row[j * 3 + 2] += c.z;
                    }
                    return;
                }
                _ => return,
            }
            o = next;
        }
    }

    /// The sun coefficients of `senders` for suns in directions `suns`
    /// (unit vectors toward each sun): one row per sender, one column per
    /// sun, RGB, per unit sun radiance.
    pub(crate) fn sun_coefficients(&self, senders: &[Sender], suns: &[[f64; 3]]) -> Matrix {
        self.sun_coefficients_disk(senders, suns, 1)
    }

    /// As [`CpuTracer::sun_coefficients`](crate::CpuTracer::sun_coefficients), each sun a disk of
    /// [`SUN_DIAMETER_DEG`] sampled by `samples` shadow rays (stratified
    /// over its solid angle, the jitter hashed from the sender and sun, so
    /// a run repeats): where a slat or a frame edge cuts the disk, the
    /// coefficient is the part of the disk seen, not all or nothing as
    /// with the one ray to the centre (`samples` 1, Radiance's `-dj 0`).
    pub(crate) fn sun_coefficients_disk(
        &self,
        senders: &[Sender],
        suns: &[[f64; 3]],
        samples: u32,
    ) -> Matrix {
        let omega = sun_solid_angle(SUN_DIAMETER_DEG);
        let cos_max = (SUN_DIAMETER_DEG.to_radians() / 2.0).cos();
        let n = samples.max(1);
        let grid = Stratified::new(n);
        let suns: Vec<DVec3> = suns
            .iter()
            .map(|&s| DVec3::from(s).normalize_or_zero())
            .collect();
        let rows: Vec<Vec<f64>> = senders
            .par_iter()
            .enumerate()
            .map(|(i, s)| {
                let mut row = vec![0f64; suns.len() * 3];
                let Some((point, normal, reflect, arrived, magnitude)) = self.receiving_point(s)
                else {
                    return row;
                };
                // Shadow rays start at a sensor's point (not seeing the
                // surface it lies on); a surface point's leave toward the
                // side and the eye it is seen from (the normal minus the
                // arrival direction): from the edge where a wall meets the
                // ceiling itself, moving along the normal alone could put
                // the start behind the neighbouring surface and let the sun
                // into the corner.
                let sensor = arrived == DVec3::ZERO;
                let start = if sensor {
                    point
                } else {
                    offset_origin(point, normal - arrived, magnitude)
                };
                for (j, &sun) in suns.iter().enumerate() {
                    if sun == DVec3::ZERO {
                        continue;
                    }
                    let mut sum = DVec3::ZERO;
                    if n == 1 {
                        let c = normal.dot(sun);
                        if c > 0.0 {
                            sum = self.transmittance_from(start, sun, sensor) * c;
                        }
                    } else {
                        let (a, b) = disk_frame(sun);
                        for k in 0..n {
                            let key = (j as u64) << 32 | k as u64;
                            let mut rng = Sampler::new(0x5d15c, i as u64, key);
                            let (u, v) = grid.sample(k, &mut rng);
                            let ct = 1.0 - u * (1.0 - cos_max);
                            let st = (1.0 - ct * ct).max(0.0).sqrt();
                            let phi = 2.0 * PI * v;
                            let d = (a * (st * phi.cos()) + b * (st * phi.sin()) + sun * ct)
                                .normalize();
                            let c = normal.dot(d);
                            if c > 0.0 {
                                sum += self.transmittance_from(start, d, sensor) * c;
                            }
                        }
                        sum /= n as f64;
                    }
                    let v = reflect * sum * omega;
                    row[j * 3] = v.x;
                    row[j * 3 + 1] = v.y;
                    row[j * 3 + 2] = v.z;
                }
                row
            })
            .collect();
        rows_to_matrix(&rows, suns.len())
    }

    /// Where a sender receives sunlight: the point, the normal it faces
    /// with, the factor from irradiance there to the sender's value, for a
    /// view ray the direction it arrived in (zero for a sensor), and the
    /// magnitude its offset is relative to (a view ray's hit).
    fn receiving_point(&self, s: &Sender) -> Option<(DVec3, DVec3, DVec3, DVec3, f64)> {
        match *s {
            Sender::Sensor { origin, normal } => Some((
                self.local(origin),
                DVec3::from(normal).normalize_or_zero(),
                DVec3::ONE,
                DVec3::ZERO,
                0.0,
            )),
            Sender::Ray { origin, dir } => {
                let (mut o, mut d) = (self.local(origin), DVec3::from(dir).normalize_or_zero());
                let mut w = DVec3::ONE;
                let mut clip = Clip::default();
                let mut start = true;
                for _ in 0..MAX_DEPTH {
                    let hit = self.accel.closest_hit(&ray(o, d))?;
                    let tri = hit.triangle as usize;
                    let pos = o + d * hit.t as f64;
                    let mut n = self.normals[tri];
                    if n.dot(d) > 0.0 {
                        n = -n;
                    }
                    let magnitude = self.hit_magnitude(tri, o, pos);
                    // Not the surface the view point lies on, nor a cut.
                    if std::mem::take(&mut start) && self.lies_on(tri, hit.t, d, magnitude) {
                        o = offset_origin(pos, -n, magnitude);
                        start = true;
                        continue;
                    }
                    let ClipStep::Surface(material) = clip.step(self, tri, d) else {
                        o = offset_origin(pos, -n, magnitude);
                        continue;
                    };
                    match &self.materials[material as usize] {
                        Material::Invisible | Material::Antimatter { .. } => {}
                        Material::Glass { tn, index } => {
                            let (_, t) = Material::glass_rt(*tn, *index, -d.dot(n));
                            w *= DVec3::from(t);
                        }
                        Material::Mirror { color } => {
                            w *= DVec3::from(*color);
                            d = d - n * (2.0 * d.dot(n));
                        }
                        Material::Ward { diffuse, .. } => {
                            return Some((pos, n, w * DVec3::from(*diffuse) / PI, d, magnitude));
                        }
                        Material::Trans { diffuse, .. } => {
                            return Some((pos, n, w * DVec3::from(*diffuse) / PI, d, magnitude));
                        }
                        Material::Emitter | Material::Black | Material::Bsdf { .. } => return None,
                    }
                    // Through (n faces the arrival side) or, off a
                    // mirror, back.
                    o = offset_origin(pos, toward(n, d), magnitude);
                }
                None
            }
        }
    }

    /// Transmittance from `point`, on a surface of normal `normal` (its
    /// offset relative to `magnitude`), toward direction `dir` out of the
    /// scene.
    fn transmittance(&self, point: DVec3, normal: DVec3, magnitude: f64, dir: DVec3) -> DVec3 {
        self.transmittance_from(
            offset_origin(point, toward(normal, dir), magnitude),
            dir,
            false,
        )
    }

    /// As [`TraceScene::transmittance`] from a point already moved off its
    /// surface ([`offset_origin`]), or from a sender's point (`sender`:
    /// surfaces it lies on are not seen).
    fn transmittance_from(&self, point: DVec3, dir: DVec3, sender: bool) -> DVec3 {
        let mut o = point;
        let mut tau = DVec3::ONE;
        let mut clip = Clip::default();
        let mut start = sender;
        for _ in 0..MAX_DEPTH {
            let Some(hit) = self.accel.closest_hit(&ray(o, dir)) else {
                return tau;
            };
            let tri = hit.triangle as usize;
            let geometric = self.normals[tri];
            let pos = o + dir * hit.t as f64;
            let magnitude = self.hit_magnitude(tri, o, pos);
            let next = offset_origin(pos, toward(geometric, dir), magnitude);
            if std::mem::take(&mut start) && self.lies_on(tri, hit.t, dir, magnitude) {
                o = next;
                start = true;
                continue;
            }
            let ClipStep::Surface(material) = clip.step(self, tri, dir) else {
                o = next;
                continue;
            };
            match &self.materials[material as usize] {
                Material::Invisible | Material::Antimatter { .. } => {}
                Material::Glass { tn, index } => {
                    let (_, t) = Material::glass_rt(*tn, *index, dir.dot(geometric).abs());
                    tau *= DVec3::from(t);
                }
                Material::Trans { specular_trans, .. } => tau *= DVec3::from(*specular_trans),
                _ => return DVec3::ZERO,
            }
            if tau.max_element() <= 0.0 {
                return DVec3::ZERO;
            }
            o = next;
        }
        DVec3::ZERO
    }
}

/// Two unit vectors completing unit `d` to a frame (for the sun's disk).
fn disk_frame(d: DVec3) -> (DVec3, DVec3) {
    let t = if d.x.abs() < 0.6 { DVec3::X } else { DVec3::Y };
    let a = t.cross(d).normalize();
    (a, d.cross(a))
}

/// One sender's scattered sun: the coefficients of BSDF surfaces outside
/// the windows (RGB per sun; empty when none) and the unweighted bins.
type SenderSun = (Vec<f64>, BTreeMap<(u32, u32), Vec<f64>>);

/// Which BSDF surfaces a sample counts.
#[derive(Clone, Copy)]
enum Mode {
    /// Any (a view ray: its one direction finds whichever it meets).
    Any,
    /// Those of no window (cosine-weighted hemisphere samples).
    Others,
    /// Only the window's, into this patch's bin (the patch's samples).
    Patch(u32, u32),
}

/// Where [`TraceScene::bsdf_sun`] adds a sender's light.
struct SunAccumulator<'a> {
    suns: &'a [DVec3],
    windows: &'a [Window],
    mode: Mode,
    row: Vec<f64>,
    bins: BTreeMap<(u32, u32), Vec<f64>>,
}

/// An hour for [`WindowSunCoefficients::apply`]: its output column, its
/// sun's column and the sun's RGB radiance.
pub type SunHour = (usize, usize, [f32; 3]);

/// The window of a [`WindowSunCoefficients`] row that holds a sender's
/// light not scattered by a window BSDF.
pub const NO_WINDOW: u32 = u32::MAX;

/// Sun coefficients with the window BSDFs not yet applied
/// ([`CpuTracer::sun_coefficients_by_patch`](crate::CpuTracer::sun_coefficients_by_patch)).
///
/// Each sender has one row with window [`NO_WINDOW`]: its coefficients
/// for the light that reaches it other than through a window BSDF (the
/// direct beam, and BSDF surfaces of no window group). It then has one row
/// per (window, outgoing Klems patch) that sunlight reached through:
/// `w tau |cos theta_sun| omega` per sun, which the BSDF value
/// f(sun, patch) multiplies.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowSunCoefficients {
    /// (sender, window or [`NO_WINDOW`], patch) of each row of `values`,
    /// senders in order, each sender's [`NO_WINDOW`] row first.
    pub rows: Vec<[u32; 3]>,
    /// One row per entry of `rows`, one column per sun, RGB.
    pub values: Matrix,
}

/// Why a matrix is not a [`WindowSunCoefficients`] file.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("not a per-patch sun coefficient matrix: {0}")]
pub struct SunMatrixError(String);

impl WindowSunCoefficients {
    /// Coefficients with no window light: one [`NO_WINDOW`] row per row
    /// of `cds` (senders x suns).
    pub fn direct(cds: Matrix) -> WindowSunCoefficients {
        let rows = (0..cds.rows() as u32).map(|r| [r, NO_WINDOW, 0]).collect();
        WindowSunCoefficients { rows, values: cds }
    }

    /// Number of senders.
    pub fn senders(&self) -> usize {
        self.rows.iter().filter(|r| r[1] == NO_WINDOW).count()
    }

    /// One matrix for files: column 0 holds each row's (sender, window,
    /// patch) as R, G, B (integers, exact in f32 below 2^24; the window
    /// [`NO_WINDOW`] as -1), the suns follow.
    pub fn to_matrix(&self) -> Matrix {
        let suns = self.values.cols();
        let mut m = Matrix::zeros(self.rows.len(), suns + 1, 3);
        for (r, id) in self.rows.iter().enumerate() {
            let row = m.row_mut(r);
            row[0] = id[0] as f32;
            row[1] = if id[1] == NO_WINDOW {
                -1.0
            } else {
                id[1] as f32
            };
            row[2] = id[2] as f32;
            row[3..].copy_from_slice(self.values.row(r));
        }
        m
    }

    /// The inverse of [`WindowSunCoefficients::to_matrix`].
    pub fn from_matrix(m: &Matrix) -> Result<WindowSunCoefficients, SunMatrixError> {
        if m.ncomp() != 3 || m.cols() == 0 {
            return Err(SunMatrixError(format!(
                "{} columns of {} components",
                m.cols(),
                m.ncomp()
            )));
        }
        let mut rows = Vec::with_capacity(m.rows());
        let mut values = Matrix::zeros(m.rows(), m.cols() - 1, 3);
        let mut next = 0u32;
        for r in 0..m.rows() {
            let row = m.row(r);
            let int =
                |v: f32| (v >= 0.0 && v.fract() == 0.0 && v < 16_777_216.0).then_some(v as u32);
            let sender = int(row[0]);
            let window = if row[1] == -1.0 {
                Some(NO_WINDOW)
            } else {
                int(row[1])
            };
            let patch = int(row[2]).filter(|&p| (p as usize) < FULL_BASIS_PATCHES);
            let (Some(s), Some(w), Some(p)) = (sender, window, patch) else {
                return Err(SunMatrixError(format!(
                    "row {r}: bad index {:?}",
                    &row[..3]
                )));
            };
            // Senders in order, each opening with its own row.
            let in_order = if w == NO_WINDOW {
                s == next
            } else {
                s + 1 == next
            };
            if !in_order {
                return Err(SunMatrixError(format!("row {r}: sender {s} out of order")));
            }
            if w == NO_WINDOW {
                next += 1;
            }
            rows.push([s, w, p]);
            values.row_mut(r).copy_from_slice(&row[3..]);
        }
        Ok(WindowSunCoefficients { rows, values })
    }

    /// Adds `scale(sun column, hour's RGB)`-weighted coefficients to `out`:
    /// for each hour `j` with sun column `suns[j]` and RGB `rgb[j]`, and
    /// each sender `s`, `out[first + s][j] += sum over s's rows of value x
    /// f x rgb`, where f is 1 for the [`NO_WINDOW`] row and
    /// `factor(window, patch, sun column)` otherwise.
    pub fn apply(
        &self,
        out: &mut Matrix,
        first: usize,
        hours: &[SunHour],
        factor: &(dyn Fn(u32, u32, usize) -> f64 + Sync),
    ) {
        // Each sender's rows add into its own output row: senders run in
        // parallel, and each output value still sums its rows in order.
        let mut starts: Vec<usize> = (0..self.rows.len())
            .filter(|&r| self.rows[r][1] == NO_WINDOW)
            .collect();
        let senders = starts.len();
        starts.push(self.rows.len());
        let width = out.cols() * 3;
        let dst = &mut out.data_mut()[first * width..(first + senders) * width];
        dst.par_chunks_mut(width).enumerate().for_each(|(s, orow)| {
            for r in starts[s]..starts[s + 1] {
                let [_, w, p] = self.rows[r];
                let vrow = self.values.row(r);
                for &(j, c, rgb) in hours {
                    let k = &vrow[c * 3..c * 3 + 3];
                    if k.iter().all(|&x| x == 0.0) {
                        continue;
                    }
                    let f = if w == NO_WINDOW { 1.0 } else { factor(w, p, c) };
                    if f == 0.0 {
                        continue;
                    }
                    let o = &mut orow[j * 3..j * 3 + 3];
                    for ch in 0..3 {
                        o[ch] = (o[ch] as f64 + k[ch] as f64 * f * rgb[ch] as f64) as f32;
                    }
                }
            }
        });
    }

    /// Cds itself for one BSDF per window (`bsdfs[window]`, the window's
    /// frame from `windows`): one row per sender, one column per sun.
    pub fn resolve(&self, windows: &[Window], bsdfs: &[&Bsdf], suns: &[[f64; 3]]) -> Matrix {
        let tables: Vec<Vec<f64>> = windows
            .iter()
            .zip(bsdfs)
            .map(|(w, b)| patch_factors(b, w, suns))
            .collect();
        let n = suns.len();
        let mut out = Matrix::zeros(self.senders(), n, 3);
        let hours: Vec<SunHour> = (0..n).map(|c| (c, c, [1.0; 3])).collect();
        self.apply(&mut out, 0, &hours, &|w, p, c| {
            tables[w as usize][p as usize * n + c]
        });
        out
    }
}

/// The BSDF factor of every (outgoing Klems patch, sun) of a window, `p *
/// suns.len() + sun`: f(sun, out) averaged over a 4 x 4 grid of outgoing
/// directions inside the patch, uniform in projected solid angle (for a
/// Klems BSDF every point gives the patch's value). Both directions are in
/// the window's frame, the sun's as it is (toward the sun), the outgoing
/// one into the room; 0 for suns parallel to the window.
pub fn patch_factors(bsdf: &Bsdf, window: &Window, suns: &[[f64; 3]]) -> Vec<f64> {
    const N: usize = 4;
    let [x, y, z] = window.frame().map(DVec3::from);
    let local = |d: DVec3| DVec3::new(d.dot(x), d.dot(y), d.dot(z));
    let outs: Vec<Vec<[f64; 3]>> = (0..FULL_BASIS_PATCHES)
        .map(|p| {
            let pa = klems::patch(p);
            let w = 2.0 * PI / pa.n as f64;
            let (c0, c1) = (pa.theta_lo.cos().powi(2), pa.theta_hi.cos().powi(2));
            let mut v = Vec::with_capacity(N * N);
            for a in 0..N {
                let ct = (c0 + (c1 - c0) * (a as f64 + 0.5) / N as f64).sqrt();
                let st = (1.0 - ct * ct).max(0.0).sqrt();
                for b in 0..N {
                    let phi = (pa.k as f64 - 0.5 + (b as f64 + 0.5) / N as f64) * w;
                    v.push([st * phi.cos(), st * phi.sin(), ct]);
                }
            }
            v
        })
        .collect();
    let incs: Vec<Option<[f64; 3]>> = suns
        .iter()
        .map(|&s| {
            let l = local(DVec3::from(s).normalize_or_zero());
            (l.z != 0.0 && l.is_finite()).then(|| l.to_array())
        })
        .collect();
    if suns.is_empty() {
        // A year without sun (or every sun culled): nothing to weigh.
        return Vec::new();
    }
    let mut t = vec![0.0; FULL_BASIS_PATCHES * suns.len()];
    t.par_chunks_mut(suns.len())
        .enumerate()
        .for_each(|(p, row)| {
            for (j, inc) in incs.iter().enumerate() {
                if let Some(inc) = inc {
                    row[j] =
                        outs[p].iter().map(|&o| bsdf.eval(*inc, o)).sum::<f64>() / (N * N) as f64;
                }
            }
        });
    t
}
