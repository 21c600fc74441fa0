//! Loading scene files straight into a [`TraceScene`]: parse, triangulate,
//! build the BVH, resolve materials.

use std::path::Path;

use daylight_accel::{mesh_scene, Accel, Quality, Tessellation};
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
    let mesh = mesh_scene(&scene, &Tessellation::default());
    let accel = Accel::build(&mesh, Quality::Medium);
    let t = TraceScene::new(&scene, &mesh, accel)?;
    Ok((scene, t))
}
