//! The `Matrix` type: rows x cols elements of `ncomp` components, row-major.

use crate::error::MatrixError;

/// Luminous efficacy Radiance uses to turn "visible radiance" into lumens (lm/W).
pub const LUMINOUS_EFFICACY: f64 = 179.0;

/// Weights of R, G, B in Radiance's luminance (before the factor 179).
pub const RGB_TO_Y: [f64; 3] = [0.265, 0.670, 0.065];

/// A dense matrix of `rows x cols` elements, each of `ncomp` components.
///
/// Element `(r, c)` component `k` is `data[(r * cols + c) * ncomp + k]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    rows: usize,
    cols: usize,
    ncomp: usize,
    data: Vec<f32>,
}

impl Matrix {
    /// A matrix of zeros.
    pub fn zeros(rows: usize, cols: usize, ncomp: usize) -> Self {
        Matrix {
            rows,
            cols,
            ncomp,
            data: vec![0.0; rows * cols * ncomp],
        }
    }

    /// A matrix over existing data, which must hold `rows * cols * ncomp` values.
    pub fn from_vec(
        rows: usize,
        cols: usize,
        ncomp: usize,
        data: Vec<f32>,
    ) -> Result<Self, MatrixError> {
        if ncomp == 0 {
            return Err(MatrixError::dimensions(
                "a matrix needs at least one component",
            ));
        }
        let needed = rows.checked_mul(cols).and_then(|n| n.checked_mul(ncomp));
        if needed != Some(data.len()) {
            let needed = needed.map_or("more than usize::MAX".to_string(), |n| n.to_string());
            return Err(MatrixError::dimensions(format!(
                "{rows}x{cols}x{ncomp} needs {needed} values, got {}",
                data.len()
            )));
        }
        Ok(Matrix {
            rows,
            cols,
            ncomp,
            data,
        })
    }

