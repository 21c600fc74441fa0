//! Every shipped file parses; malformed files fail with file, element and
//! byte offset, never a panic.

use crate::common::*;
use daylight_bsdf::{Bsdf, BsdfError, DataStructure, Distribution, ErrorKind};

#[test]
fn every_shipped_file_parses() {
    let names = all_xml();
    assert_eq!(names.len(), 19);
    for name in names {
        let b = Bsdf::load(fixture(Bsdf, &format!("{name}.xml"))).unwrap();
        assert!(!b.components.is_empty(), "{name}");
        let layer = &b.document.layers[0];
        assert!(layer.material.thickness.is_some(), "{name}");
        for c in &b.components {
            match (&c.dist, b.structure) {
                (Distribution::Klems(m), DataStructure::Columns) => {
                    assert_eq!(m.values.len(), m.incident.len() * m.outgoing.len())
                }
                (Distribution::Tree(t), DataStructure::TensorTree3) => assert_eq!(t.ndim, 3),
                (Distribution::Tree(t), DataStructure::TensorTree4) => assert_eq!(t.ndim, 4),
                other => panic!("{name}: {:?}", other.1),
            }
        }
    }
}

#[test]
fn material_units_convert() {
    let b = Bsdf::load(fixture(Bsdf, "testBSDF_tensortree_t3.xml")).unwrap();
    let m = &b.document.layers[0].material;
    assert_eq!(m.name.as_deref(), Some("Bogus"));
    assert!((m.thickness.as_ref().unwrap().meters().unwrap() - 0.0254).abs() < 1e-12);
}

fn load_str(name: &str, s: &str) -> Result<Bsdf, BsdfError> {
    Bsdf::from_bytes(name, s.as_bytes())
}

fn small_klems() -> String {
    std::fs::read_to_string(fixture(Bsdf, "simple_klems_spot_trans.xml")).unwrap()
}

fn small_tree() -> String {
    std::fs::read_to_string(fixture(Bsdf, "testBSDF_tensortree_t3.xml")).unwrap()
}

/// Asserts the error names the file, the element and an offset inside the
/// text, and returns it.
fn expect_err(name: &str, s: &str, element: &str) -> BsdfError {
    let e = load_str(name, s).expect_err(name);
    assert_eq!(e.file.to_str(), Some(name));
    assert_eq!(e.element, element, "{e}");
    assert!(e.offset as usize <= s.len(), "{e}");
    let msg = e.to_string();
    assert!(msg.starts_with(name) && msg.contains("at byte"), "{msg}");
    e
}

#[test]
fn truncated_file_fails_with_location() {
    let s = small_klems();
    for cut in [10, 200, s.len() / 2, s.len() - 20] {
        let t = &s[..cut];
        let e = load_str("trunc.xml", t).expect_err("truncated");
        assert!(matches!(e.kind, ErrorKind::Xml(_)), "{e}");
        assert!(e.offset as usize <= t.len(), "{e}");
    }
}

