//! Scene parsing against Radiance itself: the golden outputs of the real
//! `xform` (which runs genbox and genprism), the rfluxmtx test scene,
//! sawtooth.rad, and a corpus of malformed scenes that must each be
//! reported with file:line.

use daylight_scene::{check_files, parse_files, ParseOptions, Primitive};
use daylight_testkit::{fixture, Fixtures};
use std::path::{Path, PathBuf};

fn opts() -> ParseOptions {
    ParseOptions::default()
}

/// Compares two record lists: same types, names, modifiers, strings, and
/// reals within `tol` (Radiance prints %18.12g).
fn assert_same(ours: &[Primitive], golden: &[Primitive], tol: f64) {
    assert_eq!(ours.len(), golden.len(), "primitive counts differ");
    for (a, b) in ours.iter().zip(golden) {
        let ctx = format!("{} {} {} ({})", a.modifier, a.kind, a.name, a.location);
        assert_eq!(
            (&a.modifier, &a.kind, &a.name),
            (&b.modifier, &b.kind, &b.name),
            "{ctx}"
        );
        assert_eq!(a.strings, b.strings, "{ctx}");
        assert_eq!(a.reals.len(), b.reals.len(), "{ctx}");
        // xform prints these types with %12.6g, the rest with %18.12g.
        let tol = if matches!(a.kind.as_str(), "dielectric" | "interface" | "mist") {
            1e-6
        } else {
            tol
        };
        for (x, y) in a.reals.iter().zip(&b.reals) {
            assert!((x - y).abs() <= tol * (1.0 + y.abs()), "{ctx}: {x} vs {y}");
        }
    }
}

#[test]
fn xform_genbox_genprism_match_radiance() {
    // brightfunc is a pattern daylight does not simulate: allowed here.
    // The BSDF's XML is not part of the fixture (xform and oconv never
    // open it), so it is not looked up.
    let allow = ParseOptions {
        allow_unsupported: true,
        data_files: false,
        ..Default::default()
    };
    let ours = parse_files(&[fixture(Fixtures::Scene, "xform/main.rad")], &allow).unwrap();
    let golden = parse_files(&[fixture(Fixtures::Scene, "xform/golden.rad")], &allow).unwrap();
    assert!(ours.primitives.len() > 100);
    assert_same(&ours.primitives, &golden.primitives, 1e-9);
    // Nested include resolved relative to sub/, and recorded.
    assert!(ours.files.iter().any(|f| f.ends_with("sub/leaf.rad")));
    // Generated records point at the command line that made them.
    let gb = ours
        .primitives
        .iter()
        .find(|p| p.name == "gb.dhgc")
        .unwrap();
    assert!(gb.location.file.ends_with("main.rad"));
    assert_eq!(gb.location.line, 13);
}

#[test]
fn rfluxmtx_scene_parses_in_oconv_order() {
    let names = [
        "mirror.rad",
        "dummysky.rad",
        "basic.mat",
        "diorama_walls.rad",
        "closed_end.rad",
        "front_cap.rad",
        "glass_pane.rad",
        "antimatter_portal.rad",
    ];
    let files: Vec<PathBuf> = names
        .iter()
        .map(|n| fixture(Fixtures::Scene, &format!("rfluxmtx_scene/{n}")))
        .collect();
    let s = parse_files(&files, &opts()).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let count = |k: &str| s.primitives.iter().filter(|p| p.kind == k).count();
    // 10 diorama polygons, 6 genbox faces, cap, glazing, mirror = 19.
    assert_eq!(count("polygon"), 19);
    assert_eq!(count("ring"), 2);
    assert_eq!(count("cone"), 1);
    assert_eq!(count("source"), 2);
    // The genbox | xform pipeline: end_wall.1540 translated by -8.2 -.1 -.1.
    let e = s
        .primitives
        .iter()
        .find(|p| p.name == "end_wall.1540")
        .unwrap();
    assert_eq!(e.modifier, "wall_mat");
    let v: Vec<[f64; 3]> = e.vertices().collect();
    assert!((v[0][0] - -8.0).abs() < 1e-12 && (v[0][1] - -0.1).abs() < 1e-12);
    // Modifier chains: the mirror's material is the mirror, which names
    // pink_mirror_mat as its alternate.
    let mi = s
        .primitives
        .iter()
        .position(|p| p.name == "mirror")
        .unwrap();
    let m = s.material_of(mi).unwrap();
    assert_eq!(s.primitives[m].name, "wall_mirror");
    assert_eq!(s.primitives[m].strings, ["pink_mirror_mat"]);
    let alone = parse_files(
        &[fixture(Fixtures::Scene, "rfluxmtx_scene/closed_end.rad")],
        &opts(),
    );
    assert!(alone.is_err(), "closed_end alone needs basic.mat first");
}

