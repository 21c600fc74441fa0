//! Files named inside scene files are found as Radiance finds them: the
//! RAYPATH directories, the current directory (a project's root), then the
//! naming file's folder; a file found nowhere names every place tried.

use daylight_scene::{parse_files, ErrorKind, ParseOptions, SearchPath};
use std::path::{Path, PathBuf};

/// A fresh folder under the temporary directory.
fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("daylight-search-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("scene")).unwrap();
    d
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

const WINDOW: &str = "# a window with a BSDF named from the project root\n\
void BSDF blinds\n6 0 bsdf/x.xml 0 0 1 .\n0\n0\n\n\
blinds polygon pane\n0\n0\n12 0 0 1  1 0 1  1 0 2  0 0 2\n";

fn opts(raypath: Vec<PathBuf>, current: Option<PathBuf>) -> ParseOptions {
    ParseOptions {
        search: SearchPath::new(raypath, current),
        ..ParseOptions::default()
    }
}

#[test]
fn a_bsdf_named_from_the_project_root_is_found() {
    let root = folder("root");
    write(&root.join("scene/window.rad"), WINDOW);
    write(&root.join("bsdf/x.xml"), "<root/>");
    let s = parse_files(
        &[root.join("scene/window.rad")],
        &opts(vec![], Some(root.clone())),
    )
    .unwrap();
    assert_eq!(s.primitives[0].data_file, Some(root.join("bsdf/x.xml")));
    // without the current directory only scene/ is searched: not found
    let e = parse_files(&[root.join("scene/window.rad")], &ParseOptions::default()).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::FileNotFound { .. }), "{e}");
    // a copy beside the scene file loses to the root's
    write(&root.join("scene/bsdf/x.xml"), "<scene/>");
    let s = parse_files(
        &[root.join("scene/window.rad")],
        &opts(vec![], Some(root.clone())),
    )
    .unwrap();
    assert_eq!(s.primitives[0].data_file, Some(root.join("bsdf/x.xml")));
    let s = parse_files(&[root.join("scene/window.rad")], &ParseOptions::default()).unwrap();
    assert_eq!(
        s.primitives[0].data_file,
        Some(root.join("scene/bsdf/x.xml"))
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_raypath_directory_wins_over_the_others() {
    let root = folder("raypath");
    let lib = root.join("lib");
    write(&root.join("scene/window.rad"), WINDOW);
    write(&root.join("bsdf/x.xml"), "<root/>");
    write(&root.join("scene/bsdf/x.xml"), "<scene/>");
    write(&lib.join("bsdf/x.xml"), "<lib/>");
    let empty = root.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let s = parse_files(
        &[root.join("scene/window.rad")],
        &opts(vec![empty, lib.clone()], Some(root.clone())),
    )
    .unwrap();
    assert_eq!(s.primitives[0].data_file, Some(lib.join("bsdf/x.xml")));
    // a relative RAYPATH entry is relative to the current directory
    let s = parse_files(
        &[root.join("scene/window.rad")],
        &opts(vec![PathBuf::from("lib")], Some(root.clone())),
    )
    .unwrap();
    assert_eq!(s.primitives[0].data_file, Some(lib.join("bsdf/x.xml")));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_missing_file_names_the_scene_line_name_and_every_place() {
    let root = folder("missing");
    let lib = root.join("lib");
    write(&root.join("scene/window.rad"), WINDOW);
    let e = parse_files(
        &[root.join("scene/window.rad")],
        &opts(vec![lib.clone()], Some(root.clone())),
    )
    .unwrap_err();
    let loc = e.location.clone().expect("a line");
    assert_eq!(loc.file.as_ref(), root.join("scene/window.rad"));
    assert_eq!(loc.line, 2);
    match &e.kind {
        ErrorKind::FileNotFound { name, tried, .. } => {
            assert_eq!(name, "bsdf/x.xml");
            assert_eq!(
                tried,
                &vec![
                    lib.join("bsdf/x.xml"),
                    root.join("bsdf/x.xml"),
                    root.join("scene/bsdf/x.xml"),
                ]
            );
        }
        k => panic!("{k}"),
    }
    let text = e.to_string();
    for p in [
        "window.rad:2",
        "bsdf/x.xml",
        "lib/bsdf/x.xml",
        "scene/bsdf/x.xml",
    ] {
        assert!(text.contains(p), "{text}");
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn includes_are_found_the_same_way() {
    let root = folder("include");
    write(
        &root.join("scene/main.rad"),
        "!xform -t 0 0 1 objects/box.rad\n!cat objects/box.rad\n",
    );
    write(
        &root.join("objects/box.rad"),
        "void plastic grey\n0\n0\n5 .5 .5 .5 0 0\n",
    );
    let s = parse_files(
        &[root.join("scene/main.rad")],
        &opts(vec![], Some(root.clone())),
    )
    .unwrap();
    assert_eq!(s.primitives.len(), 2);
    assert_eq!(s.files[1], root.join("objects/box.rad"));
    let e = parse_files(&[root.join("scene/main.rad")], &ParseOptions::default()).unwrap_err();
    assert_eq!(e.location.as_ref().expect("a line").line, 1);
    assert!(e.to_string().contains("scene/objects/box.rad"), "{e}");
    let _ = std::fs::remove_dir_all(&root);
}
