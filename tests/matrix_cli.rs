//! `daylight matrix view --view ... --images DIR`: one image per Klems
//! patch, as rfluxmtx writes per-bin pictures, that add up to the matrix.

use std::path::Path;

use daylight::matrix::io;

use crate::harness::{daylight, stderr};

#[test]
fn a_view_matrix_writes_one_image_per_patch_that_sum_to_its_rows() {
    let dir = tempfile::tempdir().unwrap();
    let office = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/office");
    for f in [
        "office.rad",
        "materials.mat",
        "room.rad",
        "desks.rad",
        "exterior.rad",
        "window_blinds_bsdf.rad",
        "blinds30.xml",
        "occupant.vf",
    ] {
        std::fs::copy(office.join(f), dir.path().join(f)).unwrap();
    }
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
