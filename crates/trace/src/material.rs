//! Materials as the tracer needs them, resolved from Radiance records, and
//! how each one scatters a path.
//!
//! The models follow Radiance's definitions of the arguments:
//! - `plastic r g b spec rough`: diffuse `rgb (1 - spec)`, white specular
//!   `spec` (Ward isotropic lobe of roughness `rough`, a mirror at 0);
//! - `metal`: the same with the specular coloured by `rgb`;
//! - `trans r g b spec rough trans tspec`: of the non-specular part `trans`
//!   is transmitted, of that `tspec` straight through, the rest diffusely;
//! - `glass tn_r tn_g tn_b [n]`: a thin pane of index `n` (1.52), Fresnel
//!   reflection and transmission with the two faces' interreflections
//!   summed, as Radiance's m_glass.c; the ray passes straight through;
//! - `mirror r g b`: specular reflection;
//! - `glow`, `light`, `spotlight`: emitters; a path that reaches one ends
//!   there, in a receiver bin if the surface is one;
//! - `illum` and `void`: invisible to these paths (Radiance uses illum only
//!   for its direct-source sampling);
//! - `antimatter mod1 .. modN`: a closed volume (outward normals) inside
//!   which the surfaces modified by `mod1 .. modN` are invisible; where a
//!   path leaves the volume inside such an object (it went through more
//!   of their front faces than back faces), the exit is shaded with
//!   `mod1`, as Radiance's m_clip.c does (`void` first: never shaded).
//!   The tracer resolves the names ([`crate::TraceScene::new`]);
//! - `BSDF 6 thick file.xml ux uy uz funcfile`: WINDOW XML data (Klems or
//!   tensor tree, daylight_bsdf) in the surface's frame, +Z the surface
//!   normal (Radiance's front, the interior), +Y the up vector made
//!   perpendicular to it. The file is found relative to the folder of the
//!   scene file that names it. Scattering through it is importance-sampled
//!   and does not use up a diffuse bounce.

use std::path::PathBuf;
use std::sync::Arc;

use daylight_bsdf::Bsdf;
use daylight_scene::Primitive;

/// What a surface does to a path.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Diffuse plus a Ward specular lobe.
    Ward {
        /// Diffuse reflectance.
        diffuse: [f64; 3],
        /// Specular reflectance.
        specular: [f64; 3],
        /// Ward roughness (0: a mirror-like specular).
        roughness: f64,
    },
    /// Radiance's `trans`.
    Trans {
        /// Diffuse reflectance.
        diffuse: [f64; 3],
        /// Specular (white) reflectance.
        specular: f64,
        /// Diffuse transmittance.
        diffuse_trans: [f64; 3],
        /// Straight-through transmittance.
        specular_trans: [f64; 3],
    },
    /// Radiance's `glass`: transmissivity at normal incidence and index.
    Glass {
        /// Transmissivity per channel (Radiance's `tn`).
        tn: [f64; 3],
        /// Refractive index.
        index: f64,
    },
    /// Specular reflection.
    Mirror {
        /// Reflectance.
        color: [f64; 3],
    },
    /// An emitter: paths end here.
    Emitter,
    /// Invisible: paths pass through.
    Invisible,
    /// Absorbs everything (the direct-only override of reflecting surfaces).
    Black,
    /// Radiance's `antimatter`: entering its volume makes the surfaces
    /// of the clip bits `mask` invisible, leaving it visible again.
    Antimatter {
        /// The clip bits of the modifiers it cuts ([`crate::TraceScene`]
        /// gives each cut modifier one bit).
        mask: u32,
        /// The material (index into the tracer's list) of the first
        /// modifier, shading an exit inside a cut object; `None` for void.
        shade: Option<u32>,
    },
    /// Measured data (Radiance's `BSDF`).
    Bsdf {
        /// The loaded BSDF.
        bsdf: Arc<Bsdf>,
        /// The up vector (the BSDF frame's +Y before orthogonalising).
        up: [f64; 3],
        /// The XML file it came from.
        file: PathBuf,
    },
}

/// A material record the tracer cannot use.
#[derive(Debug, thiserror::Error)]
#[error("{location}: {kind} {name:?}: {message}")]
pub struct MaterialError {
    /// Where the record was written (`file:line`).
    pub location: String,
    /// The material type.
    pub kind: String,
    /// Its identifier.
    pub name: String,
    /// What is wrong.
    pub message: String,
}

