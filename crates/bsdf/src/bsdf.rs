//! A BSDF ready to evaluate: its four components (reflection and
//! transmission for each Radiance side), each a Klems matrix or a tensor
//! tree plus the Lambertian part Radiance separates from it.
//!
//! Built from a [`Document`] as Radiance's `SDloadFile` does: only the first
//! layer and only the Visible wavelength are used; the smallest value of each
//! component is separated as a Lambertian (diffuse) part (for trees only when
//! it lies between 0.01/pi and 1.5/pi); missing transmission on one side is
//! taken from the other by reciprocity.

use std::f64::consts::PI;
use std::path::Path;

use crate::document::{DataBlock, DataStructure, Document, Scattering, Wavelength};
use crate::error::{BsdfError, ErrorKind};
use crate::klems::{KlemsBasis, KlemsMatrix};
use crate::tree::{square_to_disk, SliceCell, TensorTree};
use rayon::prelude::*;

/// The side of a BSDF, interior or exterior (defined with the document,
/// whose WINDOW convention names them oppositely to Radiance's).
pub use crate::document::Side;

/// Which scattering a component describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ComponentKind {
    /// Reflection or transmission.
    pub scattering: Scattering,
    /// The incident side (Radiance's convention).
    pub incident: Side,
}

/// The data of a component.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// A Klems matrix.
    Klems(KlemsMatrix),
    /// A tensor tree.
    Tree(TensorTree),
}

/// One of the four components.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// What it scatters.
    pub kind: ComponentKind,
    /// Its data, with the Lambertian part already subtracted.
    pub dist: Distribution,
    /// The Lambertian part separated from it, as a BSDF value (1/sr);
    /// its hemispherical total is pi times this.
    pub lambertian: f64,
}

/// Flags of [`Bsdf::direct_hemi`], as Radiance's SDsamp* bits.
pub mod flags {
    /// Reflection.
    pub const R: u32 = 1;
    /// Transmission.
    pub const T: u32 = 2;
    /// The non-diffuse (matrix or tree) part.
    pub const SPECULAR: u32 = 4;
    /// The Lambertian part.
    pub const DIFFUSE: u32 = 8;
    /// Everything.
    pub const ALL: u32 = 15;
}

/// An importance-sampled outgoing direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Outgoing direction (unit, pointing away from the surface).
    pub dir: [f64; 3],
    /// BSDF value for the pair (1/sr).
    pub value: f64,
    /// Probability density of `dir` per steradian (the mixture of all
    /// strategies, so it is the density of the returned direction whatever
    /// branch produced it).
    pub pdf: f64,
}

/// A near-specular peak found in a tensor-tree component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// The peak direction: straight through (-in) or the mirror direction.
    pub dir: [f64; 3],
    /// Fraction of incident light in the peak (above the surrounding cells).
    pub weight: f64,
    /// Width of the tree cell holding it, in square coordinates.
    pub cell: f64,
}

/// A BSDF as Radiance evaluates it.
#[derive(Debug, Clone, PartialEq)]
pub struct Bsdf {
    /// The parsed document (kept for names and dimensions).
    pub document: Document,
    /// The data structure of the file.
    pub structure: DataStructure,
    /// The present components.
    pub components: Vec<Component>,
}

fn orient_klems_in(v: [f64; 3]) -> [f64; 3] {
    [-v[0], -v[1], v[2].abs()]
}

fn orient_klems_out(v: [f64; 3]) -> [f64; 3] {
    [v[0], v[1], v[2].abs()]
}

impl Component {
    /// Non-diffuse value for a pair of vectors whose sides match this
    /// component, trying reciprocity (swapping the vectors) when the
    /// incident vector is on the other side. None when the pair does not
    /// belong to this component.
    pub fn value(&self, inc: [f64; 3], out: [f64; 3]) -> Option<f64> {
        let (i, o) = self.orient(inc, out)?;
        Some(match &self.dist {
            Distribution::Tree(t) => t.value(i, o) as f64,
            Distribution::Klems(m) => {
                let ii = m.incident.patch(orient_klems_in(i))?;
                let oo = m.outgoing.patch(orient_klems_out(o))?;
                m.value(ii, oo) as f64
            }
        })
    }

