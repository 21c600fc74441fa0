//! The crate's error type: what went wrong, in which file, in which XML
//! element and at which byte offset.
//!
//! Every failure while reading a BSDF names its place so that a user can open
//! the file at the right spot; the library never prints or exits.

use std::fmt;
use std::path::PathBuf;

/// What went wrong (the messages are lowercase, without the location).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file could not be read.
    #[error("cannot read file: {0}")]
    Io(String),
    /// The file is not UTF-8 text.
    #[error("file is not valid utf-8")]
    NotUtf8,
    /// The XML itself is malformed (unclosed tags, truncated file...).
    #[error("malformed xml: {0}")]
    Xml(String),
    /// A required element is absent.
    #[error("missing element <{0}>")]
    Missing(&'static str),
    /// An element that must hold text is empty.
    #[error("empty element")]
    Empty,
    /// A number could not be read.
    #[error("bad number {0:?}")]
    BadNumber(String),
    /// An angle basis name that is neither built in nor defined in the file.
    #[error("unknown angle basis {0:?}")]
    UnknownBasis(String),
    /// An angle basis definition that is inconsistent.
    #[error("bad angle basis: {0}")]
    BadBasis(String),
    /// ScatteringData holds fewer values than the bases require.
    #[error("too few values in scattering data: expected {expected}, found {found}")]
    TooFewValues {
        /// Values the bases call for (rows x columns).
        expected: usize,
        /// Values present.
        found: usize,
    },
    /// ScatteringData holds more values than the bases require.
    #[error("too many values in scattering data: expected {expected}")]
    TooManyValues {
        /// Values the bases call for.
        expected: usize,
    },
    /// A tensor tree that is malformed (braces, value counts, depth).
    #[error("bad tensor tree: {0}")]
    Tree(String),
    /// A value this library does not support (or Radiance does not).
    #[error("unsupported {0}")]
    Unsupported(String),
    /// The file has no scattering data that Radiance would use.
    #[error("no usable bsdf data (visible wavelength blocks)")]
    NoData,
}

/// An error with its location: file, XML element and byte offset.
#[derive(Debug, Clone, PartialEq)]
pub struct BsdfError {
    /// The file being read (empty when reading from memory without a name).
    pub file: PathBuf,
    /// The innermost XML element concerned (empty when none).
    pub element: String,
    /// Byte offset in the file where the problem was found.
    pub offset: u64,
    /// The 1-based line of `offset`, or 0 when the text is not at hand
    /// (errors from [`crate::Bsdf::load`] and the `from_bytes` readers
    /// always have it).
    pub line: usize,
    /// What went wrong.
    pub kind: ErrorKind,
}

impl BsdfError {
    /// Makes an error at the given place.
    pub fn new(file: impl Into<PathBuf>, element: &str, offset: u64, kind: ErrorKind) -> Self {
        Self {
            file: file.into(),
            element: element.to_string(),
            offset,
            line: 0,
            kind,
        }
    }

    /// This error with the line of its offset in `src`, the text it was
    /// read from (unless it has one already).
    pub fn locate(mut self, src: &[u8]) -> Self {
        if self.line == 0 {
            let end = (self.offset as usize).min(src.len());
            self.line = 1 + src[..end].iter().filter(|&&b| b == b'\n').count();
        }
        self
    }
}

impl fmt::Display for BsdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
        }
        if !self.element.is_empty() {
            write!(f, ": in <{}>", self.element)?;
        }
        write!(f, " at byte {}: {}", self.offset, self.kind)
    }
}

impl std::error::Error for BsdfError {}
