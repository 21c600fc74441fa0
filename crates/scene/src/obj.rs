//! Wavefront OBJ meshes (through tobj) as Radiance polygon records.
//!
//! Each face becomes a `polygon` primitive whose modifier is chosen by the
//! face's OBJ material name through a mapping (OBJ material to Radiance
//! modifier), falling back to a default modifier. The location of every
//! record is the OBJ file (line 0: tobj does not report face lines).

use crate::error::{ErrorKind, Location, Result, SceneError};
use crate::Primitive;
use std::collections::HashMap;
use std::path::Path;

/// Loads an OBJ file as polygon records. `materials` maps OBJ material
/// names to Radiance modifier names; faces without a mapped material use
/// `default_modifier`.
pub fn load_obj(
    path: &Path,
    materials: &HashMap<String, String>,
    default_modifier: &str,
) -> Result<Vec<Primitive>> {
    let opts = tobj::LoadOptions {
        triangulate: false,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, mats) = tobj::load_obj(path, &opts)
        .map_err(|e| SceneError::new(ErrorKind::Obj(format!("{}: {e}", path.display()))))?;
    let mat_names: Vec<String> = match mats {
        Ok(m) => m.into_iter().map(|m| m.name).collect(),
        Err(_) => Vec::new(),
    };
    let location = Location::new(path, 0);
    let mut out = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let modifier = mesh
            .material_id
            .and_then(|i| mat_names.get(i))
            .and_then(|n| materials.get(n))
            .map(String::as_str)
            .unwrap_or(default_modifier);
        let arities: Vec<u32> = if mesh.face_arities.is_empty() {
            vec![3; mesh.indices.len() / 3]
        } else {
            mesh.face_arities.clone()
        };
        let mut start = 0usize;
        for (f, &n) in arities.iter().enumerate() {
            let n = n as usize;
            let mut reals = Vec::with_capacity(3 * n);
            for &vi in &mesh.indices[start..start + n] {
                let k = 3 * vi as usize;
                reals.extend(mesh.positions[k..k + 3].iter().map(|&c| f64::from(c)));
            }
            start += n;
            out.push(Primitive {
                modifier: modifier.to_string(),
                kind: "polygon".into(),
                name: format!("{}.{f}", model.name),
                strings: Vec::new(),
                ints: Vec::new(),
                reals,
                location: location.clone(),
                modifier_ref: None,
                data_file: None,
            });
        }
    }
    Ok(out)
}
