//! dctimestep's job as a library: a chain of coefficient matrices ending in
//! a sky matrix, a run of its hours selected, the product associated the
//! cheapest way and streamed, band by band, to a matrix file (atomically)
//! or to any writer (standard output).
//!
//! The operands are named as dctimestep names them: `DC SKY` (two-phase)
//! or `V T D SKY` (three-phase) ([`operand_names`]); reading them from
//! files, where T may also be a WINDOW XML file, is
//! `daylight_bsdf::operand::read_chain`'s job, since only that crate reads
//! BSDFs.
//!
//! ```
//! use daylight_matrix::timestep::{Operand, Timestep};
//! use daylight_matrix::{CpuBackend, Format, Header, Matrix};
//! let dc = Matrix::from_fn(2, 3, |r, c| [(r + c) as f32; 3]);
//! let sky = Matrix::from_fn(3, 5, |_, t| [t as f32; 3]);
//! let job = Timestep::new(
//!     vec![Operand::new("DC", dc), Operand::new("SKY", sky)],
//!     1,
//!     Some(2),
//! )?;
//! assert_eq!(job.shape(), (2, 2, 3));
//! let text = job.write_to(&CpuBackend::new(), Vec::new(), &Header::default(), Format::Ascii)?;
//! assert!(String::from_utf8(text).unwrap().contains("NCOLS=2"));
//! # Ok::<(), daylight_matrix::MatrixError>(())
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::io::{MatrixWriter, RowWriter};
use crate::product::{check_chain, multiply_chain_into, Backend, BandSink};
use crate::{Format, Header, Matrix, MatrixError};

/// The names dctimestep gives `n` operands: `DC SKY` for two, `V T D SKY`
/// for four; any other count is an error.
pub fn operand_names(n: usize) -> Result<&'static [&'static str], MatrixError> {
    match n {
        2 => Ok(&["DC", "SKY"]),
        4 => Ok(&["V", "T", "D", "SKY"]),
        n => Err(MatrixError::dimensions(format!(
            "timestep takes 2 operands (DC SKY) or 4 (V T D SKY), not {n}"
        ))),
    }
}

/// One operand of the chain: its name (`DC`, `V`, `SKY`...), the file it
/// came from, and its matrix.
#[derive(Clone, Debug)]
pub struct Operand {
    /// dctimestep's name of the operand.
    pub name: String,
    /// The file it was read from, if any.
    pub path: Option<PathBuf>,
    /// The matrix.
    pub matrix: Matrix,
}

impl Operand {
    /// An operand named `name`, not from a file.
    pub fn new(name: impl Into<String>, matrix: Matrix) -> Self {
        Operand {
            name: name.into(),
            path: None,
            matrix,
        }
    }

    /// The same operand, read from `path`.
    pub fn from_file(mut self, path: impl Into<PathBuf>) -> Self {
        self.path = Some(path.into());
        self
    }

    /// How errors name it: `"V (view.mtx)"`, or the name alone.
    pub fn label(&self) -> String {
        match &self.path {
            Some(p) => format!("{} ({})", self.name, p.display()),
            None => self.name.clone(),
        }
    }
}

/// Columns `start .. start + steps` of `sky` (all from `start` when
/// `steps` is `None`); the sky itself when that is every column.
pub fn select_hours(
    sky: Matrix,
    start: usize,
    steps: Option<usize>,
) -> Result<Matrix, MatrixError> {
    if start == 0 && steps.is_none_or(|n| n == sky.cols()) {
        return Ok(sky);
    }
    let end = steps.map_or(sky.cols(), |n| start + n);
    if end > sky.cols() || start >= end {
        return Err(MatrixError::dimensions(format!(
            "time steps {start}..{end} requested but the sky has {} columns",
            sky.cols()
        )));
    }
    Ok(sky.select_columns(&(start..end).collect::<Vec<_>>()))
}

/// A checked chain of operands, the last one the sky (hours already
/// selected), ready to be multiplied into a file or a writer.
#[derive(Clone, Debug)]
pub struct Timestep {
    operands: Vec<Operand>,
    labels: Vec<String>,
}

impl Timestep {
    /// The chain `operands[0] . ... . sky`, keeping only the sky's hours
    /// `start .. start + steps` (see [`select_hours`]; an error there
    /// names the sky's label). Fails when the shapes do not chain.
    pub fn new(
        mut operands: Vec<Operand>,
        start: usize,
        steps: Option<usize>,
    ) -> Result<Self, MatrixError> {
        let Some(sky) = operands.pop() else {
            return Err(MatrixError::dimensions("an empty product"));
        };
        let matrix = select_hours(sky.matrix, start, steps).map_err(|e| match &sky.path {
            Some(p) => e.in_file(p),
            None => e,
        })?;
        operands.push(Operand { matrix, ..sky });
        let labels = operands.iter().map(Operand::label).collect();
        let t = Timestep { operands, labels };
        check_chain(&t.chain())?;
        Ok(t)
    }

