//! Property tests of the BSDFs (issue 9; `property_*`): for random
//! directions on every shipped file, values are finite, non-negative and
//! at most the file's largest value; hemispherical totals are at most 1
//! where the data claim to be physical; and f(a, b) = f(b, a) where the
//! data are reciprocal.
//!
//! Reciprocal: every file with a single transmission component (Radiance
//! derives the other side by reciprocity, so its transmission is
//! reciprocal by construction), `simple_klems_through_trans` (both
//! transmission sides tabulated, and equal), and the reflections of
//! `blinds_20deg_t45_tensortree4`, `simple_tensor_refl` and
//! `simple_tensor_front_refl`. Not reciprocal in reflection: the measured
//! or simulated Klems data (`blinds30`, `sawtooth_klems_genBSDF`: Monte
//! Carlo noise of genBSDF, up to 30% and 70%) and the synthetic test
//! patterns (spots, lines, Radiance's `testBSDF_tensortree_t3`).

use std::f64::consts::PI;
use std::sync::OnceLock;

use crate::common::*;
use crate::physics::KNOWN_NON_PHYSICAL;
use crate::stability::value_bound;
use daylight_bsdf::{flags, Bsdf};
use proptest::prelude::*;

/// Files whose reflections are reciprocal (see the module doc).
const RECIPROCAL_REFLECTION: &[&str] = &[
    "blinds_20deg_t45_tensortree4",
    "simple_klems_spot_trans",
    "simple_klems_through_trans",
    "simple_tensor_d2_t3_trans",
    "simple_tensor_d2_trans",
    "simple_tensor_front_refl",
    "simple_tensor_refl",
    "simple_tensor_spot_t3_trans",
    "simple_tensor_spot_trans",
    "simple_tensor_trans",
];

/// Every shipped file, loaded once: (name, BSDF, largest value).
fn files() -> &'static [(String, Bsdf, f64)] {
    static FILES: OnceLock<Vec<(String, Bsdf, f64)>> = OnceLock::new();
    FILES.get_or_init(|| {
        all_xml()
            .into_iter()
            .map(|n| {
                let b = Bsdf::load(fixture(Bsdf, &format!("{n}.xml"))).unwrap();
                let m = value_bound(&b);
                (n, b, m)
            })
            .collect()
    })
}

/// A unit vector from a cosine in [-1, 1] and an azimuth.
fn unit(z: f64, phi: f64) -> [f64; 3] {
    let r = (1.0 - z * z).max(0.0).sqrt();
    [r * phi.cos(), r * phi.sin(), z]
}

fn direction() -> impl Strategy<Value = [f64; 3]> {
    (-1.0f64..1.0, 0.0f64..2.0 * PI).prop_map(|(z, p)| unit(z, p))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn property_bsdf_values_and_totals_are_bounded(
        file in 0usize..19,
        a in direction(),
        b in direction(),
    ) {
        let (name, bsdf, m) = &files()[file];
        let f = bsdf.eval(a, b);
        prop_assert!(f.is_finite() && f >= 0.0 && f <= m * (1.0 + 1e-6), "{}: f = {} (bound {})", name, f, m);
        let (r, t) = (
            bsdf.direct_hemi(a, flags::R | flags::SPECULAR | flags::DIFFUSE),
            bsdf.direct_hemi(a, flags::T | flags::SPECULAR | flags::DIFFUSE),
        );
        prop_assert!(r.is_finite() && r >= 0.0 && t.is_finite() && t >= 0.0);
        prop_assert!((bsdf.direct_hemi(a, flags::ALL) - (r + t)).abs() <= 1e-9 * (r + t).max(1.0));
        if !KNOWN_NON_PHYSICAL.contains(&name.as_str()) {
            prop_assert!(r + t <= 1.0 + 1e-3, "{}: R + T = {} at {:?}", name, r + t, a);
        } else {
            prop_assert!(r + t <= PI * m * (1.0 + 1e-6));
        }
        let pdf = bsdf.pdf(a, b);
        prop_assert!(pdf.is_finite() && pdf >= 0.0);
    }

    #[test]
    fn property_bsdf_reciprocity_where_the_data_allow(
        file in 0usize..19,
        a in direction(),
        b in direction(),
    ) {
        let (name, bsdf, _) = &files()[file];
        let (f, g) = (bsdf.eval(a, b), bsdf.eval(b, a));
        let transmission = (a[2] > 0.0) != (b[2] > 0.0);
        let single_t = bsdf
            .components
            .iter()
            .filter(|c| c.kind.scattering == daylight_bsdf::Scattering::Transmission)
            .count()
            <= 1;
        if (transmission && (single_t || name == "simple_klems_through_trans"))
            || (!transmission && RECIPROCAL_REFLECTION.contains(&name.as_str()))
        {
            prop_assert!((f - g).abs() <= 1e-6 * f.max(g), "{}: f(a, b) = {} but f(b, a) = {}", name, f, g);
        }
    }
}

#[test]
fn property_bsdf_non_reciprocal_files_are_listed() {
    // the files left out of the reciprocity property really are not
    // reciprocal: some pair of directions differs by more than 1%
    let mut not = Vec::new();
    for (name, bsdf, _) in files() {
        let mut worst = 0f64;
        for k in 0..400u64 {
            let a = unit(
                2.0 * hash01(11, 4 * k) - 1.0,
                2.0 * PI * hash01(11, 4 * k + 1),
            );
            let b = unit(
                2.0 * hash01(11, 4 * k + 2) - 1.0,
                2.0 * PI * hash01(11, 4 * k + 3),
            );
            if (a[2] > 0.0) == (b[2] > 0.0) {
                let (f, g) = (bsdf.eval(a, b), bsdf.eval(b, a));
                worst = worst.max((f - g).abs() / f.max(g).max(1e-9));
            }
        }
        if worst > 0.01 {
            not.push(name.as_str());
        }
    }
    let listed: Vec<&str> = files()
        .iter()
        .map(|f| f.0.as_str())
        .filter(|n| !RECIPROCAL_REFLECTION.contains(n))
        .collect();
    assert_eq!(
        not, listed,
        "update RECIPROCAL_REFLECTION and the module doc"
    );
}
