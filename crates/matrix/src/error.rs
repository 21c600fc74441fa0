//! The error type of the matrix crate: what went wrong, and where.

use std::fmt;
use std::path::PathBuf;

/// An error from reading, writing or combining matrices.
///
/// It carries the file (when one is involved) and, for text data, the line,
/// so that a message reads `sky.smx:12: not a number: "abc"`.
#[derive(Debug)]
pub struct MatrixError {
    /// The file the error is about, if any.
    pub path: Option<PathBuf>,
    /// The 1-based line in that file, if known.
    pub line: Option<usize>,
    /// What went wrong.
    pub kind: ErrorKind,
}

/// The kinds of matrix errors.
#[derive(Debug)]
#[non_exhaustive]
pub enum ErrorKind {
    /// An operating-system I/O error.
    Io(std::io::Error),
    /// The header is malformed or lacks something required.
    Header(String),
    /// The header names a data format this crate does not read.
    UnknownFormat(String),
    /// The data ended before the header's dimensions were filled.
    Truncated {
        /// Values (or bytes, for binary data) the header promises.
        expected: usize,
        /// Values (or bytes) actually present.
        found: usize,
        /// "values" or "bytes".
        unit: &'static str,
    },
    /// More data than the header's dimensions hold.
    TrailingData {
        /// Values (or bytes) the header promises.
        expected: usize,
        /// Values (or bytes) actually present.
        found: usize,
        /// "values" or "bytes".
        unit: &'static str,
    },
    /// A token in ascii data is not a number.
    BadValue(String),
    /// A value that is NaN or infinite (or, in ascii data, beyond the
    /// range of `f32`), in data read or about to be written.
    NonFinite(Box<NonFinite>),
    /// The header's dimensions cannot be the file's: their product
    /// overflows, or the data after the header is too short (or, for
    /// binary data, not exactly long enough) to hold them. Checked before
    /// anything is allocated.
    Size(Box<SizeMismatch>),
    /// Operand dimensions that do not fit together.
    Dimensions(String),
    /// A failure inside a product backend (e.g. the GPU).
    Backend(String),
}

/// Where a value that is not finite is ([`ErrorKind::NonFinite`]).
#[derive(Debug, Clone, PartialEq)]
pub struct NonFinite {
    /// The value as written in the file, or as held (`inf`, `NaN`).
    pub value: String,
    /// Its 0-based index among the data's values.
    pub index: usize,
    /// Its 0-based row, column and component, where the dimensions are
    /// known.
    pub position: Option<(usize, usize, usize)>,
}

/// Header dimensions that do not fit the data ([`ErrorKind::Size`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SizeMismatch {
    /// NROWS as the header states it.
    pub rows: usize,
    /// NCOLS as the header states it.
    pub cols: usize,
    /// NCOMP (3 if the header does not state it).
    pub ncomp: usize,
    /// The data format.
    pub format: crate::io::Format,
    /// Bytes (binary) or at least that many characters (ascii) the
    /// dimensions need; `None` when the count overflows.
    pub needed: Option<u64>,
    /// Bytes of data after the header, where the length is known.
    pub available: Option<u64>,
}

impl MatrixError {
    /// An error of `kind` with no location.
    pub fn new(kind: ErrorKind) -> Self {
        MatrixError {
            path: None,
            line: None,
            kind,
        }
    }

    /// A dimension mismatch described by `msg` ("V is 192x145 but T is 146x145").
    pub fn dimensions(msg: impl Into<String>) -> Self {
        Self::new(ErrorKind::Dimensions(msg.into()))
    }

    /// A backend failure described by `msg`.
    pub fn backend(msg: impl Into<String>) -> Self {
        Self::new(ErrorKind::Backend(msg.into()))
    }

    /// The same error, located in `path` (kept if already set).
    pub fn in_file(mut self, path: impl Into<PathBuf>) -> Self {
        if self.path.is_none() {
            self.path = Some(path.into());
        }
        self
    }

    /// The same error, located at `line` (kept if already set).
    pub fn at_line(mut self, line: usize) -> Self {
        if self.line.is_none() {
            self.line = Some(line);
        }
        self
    }
}

impl fmt::Display for MatrixError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.path, self.line) {
            (Some(p), Some(l)) => write!(f, "{}:{}: ", p.display(), l)?,
            (Some(p), None) => write!(f, "{}: ", p.display())?,
            (None, Some(l)) => write!(f, "line {}: ", l)?,
            (None, None) => {}
        }
        match &self.kind {
            ErrorKind::Io(e) => write!(f, "{e}"),
            ErrorKind::Header(m) => write!(f, "bad header: {m}"),
            ErrorKind::UnknownFormat(s) => {
                write!(f, "unknown FORMAT={s:?} (expected ascii, float or double)")
            }
            ErrorKind::Truncated {
                expected,
                found,
                unit,
            } => write!(
                f,
                "truncated data: the header promises {expected} {unit}, the file holds {found}"
            ),
            ErrorKind::TrailingData {
                expected,
                found,
                unit,
            } => write!(
                f,
                "more data than the header's dimensions: expected {expected} {unit}, found {found}"
            ),
            ErrorKind::BadValue(t) => write!(f, "not a number: {t:?}"),
            ErrorKind::NonFinite(b) => {
                let NonFinite {
                    value,
                    index,
                    position,
                } = b.as_ref();
                write!(
                    f,
                    "not a finite number: {value:?} (value {index} of the data"
                )?;
                if let Some((r, c, k)) = position {
                    write!(f, ": row {r}, column {c}, component {k}, counted from 0")?;
                }
                write!(f, ")")
            }
            ErrorKind::Size(b) => {
                let SizeMismatch {
                    rows,
                    cols,
                    ncomp,
                    format,
                    needed,
                    available,
                } = b.as_ref();
                let dims = format!(
                    "header NROWS={rows} NCOLS={cols} NCOMP={ncomp} FORMAT={}",
                    format.header_name()
                );
                match (needed, available) {
                    (None, _) => write!(f, "{dims}: the number of values overflows"),
                    (Some(n), Some(a)) if *format == crate::io::Format::Ascii => write!(
                        f,
                        "{dims} needs at least {n} characters of data, the file holds {a} after its header"
                    ),
                    (Some(n), Some(a)) => write!(
                        f,
                        "{dims} needs {n} bytes of data, the file holds {a} after its header"
                    ),
                    (Some(n), None) => write!(f, "{dims} needs {n} bytes of data"),
                }
            }
            ErrorKind::Dimensions(m) => write!(f, "{m}"),
            ErrorKind::Backend(m) => write!(f, "backend: {m}"),
        }
    }
}

impl std::error::Error for MatrixError {
    /// The message already holds the I/O error's text, so the source is
    /// that error's own source (usually none): an error chain printed
    /// whole (`{:#}` of anyhow) does not repeat the operating system's
    /// words.
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            ErrorKind::Io(e) => e.source(),
            _ => None,
        }
    }
}

impl From<std::io::Error> for MatrixError {
    fn from(e: std::io::Error) -> Self {
        MatrixError::new(ErrorKind::Io(e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_error_stays_small() {
        // Errors of other crates embed it; clippy's result_large_err
        // fires on them from 128 bytes. Large details are boxed.
        assert!(std::mem::size_of::<ErrorKind>() <= 40);
        assert!(std::mem::size_of::<MatrixError>() <= 80);
    }
}