impl Material {
    /// The tracer's material for a Radiance material record.
    pub fn from_primitive(p: &Primitive) -> Result<Material, MaterialError> {
        let err = |message: String| MaterialError {
            location: p.location.to_string(),
            kind: p.kind.clone(),
            name: p.name.clone(),
            message,
        };
        let need = |n: usize| -> Result<&[f64], MaterialError> {
            if p.reals.len() < n {
                Err(err(format!(
                    "needs {n} real arguments, has {}",
                    p.reals.len()
                )))
            } else {
                Ok(&p.reals[..n])
            }
        };
        let rgb = |r: &[f64]| [r[0], r[1], r[2]];
        Ok(match p.kind.as_str() {
            "plastic" | "plastic2" => {
                let r = need(5)?;
                let c = rgb(r);
                Material::Ward {
                    diffuse: c.map(|v| v * (1.0 - r[3])),
                    specular: [r[3]; 3],
                    roughness: r[4],
                }
            }
            "metal" | "metal2" => {
                let r = need(5)?;
                let c = rgb(r);
                Material::Ward {
                    diffuse: c.map(|v| v * (1.0 - r[3])),
                    specular: c.map(|v| v * r[3]),
                    roughness: r[4],
                }
            }
            "trans" | "trans2" => {
                let r = need(7)?;
                let c = rgb(r);
                let (spec, trans, tspec) = (r[3], r[5], r[6]);
                Material::Trans {
                    diffuse: c.map(|v| v * (1.0 - spec) * (1.0 - trans)),
                    specular: spec,
                    diffuse_trans: c.map(|v| v * (1.0 - spec) * trans * (1.0 - tspec)),
                    specular_trans: c.map(|v| v * (1.0 - spec) * trans * tspec),
                }
            }
            "glass" => {
                let r = need(3)?;
                let index = p.reals.get(3).copied().unwrap_or(1.52);
                if index <= 1.0 {
                    return Err(err(format!("refractive index {index} must exceed 1")));
                }
                Material::Glass { tn: rgb(r), index }
            }
            "mirror" => Material::Mirror {
                color: rgb(need(3)?),
            },
            "glow" | "light" | "spotlight" => Material::Emitter,
            "illum" => Material::Invisible,
            "BSDF" => {
                if p.strings.len() < 5 {
                    return Err(err(format!(
                        "needs at least 5 string arguments (thickness, file, up vector), has {}",
                        p.strings.len()
                    )));
                }
                let thick: f64 = p.strings[0]
                    .parse()
                    .map_err(|_| err(format!("thickness {:?} is not a number", p.strings[0])))?;
                if thick != 0.0 {
                    return Err(err(format!(
                        "thickness {thick} is not supported yet (only 0, a thin proxy)"
                    )));
                }
                let mut up = [0.0; 3];
                for (k, u) in up.iter_mut().enumerate() {
                    *u = p.strings[2 + k].parse().map_err(|_| {
                        err(format!(
                            "up vector component {:?} is not a number (a function name \
                             is not supported)",
                            p.strings[2 + k]
                        ))
                    })?;
                }
                // found by the loader's search path; a scene built without
                // file access names it from the material's own folder
                let file = p.data_file.clone().unwrap_or_else(|| {
                    p.location
                        .file
                        .parent()
                        .map(|d| d.join(&p.strings[1]))
                        .unwrap_or_else(|| PathBuf::from(&p.strings[1]))
                });
                let bsdf = Bsdf::load(&file).map_err(|e| err(e.to_string()))?;
                Material::Bsdf {
                    bsdf: Arc::new(bsdf),
                    up,
                    file,
                }
            }
            other => {
                return Err(err(format!(
                    "material type {other:?} is not supported by the tracer yet"
                )))
            }
        })
    }

    /// Fresnel reflectance and transmittance of a thin pane at incidence
    /// cosine `cos_i`, per channel, as Radiance's m_glass.c computes them
    /// (both polarisations, interreflections between the faces summed).
    pub fn glass_rt(tn: [f64; 3], index: f64, cos_i: f64) -> ([f64; 3], [f64; 3]) {
        let ci = cos_i.abs().clamp(1e-9, 1.0);
        let n2 = index * index;
        let cos_t = (1.0 - 1.0 / n2 + ci * ci / n2).sqrt();
        let r1e = ((ci - index * cos_t) / (ci + index * cos_t)).powi(2);
        let r1m = ((1.0 / ci - index / cos_t) / (1.0 / ci + index / cos_t)).powi(2);
        let mut r = [0.0; 3];
        let mut t = [0.0; 3];
        for c in 0..3 {
            let d = tn[c].max(0.0).powf(1.0 / cos_t);
            let d2 = d * d;
            t[c] = 0.5 * (1.0 - r1e).powi(2) * d / (1.0 - r1e * r1e * d2)
                + 0.5 * (1.0 - r1m).powi(2) * d / (1.0 - r1m * r1m * d2);
            r[c] = 0.5 * r1e * (1.0 + (1.0 - 2.0 * r1e) * d2) / (1.0 - r1e * r1e * d2)
                + 0.5 * r1m * (1.0 + (1.0 - 2.0 * r1m) * d2) / (1.0 - r1m * r1m * d2);
        }
        (r, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clear_glass_transmits_its_nominal_value_at_normal_incidence() {
        // tn 0.96 is Radiance's 88% clear glass (T = 0.88 at normal incidence).
        let (r, t) = Material::glass_rt([0.96; 3], 1.52, 1.0);
        assert!((t[0] - 0.88).abs() < 2e-3, "{t:?}");
        assert!(r[0] > 0.07 && r[0] < 0.09, "{r:?}");
        // At grazing incidence almost everything is reflected.
        let (r, t) = Material::glass_rt([0.96; 3], 1.52, 1e-3);
        assert!(t[0] < 0.01 && r[0] > 0.98, "{r:?} {t:?}");
        for c in [1.0, 0.5, 0.1] {
            let (r, t) = Material::glass_rt([1.0; 3], 1.52, c);
            assert!(
                (r[0] + t[0] - 1.0).abs() < 1e-9,
                "lossless glass conserves energy"
            );
        }
    }
}
