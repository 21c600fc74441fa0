//! Klems bases, patch lookup and sampling, and T against `rmtxop -ff`.

use crate::common::*;
use daylight_bsdf::{klems_transmission_matrix, KlemsBasis};

#[test]
fn transmission_matrix_matches_rmtxop_within_1e6() {
    for name in [
        "blinds30",
        "simple_klems_spot_trans",
        "simple_klems_through_trans",
        "sawtooth_klems_genBSDF",
    ] {
        let ours = klems_transmission_matrix(fixture(Bsdf, &format!("{name}.xml"))).unwrap();
        let (theirs, _) =
            daylight_matrix::io::read(fixture(Bsdf, &format!("{name}.T.mtx"))).unwrap();
        assert_eq!(
            (ours.rows(), ours.cols()),
            (theirs.rows(), theirs.cols()),
            "{name}"
        );
        let mut worst = 0.0f64;
        for (a, b) in ours.data().iter().zip(theirs.data()) {
            let (a, b) = (*a as f64, *b as f64);
            let rel = (a - b).abs() / b.abs().max(1e-30);
            if b == 0.0 {
                assert_eq!(a, 0.0, "{name}");
            } else {
                worst = worst.max(rel);
            }
        }
        assert!(worst <= 1e-6, "{name}: worst relative {worst}");
    }
}

#[test]
fn bases_have_the_documented_sizes_and_cover_the_hemisphere() {
    for (b, n) in [
        (KlemsBasis::full(), 145),
        (KlemsBasis::half(), 73),
        (KlemsBasis::quarter(), 41),
    ] {
        assert_eq!(b.len(), n);
        let total: f64 = (0..n).map(|i| b.projected_solid_angle(i)).sum();
        assert!((total - std::f64::consts::PI).abs() < 1e-12, "{}", b.name);
    }
    assert!(KlemsBasis::builtin("lbnl/klems full").is_some());
    assert!(KlemsBasis::builtin("LBNL/Klems Eighth").is_none());
}

#[test]
fn direction_and_patch_round_trip_including_edges() {
    let b = KlemsBasis::full();
    for i in 0..b.len() {
        for k in 0..25 {
            let u = [hash01(i as u64, k), hash01(i as u64 + 999, k)];
            let d = b.direction(i, u).unwrap();
            assert!((d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - 1.0).abs() < 1e-12);
            assert_eq!(b.patch(d), Some(i), "patch {i} u {u:?}");
        }
        assert_eq!(b.patch(b.center(i).unwrap()), Some(i));
    }
    // degenerate: below the horizon, grazing, NaN
    assert_eq!(b.patch([1.0, 0.0, 0.0]), None);
    assert_eq!(b.patch([0.0, 0.0, -1.0]), None);
    assert_eq!(b.patch([f64::NAN, 0.0, 1.0]), None);
    let g = daylight_bsdf::direction_from_degrees(89.9, 10.0);
    assert_eq!(b.patch(g).map(|p| p >= 133), Some(true));
}

#[test]
fn straight_through_file_gives_identity_t() {
    // simple_klems_through_trans is diagonal: straight through keeps its
    // index, so T is diagonal with values in (0, 1]
    let t = klems_transmission_matrix(fixture(Bsdf, "simple_klems_through_trans.xml")).unwrap();
    for r in 0..145 {
        for c in 0..145 {
            let v = t.element(r, c)[1] as f64;
            if r == c {
                assert!(v > 0.0 && v <= 1.0, "T[{r}][{c}] = {v}");
            } else {
                assert_eq!(v, 0.0, "T[{r}][{c}]");
            }
        }
    }
}
