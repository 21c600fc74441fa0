//! Errors and warnings of the scene crate: what went wrong, and where.
//!
//! Every diagnostic carries the file and 1-based line it is about, so that
//! a message reads `room.rad:12: polygon "floor": 10 real arguments is not a
//! multiple of 3`. Messages are lowercase and never printed by this crate.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A place in a source file: the file and the 1-based line.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Location {
    /// The file, as it was opened (relative to the including file's folder).
    pub file: Arc<Path>,
    /// The 1-based line number.
    pub line: usize,
}

impl Location {
    /// A location in `file` at `line`.
    pub fn new(file: impl Into<PathBuf>, line: usize) -> Self {
        Location {
            file: Arc::from(file.into()),
            line,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.file.display(), self.line)
    }
}

/// The kinds of errors the parser reports.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// An operating-system I/O error while reading a file.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file that could not be read.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The input ended in the middle of a primitive.
    #[error("unexpected end of file: {0}")]
    UnexpectedEof(String),
    /// A word that should have been a number was not one.
    #[error("expected {expected}, found \"{found}\"")]
    NotANumber {
        /// What was expected ("an integer count", "a real number").
        expected: &'static str,
        /// The word found instead.
        found: String,
    },
    /// A real argument is NaN or infinite.
    #[error("{what} \"{name}\": real argument {index} is not finite ({value})")]
    NotFinite {
        /// The primitive type.
        what: String,
        /// The primitive name.
        name: String,
        /// 0-based index of the real argument.
        index: usize,
        /// The offending value as written.
        value: String,
    },
    /// A quoted string that is not closed before the end of the file.
    #[error("unterminated quoted string")]
    UnterminatedString,
    /// The argument counts do not fit the primitive type.
    #[error("{what} \"{name}\": {message}")]
    BadArguments {
        /// The primitive type.
        what: String,
        /// The primitive name.
        name: String,
        /// What is wrong, e.g. "needs 4 real arguments, found 3".
        message: String,
    },
    /// A primitive type this crate does not know at all.
    #[error("unknown primitive type \"{0}\"")]
    UnknownType(String),
    /// A known Radiance type that daylight does not simulate.
    #[error("unsupported {category} type \"{kind}\" (\"{name}\")")]
    Unsupported {
        /// "surface", "material", "pattern", ...
        category: &'static str,
        /// The type word.
        kind: String,
        /// The primitive name.
        name: String,
    },
    /// A modifier used before (or without) being defined.
    #[error("undefined modifier \"{modifier}\" used by \"{name}\"")]
    UndefinedModifier {
        /// The missing modifier name.
        modifier: String,
        /// The primitive that uses it.
        name: String,
    },
    /// An alias whose target is not defined.
    #[error("alias \"{name}\" refers to undefined modifier \"{target}\"")]
    UndefinedAlias {
        /// The alias name.
        name: String,
        /// The missing target.
        target: String,
    },
    /// A surface used as a modifier.
    #[error("\"{modifier}\" is a surface, not a modifier (used by \"{name}\")")]
    NotAModifier {
        /// The surface's name.
        modifier: String,
        /// The primitive that uses it.
        name: String,
    },
    /// A polygon with zero area (fewer than 3 distinct vertices or collinear).
    #[error("degenerate polygon \"{0}\" (zero area)")]
    DegeneratePolygon(String),
    /// A polygon whose vertices do not lie in one plane.
    #[error("non-planar polygon \"{name}\" (a vertex is {offset:.3e} off its plane)")]
    NonPlanarPolygon {
        /// The polygon name.
        name: String,
        /// The largest distance of a vertex from the mean plane.
        offset: f64,
    },
    /// A file named inside a scene file (a BSDF's XML, an included file)
    /// that is in none of the places searched.
    #[error("{what} {name:?} not found; tried {}", tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "))]
    FileNotFound {
        /// What names it ("BSDF \"blinds\"", "xform").
        what: String,
        /// The name as written.
        name: String,
        /// Every path tried, in order.
        tried: Vec<PathBuf>,
    },
    /// A file includes itself, directly or through others.
    #[error("include loop: {0} is already being read")]
    IncludeLoop(PathBuf),
    /// Loading would make more primitives than
    /// [`ParseOptions::max_primitives`](crate::ParseOptions::max_primitives)
    /// allows; the location is the line (an include, a copy, a primitive)
    /// that passed it.
    #[error(
        "the scene passes its budget of {limit} primitives here ({total} with this line's); \
         includes or copies that multiply? (raise max_primitives if the scene is really that large)"
    )]
    PrimitiveBudget {
        /// The budget.
        limit: usize,
        /// Primitives there would be with this line's.
        total: usize,
    },
    /// Files including files deeper than
    /// [`ParseOptions::max_include_depth`](crate::ParseOptions::max_include_depth).
    #[error("includes nested more than {limit} deep: {path} is not read")]
    IncludeDepth {
        /// The deepest nesting allowed.
        limit: usize,
        /// The file that would have been one level too deep.
        path: PathBuf,
    },
    /// More files opened by commands than
    /// [`ParseOptions::max_file_reads`](crate::ParseOptions::max_file_reads).
    #[error(
        "more than {limit} files opened by includes: {path} is not read (includes that fan out?)"
    )]
    TooManyFileReads {
        /// The most file reads allowed.
        limit: usize,
        /// The file that would have been one read too many.
        path: PathBuf,
    },
    /// A `!command` this crate does not run.
    #[error(
        "unsupported command \"{0}\" (only xform, genbox, genprism and cat are run, natively)"
    )]
    UnsupportedCommand(String),
    /// A `!command` whose arguments are malformed.
    #[error("bad {command} arguments: {message}")]
    BadCommand {
        /// The command name.
        command: String,
        /// What is wrong.
        message: String,
    },
    /// A view option or view file that is malformed.
    #[error("bad view: {0}")]
    BadView(String),
    /// A sensor file line or grid specification that is malformed.
    #[error("bad sensor: {0}")]
    BadSensor(String),
    /// An OBJ file that tobj could not load.
    #[error("bad obj file: {0}")]
    Obj(String),
    /// No polygon of the scene has the name asked for.
    #[error("no polygon named \"{0}\"")]
    NoSuchPolygon(String),
}

/// An error with the place it happened.
#[derive(Debug)]
pub struct SceneError {
    /// Where, if known (an I/O error on the top file has no line).
    pub location: Option<Location>,
    /// What went wrong.
    pub kind: ErrorKind,
}

impl SceneError {
    /// An error at a location.
    pub fn at(location: Location, kind: ErrorKind) -> Self {
        SceneError {
            location: Some(location),
            kind,
        }
    }

    /// An error without a location.
    pub fn new(kind: ErrorKind) -> Self {
        SceneError {
            location: None,
            kind,
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.location {
            Some(l) => write!(f, "{l}: {}", self.kind),
            None => write!(f, "{}", self.kind),
        }
    }
}

impl std::error::Error for SceneError {
    /// The message already holds an I/O error's text, so the source is
    /// what lies below that error (usually nothing): a chain printed whole
    /// (`{:#}` of anyhow) does not repeat the operating system's words.
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            ErrorKind::Io { source, .. } => source.source(),
            _ => None,
        }
    }
}

/// A problem that does not stop parsing (or an error demoted to one by
/// `allow_unsupported`).
#[derive(Debug)]
pub struct Warning {
    /// Where.
    pub location: Location,
    /// What.
    pub kind: ErrorKind,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: warning: {}", self.location, self.kind)
    }
}

/// The result type of this crate.
pub type Result<T> = std::result::Result<T, SceneError>;
