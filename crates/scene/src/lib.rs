//! Radiance scene and material files, views and sensors, read into plain
//! records that keep their source location (file and line).
//!
//! The parser builds nothing: geometry and materials stay as the
//! [`Primitive`] records Radiance would read, with modifiers bound to their
//! definitions, so that later stages (triangles, BVH, tracing) build from
//! them and every problem can name where it came from. `!xform`, `!genbox`
//! and `!cat` lines are run natively; no shell is ever started.
//!
//! Axes as Radiance: +Z up, +Y north, +X east.

#![warn(missing_docs)]

mod error;
mod genbox;
mod genprism;
pub mod grid;
pub mod obj;
mod reader;
mod scene;
mod search;
pub mod sensors;
pub mod transform;
pub mod types;
pub mod view;

pub use error::{ErrorKind, Location, Result, SceneError, Warning};
pub use scene::{
    check_files, parse_files, parse_str, Checked, ParseOptions, Primitive, Scene,
    DEFAULT_MAX_FILE_READS, DEFAULT_MAX_INCLUDE_DEPTH, DEFAULT_MAX_PRIMITIVES,
};
pub use search::SearchPath;
pub use transform::Transform;
pub use types::{type_info, Category, TypeInfo};
