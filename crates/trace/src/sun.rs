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
//! - Through a BSDF window ([`TraceScene::sun_coefficients_through`]) the
//!   sun is scattered: a sensor samples its hemisphere, and where a
//!   sample sees a BSDF surface, every sun adds `f(sun, view) cos omega`
//!   times the shadow ray's transmittance from that point, as Radiance's
//!   direct calculation through a BSDF material does; a pixel that sees a
//!   BSDF surface gets the same without sampling.
//!
//! The units match the five-phase sun sky matrix (gendaymtx `-5 0.533`),
//! which divides each sun's radiance by the same disk solid angle.

use std::f64::consts::PI;

use daylight_accel::Ray;
use daylight_matrix::Matrix;
use glam::DVec3;
use rayon::prelude::*;

use crate::material::Material;
use crate::rng::{Sampler, Stratified};
use crate::tracer::{
    cosine_sample, rows_to_matrix, BsdfFrame, Sender, TraceParams, TraceScene, MAX_DEPTH,
    RAY_EPSILON,
};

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

    /// As [`TraceScene::sun_coefficients`], and sunlight scattered by BSDF
    /// surfaces: `params.samples` (at most 8192) hemisphere samples per
    /// sensor find them. Without BSDF materials this is
    /// `sun_coefficients`.
    pub fn sun_coefficients_through(
        &self,
        senders: &[Sender],
        suns: &[[f64; 3]],
        params: &TraceParams,
    ) -> Matrix {
        let mut m = self.sun_coefficients(senders, suns);
        if !self
            .materials
            .iter()
            .any(|m| matches!(m, Material::Bsdf { .. }))
        {
            return m;
        }
        let omega = sun_solid_angle(SUN_DIAMETER_DEG);
        let suns: Vec<DVec3> = suns
            .iter()
            .map(|&s| DVec3::from(s).normalize_or_zero())
            .collect();
        let n = params.samples.clamp(1, 8192);
        let rows: Vec<Vec<f64>> = senders
            .par_iter()
            .enumerate()
            .map(|(i, s)| {
                let mut row = vec![0f64; suns.len() * 3];
                match *s {
                    Sender::Sensor { origin, normal } => {
                        let nrm = DVec3::from(normal).normalize_or_zero();
                        let grid = Stratified::new(n);
                        for k in 0..n {
                            let mut rng = Sampler::new(params.seed ^ 0x5u64, i as u64, k as u64);
                            let (u, v) = grid.sample(k, &mut rng);
                            let d = cosine_sample(nrm, u, v);
                            self.bsdf_sun(
                                DVec3::from(origin),
                                d,
                                &suns,
                                PI / n as f64 * omega,
                                &mut row,
                            );
                        }
                    }
                    Sender::Ray { origin, dir } => {
                        let d = DVec3::from(dir).normalize_or_zero();
                        if d != DVec3::ZERO {
                            self.bsdf_sun(DVec3::from(origin), d, &suns, omega, &mut row);
                        }
                    }
                }
                row
            })
            .collect();
        for (r, row) in rows.iter().enumerate() {
            for (dst, &v) in m.row_mut(r).iter_mut().zip(row) {
                *dst += v as f32;
            }
        }
        m
    }

    /// Follows a view direction through specular surfaces; where it meets
    /// a BSDF surface, adds every sun's scattered light times `scale`.
    fn bsdf_sun(&self, origin: DVec3, dir: DVec3, suns: &[DVec3], scale: f64, row: &mut [f64]) {
        let (mut o, mut w) = (origin, DVec3::ONE);
        for _ in 0..MAX_DEPTH {
            let Some(hit) = self.accel.closest_hit(&Ray::new(
                o.as_vec3().to_array(),
                dir.as_vec3().to_array(),
                RAY_EPSILON,
            )) else {
                return;
            };
            let tri = hit.triangle as usize;
            let pos = o + dir * hit.t as f64;
            let geometric = self.normals[tri];
            match &self.materials[self.tri_material[tri] as usize] {
                Material::Invisible => {}
                Material::Glass { tn, index } => {
                    let (_, t) = Material::glass_rt(*tn, *index, dir.dot(geometric).abs());
                    w *= DVec3::from(t);
                }
                Material::Bsdf { bsdf, up, .. } => {
                    let Some(f) = BsdfFrame::new(geometric, DVec3::from(*up)) else {
                        return;
                    };
                    let view = f.to_local(-dir);
                    for (j, &sun) in suns.iter().enumerate() {
                        let inc = f.to_local(sun);
                        if inc.z == 0.0 || sun == DVec3::ZERO {
                            continue;
                        }
                        let v = bsdf.eval(inc.to_array(), view.to_array());
                        if v <= 0.0 {
                            continue;
                        }
                        let tau = self.transmittance(pos, sun);
                        let c = w * tau * (v * inc.z.abs() * scale);
                        row[j * 3] += c.x;
                        row[j * 3 + 1] += c.y;
                        row[j * 3 + 2] += c.z;
                    }
                    return;
                }
                _ => return,
            }
            o = pos;
        }
    }

    /// The sun coefficients of `senders` for suns in directions `suns`
    /// (unit vectors toward each sun): one row per sender, one column per
    /// sun, RGB, per unit sun radiance.
    pub fn sun_coefficients(&self, senders: &[Sender], suns: &[[f64; 3]]) -> Matrix {
        let omega = sun_solid_angle(SUN_DIAMETER_DEG);
        let suns: Vec<DVec3> = suns
            .iter()
            .map(|&s| DVec3::from(s).normalize_or_zero())
            .collect();
        let rows: Vec<Vec<f64>> = senders
            .par_iter()
            .map(|s| {
                let mut row = vec![0f64; suns.len() * 3];
                let Some((point, normal, reflect)) = self.receiving_point(s) else {
                    return row;
                };
                for (j, &sun) in suns.iter().enumerate() {
                    let c = normal.dot(sun);
                    if c <= 0.0 {
                        continue;
                    }
                    let tau = self.transmittance(point, sun);
                    let v = reflect * tau * (c * omega);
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
    /// with, and the factor from irradiance there to the sender's value.
    fn receiving_point(&self, s: &Sender) -> Option<(DVec3, DVec3, DVec3)> {
        match *s {
            Sender::Sensor { origin, normal } => Some((
                DVec3::from(origin),
                DVec3::from(normal).normalize_or_zero(),
                DVec3::ONE,
            )),
            Sender::Ray { origin, dir } => {
                let (mut o, mut d) = (DVec3::from(origin), DVec3::from(dir).normalize_or_zero());
                let mut w = DVec3::ONE;
                for _ in 0..MAX_DEPTH {
                    let hit = self.accel.closest_hit(&Ray::new(
                        o.as_vec3().to_array(),
                        d.as_vec3().to_array(),
                        RAY_EPSILON,
                    ))?;
                    let tri = hit.triangle as usize;
                    let pos = o + d * hit.t as f64;
                    let mut n = self.normals[tri];
                    if n.dot(d) > 0.0 {
                        n = -n;
                    }
                    match &self.materials[self.tri_material[tri] as usize] {
                        Material::Invisible => {}
                        Material::Glass { tn, index } => {
                            let (_, t) = Material::glass_rt(*tn, *index, -d.dot(n));
                            w *= DVec3::from(t);
                        }
                        Material::Mirror { color } => {
                            w *= DVec3::from(*color);
                            d = d - n * (2.0 * d.dot(n));
                        }
                        Material::Ward { diffuse, .. } => {
                            return Some((pos, n, w * DVec3::from(*diffuse) / PI));
                        }
                        Material::Trans { diffuse, .. } => {
                            return Some((pos, n, w * DVec3::from(*diffuse) / PI));
                        }
                        Material::Emitter | Material::Black | Material::Bsdf { .. } => return None,
                    }
                    o = pos;
                }
                None
            }
        }
    }

    /// Transmittance from `point` toward direction `dir` out of the scene.
    fn transmittance(&self, point: DVec3, dir: DVec3) -> DVec3 {
        let mut o = point;
        let mut tau = DVec3::ONE;
        for _ in 0..MAX_DEPTH {
            let Some(hit) = self.accel.closest_hit(&Ray::new(
                o.as_vec3().to_array(),
                dir.as_vec3().to_array(),
                RAY_EPSILON,
            )) else {
                return tau;
            };
            let tri = hit.triangle as usize;
            let geometric = self.normals[tri];
            match &self.materials[self.tri_material[tri] as usize] {
                Material::Invisible => {}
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
            o += dir * hit.t as f64;
        }
        DVec3::ZERO
    }
}
