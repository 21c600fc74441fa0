//! The error type of the sky crate: what went wrong, in which file, at which line.
//!
//! Messages are lowercase and name the location first, as compilers do:
//! `oak.wea:9: field 4 (direct normal irradiance): not a number: "x"`.

use std::fmt;
use std::path::PathBuf;

/// An error from reading weather data or building a sky.
#[derive(Debug)]
pub struct SkyError {
    /// The file the error is about, if any.
    pub path: Option<PathBuf>,
    /// The 1-based line in that file, if known.
    pub line: Option<usize>,
    /// What went wrong.
    pub kind: ErrorKind,
}

/// The kinds of sky errors.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// An operating-system I/O error (its text is the message, so that a
    /// chain of sources does not repeat it).
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The file does not look like any weather format this crate reads.
    #[error("unknown weather file format: {0}")]
    UnknownFormat(String),
    /// A header line is missing or malformed.
    #[error("bad header: expected {expected}, found {found:?}")]
    Header {
        /// What the line should hold.
        expected: String,
        /// What it holds.
        found: String,
    },
    /// A data field could not be parsed or is out of range.
    #[error("field {index} ({name}): {problem}: {found:?}")]
    Field {
        /// 1-based field number on the line.
        index: usize,
        /// What the field holds.
        name: &'static str,
        /// What is wrong with it.
        problem: &'static str,
        /// The text of the field.
        found: String,
    },
    /// A data line has fewer fields than the format needs.
    #[error("expected at least {expected} fields, found {found}")]
    TooFewFields {
        /// Fields the format needs.
        expected: usize,
        /// Fields on the line.
        found: usize,
    },
    /// The file holds no time steps.
    #[error("no time steps in weather data")]
    Empty,
    /// An option that cannot be used (e.g. `MF:0`).
    #[error("invalid option: {0}")]
    Option(String),
    /// Writing a matrix failed.
    #[error("{0}")]
    Matrix(String),
    /// The matrix asked for would not fit in the memory allowed.
    #[error(
        "a sky matrix of {patches} patches x {steps} time steps needs {gib:.1} GiB, \
         more than the {limit_gib:.1} GiB allowed: lower the subdivision (-m), \
         keep fewer time steps (-u), or allow more memory"
    )]
    TooLarge {
        /// Rows: sky patches and the ground.
        patches: usize,
        /// Columns: time steps.
        steps: usize,
        /// The matrix's size in GiB.
        gib: f64,
        /// The limit in GiB.
        limit_gib: f64,
    },
}

impl SkyError {
    /// An error of `kind` with no location.
    pub fn new(kind: ErrorKind) -> Self {
        SkyError {
            path: None,
            line: None,
            kind,
        }
    }

    /// This error, located in file `path`.
    pub fn in_file(mut self, path: impl Into<PathBuf>) -> Self {
        self.path = Some(path.into());
        self
    }

    /// This error, located at 1-based line `line`.
    pub fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }

    /// An invalid-option error.
    pub fn option(msg: impl Into<String>) -> Self {
        SkyError::new(ErrorKind::Option(msg.into()))
    }
}

impl fmt::Display for SkyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.path, self.line) {
            (Some(p), Some(l)) => write!(f, "{}:{l}: {}", p.display(), self.kind),
            (Some(p), None) => write!(f, "{}: {}", p.display(), self.kind),
            (None, Some(l)) => write!(f, "line {l}: {}", self.kind),
            (None, None) => write!(f, "{}", self.kind),
        }
    }
}

impl std::error::Error for SkyError {
    /// The message already holds the kind's text (an I/O error's too), so
    /// the source is what lies below it: a chain printed whole (`{:#}` of
    /// anyhow) does not repeat the operating system's words.
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        std::error::Error::source(&self.kind)
    }
}

impl From<std::io::Error> for SkyError {
    fn from(e: std::io::Error) -> Self {
        SkyError::new(ErrorKind::Io(e))
    }
}