#[test]
fn too_few_values_fails_at_the_end_of_the_data() {
    let s = small_klems();
    let start = s.find("<ScatteringData>").unwrap() + "<ScatteringData>".len();
    let end = s.find("</ScatteringData>").unwrap();
    // drop the last 100 characters of data
    let bad = format!("{}{}", &s[..end - 100], &s[end..]);
    let e = expect_err("few.xml", &bad, "ScatteringData");
    assert!(
        matches!(
            e.kind,
            ErrorKind::TooFewValues {
                expected: 21025,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.offset as usize > start);
    // a bad number points at itself
    let bad = format!("{}1.0x{}", &s[..start], &s[start..]);
    let e = expect_err("num.xml", &bad, "ScatteringData");
    assert_eq!(e.offset as usize, start, "{e}");
    assert!(matches!(e.kind, ErrorKind::BadNumber(_)));
}

#[test]
fn unknown_basis_and_bad_counts_fail() {
    let s = small_klems();
    let bad = s.replacen(
        "<ColumnAngleBasis>LBNL/Klems Full",
        "<ColumnAngleBasis>LBNL/Klems Eighth",
        1,
    );
    let e = expect_err("basis.xml", &bad, "ColumnAngleBasis");
    assert!(matches!(e.kind, ErrorKind::UnknownBasis(_)));
    // a restated built-in basis whose ring counts do not add up
    let s = std::fs::read_to_string(fixture(Bsdf, "blinds30.xml")).unwrap();
    let bad = s.replacen("<nPhis>8</nPhis>", "<nPhis>9</nPhis>", 1);
    let e = expect_err("counts.xml", &bad, "AngleBasis");
    assert!(matches!(e.kind, ErrorKind::BadBasis(_)), "{e}");
    // rings that do not chain
    let bad = s.replacen(
        "<LowerTheta>5</LowerTheta>",
        "<LowerTheta>6</LowerTheta>",
        1,
    );
    let e = expect_err("chain.xml", &bad, "AngleBasisBlock");
    assert!(matches!(e.kind, ErrorKind::BadBasis(_)), "{e}");
}

#[test]
fn tree_with_missing_brace_fails() {
    let s = small_tree();
    let i = s.find("{ 3.225000e+01 }").unwrap();
    let bad = format!("{}{}", &s[..i], &s[i + 1..]);
    let e = expect_err("brace.xml", &bad, "ScatteringData");
    assert!(matches!(e.kind, ErrorKind::Tree(_)), "{e}");
    // a closing brace removed at the end
    let j = s.rfind('}').unwrap();
    let bad = format!("{}{}", &s[..j], &s[j + 1..]);
    let e = expect_err("brace2.xml", &bad, "ScatteringData");
    assert!(matches!(e.kind, ErrorKind::Tree(_)), "{e}");
    // a leaf of 5 values
    let bad = s.replacen("{ 3.225000e+01 }", "{ 1 2 3 4 5 }", 1);
    let e = expect_err("count.xml", &bad, "ScatteringData");
    assert!(matches!(e.kind, ErrorKind::Tree(_)), "{e}");
    // absurd nesting is refused, not a stack overflow
    let deep = "{".repeat(10_000) + &"}".repeat(10_000);
    let bad = s.replacen(
        &s[s.find("<ScatteringData>").unwrap() + 16..s.find("</ScatteringData>").unwrap()],
        &deep,
        1,
    );
    let e = expect_err("deep.xml", &bad, "ScatteringData");
    assert!(matches!(e.kind, ErrorKind::Tree(_)), "{e}");
}

#[test]
fn degenerate_documents_fail_cleanly() {
    for (s, what) in [
        ("", "empty"),
        ("<WindowElement/>", "no optical"),
        ("<Other><Optical/></Other>", "wrong root"),
        ("<WindowElement><Optical><Layer><DataDefinition><IncidentDataStructure>Columns</IncidentDataStructure></DataDefinition></Layer></Optical></WindowElement>", "no data"),
        ("<WindowElement><Optical><Layer><DataDefinition><IncidentDataStructure>Spiral</IncidentDataStructure></DataDefinition></Layer></Optical></WindowElement>", "unknown structure"),
    ] {
        let e = load_str("d.xml", s).expect_err(what);
        assert!(e.offset as usize <= s.len(), "{what}: {e}");
    }
    let e = Bsdf::from_bytes("bin.xml", &[0x3c, 0xff, 0xfe]).expect_err("binary");
    assert_eq!(e.kind, ErrorKind::NotUtf8);
}

#[test]
fn custom_basis_from_the_file_is_used() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus/parse/custom_basis_ok.xml");
    let b = Bsdf::load(&path).unwrap();
    let Distribution::Klems(m) = &b.components[0].dist else {
        panic!("klems expected")
    };
    assert_eq!(m.incident.name, "Tiny");
    assert_eq!(m.incident.len(), 5);
    // 0.1/sr everywhere: hemispherical transmittance 0.1 pi
    let t = b.direct_hemi([0.0, 0.0, -1.0], daylight_bsdf::flags::ALL);
    assert!((t - 0.1 * std::f64::consts::PI).abs() < 1e-6, "{t}");
    // and a too-large basis is refused without reserving memory for it
    let huge = path.with_file_name("huge_custom_basis.xml");
    let e = Bsdf::load(&huge).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::TooFewValues { .. }), "{e}");
}
