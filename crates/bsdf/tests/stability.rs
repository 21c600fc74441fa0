//! Numerical stability suite of the BSDFs (issue 9; every test named
//! `stability_*`): grazing incidence (theta 89.9 degrees) on every shipped
//! file, a synthesized near-specular tensor tree with a peak of 1.5e4/sr
//! whose totals are known in closed form, and NaN or overflowing values
//! reported with their file and place.

use std::f64::consts::PI;

use crate::common::*;
use daylight_bsdf::tree::{square_to_disk, Node};
use daylight_bsdf::{
    direction_from_degrees, flags, Bsdf, Distribution, ErrorKind, KlemsBasis, Scattering,
};

/// Largest value a file can give: the largest Lambertian part plus the
/// largest tabulated (non-diffuse) value, over all components.
pub fn value_bound(b: &Bsdf) -> f64 {
    fn tree_max(n: &Node) -> f32 {
        match n {
            Node::Branch(c) => c.iter().map(tree_max).fold(0.0, f32::max),
            Node::Grid { values, .. } => values.iter().copied().fold(0.0, f32::max),
        }
    }
    let lamb = b
        .components
        .iter()
        .map(|c| c.lambertian)
        .fold(0.0, f64::max);
    let table = b
        .components
        .iter()
        .map(|c| match &c.dist {
            Distribution::Tree(t) => tree_max(&t.root) as f64,
            Distribution::Klems(m) => m.values.iter().copied().fold(0.0, f32::max) as f64,
        })
        .fold(0.0, f64::max);
    lamb + table
}

fn finite_non_negative(v: f64) -> bool {
    v.is_finite() && v >= 0.0
}

/// Directions at theta 89.9 degrees on both sides, several azimuths.
fn grazing() -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for phi in [0.0, 30.0, 45.0, 90.0, 137.0, 180.0, 270.0, 333.0] {
        v.push(direction_from_degrees(89.9, phi));
        v.push(direction_from_degrees(180.0 - 89.9, phi));
    }
    v
}

#[test]
fn stability_grazing_incidence_on_every_shipped_bsdf() {
    let names = all_xml();
    assert_eq!(names.len(), 19, "every shipped file is covered");
    let mut outs = grazing();
    for k in 0..64 {
        let z = 2.0 * hash01(7, 2 * k) - 1.0;
        let phi = 2.0 * PI * hash01(7, 2 * k + 1);
        let r = (1.0 - z * z).sqrt();
        outs.push([r * phi.cos(), r * phi.sin(), z]);
    }
    for name in &names {
        let bsdf = Bsdf::load(fixture(Bsdf, &format!("{name}.xml"))).unwrap();
        let m = value_bound(&bsdf);
        assert!(m.is_finite() && m > 0.0, "{name}: bound {m}");
        for inc in grazing() {
            for out in &outs {
                let f = bsdf.eval(inc, *out);
                assert!(
                    finite_non_negative(f) && f <= m * (1.0 + 1e-6),
                    "{name}: f({inc:?}, {out:?}) = {f} (bound {m})"
                );
            }
            for fl in [
                flags::R | flags::SPECULAR | flags::DIFFUSE,
                flags::T | flags::SPECULAR | flags::DIFFUSE,
                flags::ALL,
            ] {
                let h = bsdf.direct_hemi(inc, fl);
                // the totals of the physical files stay at most 1 at grazing
                let limit = if crate::physics::KNOWN_NON_PHYSICAL.contains(&name.as_str()) {
                    PI * m * (1.0 + 1e-6)
                } else {
                    1.0 + 1e-3
                };
                assert!(
                    finite_non_negative(h) && h <= limit,
                    "{name}: hemi({inc:?}, {fl}) = {h}"
                );
            }
            let s = bsdf.sampler(inc);
            assert!(
                finite_non_negative(s.total()),
                "{name}: sampler total {}",
                s.total()
            );
            for k in 0..32 {
                let u = [hash01(k, 1), hash01(k, 2), hash01(k, 3)];
                if let Some(x) = s.sample(u) {
                    let len = x.dir.iter().map(|c| c * c).sum::<f64>().sqrt();
                    assert!((len - 1.0).abs() < 1e-9, "{name}: sample {:?}", x.dir);
                    assert!(
                        finite_non_negative(x.value),
                        "{name}: sample value {}",
                        x.value
                    );
                    assert!(
                        x.pdf.is_finite() && x.pdf > 0.0,
                        "{name}: sample pdf {}",
                        x.pdf
                    );
                    assert!(finite_non_negative(s.pdf(x.dir)), "{name}: pdf");
                }
            }
            for out in &outs {
                assert!(finite_non_negative(s.pdf(*out)), "{name}: pdf({out:?})");
            }
        }
        // Klems conversion (bsdf2klems) and the three-phase T matrix: the
        // grazing ring (75..90 degrees) included
        let klems = bsdf.to_klems(&KlemsBasis::quarter(), 1);
        let t = klems.transmission_matrix();
        assert!(
            t.data().iter().all(|v| v.is_finite() && *v >= 0.0),
            "{name}: Klems T"
        );
        for inc in grazing() {
            let h = klems.direct_hemi(inc, flags::ALL);
            assert!(
                finite_non_negative(h) && h <= PI * m * (1.0 + 1e-6),
                "{name}: Klems hemi {h}"
            );
        }
    }
}

