//! `daylight matrix view --view ... --images DIR`: one image per Klems
//! patch, as rfluxmtx writes per-bin pictures, that add up to the matrix.

use daylight::matrix::io;
use daylight_testkit::{copy_office, Weather};

use crate::harness::{daylight, stderr};

#[test]
fn a_view_matrix_writes_one_image_per_patch_that_sum_to_its_rows() {
    let dir = tempfile::tempdir().unwrap();
    copy_office(dir.path(), Weather::None);
    let out = daylight(
        dir.path(),
        &[
            "matrix",
            "view",
            "--view",
            "occupant.vf",
            "--res",
            "16x12",
            "--ad",
            "8",
            "--ab",
            "1",
            "--images",
            "bins",
            "-o",
            "v.mtx",
            "office.rad",
            "window_blinds_bsdf.rad",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let (v, _) = io::read(dir.path().join("v.mtx")).unwrap();
    assert_eq!((v.rows(), v.cols()), (16 * 12, 145));
    let mut total = vec![0f64; v.rows()];
    for c in 0..145 {
        let img = image::open(dir.path().join(format!("bins/view_{c:03}.hdr")))
            .unwrap()
            .to_rgb32f();
        assert_eq!(img.dimensions(), (16, 12));
        for (p, px) in img.pixels().enumerate() {
            total[p] += px.0[1] as f64;
        }
    }
    // RGBE keeps about 1% per pixel; the row sums agree to that.
    let mut seen = 0;
    for (p, t) in total.iter().enumerate() {
        let want: f64 = (0..145).map(|c| v.element(p, c)[1] as f64).sum();
        assert!(
            (t - want).abs() <= 0.02 * want + 1e-6,
            "pixel {p}: {t} vs {want}"
        );
        seen += (want > 0.0) as usize;
    }
    assert!(seen > 0, "some pixels see the window");
}

/// `daylight glare --annual V T D SKY` equals the two-operand form on the
/// view coefficients V.T.D formed apart (here by `daylight timestep` with
/// an identity "sky", which leaves V.T.D itself).
#[test]
fn annual_glare_takes_the_three_phase_operands() {
    let dir = tempfile::tempdir().unwrap();
    copy_office(dir.path(), Weather::Test);
    let scene = ["office.rad", "window_blinds_bsdf.rad"];
    let run = |args: &[&str]| {
        let out = daylight(dir.path(), args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    };
    run(&[
        &[
            "matrix",
            "view",
            "--view",
            "occupant.vf",
            "--res",
            "24x24",
            "--ad",
            "8",
            "--ab",
            "2",
            "-o",
            "v.mtx",
        ][..],
        &scene[..],
    ]
    .concat());
    run(&[
        &["matrix", "daylight", "-c", "64", "--ab", "1", "-o", "d.mtx"][..],
        &scene[..],
    ]
    .concat());
    run(&["sky", "test.wea", "-o", "f", "--output", "sky.smx"]);
    let eye = daylight::matrix::Matrix::from_fn(146, 146, |r, c| [(r == c) as u8 as f32; 3]);
    io::write(
        dir.path().join("eye.mtx"),
        &eye,
        &daylight::matrix::Header::with_command("identity"),
        daylight::matrix::Format::Float,
    )
    .unwrap();
    run(&[
        "timestep",
        "v.mtx",
        "blinds30.xml",
        "d.mtx",
        "eye.mtx",
        "-o",
        "vtd.mtx",
        "--format",
        "float",
    ]);
    let common = [
        "--vf",
        "occupant.vf",
        "--res",
        "24",
        "24",
        "--backend",
        "cpu",
    ];
    run(&[
        &[
            "glare",
            "--annual",
            "v.mtx",
            "blinds30.xml",
            "d.mtx",
            "sky.smx",
            "-o",
            "g4",
        ][..],
        &common[..],
    ]
    .concat());
    run(&[
        &["glare", "--annual", "vtd.mtx", "sky.smx", "-o", "g2"][..],
        &common[..],
    ]
    .concat());
    let a = std::fs::read_to_string(dir.path().join("g4/glare.csv")).unwrap();
    let b = std::fs::read_to_string(dir.path().join("g2/glare.csv")).unwrap();
    assert!(a.lines().count() > 10, "{a}");
    // hour, dgp, ev, av_lum, sources. The pictures differ by f32 rounding
    // only (the two associate the product differently), so Ev and the mean
    // luminance agree closely; DGP may move by a pixel flipping across the
    // source threshold, a few thousandths at most.
    let rows = |s: &str| -> Vec<Vec<f64>> {
        s.lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|x| x.trim().parse::<f64>().unwrap())
                    .collect()
            })
            .collect()
    };
    let (x, y) = (rows(&a), rows(&b));
    assert_eq!(x.len(), y.len());
    for (p, q) in x.iter().zip(&y) {
        assert_eq!(p[0], q[0]);
        assert!(
            (p[1] - q[1]).abs() <= 0.005,
            "hour {}: DGP {} vs {}",
            p[0],
            p[1],
            q[1]
        );
        for k in [2, 3] {
            assert!(
                (p[k] - q[k]).abs() <= 1e-3 * p[k].abs().max(q[k].abs()) + 0.01,
                "{p:?} vs {q:?}"
            );
        }
    }
}
