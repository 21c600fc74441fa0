//! A summary of a BSDF file for people: its material, its data layout and
//! components, hemispherical totals at normal incidence, their range over
//! the incident Klems patches, the patches where R + T exceeds 1 (a
//! non-physical file), and the reciprocity error of each component (as
//! Radiance's checkBSDF reports it). [`Summary`]'s `Display` is what `daylight bsdf
//! info` prints.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::document::Length;
use crate::reciprocity::{reciprocity, Reciprocity};
use crate::{flags, Bsdf, Distribution, KlemsBasis, Side};

/// R + T above 1 by more than this counts as non-physical.
const PHYSICAL_TOLERANCE: f64 = 1e-3;

/// One component as listed: its scattering, the side light comes from,
/// its data, and its Lambertian part.
#[derive(Clone, Debug, PartialEq)]
pub struct ComponentSummary {
    /// Reflection or transmission (`Debug` of [`crate::Scattering`]).
    pub scattering: String,
    /// The incident side, in words ("front (+Z, room)").
    pub incident: &'static str,
    /// The data: Klems matrix size and bases, or the tensor tree's size.
    pub data: String,
    /// The Lambertian part as a fraction of the incident flux (pi times
    /// the BSDF's constant part).
    pub lambertian: f64,
}

/// Hemispherical totals (R, T) for light from one side: at normal
/// incidence, and their range over the 145 incident Klems patches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SideTotals {
    /// "front" or "back".
    pub side: &'static str,
    /// R and T at normal incidence.
    pub normal: (f64, f64),
    /// Smallest and largest R over the patches.
    pub r_range: (f64, f64),
    /// Smallest and largest T over the patches.
    pub t_range: (f64, f64),
}

/// The summary of one BSDF file.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// The file.
    pub file: PathBuf,
    /// The first layer's material name, if given.
    pub material: Option<String>,
    /// The first layer's thickness, if given.
    pub thickness: Option<Length>,
    /// The data structure (`Debug` of [`crate::DataStructure`]).
    pub structure: String,
    /// Every component.
    pub components: Vec<ComponentSummary>,
    /// Totals from the front, then from the back.
    pub sides: [SideTotals; 2],
    /// Incident patches where R + T exceeds 1: "front patch 12: R + T = 1.0123".
    pub non_physical: Vec<String>,
    /// Reciprocity errors: front reflection, back reflection, transmission.
    pub reciprocity: [Reciprocity; 3],
}

impl Summary {
    /// Loads `file` and summarises it.
    pub fn load(file: impl AsRef<Path>) -> Result<Self, crate::BsdfError> {
        let file = file.as_ref();
        Ok(Self::of(&Bsdf::load(file)?, file))
    }

    /// The summary of `b`, read from `file`.
    pub fn of(b: &Bsdf, file: &Path) -> Self {
        let layer = &b.document.layers[0];
        let components = b
            .components
            .iter()
            .map(|c| ComponentSummary {
                scattering: format!("{:?}", c.kind.scattering),
                incident: match c.kind.incident {
                    Side::Interior => "front (+Z, room)",
                    Side::Exterior => "back (-Z, exterior)",
                },
                data: match &c.dist {
                    Distribution::Klems(m) => format!(
                        "Klems {} x {} ({} -> {})",
                        m.outgoing.len(),
                        m.incident.len(),
                        m.incident.name,
                        m.outgoing.name
                    ),
                    Distribution::Tree(t) => {
                        let (nodes, values) = t.counts();
                        format!(
                            "tensor tree {}D, {nodes} nodes, {values} values, smallest cell 1/{}",
                            t.ndim,
                            (1.0 / t.smallest_cell()).round()
                        )
                    }
                },
                lambertian: std::f64::consts::PI * c.lambertian,
            })
            .collect();
        let r = |v: [f64; 3]| b.direct_hemi(v, flags::R | flags::SPECULAR | flags::DIFFUSE);
        let t = |v: [f64; 3]| b.direct_hemi(v, flags::T | flags::SPECULAR | flags::DIFFUSE);
        let basis = KlemsBasis::full();
        let side = |name: &'static str, sign: f64| {
            let n = [0.0, 0.0, sign];
            let (mut rmin, mut rmax, mut tmin, mut tmax) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
            for i in 0..basis.len() {
                let c = basis.center(i).expect("patch");
                let v = [-c[0], -c[1], c[2] * sign];
                let (ri, ti) = (r(v), t(v));
                rmin = rmin.min(ri);
                rmax = rmax.max(ri);
                tmin = tmin.min(ti);
                tmax = tmax.max(ti);
            }
            SideTotals {
                side: name,
                normal: (r(n), t(n)),
                r_range: (rmin, rmax),
                t_range: (tmin, tmax),
            }
        };
        let sides = [side("front", 1.0), side("back", -1.0)];
        Summary {
            file: file.to_path_buf(),
            material: layer.material.name.clone(),
            thickness: layer.material.thickness.clone(),
            structure: format!("{:?}", b.structure),
            components,
            sides,
            non_physical: non_physical(b),
            reciprocity: reciprocity(b),
        }
    }
}