/// Levels of the synthesized tree: the peak cell is 2^-8 wide.
const DEPTH: u32 = 8;
/// The peak (1/sr) and the background around it.
const PEAK: f32 = 1.5e4;
const BACKGROUND: f32 = 0.02;
/// The incident point in square coordinates (away from every cell edge).
const P: [f64; 2] = [0.3141, 0.6181];

/// A TensorTree4 "Transmission Front" (Radiance: light from the back)
/// whose cells are refined only around (P, P), the straight-through
/// direction of the incident point P, down to a cell of width 2^-DEPTH
/// holding PEAK; every other cell holds BACKGROUND.
fn peaked_tree(depth: u32, corner: [f64; 4], size: f64, out: &mut String) {
    let inside = (0..4).all(|i| {
        let p = P[i % 2];
        p >= corner[i] && p < corner[i] + size
    });
    if !inside {
        out.push_str(&format!("{{ {BACKGROUND} }}"));
    } else if depth == DEPTH {
        out.push_str(&format!("{{ {PEAK} }}"));
    } else {
        out.push('{');
        let h = size / 2.0;
        for n in 0..16 {
            let mut c = corner;
            for (i, ci) in c.iter_mut().enumerate() {
                if n & (1 << i) != 0 {
                    *ci += h;
                }
            }
            peaked_tree(depth + 1, c, h, out);
        }
        out.push('}');
    }
}

fn peaked_xml() -> String {
    let mut tree = String::new();
    peaked_tree(0, [0.0; 4], 1.0, &mut tree);
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<WindowElement xmlns="http://windows.lbl.gov">
<WindowElementType>System</WindowElementType>
<Optical><Layer>
<Material><Name>peak</Name></Material>
<DataDefinition><IncidentDataStructure>TensorTree4</IncidentDataStructure></DataDefinition>
<WavelengthData>
<LayerNumber>System</LayerNumber>
<Wavelength unit="Integral">Visible</Wavelength>
<WavelengthDataBlock>
<WavelengthDataDirection>Transmission Front</WavelengthDataDirection>
<AngleBasis>LBNL/Shirley-Chiu</AngleBasis>
<ScatteringDataType>BTDF</ScatteringDataType>
<ScatteringData>
{tree}
</ScatteringData>
</WavelengthDataBlock>
</WavelengthData>
</Layer></Optical>
</WindowElement>
"#
    )
}

