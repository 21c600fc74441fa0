//! Loading scene files straight into a [`TraceScene`]: parse, triangulate,
//! recentre, build the BVH, resolve materials.

use std::path::Path;

use daylight_accel::{Quality, Tessellation};
use daylight_scene::{parse_files, ParseOptions, Scene, SceneError};

use crate::material::MaterialError;
use crate::tracer::TraceScene;

/// Why a scene could not be made ready for tracing.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The files did not parse.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A material the tracer cannot use.
    #[error(transparent)]
    Material(#[from] MaterialError),
}

/// Parses `paths` (Radiance scene and material files, in order), and
/// builds the tracer's scene. The records are returned too (receivers are
/// named by their materials).
pub fn load_scene<P: AsRef<Path>>(
    paths: &[P],
    opts: &ParseOptions,
) -> Result<(Scene, TraceScene), LoadError> {
    let scene = parse_files(paths, opts)?;
    // Recentred: the scene's f64 coordinates are moved to the centre of
    // its bounds before it is triangulated and the BVH rounds it to f32.
    let t = TraceScene::recentred(&scene, &Tessellation::default(), Quality::Medium)?;
    Ok((scene, t))
}