    /// The operands, the sky last.
    pub fn operands(&self) -> &[Operand] {
        &self.operands
    }

    /// The result's rows, columns (time steps) and components.
    pub fn shape(&self) -> (usize, usize, usize) {
        let (first, last) = (
            &self.operands[0].matrix,
            &self.operands[self.operands.len() - 1].matrix,
        );
        (first.rows(), last.cols(), first.ncomp())
    }

    fn chain(&self) -> Vec<(&str, &Matrix)> {
        self.labels
            .iter()
            .map(String::as_str)
            .zip(self.operands.iter().map(|o| &o.matrix))
            .collect()
    }

    /// Streams the product into `sink`.
    pub fn multiply_into(
        &self,
        backend: &dyn Backend,
        sink: &mut dyn BandSink,
    ) -> Result<(), MatrixError> {
        multiply_chain_into(backend, &self.chain(), sink)
    }

    /// Writes the product to the matrix file `path` in `format`, atomically
    /// (nothing is left at `path` on an error).
    pub fn write_file(
        &self,
        backend: &dyn Backend,
        path: impl AsRef<Path>,
        header: &Header,
        format: Format,
    ) -> Result<(), MatrixError> {
        let (rows, cols, nc) = self.shape();
        let mut w = MatrixWriter::create(path, rows, cols, nc, header, format)?;
        self.multiply_into(backend, &mut w)?;
        w.finish()
    }

    /// Writes the product as a matrix file's text to `out` (flushed) and
    /// hands `out` back.
    pub fn write_to<W: Write>(
        &self,
        backend: &dyn Backend,
        out: W,
        header: &Header,
        format: Format,
    ) -> Result<W, MatrixError> {
        let (rows, cols, nc) = self.shape();
        let mut w = RowWriter::new(out, rows, cols, nc, header, format)?;
        self.multiply_into(backend, &mut w as &mut dyn BandSink)?;
        let mut out = w.finish()?;
        out.flush()?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CpuBackend;

    fn sky(cols: usize) -> Matrix {
        Matrix::from_fn(3, cols, |r, t| [(r + 10 * t) as f32; 3])
    }

    #[test]
    fn operand_names_are_dctimesteps() {
        assert_eq!(operand_names(2).unwrap(), ["DC", "SKY"]);
        assert_eq!(operand_names(4).unwrap(), ["V", "T", "D", "SKY"]);
        let e = operand_names(3).unwrap_err().to_string();
        assert!(e.contains("not 3"), "{e}");
    }

    #[test]
    fn hours_are_a_column_range_or_an_error() {
        let s = select_hours(sky(6), 0, None).unwrap();
        assert_eq!(s.cols(), 6);
        let s = select_hours(sky(6), 2, Some(3)).unwrap();
        assert_eq!((s.cols(), s.element(1, 0)[0]), (3, 21.0));
        assert_eq!(select_hours(sky(6), 4, None).unwrap().cols(), 2);
        let e = select_hours(sky(6), 5, Some(3)).unwrap_err().to_string();
        assert!(
            e.contains("time steps 5..8") && e.contains("6 columns"),
            "{e}"
        );
    }

    #[test]
    fn a_bad_hour_range_names_the_sky_file_and_shapes_must_chain() {
        let dc = Operand::new("DC", Matrix::from_fn(2, 3, |_, _| [1.0; 3]));
        let s = Operand::new("SKY", sky(4)).from_file("sky.smx");
        let e = Timestep::new(vec![dc.clone(), s.clone()], 9, None).unwrap_err();
        assert!(e.to_string().starts_with("sky.smx: "), "{e}");
        let bad = Operand::new("DC", Matrix::from_fn(2, 5, |_, _| [1.0; 3])).from_file("dc.mtx");
        let e = Timestep::new(vec![bad, s.clone()], 0, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("DC (dc.mtx)") && e.contains("SKY (sky.smx)"),
            "{e}"
        );
        let job = Timestep::new(vec![dc, s], 1, Some(2)).unwrap();
        assert_eq!(job.shape(), (2, 2, 3));
    }

    #[test]
    fn the_writer_output_equals_the_file() {
        let dc = Operand::new("DC", Matrix::from_fn(2, 3, |r, c| [(r * 3 + c) as f32; 3]));
        let job = Timestep::new(vec![dc, Operand::new("SKY", sky(4))], 0, None).unwrap();
        let cpu = CpuBackend::new();
        let h = Header::with_command("test");
        let text = job.write_to(&cpu, Vec::new(), &h, Format::Ascii).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.mtx");
        job.write_file(&cpu, &p, &h, Format::Ascii).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), text);
        let (m, _) = crate::io::read(&p).unwrap();
        // Row 1 of DC is 3 4 5; sky patch r at hour 3 is r + 30.
        assert_eq!(m.element(1, 3)[0], 3.0 * 30.0 + 4.0 * 31.0 + 5.0 * 32.0);
    }
}