    /// A matrix whose element `(r, c)` is `f(r, c)` (an array of `ncomp` values).
    pub fn from_fn<const N: usize>(
        rows: usize,
        cols: usize,
        mut f: impl FnMut(usize, usize) -> [f32; N],
    ) -> Self {
        let mut m = Matrix::zeros(rows, cols, N);
        for r in 0..rows {
            for c in 0..cols {
                m.element_mut(r, c).copy_from_slice(&f(r, c));
            }
        }
        m
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Components per element (3 for RGB).
    pub fn ncomp(&self) -> usize {
        self.ncomp
    }

    /// `"ROWSxCOLS"`, as error messages print a shape.
    pub fn shape(&self) -> String {
        format!("{}x{}", self.rows, self.cols)
    }

    /// All values, row-major, components adjacent.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// All values, mutable.
    pub fn data_mut(&mut self) -> &mut [f32] {
        &mut self.data
    }

    /// The values, consuming the matrix.
    pub fn into_vec(self) -> Vec<f32> {
        self.data
    }

    /// The `ncomp` components of element `(r, c)`.
    pub fn element(&self, r: usize, c: usize) -> &[f32] {
        let i = (r * self.cols + c) * self.ncomp;
        &self.data[i..i + self.ncomp]
    }

    /// The components of element `(r, c)`, mutable.
    pub fn element_mut(&mut self, r: usize, c: usize) -> &mut [f32] {
        let i = (r * self.cols + c) * self.ncomp;
        &mut self.data[i..i + self.ncomp]
    }

    /// Row `r`: `cols * ncomp` values.
    pub fn row(&self, r: usize) -> &[f32] {
        let w = self.cols * self.ncomp;
        &self.data[r * w..(r + 1) * w]
    }

    /// Row `r`, mutable.
    pub fn row_mut(&mut self, r: usize) -> &mut [f32] {
        let w = self.cols * self.ncomp;
        &mut self.data[r * w..(r + 1) * w]
    }

    /// The transpose (elements move; components stay together).
    pub fn transpose(&self) -> Matrix {
        let mut t = Matrix::zeros(self.cols, self.rows, self.ncomp);
        for r in 0..self.rows {
            for c in 0..self.cols {
                let (src, nc) = (self.element(r, c), self.ncomp);
                t.data[(c * self.rows + r) * nc..(c * self.rows + r + 1) * nc].copy_from_slice(src);
            }
        }
        t
    }

    /// Every component multiplied by `factors[k]` (one factor per component,
    /// or a single factor for all).
    pub fn scale(&mut self, factors: &[f64]) -> Result<(), MatrixError> {
        let nc = self.ncomp;
        if factors.len() != 1 && factors.len() != nc {
            return Err(MatrixError::dimensions(format!(
                "{} scale factors for a matrix of {nc} components",
                factors.len()
            )));
        }
        for (i, v) in self.data.iter_mut().enumerate() {
            let f = if factors.len() == 1 {
                factors[0]
            } else {
                factors[i % nc]
            };
            *v = (*v as f64 * f) as f32;
        }
        Ok(())
    }

    /// One component per element: `179 (0.265 R + 0.670 G + 0.065 B)`,
    /// illuminance in lux for irradiance, luminance in cd/m2 for radiance.
    pub fn to_photometric(&self) -> Result<Matrix, MatrixError> {
        if self.ncomp != 3 {
            return Err(MatrixError::dimensions(format!(
                "photometric conversion needs 3 components (R, G, B), this matrix has {}",
                self.ncomp
            )));
        }
        let data = self
            .data
            .chunks_exact(3)
            .map(|c| rgb_to_photometric([c[0], c[1], c[2]]) as f32)
            .collect();
        Ok(Matrix {
            rows: self.rows,
            cols: self.cols,
            ncomp: 1,
            data,
        })
    }

    /// `true` if every component of column `c` is zero.
    pub fn column_is_zero(&self, c: usize) -> bool {
        (0..self.rows).all(|r| self.element(r, c).iter().all(|&v| v == 0.0))
    }

    /// `true` if every component of row `r` is zero.
    pub fn row_is_zero(&self, r: usize) -> bool {
        self.row(r).iter().all(|&v| v == 0.0)
    }

    /// The rows of `blocks` one after another (every block with the same
    /// columns and components); an empty list gives a 0 x 0 matrix.
    pub fn stack_rows(blocks: &[Matrix]) -> Result<Matrix, MatrixError> {
        let Some(first) = blocks.first() else {
            return Ok(Matrix::zeros(0, 0, 3));
        };
        let mut data = Vec::new();
        let mut rows = 0;
        for (i, b) in blocks.iter().enumerate() {
            if b.cols != first.cols || b.ncomp != first.ncomp {
                return Err(MatrixError::dimensions(format!(
                    "block {i} is {} but block 0 is {}",
                    b.shape(),
                    first.shape()
                )));
            }
            data.extend_from_slice(&b.data);
            rows += b.rows;
        }
        Ok(Matrix {
            rows,
            cols: first.cols,
            ncomp: first.ncomp,
            data,
        })
    }

    /// The columns `cols` of this matrix, in that order.
    pub fn select_columns(&self, cols: &[usize]) -> Matrix {
        let nc = self.ncomp;
        let mut m = Matrix::zeros(self.rows, cols.len(), nc);
        for r in 0..self.rows {
            for (j, &c) in cols.iter().enumerate() {
                let src = self.element(r, c);
                m.data[(r * cols.len() + j) * nc..(r * cols.len() + j + 1) * nc]
                    .copy_from_slice(src);
            }
        }
        m
    }

    /// The five-phase combination `E3 - E3d + Esun`, element by element.
    /// Tiny negative results (Monte Carlo noise in `E3 - E3d`) are kept:
    /// clamping would bias the annual sums.
    pub fn five_phase(e3: &Matrix, e3d: &Matrix, esun: &Matrix) -> Result<Matrix, MatrixError> {
        for (name, m) in [("E3d", e3d), ("Esun", esun)] {
            if m.rows != e3.rows || m.cols != e3.cols || m.ncomp != e3.ncomp {
                return Err(MatrixError::dimensions(format!(
                    "E3 is {}x{}x{} but {name} is {}x{}x{}",
                    e3.rows, e3.cols, e3.ncomp, m.rows, m.cols, m.ncomp
                )));
            }
        }
        let data = e3
            .data
            .iter()
            .zip(&e3d.data)
            .zip(&esun.data)
            .map(|((&a, &b), &c)| (a as f64 - b as f64 + c as f64) as f32)
            .collect();
        Ok(Matrix {
            rows: e3.rows,
            cols: e3.cols,
            ncomp: e3.ncomp,
            data,
        })
    }
}

/// `179 (0.265 R + 0.670 G + 0.065 B)` for one RGB triple.
pub fn rgb_to_photometric(rgb: [f32; 3]) -> f64 {
    LUMINOUS_EFFICACY
        * (RGB_TO_Y[0] * rgb[0] as f64 + RGB_TO_Y[1] * rgb[1] as f64 + RGB_TO_Y[2] * rgb[2] as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn photometric_of_white_is_179() {
        let m = Matrix::from_fn(1, 1, |_, _| [1.0, 1.0, 1.0]);
        let y = m.to_photometric().unwrap();
        assert!((y.data()[0] - 179.0).abs() < 1e-4);
    }

    #[test]
    fn transpose_moves_elements_not_components() {
        let m = Matrix::from_fn(2, 3, |r, c| [r as f32, c as f32, 7.0]);
        let t = m.transpose();
        assert_eq!(t.shape(), "3x2");
        assert_eq!(t.element(2, 1), &[1.0, 2.0, 7.0]);
    }

    #[test]
    fn five_phase_rejects_mismatch() {
        let a = Matrix::zeros(2, 2, 3);
        let b = Matrix::zeros(2, 3, 3);
        let e = Matrix::five_phase(&a, &a, &b).unwrap_err().to_string();
        assert!(e.contains("Esun is 2x3x3"), "{e}");
    }

    #[test]
    fn five_phase_combines() {
        let a = Matrix::from_fn(1, 1, |_, _| [3.0]);
        let b = Matrix::from_fn(1, 1, |_, _| [1.0]);
        let c = Matrix::from_fn(1, 1, |_, _| [5.0]);
        assert_eq!(Matrix::five_phase(&a, &b, &c).unwrap().data(), &[7.0]);
    }
}
