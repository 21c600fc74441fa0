//! Importance sampling: a chi-square test of sampled directions against the
//! distribution of eval * |cos| integrated on a fine grid, and the pdf's
//! consistency (it integrates to one, sample() reports what pdf() says).

use crate::common::*;
use daylight_bsdf::tree::square_to_disk;
use daylight_bsdf::{direction_from_degrees, Bsdf, KlemsBasis};

/// Bin of an outgoing direction: Klems full patch, offset by 145 below.
fn bin(b: &KlemsBasis, d: [f64; 3]) -> Option<usize> {
    let p = b.patch([d[0], d[1], d[2].abs()])?;
    Some(if d[2] >= 0.0 { p } else { p + 145 })
}

/// Expected bin probabilities from eval: midpoint rule on the Shirley-Chiu
/// square of each hemisphere (uniform in projected solid angle).
fn expected(bsdf: &Bsdf, inc: [f64; 3], n: usize) -> Vec<f64> {
    let b = KlemsBasis::full();
    let mut e = vec![0.0; 290];
    for side in [1.0, -1.0] {
        for i in 0..n {
            for j in 0..n {
                let d = square_to_disk((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                let z = (1.0 - d[0] * d[0] - d[1] * d[1]).max(1e-12).sqrt() * side;
                let out = [d[0], d[1], z];
                if let Some(k) = bin(&b, out) {
                    e[k] += bsdf.eval(inc, out);
                }
            }
        }
    }
    let total: f64 = e.iter().sum();
    e.iter().map(|v| v / total).collect()
}

fn chi_square(name: &str, theta: f64, phi: f64) {
    let bsdf = Bsdf::load(fixture(Bsdf, &format!("{name}.xml"))).unwrap();
    let inc = direction_from_degrees(theta, phi);
    let b = KlemsBasis::full();
    let n = 40_000;
    let mut counts = vec![0.0; 290];
    let sampler = bsdf.sampler(inc);
    for k in 0..n {
        let u = [hash01(1, k), hash01(2, k), hash01(3, k)];
        let s = sampler.sample(u).expect("a sample");
        assert!(s.pdf > 0.0 && s.pdf.is_finite(), "{name}: pdf {}", s.pdf);
        let p = if k % 1000 == 0 {
            bsdf.pdf(inc, s.dir)
        } else {
            sampler.pdf(s.dir)
        };
        assert!(
            (p - s.pdf).abs() <= 1e-9 * p.max(1.0),
            "{name}: {p} vs {}",
            s.pdf
        );
        assert!((s.value - bsdf.eval(inc, s.dir)).abs() < 1e-12);
        if let Some(k) = bin(&b, s.dir) {
            counts[k] += 1.0;
        }
    }
    let e = expected(&bsdf, inc, 600);
    // merge bins with few expected samples so the statistic is valid
    let (mut chi2, mut dof, mut acc_e, mut acc_o) = (0.0, 0usize, 0.0, 0.0);
    for k in 0..290 {
        acc_e += e[k] * n as f64;
        acc_o += counts[k];
        if acc_e >= 20.0 {
            chi2 += (acc_o - acc_e) * (acc_o - acc_e) / acc_e;
            dof += 1;
            acc_e = 0.0;
            acc_o = 0.0;
        }
    }
    let limit = dof as f64 + 6.0 * (2.0 * dof as f64).sqrt() + 10.0;
    assert!(dof >= 3, "{name}: only {dof} bins");
    assert!(
        chi2 < limit,
        "{name} ({theta},{phi}): chi2 {chi2} with {dof} bins, limit {limit}"
    );
}

#[test]
fn tensor_tree_sampling_passes_chi_square() {
    chi_square("blinds_20deg_t45_tensortree4", 0.0, 0.0);
    chi_square("blinds_20deg_t45_tensortree4", 40.0, 100.0);
    // back incidence: the tree only has front transmission (reciprocity)
    chi_square("blinds_20deg_t45_tensortree4", 130.0, 30.0);
    chi_square("simple_tensor_d3_refl", 25.0, 60.0);
    chi_square("testBSDF_tensortree_t3", 35.0, 200.0);
    chi_square("simple_tensor_d2_t3_refl", 50.0, 10.0);
}

#[test]
fn klems_sampling_passes_chi_square() {
    chi_square("blinds30", 0.0, 0.0);
    chi_square("blinds30", 47.0, 300.0);
    chi_square("blinds30", 160.0, 20.0);
    chi_square("sawtooth_klems_genBSDF", 30.0, 15.0);
}

#[test]
fn pdf_integrates_to_one() {
    for (name, t, p) in [
        ("blinds_20deg_t45_tensortree4", 20.0, 45.0),
        ("blinds30", 30.0, 10.0),
        ("simple_tensor_d2_trans", 10.0, 80.0),
    ] {
        let bsdf = Bsdf::load(fixture(Bsdf, &format!("{name}.xml"))).unwrap();
        let inc = direction_from_degrees(t, p);
        let sampler = bsdf.sampler(inc);
        let n = 1024;
        let mut sum = 0.0;
        for side in [1.0, -1.0] {
            for i in 0..n {
                for j in 0..n {
                    let d =
                        square_to_disk((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                    let z = (1.0 - d[0] * d[0] - d[1] * d[1]).max(1e-12).sqrt();
                    // projected solid angle element pi/n^2, dω = dproj/|cos|
                    sum += sampler.pdf([d[0], d[1], z * side]) / z;
                }
            }
        }
        let integral = sum * std::f64::consts::PI / (n * n) as f64;
        assert!((integral - 1.0).abs() < 0.02, "{name}: {integral}");
    }
}

#[test]
fn sampling_degenerate_inputs() {
    let bsdf = Bsdf::load(fixture(Bsdf, "simple_tensor_trans.xml")).unwrap();
    // only back-side transmission data: a front-incident sample transmits
    let s = bsdf.sample([0.0, 0.0, 1.0], [0.5, 0.5, 0.5]).unwrap();
    assert!(s.dir[2] < 0.0);
    // u at the top of the range, grazing incidence
    let s = bsdf.sample(
        direction_from_degrees(89.9, 0.0),
        [0.999999, 0.999999, 0.999999],
    );
    assert!(s.is_none_or(|s| s.dir.iter().all(|v| v.is_finite())));
    assert_eq!(bsdf.eval([f64::NAN, 0.0, 1.0], [0.0, 0.0, -1.0]), 0.0);
}