#[test]
fn closed_end_matches_xform_expansion() {
    let ours = parse_files(
        &[
            fixture(Fixtures::Scene, "rfluxmtx_scene/basic.mat"),
            fixture(Fixtures::Scene, "rfluxmtx_scene/closed_end.rad"),
        ],
        &opts(),
    )
    .unwrap();
    let golden = parse_files(
        &[
            fixture(Fixtures::Scene, "rfluxmtx_scene/basic.mat"),
            fixture(Fixtures::Scene, "expanded/closed_end.rad"),
        ],
        &opts(),
    )
    .unwrap();
    assert_same(&ours.primitives, &golden.primitives, 1e-9);
}

#[test]
fn sawtooth_matches_xform_expansion() {
    let ours = parse_files(&[fixture(Fixtures::Scene, "bsdf/sawtooth.rad")], &opts()).unwrap();
    let golden = parse_files(
        &[fixture(Fixtures::Scene, "expanded/sawtooth.rad")],
        &opts(),
    )
    .unwrap();
    assert!(ours.primitives.len() > 50);
    assert_same(&ours.primitives, &golden.primitives, 1e-9);
}

#[test]
fn malformed_corpus_reports_file_and_line() {
    let dir = fixture(Fixtures::Scene, "malformed");
    let table = std::fs::read_to_string(dir.join("expected.txt")).unwrap();
    let mut n = 0;
    for line in table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let mut it = line.splitn(4, ' ');
        let (file, loc, sev, msg) = (
            it.next().unwrap(),
            it.next().unwrap(),
            it.next().unwrap(),
            it.next().unwrap(),
        );
        let c = check_files(&[dir.join(file)], &opts());
        let (where_, text) = if sev == "error" {
            let e = c
                .errors
                .first()
                .unwrap_or_else(|| panic!("{file}: no error"));
            (e.location.clone().expect("a location"), e.to_string())
        } else {
            assert!(c.errors.is_empty(), "{file}: {:?}", c.errors);
            let w = c
                .scene
                .warnings
                .first()
                .unwrap_or_else(|| panic!("{file}: no warning"));
            (w.location.clone(), w.to_string())
        };
        let (lf, ll) = loc.rsplit_once(':').unwrap();
        assert!(
            where_.file.ends_with(lf),
            "{file}: at {where_}, expected {loc}"
        );
        assert_eq!(where_.line, ll.parse::<usize>().unwrap(), "{file}: {text}");
        assert!(text.contains(msg), "{file}: {text:?} lacks {msg:?}");
        assert!(text.contains(&format!("{lf}:{ll}")), "{file}: {text}");
        n += 1;
    }
    assert_eq!(n, 20);
}

#[test]
fn unsupported_becomes_warning_when_allowed() {
    let dir = fixture(Fixtures::Scene, "malformed");
    let allow = ParseOptions {
        allow_unsupported: true,
        ..Default::default()
    };
    for f in ["unsupported_type.rad", "unsupported_command.rad"] {
        let s = parse_files(&[dir.join(f)], &allow).unwrap();
        assert_eq!(s.warnings.len(), 1, "{f}");
        assert!(s.warnings[0].to_string().contains("warning: unsupported"));
    }
}

#[test]
fn redefinition_binds_most_recent() {
    let text = "void plastic a\n0\n0\n5 1 0 0 0 0\n\na polygon p1\n0\n0\n9 0 0 0 1 0 0 0 1 0\n\
                void metal a\n0\n0\n5 0 1 0 0 0\n\na polygon p2\n0\n0\n9 0 0 0 1 0 0 0 1 0\n\
                void alias b a\n\nb polygon p3\n0\n0\n9 0 0 0 1 0 0 0 1 0\n";
    let s = daylight_scene::parse_str(text, Path::new("mem.rad"), &opts()).unwrap();
    let kind_of = |name: &str| {
        let i = s.primitives.iter().position(|p| p.name == name).unwrap();
        s.primitives[s.material_of(i).unwrap()].kind.clone()
    };
    assert_eq!(kind_of("p1"), "plastic");
    assert_eq!(kind_of("p2"), "metal");
    assert_eq!(kind_of("p3"), "metal");
}

#[test]
fn empty_scene_is_fine() {
    let s = daylight_scene::parse_str("# nothing\n", Path::new("e.rad"), &opts()).unwrap();
    assert!(s.primitives.is_empty());
}

#[test]
fn antimatter_may_name_void_first_but_not_an_undefined_modifier() {
    // Radiance skips "void" among antimatter's modifiers (no exit shading).
    let ok = "void plastic wall 0 0 5 .5 .5 .5 0 0\nvoid antimatter cut 2 void wall 0 0\n";
    assert!(daylight_scene::parse_str(ok, Path::new("mem.rad"), &opts()).is_ok());
    let bad = "void antimatter cut 2 void missing 0 0\n";
    let e = daylight_scene::parse_str(bad, Path::new("mem.rad"), &opts())
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing") && e.contains("mem.rad:1"), "{e}");
}