#[test]
fn stability_near_specular_tree_keeps_its_peak_and_total() {
    let bsdf = Bsdf::from_bytes("peak.xml", peaked_xml().as_bytes()).unwrap();
    // incident from the back (exterior) side, (-in.x, -in.y) at P's disk point
    let d = square_to_disk(P[0], P[1]);
    let inc = [-d[0], -d[1], -(1.0 - d[0] * d[0] - d[1] * d[1]).sqrt()];
    let through = [-inc[0], -inc[1], -inc[2]];
    // the Shirley-Chiu map preserves area: a cell of width s subtends a
    // projected solid angle pi s^2
    let s2 = (0.5f64).powi(2 * DEPTH as i32);
    let (v, b) = (PEAK as f64, BACKGROUND as f64);
    let total = PI * (v * s2 + b * (1.0 - s2));
    assert!(
        v * s2 * PI > 0.5 && total < 1.0,
        "a physical, peaked test case"
    );
    let hemi = bsdf.direct_hemi(inc, flags::T | flags::SPECULAR | flags::DIFFUSE);
    assert!(
        (hemi - total).abs() <= 1e-3 * total,
        "total {hemi} vs {total}"
    );
    assert!(bsdf.direct_hemi(inc, flags::R | flags::SPECULAR | flags::DIFFUSE) == 0.0);
    // the background went into the Lambertian part, the peak stays
    assert!(
        (PI * bsdf.lambertian(Scattering::Transmission, daylight_bsdf::Side::Exterior) - PI * b)
            .abs()
            < 1e-6
    );
    assert!((bsdf.eval(inc, through) - v).abs() <= 1e-6 * v);
    let peak = bsdf
        .peak(inc, Scattering::Transmission)
        .expect("the peak is found");
    assert_eq!(peak.dir, through);
    let want = PI * (v - b) * s2;
    assert!(
        (peak.weight - want).abs() <= 1e-3 * want,
        "peak {} vs {want}",
        peak.weight
    );
    assert!((peak.cell - 0.5f64.powi(DEPTH as i32)).abs() < 1e-12);
    // reciprocity: light from the room straight back out sees the same peak
    assert!((bsdf.eval(through, inc) - v).abs() <= 1e-6 * v);
    // sampling: the total, and samples that land in the peak carry its value
    let sampler = bsdf.sampler(inc);
    assert!((sampler.total() - total).abs() <= 1e-3 * total);
    let (mut in_peak, n) = (0, 2000);
    for k in 0..n {
        let x = sampler
            .sample([hash01(3, 3 * k), hash01(3, 3 * k + 1), hash01(3, 3 * k + 2)])
            .expect("a sample");
        assert!(x.value.is_finite() && x.pdf.is_finite() && x.pdf > 0.0);
        if x.value > 1e3 {
            in_peak += 1;
        }
    }
    // the share of samples in the peak is its share of the total
    let share = in_peak as f64 / n as f64;
    let expect = v * s2 * PI / total;
    assert!(
        (share - expect).abs() < 0.05,
        "{share} of samples in the peak, expected {expect}"
    );
    // off the peak's incident cell the tree is the background only
    let other = direction_from_degrees(160.0, 10.0);
    let h = bsdf.direct_hemi(other, flags::T | flags::SPECULAR | flags::DIFFUSE);
    assert!((h - PI * b).abs() <= 1e-3 * PI * b, "{h}");
    assert!(bsdf.peak(other, Scattering::Transmission).is_none());
}

/// `file` with its first `ScatteringData` value replaced by `bad`.
fn with_bad_value(file: &str, bad: &str) -> (String, u64) {
    let text = std::fs::read_to_string(fixture(Bsdf, file)).unwrap();
    let start = text.find("<ScatteringData>").unwrap() + "<ScatteringData>".len();
    let rest = &text[start..];
    let skip = rest.find(|c: char| c.is_ascii_digit()).unwrap();
    let at = start + skip;
    let len = text[at..]
        .find(|c: char| c.is_ascii_whitespace() || c == ',' || c == '}')
        .unwrap();
    let mut s = text.clone();
    s.replace_range(at..at + len, bad);
    (s, at as u64)
}

#[test]
fn stability_non_finite_bsdf_values_are_reported_where_they_are() {
    for file in [
        "blinds30.xml",
        "simple_tensor_trans.xml",
        "testBSDF_tensortree_t3.xml",
    ] {
        // 1e39 is finite text but infinite as the f32 the data are kept in
        for bad in ["nan", "NaN", "inf", "-inf", "1e39", "3.5e38"] {
            let (text, at) = with_bad_value(file, bad);
            let e = Bsdf::from_bytes(file, text.as_bytes()).expect_err(bad);
            assert!(
                matches!(e.kind, ErrorKind::BadNumber(_)),
                "{file} {bad}: {e}"
            );
            assert_eq!(e.offset, at, "{file} {bad}: {e}");
            assert_eq!(e.file.to_str(), Some(file));
            // file and line first, as compilers print them
            let line = 1 + text[..at as usize].matches('\n').count();
            assert_eq!(e.line, line);
            let msg = e.to_string();
            assert!(
                msg.starts_with(&format!("{file}:{line}:")) && msg.contains(bad),
                "{msg}"
            );
        }
        // large but representable values are kept
        let (text, _) = with_bad_value(file, "3e38");
        assert!(Bsdf::from_bytes(file, text.as_bytes()).is_ok());
    }
}