    /// Puts the pair in this component's order (incident first), or None.
    fn orient(&self, inc: [f64; 3], out: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        let s = self.kind.incident.sign();
        let on = |v: [f64; 3], sign: f64| v[2] * sign > 0.0;
        match self.kind.scattering {
            Scattering::Reflection => {
                // Radiance tests with strict signs: a vector at z = 0 counts
                // for both sides of a reflection.
                let ok = |v: [f64; 3]| v[2] * s >= 0.0;
                (ok(inc) && ok(out)).then_some((inc, out))
            }
            Scattering::Transmission => {
                if on(inc, s) && !on(out, s) {
                    Some((inc, out))
                } else if on(out, s) && !on(inc, s) {
                    Some((out, inc))
                } else {
                    None
                }
            }
        }
    }

    /// Non-diffuse directional-hemispherical total for an incident vector.
    pub fn hemispherical(&self, inc: [f64; 3]) -> f64 {
        let s = self.kind.incident.sign();
        let reverse = inc[2] * s <= 0.0;
        if reverse && self.kind.scattering == Scattering::Reflection {
            return 0.0;
        }
        match &self.dist {
            Distribution::Tree(t) => {
                if reverse && t.ndim == 3 {
                    // Radiance 6.0a: "unhandled reciprocity" for isotropic
                    // trees; only the Lambertian part counts.
                    return 0.0;
                }
                if t.ndim == 3 && t.incident_coords(inc)[0] < 0.0 {
                    // within 0.06 degrees of grazing the isotropic incident
                    // coordinate (0.5 - 1e-6) - 0.5 sin(theta) turns
                    // negative; Radiance then builds no distribution and
                    // counts only the Lambertian part (eval still looks up
                    // the first cell). Same here, to match.
                    return 0.0;
                }
                slice_for(t, inc, reverse)
                    .iter()
                    .map(|c| c.value as f64 * c.size * c.size)
                    .sum::<f64>()
                    * PI
            }
            Distribution::Klems(m) => {
                if reverse {
                    // reciprocity: the incident vector seen as outgoing
                    let Some(o) = m.outgoing.patch(orient_klems_out(inc)) else {
                        return 0.0;
                    };
                    (0..m.incident.len())
                        .map(|i| m.value(i, o) as f64 * m.incident.projected_solid_angle(i))
                        .sum()
                } else {
                    match m.incident.patch(orient_klems_in(inc)) {
                        Some(i) => m.hemispherical(i),
                        None => 0.0,
                    }
                }
            }
        }
    }
}

fn slice_for(t: &TensorTree, inc: [f64; 3], reverse: bool) -> Vec<SliceCell> {
    if reverse {
        // the incident vector takes the outgoing coordinates
        let ic = crate::tree::disk_to_square(inc[0], inc[1]);
        t.slice(ic, true)
            .into_iter()
            .map(|c| SliceCell {
                // reversed sense: -x, -y maps the square point-symmetrically
                min: [1.0 - c.min[0] - c.size, 1.0 - c.min[1] - c.size],
                ..c
            })
            .collect()
    } else {
        t.slice(t.incident_coords(inc), false)
    }
}

/// Maps a unit-square point to a hemisphere direction on the side `sign`.
fn square_dir(sx: f64, sy: f64, sign: f64) -> [f64; 3] {
    let d = square_to_disk(sx, sy);
    let z = (1.0 - d[0] * d[0] - d[1] * d[1]).max(0.0).sqrt();
    [d[0], d[1], z * sign]
}

fn spin_z(v: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    [v[0] * c - v[1] * s, v[1] * c + v[0] * s, v[2]]
}

