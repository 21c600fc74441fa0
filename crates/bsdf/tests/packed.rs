//! The packed layout's table sampler (the CPU twin of
//! shaders/bsdf_packed.wgsl's pbsdf_table_sample): its weights estimate the
//! same integral as the reference sampler's, an exact Klems table gives
//! every view patch one constant weight, and the buffer is size-checked.
//! (Tree records sample as the reference does; tests/gpu.rs of
//! daylight-trace compares them on the GPU.)

use crate::common::*;
use daylight_bsdf::packed::{pack, PackedBsdf, PREFIX_WORDS, RECORD_WORDS, TABLE_BINS};
use daylight_bsdf::{direction_from_degrees, Bsdf};

fn f3(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// Mean and standard error of the packed sampler's weights for `view`.
fn packed_mean(p: &PackedBsdf, view: [f64; 3], n: u64) -> (f64, f64) {
    let ws: Vec<f64> = (0..n)
        .map(|k| {
            let u = [1, 2, 3, 4].map(|s| hash01(s, k) as f32);
            p.sample(f3(view), u).map_or(0.0, |(_, w)| w as f64)
        })
        .collect();
    mean_se(&ws)
}

fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (v / n).sqrt())
}

/// The reference: E[f(light, view) |cos| / pdf] over the CPU tracer's
/// sampler (Bsdf::sample from the view), the same integral.
fn reference_mean(b: &Bsdf, view: [f64; 3], n: u64) -> (f64, f64) {
    let s = b.sampler(view);
    let ws: Vec<f64> = (0..n)
        .map(|k| {
            let u = [hash01(11, k), hash01(12, k), hash01(13, k)];
            match s.sample(u) {
                Some(x) if x.pdf > 0.0 => b.eval(x.dir, view) * x.dir[2].abs() / x.pdf,
                _ => 0.0,
            }
        })
        .collect();
    mean_se(&ws)
}

#[test]
fn packed_weights_estimate_what_the_reference_sampler_does() {
    let blinds = Bsdf::load(fixture(Bsdf, "blinds30.xml")).unwrap();
    // The half basis: an estimated table, with its defensive part.
    let half = blinds.to_klems(&daylight_bsdf::KlemsBasis::half(), 2);
    let cases = [
        ("blinds30", blinds),
        ("blinds30 in the half basis", half),
        (
            "sawtooth_klems_genBSDF",
            Bsdf::load(fixture(Bsdf, "sawtooth_klems_genBSDF.xml")).unwrap(),
        ),
    ];
    for (name, b) in cases {
        let p = PackedBsdf::new(&b).unwrap();
        assert_eq!(p.defensive > 0.0, name.contains("half"), "{name}");
        for (theta, phi) in [(10.0, 30.0), (50.0, 200.0), (130.0, 80.0), (170.0, 300.0)] {
            let view = direction_from_degrees(theta, phi);
            let (a, sa) = packed_mean(&p, view, 20_000);
            let (r, sr) = reference_mean(&b, view, 20_000);
            let se = (sa * sa + sr * sr).sqrt().max(1e-6 * r.abs());
            assert!(
                (a - r).abs() <= 5.0 * se,
                "{name} view {theta} {phi}: packed {a} (se {sa}) reference {r} (se {sr})"
            );
            eprintln!(
                "{name} {theta} {phi}: packed {a:.5} +- {sa:.5}, reference {r:.5} +- {sr:.5}"
            );
        }
    }
}

#[test]
fn an_exact_klems_table_gives_one_weight_per_view_patch() {
    // blinds30 is in the full Klems basis: no defensive part, and within a
    // view patch every sample weighs the row's total.
    let b = Bsdf::load(fixture(Bsdf, "blinds30.xml")).unwrap();
    let p = PackedBsdf::new(&b).unwrap();
    assert_eq!(p.defensive, 0.0);
    for view in [
        direction_from_degrees(20.0, 45.0),
        direction_from_degrees(120.0, 10.0),
    ] {
        let w: Vec<f32> = (0..2000)
            .filter_map(|k| {
                let u = [1, 2, 3, 4].map(|s| hash01(s + 20, k) as f32);
                p.sample(f3(view), u).map(|(_, w)| w)
            })
            .collect();
        assert!(w.len() > 1990, "few samples scatter: {}", w.len());
        let (lo, hi) = w
            .iter()
            .fold((f32::MAX, 0f32), |(a, b), &x| (a.min(x), b.max(x)));
        // f32 rounding of the table, and the odd sample on a patch edge.
        let spread = w.iter().filter(|&&x| (x - lo).abs() > 1e-3 * lo).count();
        assert!(
            spread <= 20,
            "{view:?}: weights {lo} .. {hi}, {spread} apart"
        );
    }
    // A tensor tree needs no table: it is sampled from its own slices.
    let t = PackedBsdf::new(&Bsdf::load(fixture(Bsdf, "simple_tensor_d3_t3_refl.xml")).unwrap())
        .unwrap();
    assert!(t.trees && t.table.is_empty());
    assert_eq!(t.sample([0.0, 0.0, 1.0], [0.5; 4]), None);
}

#[test]
fn the_packed_buffer_is_size_checked() {
    let b = Bsdf::load(fixture(Bsdf, "blinds30.xml")).unwrap();
    let p = PackedBsdf::new(&b).unwrap();
    let words = p.words().unwrap();
    assert!(words.len() > RECORD_WORDS + TABLE_BINS * TABLE_BINS);
    let (all, offsets) = pack(&[&p, &p], u64::MAX).unwrap();
    assert_eq!(
        offsets,
        [PREFIX_WORDS as u32, (PREFIX_WORDS + words.len()) as u32]
    );
    assert_eq!(all.len(), PREFIX_WORDS + 2 * words.len());
    assert_eq!(&all[PREFIX_WORDS..PREFIX_WORDS + words.len()], &words[..]);
    // One byte short of the two records: an error naming the sizes.
    let limit = all.len() as u64 * 4 - 1;
    let e = pack(&[&p, &p], limit).unwrap_err();
    assert_eq!(e.bytes, limit + 1);
    assert!(e.to_string().contains("2 materials"), "{e}");
    // No materials: the shared prefix alone.
    assert_eq!(pack(&[], 1 << 20).unwrap().0.len(), PREFIX_WORDS);
}
