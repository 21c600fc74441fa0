//! View rays against the real vwrays for every view type (golden file made
//! by fixtures/views/make_views.sh): same resolution, same invalid
//! fisheye pixels, origins and directions within 1e-6.

use daylight_scene::view::View;
use daylight_testkit::{fixture, Fixtures};
use std::path::Path;

#[test]
fn view_rays_match_vwrays() {
    let dir = fixture(Fixtures::Scene, "views");
    let text = std::fs::read_to_string(dir.join("golden.txt")).unwrap();
    let mut lines = text.lines().peekable();
    let mut views = 0;
    let mut rays = 0;
    let mut invalid = 0;
    while let Some(line) = lines.next() {
        let opts = line.strip_prefix("view ").expect("a view line");
        let words: Vec<String> = opts.split_whitespace().map(String::from).collect();
        let mut v = View::default();
        v.apply_args(&words, &dir).unwrap();
        let s = v.setup().unwrap();
        let res: Vec<usize> = lines
            .next()
            .unwrap()
            .strip_prefix("res ")
            .unwrap()
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        assert_eq!(s.resolution(17, 13, 1.0), (res[0], res[1]), "{opts}");
        let ours = s.pixel_rays(res[0], res[1]);
        for (k, r) in ours.iter().enumerate() {
            let g: Vec<f64> = lines
                .next()
                .unwrap()
                .split_whitespace()
                .map(|w| w.parse().unwrap())
                .collect();
            let ours: [f64; 6] = match r {
                None => {
                    invalid += 1;
                    [0.0; 6]
                }
                Some(r) => {
                    let l = if r.max_dist > 0.0 { r.max_dist } else { 1.0 };
                    [
                        r.origin[0],
                        r.origin[1],
                        r.origin[2],
                        r.dir[0] * l,
                        r.dir[1] * l,
                        r.dir[2] * l,
                    ]
                }
            };
            for c in 0..6 {
                assert!(
                    (ours[c] - g[c]).abs() <= 1e-6,
                    "{opts}: pixel {k} component {c}: {} vs {}",
                    ours[c],
                    g[c]
                );
            }
            rays += 1;
        }
        views += 1;
        if lines.peek().is_none() {
            break;
        }
    }
    assert_eq!(views, 11);
    assert!(rays > 1500);
    // The fisheye corners are outside their circles.
    assert!(invalid > 100, "{invalid}");
}

#[test]
fn bad_views_are_errors() {
    for opts in [
        "-vtv -vh 180",
        "-vtv -vd 0 0 0",
        "-vtv -vd 0 0 1 -vu 0 0 1",
        "-vth -vh 200",
        "-vta -vv 400",
        "-vtv -vo 2 -va 1",
        "-vtx",
        "-vp 1 2",
        "-vh abc",
    ] {
        let r = View::from_args(opts).and_then(|v| v.setup());
        assert!(r.is_err(), "{opts}");
    }
    // A view file without a view line.
    let mut v = View::default();
    assert!(v
        .apply_file_text("# nothing here\n", Path::new("x.vf"))
        .is_err());
}

#[test]
fn a_zero_view_direction_in_a_view_file_names_the_file_line_and_value() {
    // Issue 20, item 14: `-vd 0 0 0` named no file.
    let dir = tempfile::tempdir().unwrap();
    let vf = dir.path().join("eye.vf");
    std::fs::write(
        &vf,
        "# desk\nrvu -vtv -vp 1 1 1 -vd 0 0 0 -vu 0 0 1 -vh 60 -vv 45\n",
    )
    .unwrap();
    let e = View::from_file(&vf).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:2:", vf.display()))
            && e.contains("zero view direction (-vd 0 0 0)"),
        "{e}"
    );
    // Options given after the file may complete it: the view is checked
    // as a whole.
    let v = View::from_file_and_args(Some(&vf), Some("-vd 0 1 0")).unwrap();
    assert_eq!(v.vdir, [0.0, 1.0, 0.0]);
    let e = View::from_file_and_args(Some(&vf), Some("-vu 0 0 0 -vd 0 1 0"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("zero view up vector (-vu 0 0 0)"), "{e}");
    let e = View::from_args("-vd 0 0 0")
        .unwrap()
        .setup()
        .unwrap_err()
        .to_string();
    assert!(e.contains("(-vd 0 0 0)"), "{e}");
}