impl Bsdf {
    /// Reads, parses and builds a BSDF from a WINDOW XML file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, BsdfError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| {
            BsdfError::new(path, "", 0, ErrorKind::Io(e.to_string().to_lowercase()))
        })?;
        Self::from_bytes(path, &bytes)
    }

    /// Parses and builds from file contents; `path` names it in errors.
    pub fn from_bytes(path: impl AsRef<Path>, bytes: &[u8]) -> Result<Self, BsdfError> {
        Self::from_document(Document::from_bytes(path.as_ref(), bytes)?)
            .map_err(|e| e.locate(bytes))
    }

    /// Builds the components from a parsed document.
    pub fn from_document(document: Document) -> Result<Self, BsdfError> {
        let file = document.path.clone();
        let Some(layer) = document.layers.first() else {
            return Err(BsdfError::new(
                &file,
                "Optical",
                0,
                ErrorKind::Missing("Layer"),
            ));
        };
        let structure = layer.structure;
        let mut bases = Vec::new();
        for rec in &layer.bases {
            bases.push(KlemsBasis::from_record(&file, rec)?);
        }
        let find_basis = |name: Option<&String>, block: &DataBlock, el: &'static str| {
            let Some(name) = name else {
                return Err(BsdfError::new(
                    &file,
                    "WavelengthDataBlock",
                    block.offset,
                    ErrorKind::Missing(el),
                ));
            };
            bases
                .iter()
                .find(|b| b.name.eq_ignore_ascii_case(name.trim()))
                .cloned()
                .or_else(|| KlemsBasis::builtin(name))
                .ok_or_else(|| {
                    BsdfError::new(
                        &file,
                        el,
                        block.offset,
                        ErrorKind::UnknownBasis(name.clone()),
                    )
                })
        };
        let mut components: Vec<Component> = Vec::new();
        for wd in &layer.wavelength_data {
            if wd.wavelength != Wavelength::Visible {
                continue;
            }
            for block in &wd.blocks {
                // "Transmission Front" is light arriving from the exterior,
                // Radiance's -Z side (the document maps WINDOW's names).
                let incident = block.direction.side;
                let kind = ComponentKind {
                    scattering: block.direction.scattering,
                    incident,
                };
                let dist = match structure {
                    DataStructure::Columns | DataStructure::Rows => {
                        let inc =
                            find_basis(block.column_basis.as_ref(), block, "ColumnAngleBasis")?;
                        let out = find_basis(block.row_basis.as_ref(), block, "RowAngleBasis")?;
                        Distribution::Klems(KlemsMatrix::parse(
                            &file,
                            &block.data,
                            block.data_offset,
                            structure,
                            inc,
                            out,
                        )?)
                    }
                    DataStructure::TensorTree3 | DataStructure::TensorTree4 => {
                        match block.angle_basis.as_deref() {
                            Some(b) if b.eq_ignore_ascii_case("LBNL/Shirley-Chiu") => {}
                            Some(b) => {
                                return Err(BsdfError::new(
                                    &file,
                                    "AngleBasis",
                                    block.offset,
                                    ErrorKind::UnknownBasis(b.to_string()),
                                ))
                            }
                            None => {
                                return Err(BsdfError::new(
                                    &file,
                                    "WavelengthDataBlock",
                                    block.offset,
                                    ErrorKind::Missing("AngleBasis"),
                                ))
                            }
                        }
                        let nd = if structure == DataStructure::TensorTree3 {
                            3
                        } else {
                            4
                        };
                        Distribution::Tree(TensorTree::parse(
                            &file,
                            &block.data,
                            block.data_offset,
                            nd,
                        )?)
                    }
                };
                components.retain(|c| c.kind != kind);
                components.push(Component {
                    kind,
                    dist,
                    lambertian: 0.0,
                });
            }
        }
        if components.is_empty() {
            return Err(BsdfError::new(
                &file,
                "Layer",
                layer.offset,
                ErrorKind::NoData,
            ));
        }
        for c in &mut components {
            c.lambertian = match &mut c.dist {
                // Radiance 6.0a applies the same thresholds to matrices
                // (checked on the fixtures: blinds30 keeps its transmission
                // minimum 2e-4 but separates the reflection minimum 4e-3)
                Distribution::Klems(m) => {
                    let min = m.min_value();
                    if min as f64 <= 0.01 / PI || min >= (1.5 / PI) as f32 {
                        0.0
                    } else {
                        m.values.iter_mut().for_each(|v| *v -= min);
                        min as f64
                    }
                }
                Distribution::Tree(t) => {
                    let vmaxmin = (1.5 / PI) as f32;
                    let vmin = t.min_value().min(vmaxmin);
                    if vmin >= vmaxmin || vmin as f64 <= 0.01 / PI {
                        0.0
                    } else {
                        t.subtract(vmin);
                        vmin as f64
                    }
                }
            };
        }
        Ok(Self {
            document,
            structure,
            components,
        })
    }

    /// The component of a kind, if present.
    pub fn component(&self, scattering: Scattering, incident: Side) -> Option<&Component> {
        self.components
            .iter()
            .find(|c| c.kind.scattering == scattering && c.kind.incident == incident)
    }

    /// The component Radiance consults for a pair (`SDevalBSDF`): the
    /// reflection of the shared side, or the transmission for the incident
    /// side, else the other transmission (reciprocity).
    fn select(&self, inc: [f64; 3], out: [f64; 3]) -> (Scattering, Side, Option<&Component>) {
        let (fi, fo) = (inc[2] > 0.0, out[2] > 0.0);
        if fi && fo {
            let s = Side::Interior;
            (
                Scattering::Reflection,
                s,
                self.component(Scattering::Reflection, s),
            )
        } else if !fi && !fo {
            let s = Side::Exterior;
            (
                Scattering::Reflection,
                s,
                self.component(Scattering::Reflection, s),
            )
        } else {
            let s = if fi { Side::Interior } else { Side::Exterior };
            let other = if fi { Side::Exterior } else { Side::Interior };
            let c = self
                .component(Scattering::Transmission, s)
                .or_else(|| self.component(Scattering::Transmission, other));
            (Scattering::Transmission, s, c)
        }
    }

    /// The Lambertian BSDF value (1/sr) for a kind of scattering seen from
    /// an incident side.
    pub fn lambertian(&self, scattering: Scattering, incident: Side) -> f64 {
        match scattering {
            Scattering::Reflection => self
                .component(scattering, incident)
                .map_or(0.0, |c| c.lambertian),
            Scattering::Transmission => {
                let other = incident.other();
                self.component(scattering, incident)
                    .or_else(|| self.component(scattering, other))
                    .map_or(0.0, |c| c.lambertian)
            }
        }
    }

    /// BSDF value f(in, out) in 1/sr; both vectors unit and pointing away
    /// from the surface (Radiance's `SDevalBSDF`). Non-finite input gives 0.
    pub fn eval(&self, inc: [f64; 3], out: [f64; 3]) -> f64 {
        if !inc.iter().chain(out.iter()).all(|v| v.is_finite()) {
            return 0.0;
        }
        let (sc, side, comp) = self.select(inc, out);
        let lamb = self.lambertian(sc, side);
        lamb + comp.and_then(|c| c.value(inc, out)).unwrap_or(0.0)
    }

    /// Directional-hemispherical total for an incident vector, restricted
    /// by [`flags`] (Radiance's `SDdirectHemi`): at least one of R, T and
    /// one of SPECULAR, DIFFUSE must be set.
    pub fn direct_hemi(&self, inc: [f64; 3], sflags: u32) -> f64 {
        use flags::*;
        if !inc.iter().all(|v| v.is_finite()) {
            return 0.0;
        }
        let side = Side::of(inc);
        let other = side.other();
        let mut sum = 0.0;
        if sflags & (DIFFUSE | R) == DIFFUSE | R {
            sum += PI * self.lambertian(Scattering::Reflection, side);
        }
        if sflags & (DIFFUSE | T) == DIFFUSE | T {
            sum += PI * self.lambertian(Scattering::Transmission, side);
        }
        if sflags & (SPECULAR | R) == SPECULAR | R {
            if let Some(c) = self.component(Scattering::Reflection, side) {
                sum += c.hemispherical(inc);
            }
        }
        if sflags & (SPECULAR | T) == SPECULAR | T {
            if let Some(c) = self
                .component(Scattering::Transmission, side)
                .or_else(|| self.component(Scattering::Transmission, other))
            {
                sum += c.hemispherical(inc);
            }
        }
        sum
    }

    /// Prepares sampling for one incident direction: the strategy weights
    /// and the cumulative distributions are computed once and reused by
    /// every [`Sampler::sample`] and [`Sampler::pdf`] call.
    pub fn sampler(&self, inc: [f64; 3]) -> Sampler<'_> {
        use flags::*;
        let strategies = [
            (
                self.direct_hemi(inc, R | SPECULAR),
                Scattering::Reflection,
                false,
            ),
            (
                self.direct_hemi(inc, T | SPECULAR),
                Scattering::Transmission,
                false,
            ),
            (
                self.direct_hemi(inc, R | DIFFUSE),
                Scattering::Reflection,
                true,
            ),
            (
                self.direct_hemi(inc, T | DIFFUSE),
                Scattering::Transmission,
                true,
            ),
        ];
        let total = strategies.iter().map(|s| s.0).sum();
        let cdfs = [Scattering::Reflection, Scattering::Transmission]
            .map(|sc| self.component_cdf(inc, sc));
        Sampler {
            bsdf: self,
            inc,
            strategies,
            total,
            cdfs,
        }
    }

    /// Importance-samples an outgoing direction for `inc` from three
    /// uniform numbers in [0, 1) (see [`Sampler::sample`]). For many samples
    /// of one incident direction, make a [`Bsdf::sampler`] once.
    pub fn sample(&self, inc: [f64; 3], u: [f64; 3]) -> Option<Sample> {
        self.sampler(inc).sample(u)
    }

    /// Density per steradian with which [`Bsdf::sample`] returns `out`
    /// for `inc`.
    pub fn pdf(&self, inc: [f64; 3], out: [f64; 3]) -> f64 {
        self.sampler(inc).pdf(out)
    }

    fn nondiffuse_component(&self, inc: [f64; 3], sc: Scattering) -> Option<&Component> {
        let side = Side::of(inc);
        let other = side.other();
        match sc {
            Scattering::Reflection => self.component(sc, side),
            Scattering::Transmission => self
                .component(sc, side)
                .or_else(|| self.component(sc, other)),
        }
    }

    fn component_cdf(&self, inc: [f64; 3], sc: Scattering) -> Option<Cdf<'_>> {
        let c = self.nondiffuse_component(inc, sc)?;
        let reverse = inc[2] * c.kind.incident.sign() <= 0.0;
        let (cells, weights): (Vec<SliceCell>, Vec<f64>) = match &c.dist {
            Distribution::Tree(t) => {
                let cells = slice_for(t, inc, reverse);
                let w = cells
                    .iter()
                    .map(|c| c.value as f64 * c.size * c.size)
                    .collect();
                (cells, w)
            }
            Distribution::Klems(m) => {
                let w = if reverse {
                    let o = m.outgoing.patch(orient_klems_out(inc))?;
                    (0..m.incident.len())
                        .map(|i| m.value(i, o) as f64 * m.incident.projected_solid_angle(i))
                        .collect()
                } else {
                    let i = m.incident.patch(orient_klems_in(inc))?;
                    (0..m.outgoing.len())
                        .map(|o| m.value(i, o) as f64 * m.outgoing.projected_solid_angle(o))
                        .collect()
                };
                (Vec::new(), w)
            }
        };
        let mut cumulative = Vec::with_capacity(weights.len());
        let mut acc = 0.0;
        for w in &weights {
            acc += w;
            cumulative.push(acc);
        }
        (acc > 0.0).then_some(Cdf {
            component: c,
            reverse,
            cells,
            cumulative,
        })
    }

    /// Looks for a near-specular peak for `inc` in the transmission (or,
    /// for `Scattering::Reflection`, the mirror) direction of a tensor-tree
    /// component: the tree cell holding that direction counts as a peak when
    /// its value exceeds 20 times the largest of the cells around it; its
    /// weight is (value - that neighbour) times the cell's projected solid
    /// angle. A tracer can send that weight exactly along `dir` instead of
    /// spreading it over the cell. None for Klems data or no peak.
    pub fn peak(&self, inc: [f64; 3], sc: Scattering) -> Option<Peak> {
        let c = self.nondiffuse_component(inc, sc)?;
        let Distribution::Tree(t) = &c.dist else {
            return None;
        };
        let dir = match sc {
            Scattering::Transmission => [-inc[0], -inc[1], -inc[2]],
            Scattering::Reflection => [-inc[0], -inc[1], inc[2]],
        };
        let (i, o) = c.orient(inc, dir)?;
        let g = t.grid_position(i, o);
        let (v, corner, size) = t.lookup(&g[..t.ndim]);
        let nd = t.ndim;
        let mut neighbour = 0.0f32;
        for dx in [-1.0, 0.0, 1.0] {
            for dy in [-1.0, 0.0, 1.0] {
                if dx == 0.0 && dy == 0.0 {
                    continue;
                }
                let mut p = g;
                p[nd - 2] = corner[nd - 2] + (0.5 + dx) * size;
                p[nd - 1] = corner[nd - 1] + (0.5 + dy) * size;
                if p[nd - 2] < 0.0 || p[nd - 2] >= 1.0 || p[nd - 1] < 0.0 || p[nd - 1] >= 1.0 {
                    continue;
                }
                neighbour = neighbour.max(t.lookup(&p[..nd]).0);
            }
        }
        if v as f64 > 20.0 * (neighbour as f64 + c.lambertian) && v > 0.0 {
            Some(Peak {
                dir,
                weight: (v - neighbour) as f64 * PI * size * size,
                cell: size,
            })
        } else {
            None
        }
    }

    /// Converts to Klems matrices in `basis` as bsdf2klems does: each
    /// (incident, outgoing) patch pair gets the mean BSDF over the pair of
    /// patches. The incident patch is sampled at `n x n` stratified points
    /// (uniform in projected solid angle); for tensor trees the outgoing
    /// mean is exact up to a 1/128 grid of the tree's cells, so narrow peaks
    /// are not missed; Klems input is averaged over `n x n` outgoing points.
    /// bsdf2klems uses random points; these are deterministic. The
    /// Lambertian parts are folded in.
    pub fn to_klems(&self, basis: &KlemsBasis, n: usize) -> Bsdf {
        self.to_klems_where(basis, n, |_| true)
    }

    /// As [`Bsdf::to_klems`], only the transmission components (the
    /// three-phase T and the sun through a window need no more, and a
    /// tensor tree's conversion costs seconds per component).
    pub fn to_klems_transmission(&self, basis: &KlemsBasis, n: usize) -> Bsdf {
        self.to_klems_where(basis, n, |k| k.scattering == Scattering::Transmission)
    }

    fn to_klems_where(
        &self,
        basis: &KlemsBasis,
        n: usize,
        keep: impl Fn(ComponentKind) -> bool,
    ) -> Bsdf {
        let n = n.max(1);
        let pts: Vec<[f64; 2]> = (0..n * n)
            .map(|k| {
                [
                    ((k / n) as f64 + 0.5) / n as f64,
                    ((k % n) as f64 + 0.5) / n as f64,
                ]
            })
            .collect();
        let nb = basis.len();
        let mut components = Vec::new();
        for kind in self.components.iter().map(|c| c.kind).filter(|&k| keep(k)) {
            let s = kind.incident.sign();
            let o_sign = if kind.scattering == Scattering::Reflection {
                s
            } else {
                -s
            };
            let dirs = |p: usize| -> Vec<[f64; 3]> {
                pts.iter().filter_map(|&u| basis.direction(p, u)).collect()
            };
            let inc_dirs: Vec<Vec<[f64; 3]>> = (0..nb)
                .map(|i| {
                    dirs(i)
                        .into_iter()
                        .map(|d| [-d[0], -d[1], d[2] * s])
                        .collect()
                })
                .collect();
            let out_dirs: Vec<Vec<[f64; 3]>> = (0..nb)
                .map(|o| {
                    dirs(o)
                        .into_iter()
                        .map(|d| [d[0], d[1], d[2] * o_sign])
                        .collect()
                })
                .collect();
            let comp = self
                .component(kind.scattering, kind.incident)
                .expect("kind taken from the components");
            let mut values = vec![0.0f32; nb * nb];
            if let Distribution::Tree(t) = &comp.dist {
                // exact over the tree's cells: each cell's value times the
                // part of its area (projected solid angle / pi) in each
                // outgoing patch, found on a grid of at least 1/128
                // One incident patch per task (the patches are independent).
                let cols: Vec<Vec<f64>> = inc_dirs
                    .par_iter()
                    .map(|incs| {
                        let mut acc = vec![0.0f64; nb];
                        for inc in incs {
                            for cell in slice_for(t, *inc, false) {
                                // heavy cells (peaks) are split finely so that
                                // patch edges through them are resolved
                                let heavy = cell.value as f64 * cell.size * cell.size * PI > 1e-3;
                                let m = ((cell.size * 128.0).ceil() as usize).max(if heavy {
                                    16
                                } else {
                                    1
                                });
                                let sub = cell.size / m as f64;
                                let w = cell.value as f64 * sub * sub * PI;
                                for a in 0..m {
                                    for b in 0..m {
                                        let mut d = square_dir(
                                            cell.min[0] + (a as f64 + 0.5) * sub,
                                            cell.min[1] + (b as f64 + 0.5) * sub,
                                            o_sign,
                                        );
                                        if t.ndim == 3 {
                                            d = spin_z(d, (-inc[1]).atan2(-inc[0]));
                                        }
                                        if let Some(o) = basis.patch(orient_klems_out(d)) {
                                            acc[o] += w;
                                        }
                                    }
                                }
                            }
                        }
                        acc
                    })
                    .collect();
                for (i, (acc, incs)) in cols.iter().zip(&inc_dirs).enumerate() {
                    for o in 0..nb {
                        let mean = acc[o] / incs.len() as f64 / basis.projected_solid_angle(o);
                        values[o * nb + i] = (mean + comp.lambertian) as f32;
                    }
                }
            } else {
                for o in 0..nb {
                    for i in 0..nb {
                        let mut sum = 0.0;
                        for a in &inc_dirs[i] {
                            for b in &out_dirs[o] {
                                sum += self.eval(*a, *b);
                            }
                        }
                        values[o * nb + i] =
                            (sum / (inc_dirs[i].len() * out_dirs[o].len()) as f64) as f32;
                    }
                }
            }
            components.push(Component {
                kind,
                dist: Distribution::Klems(KlemsMatrix {
                    incident: basis.clone(),
                    outgoing: basis.clone(),
                    values,
                }),
                lambertian: 0.0,
            });
        }
        Bsdf {
            document: self.document.clone(),
            structure: DataStructure::Columns,
            components,
        }
    }

    /// The three-phase transmission matrix T as Radiance's `rmtxop -ff
    /// FILE.xml` (and dctimestep) builds it: rows are outgoing Klems
    /// patches on the room side, columns incident patches on the exterior
    /// side, each element the BTDF (Lambertian part included) times the
    /// incident patch's projected solid angle, in RGB (equal channels:
    /// Radiance reads only the Visible data). It uses the exterior-incident
    /// transmission (WINDOW "Transmission Front"); when only the other one
    /// exists it applies reciprocity like Radiance (indices turned half a
    /// ring). Without any transmission data the result is the Lambertian
    /// part alone over the full basis. Tensor trees are first converted with
    /// [`Bsdf::to_klems`] (8 x 8 incident points per patch); Radiance refuses them.
    pub fn transmission_matrix(&self) -> daylight_matrix::Matrix {
        let tb = self.component(Scattering::Transmission, Side::Exterior);
        let tf = self.component(Scattering::Transmission, Side::Interior);
        let any_tree = [tb, tf]
            .iter()
            .flatten()
            .any(|c| matches!(c.dist, Distribution::Tree(_)));
        if any_tree {
            return self
                .to_klems_transmission(&KlemsBasis::full(), 8)
                .transmission_matrix();
        }
        let (comp, recip) = match (tb, tf) {
            (Some(c), _) => (Some(c), false),
            (None, Some(c)) => (Some(c), true),
            (None, None) => (None, false),
        };
        let lamb = comp.map_or(0.0, |c| c.lambertian) as f32;
        let Some(c) = comp else {
            let b = KlemsBasis::full();
            let n = b.len();
            let mut m = daylight_matrix::Matrix::zeros(n, n, 3);
            for col in 0..n {
                let dom = b.projected_solid_angle(col) as f32;
                for r in 0..n {
                    m.element_mut(r, col)
                        .iter_mut()
                        .for_each(|x| *x = lamb * dom);
                }
            }
            return m;
        };
        let Distribution::Klems(k) = &c.dist else {
            // trees were converted above; kept total for safety
            return self.to_klems(&KlemsBasis::full(), 8).transmission_matrix();
        };
        let (nrows, ncols) = if recip {
            (k.incident.len(), k.outgoing.len())
        } else {
            (k.outgoing.len(), k.incident.len())
        };
        let mut m = daylight_matrix::Matrix::zeros(nrows, ncols, 3);
        for col in 0..ncols {
            for r in 0..nrows {
                let (f, dom) = if recip {
                    let ro = k.outgoing.half_turn(col);
                    let ri = k.incident.half_turn(r);
                    (k.value(ri, ro), k.outgoing.projected_solid_angle(ro) as f32)
                } else {
                    (
                        k.value(col, r),
                        k.incident.projected_solid_angle(col) as f32,
                    )
                };
                // Radiance adds the separated minimum back, then scales
                let v = (f + lamb) * dom;
                m.element_mut(r, col).iter_mut().for_each(|x| *x = v);
            }
        }
        m
    }
}

