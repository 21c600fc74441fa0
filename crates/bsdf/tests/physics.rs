//! Energy, near-specular peaks and tensor-to-Klems conversion.

use crate::common::*;
use daylight_bsdf::{direction_from_degrees, flags, Bsdf, KlemsBasis, Scattering};

/// Largest R + T over the Klems patch centres, both sides.
fn max_total(bsdf: &Bsdf) -> (f64, [f64; 3]) {
    let b = KlemsBasis::full();
    let mut worst = (0.0, [0.0; 3]);
    for i in 0..b.len() {
        let c = b.center(i).unwrap();
        for inc in [[-c[0], -c[1], c[2]], [-c[0], -c[1], -c[2]]] {
            let t = bsdf.direct_hemi(inc, flags::ALL);
            if t > worst.0 {
                worst = (t, inc);
            }
        }
    }
    worst
}

#[test]
fn reflectance_plus_transmittance_at_most_one_or_reported() {
    // files whose totals exceed 1 + 1e-3 somewhere: the synthetic test
    // trees are not physical (constant BSDFs up to grazing angles)
    let mut non_physical = Vec::new();
    for name in all_xml() {
        let bsdf = Bsdf::load(fixture(Bsdf, &format!("{name}.xml"))).unwrap();
        let (t, _) = max_total(&bsdf);
        if t > 1.0 + 1e-3 {
            non_physical.push(name);
        }
    }
    assert_eq!(
        non_physical, KNOWN_NON_PHYSICAL,
        "update the list and the report"
    );
}

// simple_klems_spot_trans: 1.002 for exterior incidence (synthetic spot);
// testBSDF_tensortree_t3: Radiance's own test tree, values up to 32/sr.
pub const KNOWN_NON_PHYSICAL: &[&str] = &["simple_klems_spot_trans", "testBSDF_tensortree_t3"];

#[test]
fn clear_transmission_peak_is_found_in_the_blinds_tree() {
    let bsdf = Bsdf::load(fixture(Bsdf, "blinds_20deg_t45_tensortree4.xml")).unwrap();
    let inc = [0.0, 0.0, 1.0];
    let peak = bsdf
        .peak(inc, Scattering::Transmission)
        .expect("a peak at normal incidence");
    assert_eq!(peak.dir, [0.0, 0.0, -1.0]);
    let total = bsdf.direct_hemi(inc, flags::T | flags::SPECULAR | flags::DIFFUSE);
    // the open gap between slats carries a large share of the transmittance
    assert!(
        peak.weight > 0.2 * total && peak.weight < total,
        "{} of {total}",
        peak.weight
    );
    // a diffuse tree has no peak
    let flat = Bsdf::load(fixture(Bsdf, "simple_tensor_trans.xml")).unwrap();
    assert!(flat.peak(inc, Scattering::Transmission).is_none());
    assert!(flat
        .peak(direction_from_degrees(40.0, 20.0), Scattering::Transmission)
        .is_none());
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn tensor_to_klems_agrees_with_bsdf2klems() {
    let bsdf = Bsdf::load(fixture(Bsdf, "blinds_20deg_t45_tensortree4.xml")).unwrap();
    // 4 x 4 incident points (transmission_matrix uses 8 x 8; 4 keeps the
    // debug-build test short)
    let t = bsdf.to_klems(&KlemsBasis::full(), 4).transmission_matrix();
    let (theirs, _) = daylight_matrix::io::read(fixture(
        Bsdf,
        "blinds_20deg_t45_tensortree4.bsdf2klems.T.mtx",
    ))
    .unwrap();
    assert_eq!((t.rows(), t.cols()), (145, 145));
    // bsdf2klems samples at random: compare column sums (hemispherical
    // transmittance per incident patch)
    // (both are sampled estimates of patch means with a narrow peak inside:
    // each column within 30%, all of them within 3%)
    let b = KlemsBasis::full();
    let (mut all_ours, mut all_ref) = (0.0, 0.0);
    for c in 0..145 {
        let ours: f64 = (0..145).map(|r| t.element(r, c)[1] as f64).sum();
        let ref_: f64 = (0..145).map(|r| theirs.element(r, c)[1] as f64).sum();
        all_ours += ours;
        all_ref += ref_;
        assert!(
            (ours - ref_).abs() < 0.3 * ref_ + 1e-3,
            "incident patch {c} (ring from {:?}): ours {ours} bsdf2klems {ref_}",
            b.ring_of(c).map(|r| r.theta_lo)
        );
    }
    assert!(
        (all_ours / all_ref - 1.0).abs() < 0.03,
        "{all_ours} vs {all_ref}"
    );
}
