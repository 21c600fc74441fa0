//! Helmholtz reciprocity of a BSDF, as Radiance's `checkBSDF` reports it:
//! for pairs of directions, the relative difference between f(a -> b) and
//! f(b -> a), with its minimum, mean and maximum per component (front
//! reflection, back reflection, transmission).
//!
//! Physical data are reciprocal (within measurement and fitting noise).
//! genBSDF's ray-traced blinds and fabrics often are not: their forward and
//! backward transmissions come from separate Monte Carlo runs, and a run
//! that evaluates a window forward (light from outside toward the room,
//! as the three-phase T matrix and this project do) can then differ by a
//! large factor from one that traces backward (rtrace, rcontrib). The
//! numbers here let `daylight bsdf info` and the run say so.
//!
//! Directions are the Klems full-basis patch centres of each hemisphere
//! (145 x 145 pairs per component), so the answer is deterministic; for
//! a Klems file these are exactly its data. As in `checkBSDF`, a pair
//! counts only where both values exceed 1e-4 per steradian, and a
//! component the file fills by reciprocity (one transmission given) has
//! no error by construction.

use std::fmt;

use crate::{Bsdf, KlemsBasis};

/// Values at or below this (1/sr) are left out, as `checkBSDF` leaves them
/// out: relative differences of near-zeros are noise.
const FLOOR: f64 = 1e-4;

/// The reciprocity error of one component: relative differences
/// |f(a->b) - f(b->a)| / max(f(a->b), f(b->a)) over the pairs compared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reciprocity {
    /// "front reflection", "back reflection" or "transmission".
    pub component: &'static str,
    /// The number of pairs compared (both values above 1e-4 1/sr); 0 when
    /// the component has no data.
    pub pairs: usize,
    /// The smallest relative difference (0 when no pair was compared).
    pub min: f64,
    /// The mean relative difference.
    pub mean: f64,
    /// The largest relative difference.
    pub max: f64,
}

impl Reciprocity {
    /// Whether the component is far from reciprocal: a mean relative
    /// difference above 5% (genBSDF's noise on a well-sampled file stays
    /// below that; the blinds that motivated the check were at 14%).
    pub fn is_far(&self) -> bool {
        self.mean > 0.05
    }
}

impl fmt::Display for Reciprocity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: min {:.1}%  mean {:.1}%  max {:.1}% over {} direction pairs",
            self.component,
            100.0 * self.min,
            100.0 * self.mean,
            100.0 * self.max,
            self.pairs
        )
    }
}

/// The reciprocity errors of `b`: front (+Z, room) reflection, back
/// reflection, transmission, in that order.
pub fn reciprocity(b: &Bsdf) -> [Reciprocity; 3] {
    let basis = KlemsBasis::full();
    let centres: Vec<[f64; 3]> = (0..basis.len()).filter_map(|i| basis.center(i)).collect();
    // A direction pointing away from the surface into the hemisphere of
    // `sign` (+1 front, -1 back).
    let on = |c: [f64; 3], sign: f64| [c[0], c[1], c[2].abs() * sign];
    let check = |component, from: f64, to: f64| {
        let mut r = Reciprocity {
            component,
            pairs: 0,
            min: f64::INFINITY,
            mean: 0.0,
            max: 0.0,
        };
        let mut sum = 0.0;
        for &a in &centres {
            for &c in &centres {
                let (inc, out) = (on(a, from), on(c, to));
                let forward = b.eval(inc, out);
                let backward = b.eval(out, inc);
                if forward <= FLOOR || backward <= FLOOR {
                    continue;
                }
                let d = (forward - backward).abs() / forward.max(backward);
                r.pairs += 1;
                sum += d;
                r.min = r.min.min(d);
                r.max = r.max.max(d);
            }
        }
        if r.pairs == 0 {
            r.min = 0.0;
        } else {
            r.mean = sum / r.pairs as f64;
        }
        r
    };
    [
        check("front reflection", 1.0, 1.0),
        check("back reflection", -1.0, -1.0),
        check("transmission", -1.0, 1.0),
    ]
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn fixture(name: &str) -> Bsdf {
        Bsdf::load(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/fixtures")
                .join(name),
        )
        .unwrap()
    }

    #[test]
    fn a_file_with_both_transmissions_the_same_is_reciprocal() {
        // simple_klems_through_trans.xml gives Tf and Tb as transposes of
        // each other; checkBSDF reports 0.0 0.0 0.0 for its transmission.
        let r = reciprocity(&fixture("simple_klems_through_trans.xml"));
        assert!(r[2].pairs > 0);
        assert!(r[2].max < 1e-6, "{}", r[2]);
        assert!(!r[2].is_far());
    }

    #[test]
    fn transmission_scaled_one_way_has_the_error_of_the_scale() {
        // Halving one of two reciprocal transmissions makes every pair
        // differ by exactly 1/2 relative: min = mean = max = 0.5.
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/simple_klems_through_trans.xml");
        let text = std::fs::read_to_string(path).unwrap();
        let half = daylight_testkit::scale_scattering(&text, "Transmission Back", 0.5);
        let b = Bsdf::from_bytes("half.xml", half.as_bytes()).unwrap();
        let t = reciprocity(&b)[2];
        assert!(t.pairs > 0);
        for v in [t.min, t.mean, t.max] {
            assert!((v - 0.5).abs() < 1e-6, "{t}");
        }
        assert!(t.is_far());
    }

    #[test]
    fn a_transmission_filled_by_reciprocity_has_no_error() {
        // blinds30.xml gives one transmission: checkBSDF prints 0 0 0.
        // Our evaluation fills the other direction by swapping the
        // vectors, so every pair compares a value with itself.
        let r = reciprocity(&fixture("blinds30.xml"));
        assert!(r[2].pairs > 0);
        assert_eq!((r[2].min, r[2].mean, r[2].max), (0.0, 0.0, 0.0));
    }

    #[test]
    fn reflection_errors_agree_with_check_bsdf() {
        // checkBSDF (Radiance 6.0a, pyradiance 1.3.1) on the fixtures,
        // "Interior Refl" min / avg / max %: blinds30 0.0 / 8.3 / 82.8,
        // sawtooth_klems_genBSDF 0.0 / 5.6 / 99.4, simple_tensor_d3_refl
        // 0.0 / 45.6 / 93.8. For Klems data both compare the patch
        // centres, so they agree to the printed digit; for a tensor tree
        // checkBSDF samples the hemisphere at random, so only to a few
        // points.
        for (name, mean, max, tol) in [
            ("blinds30.xml", 0.083, 0.828, 0.0005),
            ("sawtooth_klems_genBSDF.xml", 0.056, 0.994, 0.0005),
            ("simple_tensor_d3_refl.xml", 0.456, 0.938, 0.03),
        ] {
            let r = reciprocity(&fixture(name))[0];
            assert!((r.mean - mean).abs() < tol, "{name}: {r}");
            assert!((r.max - max).abs() < tol, "{name}: {r}");
            assert!(r.min < 0.0005, "{name}: {r}");
        }
    }
}