/// Cumulative distribution over the cells (trees) or patches (Klems) of
/// one non-diffuse component for one incident direction.
#[derive(Debug, Clone)]
struct Cdf<'a> {
    component: &'a Component,
    reverse: bool,
    /// Tree cells (empty for Klems, whose entries are patches).
    cells: Vec<SliceCell>,
    /// Running sums of the weights (value x projected solid angle).
    cumulative: Vec<f64>,
}

impl Cdf<'_> {
    /// Entry picked by `v` in [0, 1): the first whose running sum exceeds
    /// `v` times the total (so zero-weight entries are never picked).
    fn pick(&self, v: f64) -> usize {
        let total = *self.cumulative.last().unwrap_or(&0.0);
        let x = v * total;
        let k = self.cumulative.partition_point(|&c| c <= x);
        k.min(self.cumulative.len() - 1)
    }
}

/// Sampling state for one incident direction (see [`Bsdf::sampler`]).
#[derive(Debug, Clone)]
pub struct Sampler<'a> {
    bsdf: &'a Bsdf,
    inc: [f64; 3],
    /// (hemispherical weight, scattering, Lambertian?) per strategy.
    strategies: [(f64, Scattering, bool); 4],
    total: f64,
    /// Reflection and transmission distributions.
    cdfs: [Option<Cdf<'a>>; 2],
}

