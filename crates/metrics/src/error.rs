//! The metrics crate's error type: a kind, and where it happened (file,
//! line) when it came from a file.

use std::path::PathBuf;

/// An error of the metrics crate, with its location when known.
#[derive(Debug, thiserror::Error)]
#[error("{}{kind}", location(.path, .line))]
pub struct MetricsError {
    /// What went wrong.
    pub kind: ErrorKind,
    /// The file it came from, if any.
    pub path: Option<PathBuf>,
    /// The 1-based line in that file, if known.
    pub line: Option<usize>,
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum ErrorKind {
    /// An I/O error.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// A file whose content is not what was expected.
    #[error("{0}")]
    Parse(String),
    /// Inputs that do not fit together (sizes, counts).
    #[error("{0}")]
    Dimensions(String),
    /// A parameter out of its range.
    #[error("{0}")]
    Parameter(String),
    /// A matrix error from daylight-matrix (file reading, products).
    #[error("{0}")]
    Matrix(#[from] daylight_matrix::MatrixError),
    /// A view that Radiance would refuse, or one evalglare cannot use.
    #[error("{0}")]
    View(String),
    /// Drawing or encoding a picture failed.
    #[error("{0}")]
    Picture(String),
    /// A WINDOW XML file (a BSDF given as an operand).
    #[error("{0}")]
    Bsdf(Box<daylight_bsdf::BsdfError>),
    /// A view file, sensor file or scene (with its file and line).
    #[error("{0}")]
    Scene(Box<daylight_scene::SceneError>),
    /// The GPU device or one of its kernels.
    #[cfg(feature = "gpu")]
    #[error("{0}")]
    Gpu(Box<daylight_gpu::GpuError>),
}

fn location(path: &Option<PathBuf>, line: &Option<usize>) -> String {
    match (path, line) {
        (Some(p), Some(l)) => format!("{}:{l}: ", p.display()),
        (Some(p), None) => format!("{}: ", p.display()),
        _ => String::new(),
    }
}

impl MetricsError {
    /// An error of `kind` with no location.
    pub fn new(kind: ErrorKind) -> Self {
        MetricsError {
            kind,
            path: None,
            line: None,
        }
    }

    /// A parse error.
    pub fn parse(msg: impl Into<String>) -> Self {
        Self::new(ErrorKind::Parse(msg.into()))
    }

    /// A size mismatch.
    pub fn dimensions(msg: impl Into<String>) -> Self {
        Self::new(ErrorKind::Dimensions(msg.into()))
    }

    /// A parameter out of range.
    pub fn parameter(msg: impl Into<String>) -> Self {
        Self::new(ErrorKind::Parameter(msg.into()))
    }

    /// A view problem.
    pub fn view(msg: impl Into<String>) -> Self {
        Self::new(ErrorKind::View(msg.into()))
    }

    /// A picture problem.
    pub fn picture(msg: impl Into<String>) -> Self {
        Self::new(ErrorKind::Picture(msg.into()))
    }

    /// The same error, located in file `path` (kept if already set).
    pub fn in_file(mut self, path: impl Into<PathBuf>) -> Self {
        if self.path.is_none() {
            self.path = Some(path.into());
        }
        self
    }

    /// The same error, at 1-based line `line`.
    pub fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }
}

impl From<std::io::Error> for MetricsError {
    fn from(e: std::io::Error) -> Self {
        Self::new(ErrorKind::Io(e))
    }
}

impl From<daylight_matrix::MatrixError> for MetricsError {
    fn from(e: daylight_matrix::MatrixError) -> Self {
        Self::new(ErrorKind::Matrix(e))
    }
}

impl From<daylight_bsdf::BsdfError> for MetricsError {
    fn from(e: daylight_bsdf::BsdfError) -> Self {
        Self::new(ErrorKind::Bsdf(Box::new(e)))
    }
}

impl From<daylight_bsdf::operand::OperandError> for MetricsError {
    fn from(e: daylight_bsdf::operand::OperandError) -> Self {
        match e {
            daylight_bsdf::operand::OperandError::Bsdf(e) => e.into(),
            daylight_bsdf::operand::OperandError::Matrix(e) => e.into(),
        }
    }
}

impl From<daylight_scene::SceneError> for MetricsError {
    fn from(e: daylight_scene::SceneError) -> Self {
        Self::new(ErrorKind::Scene(Box::new(e)))
    }
}

#[cfg(feature = "gpu")]
impl From<daylight_gpu::GpuError> for MetricsError {
    fn from(e: daylight_gpu::GpuError) -> Self {
        Self::new(ErrorKind::Gpu(Box::new(e)))
    }
}

/// The crate's result type.
pub type Result<T, E = MetricsError> = std::result::Result<T, E>;
