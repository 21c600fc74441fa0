//! OBJ meshes through tobj, with the OBJ-material to Radiance-modifier map.

use daylight_scene::obj::load_obj;
use daylight_testkit::{fixture, Fixtures};
use std::collections::HashMap;
use std::path::Path;

#[test]
fn obj_faces_become_polygons_with_mapped_modifiers() {
    let p = fixture(Fixtures::Scene, "obj/quad.obj");
    let map: HashMap<String, String> = [("glass".to_string(), "clear_glass".to_string())].into();
    let prims = load_obj(&p, &map, "default_mat").unwrap();
    assert_eq!(prims.len(), 2);
    let quad = prims.iter().find(|q| q.reals.len() == 12).unwrap();
    let tri = prims.iter().find(|q| q.reals.len() == 9).unwrap();
    assert_eq!(quad.kind, "polygon");
    assert_eq!(quad.modifier, "default_mat");
    assert_eq!(tri.modifier, "clear_glass");
    assert_eq!(&tri.reals[6..9], &[0.0, 0.0, 1.0]);
    assert!(load_obj(Path::new("/nonexistent.obj"), &map, "m").is_err());
}
