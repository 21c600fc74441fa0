//! Matrix operands where a WINDOW XML file may stand for a matrix: the
//! transmission matrix T of the three-phase method can be given as a
//! Radiance matrix file or as the BSDF itself, as dctimestep accepts it.
//!
//! The rule, in one place: a file whose extension is `.xml` (any case) is a
//! BSDF, and stands for its Klems transmission matrix as `rmtxop -ff
//! FILE.xml` builds it ([`crate::Bsdf::transmission_matrix`]); any other
//! file is a Radiance matrix file. [`read_chain`] reads dctimestep's
//! operand lists (`DC SKY` or `V T D SKY`) with that rule for T.

use std::path::{Path, PathBuf};

use daylight_matrix::timestep::{operand_names, Operand};
use daylight_matrix::{io, Matrix, MatrixError};

use crate::BsdfError;

/// Why an operand could not be read: its BSDF or its matrix file (both
/// name the file, and the line or XML element where known).
#[derive(Debug, thiserror::Error)]
pub enum OperandError {
    /// The WINDOW XML file.
    #[error(transparent)]
    Bsdf(#[from] BsdfError),
    /// The matrix file, or an operand count that is not 2 or 4.
    #[error(transparent)]
    Matrix(#[from] MatrixError),
}

/// `true` when `path` names a WINDOW XML file (extension `.xml`, any case).
pub fn is_xml(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xml"))
}

/// The transmission matrix T read from `path`: a WINDOW XML file's Klems
/// transmission matrix (outgoing room-side patches x incident exterior
/// patches x RGB), or a Radiance matrix file as it is.
pub fn read_transmission(path: impl AsRef<Path>) -> Result<Matrix, OperandError> {
    let path = path.as_ref();
    if is_xml(path) {
        Ok(crate::klems_transmission_matrix(path)?)
    } else {
        Ok(io::read(path)?.0)
    }
}

/// dctimestep's operands read from `paths`: `DC SKY`, or `V T D SKY` where
/// T may be a WINDOW XML file ([`read_transmission`]); each operand named
/// and labelled with its file.
pub fn read_chain(paths: &[PathBuf]) -> Result<Vec<Operand>, OperandError> {
    let names = operand_names(paths.len())?;
    names
        .iter()
        .zip(paths)
        .map(|(&name, p)| {
            let m = if name == "T" {
                read_transmission(p)?
            } else {
                io::read(p)?.0
            };
            Ok(Operand::new(name, m).from_file(p))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures")
            .join(name)
    }

    #[test]
    fn xml_by_extension_in_any_case() {
        assert!(is_xml(Path::new("a/blinds.xml")));
        assert!(is_xml(Path::new("BLINDS.XML")));
        assert!(!is_xml(Path::new("t.mtx")));
        assert!(!is_xml(Path::new("xml")));
    }

    #[test]
    fn an_xml_operand_is_its_klems_transmission_matrix() {
        let p = fixture("blinds30.xml");
        let t = read_transmission(&p).unwrap();
        assert_eq!(
            t.data(),
            crate::klems_transmission_matrix(&p).unwrap().data()
        );
        assert_eq!((t.rows(), t.cols()), (145, 145));
    }

    #[test]
    fn chains_have_two_or_four_operands_and_errors_name_the_file() {
        let e = read_chain(&vec![fixture("a.mtx"); 3])
            .unwrap_err()
            .to_string();
        assert!(e.contains("not 3"), "{e}");
        let e = read_chain(&[fixture("missing.mtx"), fixture("sky.smx")]).unwrap_err();
        assert!(e.to_string().contains("missing.mtx"), "{e}");
        let e = read_transmission(fixture("missing.xml")).unwrap_err();
        assert!(matches!(e, OperandError::Bsdf(_)), "{e}");
    }
}