/// The incident Klems patches (145 from the front, then 145 from the
/// back) where the hemispherical R + T exceeds 1 by more than 1e-3, each
/// as "front patch 12: R + T = 1.0123": a file that reflects and
/// transmits more light than arrives (as measured data with a bad
/// normalisation can). Empty for a physical file.
pub fn non_physical(b: &Bsdf) -> Vec<String> {
    let basis = KlemsBasis::full();
    let mut out = Vec::new();
    for (name, sign) in [("front", 1.0), ("back", -1.0)] {
        for i in 0..basis.len() {
            let c = basis.center(i).expect("patch");
            let v = [-c[0], -c[1], c[2] * sign];
            let sum = b.direct_hemi(v, flags::R | flags::SPECULAR | flags::DIFFUSE)
                + b.direct_hemi(v, flags::T | flags::SPECULAR | flags::DIFFUSE);
            if sum > 1.0 + PHYSICAL_TOLERANCE {
                out.push(format!("{name} patch {i}: R + T = {sum:.4}"));
            }
        }
    }
    out
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "file: {}", self.file.display())?;
        if let Some(n) = &self.material {
            writeln!(f, "material: {n}")?;
        }
        if let Some(t) = &self.thickness {
            writeln!(f, "thickness: {} {}", t.value, t.unit)?;
        }
        writeln!(f, "data: {}", self.structure)?;
        for c in &self.components {
            writeln!(
                f,
                "component: {} incident from the {}: {}; Lambertian part {:.4}",
                c.scattering, c.incident, c.data, c.lambertian
            )?;
        }
        for s in &self.sides {
            writeln!(
                f,
                "normal incidence from the {}: R {:.4}  T {:.4}",
                s.side, s.normal.0, s.normal.1
            )?;
        }
        for s in &self.sides {
            writeln!(
                f,
                "over the 145 Klems patches from the {}: R {:.4} .. {:.4}  T {:.4} .. {:.4}",
                s.side, s.r_range.0, s.r_range.1, s.t_range.0, s.t_range.1
            )?;
        }
        for r in &self.reciprocity {
            writeln!(f, "reciprocity error, {r}")?;
        }
        for o in &self.non_physical {
            writeln!(
                f,
                "warning: non-physical, {}: {o} (more light leaves than arrives)",
                self.file.display()
            )?;
        }
        let t = &self.reciprocity[2];
        if t.is_far() {
            writeln!(
                f,
                "warning: transmission far from reciprocal (mean {:.1}%): daylight evaluates \
                 it forward, from the exterior into the room (as the three-phase T matrix); \
                 Radiance's rtrace and rcontrib trace it backward and can differ by as much",
                100.0 * t.mean
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_of_blinds_lists_components_and_totals() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/blinds30.xml");
        let s = Summary::load(&p).unwrap();
        assert!(!s.components.is_empty());
        let (r, t) = s.sides[0].normal;
        assert!(r > 0.0 && t > 0.0 && r + t <= 1.0 + PHYSICAL_TOLERANCE);
        let text = s.to_string();
        assert!(
            text.starts_with(&format!("file: {}\n", p.display())),
            "{text}"
        );
        assert!(
            text.contains("normal incidence from the back: R "),
            "{text}"
        );
        assert!(
            text.contains("over the 145 Klems patches from the front"),
            "{text}"
        );
        // checkBSDF: Interior Refl 0.0 8.3 82.8, transmission 0 (one given).
        assert!(
            text.contains("reciprocity error, front reflection: min 0.0%  mean 8.3%  max 82.8%"),
            "{text}"
        );
        assert!(
            text.contains("reciprocity error, transmission: min 0.0%  mean 0.0%  max 0.0%"),
            "{text}"
        );
        assert!(!text.contains("far from reciprocal"), "{text}");
    }
}
