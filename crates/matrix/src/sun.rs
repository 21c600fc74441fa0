//! The five-phase sun-only sky in compact form, and its product as a gather.
//!
//! gendaymtx's five-phase sun matrix (`-5 0.533 -d`) has at most one
//! non-zero patch per hour: the patch nearest the sun. Multiplying it
//! densely (as dctimestep does: 5186 x 8760 multiply-adds per sensor) wastes
//! almost all the work; `Cds . Ssun` is column `sun(t)` of `Cds` times that
//! hour's value, so [`SunSky::product_into`] gathers instead.

use rayon::prelude::*;

use crate::error::MatrixError;
use crate::matrix::Matrix;
use crate::product::BandSink;

/// The sun of one hour: its patch (row of the sky matrix) and its value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunColumn {
    /// Row of the sun's patch in the sky matrix.
    pub patch: u32,
    /// The patch value (R, G, B).
    pub value: [f32; 3],
}

/// A sun-only sky matrix: `patches` rows, one column per hour, each column
/// zero or holding one sun.
#[derive(Clone, Debug, PartialEq)]
pub struct SunSky {
    patches: usize,
    hours: Vec<Option<SunColumn>>,
}

impl SunSky {
    /// A sun sky over `patches` rows; every sun's patch must be below `patches`.
    pub fn new(patches: usize, hours: Vec<Option<SunColumn>>) -> Result<Self, MatrixError> {
        if let Some((t, s)) = hours
            .iter()
            .enumerate()
            .find_map(|(t, s)| s.filter(|s| s.patch as usize >= patches).map(|s| (t, s)))
        {
            return Err(MatrixError::dimensions(format!(
                "hour {t}: sun patch {} is outside a sky of {patches} patches",
                s.patch
            )));
        }
        Ok(SunSky { patches, hours })
    }

    /// The compact form of a dense sun-only matrix; fails if any column
    /// has more than one non-zero patch (it is then no sun-only matrix).
    pub fn from_dense(m: &Matrix) -> Result<Self, MatrixError> {
        if m.ncomp() != 3 {
            return Err(MatrixError::dimensions(format!(
                "a sun matrix needs 3 components, this one has {}",
                m.ncomp()
            )));
        }
        let mut hours = vec![None; m.cols()];
        for r in 0..m.rows() {
            for (t, el) in m.row(r).chunks_exact(3).enumerate() {
                if el.iter().any(|&v| v != 0.0) {
                    if let Some(prev) = hours[t] {
                        let prev: SunColumn = prev;
                        return Err(MatrixError::dimensions(format!(
                            "column {t} has non-zero patches {} and {r}: not a sun-only matrix",
                            prev.patch
                        )));
                    }
                    hours[t] = Some(SunColumn {
                        patch: r as u32,
                        value: [el[0], el[1], el[2]],
                    });
                }
            }
        }
        SunSky::new(m.rows(), hours)
    }

    /// Number of patches (rows).
    pub fn patches(&self) -> usize {
        self.patches
    }

    /// Number of hours (columns).
    pub fn hours(&self) -> usize {
        self.hours.len()
    }

    /// The sun of each hour.
    pub fn columns(&self) -> &[Option<SunColumn>] {
        &self.hours
    }

    /// The dense matrix (for writing, or to compare with a dense product).
    pub fn to_dense(&self) -> Matrix {
        let mut m = Matrix::zeros(self.patches, self.hours.len(), 3);
        for (t, s) in self.hours.iter().enumerate() {
            if let Some(s) = s {
                m.element_mut(s.patch as usize, t).copy_from_slice(&s.value);
            }
        }
        m
    }

    /// `cds . self` streamed into `sink`: element `(n, t)` is
    /// `cds(n, sun(t)) * value(t)`, component by component, zero at night.
    pub fn product_into(
        &self,
        cds: &Matrix,
        band_bytes: usize,
        sink: &mut dyn BandSink,
    ) -> Result<(), MatrixError> {
        if cds.cols() != self.patches || cds.ncomp() != 3 {
            return Err(MatrixError::dimensions(format!(
                "Cds is {}x{}x{} but the sun matrix has {} patches x 3 components",
                cds.rows(),
                cds.cols(),
                cds.ncomp(),
                self.patches
            )));
        }
        let (rows, t) = (cds.rows(), self.hours.len());
        sink.begin(rows, t, 3)?;
        let w = t * 3;
        let band_rows = (band_bytes / (w.max(1) * 4)).clamp(1, rows.max(1));
        let mut buf = vec![0f32; band_rows * w];
        let mut r0 = 0;
        while r0 < rows {
            let r1 = (r0 + band_rows).min(rows);
            let band = &mut buf[..(r1 - r0) * w];
            band.par_chunks_mut(w.max(1))
                .enumerate()
                .for_each(|(i, out)| {
                    let row = cds.row(r0 + i);
                    for (h, s) in self.hours.iter().enumerate() {
                        let o = &mut out[h * 3..h * 3 + 3];
                        match s {
                            Some(s) => {
                                let p = s.patch as usize * 3;
                                for c in 0..3 {
                                    o[c] = (row[p + c] as f64 * s.value[c] as f64) as f32;
                                }
                            }
                            None => o.fill(0.0),
                        }
                    }
                });
            sink.band(r0, band)?;
            r0 = r1;
        }
        sink.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::product::{Backend, CollectSink, CpuBackend};

    #[test]
    fn gather_equals_dense_product() {
        let cds = Matrix::from_fn(5, 7, |r, c| [r as f32 + 1.0, c as f32 * 0.5, 2.0]);
        let sun = SunSky::new(
            7,
            vec![
                None,
                Some(SunColumn {
                    patch: 3,
                    value: [1e6, 2e6, 3e6],
                }),
                Some(SunColumn {
                    patch: 6,
                    value: [1.0, 0.5, 0.25],
                }),
                None,
            ],
        )
        .unwrap();
        let dense = CpuBackend::new().multiply(&cds, &sun.to_dense()).unwrap();
        let mut sink = CollectSink::new();
        sun.product_into(&cds, 40, &mut sink).unwrap();
        assert_eq!(sink.into_matrix().unwrap(), dense);
        assert_eq!(SunSky::from_dense(&sun.to_dense()).unwrap(), sun);
    }

    #[test]
    fn two_suns_in_an_hour_is_an_error() {
        let mut m = Matrix::zeros(4, 2, 3);
        m.element_mut(1, 1)[0] = 1.0;
        m.element_mut(2, 1)[2] = 1.0;
        let e = SunSky::from_dense(&m).unwrap_err().to_string();
        assert!(e.contains("column 1"), "{e}");
    }
}
