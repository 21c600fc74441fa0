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
    /// A token in ascii data is not a finite number.
    BadValue(String),
    /// Operand dimensions that do not fit together.
    Dimensions(String),
    /// A failure inside a product backend (e.g. the GPU).
    Backend(String),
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
            ErrorKind::BadValue(t) => write!(f, "not a finite number: {t:?}"),
            ErrorKind::Dimensions(m) => write!(f, "{m}"),
            ErrorKind::Backend(m) => write!(f, "backend: {m}"),
        }
    }
}

impl std::error::Error for MatrixError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            ErrorKind::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<std::io::Error> for MatrixError {
    fn from(e: std::io::Error) -> Self {
        MatrixError::new(ErrorKind::Io(e))
    }
}