impl Sampler<'_> {
    /// Total scattered fraction for this incident direction (R + T).
    pub fn total(&self) -> f64 {
        self.total
    }

    /// Samples an outgoing direction from three uniform numbers in [0, 1):
    /// a strategy (matrix/tree or Lambertian, reflection or transmission) in
    /// proportion to its hemispherical total, then a cell or patch in
    /// proportion to its share, then a point uniform in projected solid
    /// angle inside it. None when nothing scatters.
    pub fn sample(&self, u: [f64; 3]) -> Option<Sample> {
        if self.total.is_nan() || self.total <= 0.0 {
            return None;
        }
        let mut x = u[0] * self.total;
        let mut pick = None;
        for (k, s) in self.strategies.iter().enumerate() {
            if s.0 > 0.0 {
                pick = Some(k);
                if x < s.0 {
                    break;
                }
                x -= s.0;
            }
        }
        let (w, sc, diffuse) = self.strategies[pick?];
        let v = (x / w).clamp(0.0, 1.0 - 1e-12);
        let inc = self.inc;
        let side = Side::of(inc).sign();
        let out_sign = if sc == Scattering::Reflection {
            side
        } else {
            -side
        };
        let dir = if diffuse {
            square_dir(u[1], u[2], out_sign)
        } else {
            let cdf = self.cdfs[(sc == Scattering::Transmission) as usize].as_ref()?;
            let k = cdf.pick(v);
            match &cdf.component.dist {
                Distribution::Tree(t) => {
                    let cell = cdf.cells[k];
                    let mut d = square_dir(
                        cell.min[0] + u[1] * cell.size,
                        cell.min[1] + u[2] * cell.size,
                        out_sign,
                    );
                    if t.ndim == 3 {
                        d = spin_z(d, (-inc[1]).atan2(-inc[0]));
                    }
                    d
                }
                Distribution::Klems(m) => {
                    let d = if cdf.reverse {
                        // an incident-basis patch seen as outgoing: undo the
                        // incident orientation (negated x and y)
                        let b = m.incident.direction(k, [u[1], u[2]])?;
                        [-b[0], -b[1], b[2]]
                    } else {
                        m.outgoing.direction(k, [u[1], u[2]])?
                    };
                    [d[0], d[1], d[2] * out_sign]
                }
            }
        };
        Some(Sample {
            dir,
            value: self.bsdf.eval(inc, dir),
            pdf: self.pdf(dir),
        })
    }

    /// Density per steradian of `out` under [`Sampler::sample`].
    pub fn pdf(&self, out: [f64; 3]) -> f64 {
        if self.total.is_nan() || self.total <= 0.0 {
            return 0.0;
        }
        let side = Side::of(self.inc).sign();
        let same = out[2] * side > 0.0;
        let mut p = 0.0;
        for (w, sc, diffuse) in self.strategies {
            if w <= 0.0 || same != (sc == Scattering::Reflection) {
                continue;
            }
            // projected-solid-angle density of the strategy
            let proj = if diffuse {
                1.0 / PI
            } else {
                match &self.cdfs[(sc == Scattering::Transmission) as usize] {
                    Some(c) => c.component.value(self.inc, out).unwrap_or(0.0) / w,
                    None => 0.0,
                }
            };
            p += w / self.total * proj;
        }
        p * out[2].abs()
    }
}
