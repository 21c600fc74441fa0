//! Property tests of the products (issue 9; `property_*`): the product is
//! associative within the rounding the f64-accumulating CPU backend allows,
//! every association of a chain gives the same result, and the chain order
//! is the cheapest of all associations (brute force).
//!
//! Reference: the exact product of the f32 inputs in f64, and the same
//! product of absolute values, which bounds the rounding: each CPU product
//! rounds its f64 sums to f32 once (relative u = 2^-24), so a chain of q
//! products is within (q + 1) u of the exact one, relative to
//! |A| |B| |C| ... (elementwise absolute values).

use daylight_matrix::{chain_order, multiply_chain_into, Backend, CollectSink, CpuBackend, Matrix};
use proptest::prelude::*;

const U: f64 = 1.0 / (1u64 << 24) as f64;

/// A matrix of `rows x cols x 3` from proptest values (some exactly zero,
/// some negative, magnitudes 1e-3 .. 1e3).
fn matrix(rows: usize, cols: usize) -> impl Strategy<Value = Matrix> {
    let value = prop_oneof![
        1 => Just(0.0f32),
        6 => (-3.0f64..3.0).prop_map(|e| 10f64.powf(e) as f32),
        1 => (-3.0f64..3.0).prop_map(|e| -(10f64.powf(e) as f32)),
    ];
    proptest::collection::vec(value, rows * cols * 3)
        .prop_map(move |v| Matrix::from_vec(rows, cols, 3, v).unwrap())
}

/// The exact f64 product of `ms` (and of their absolute values).
fn exact(ms: &[&Matrix]) -> (Vec<f64>, Vec<f64>, usize) {
    let mut cur: Vec<f64> = ms[0].data().iter().map(|&v| v as f64).collect();
    let mut abs: Vec<f64> = cur.iter().map(|v| v.abs()).collect();
    let mut cols = ms[0].cols();
    let rows = ms[0].rows();
    for m in &ms[1..] {
        let n = m.cols();
        let mut next = vec![0f64; rows * n * 3];
        let mut next_abs = vec![0f64; rows * n * 3];
        for r in 0..rows {
            for k in 0..cols {
                for t in 0..n {
                    for c in 0..3 {
                        let a = cur[(r * cols + k) * 3 + c];
                        let aa = abs[(r * cols + k) * 3 + c];
                        let b = m.element(k, t)[c] as f64;
                        next[(r * n + t) * 3 + c] += a * b;
                        next_abs[(r * n + t) * 3 + c] += aa * b.abs();
                    }
                }
            }
        }
        cur = next;
        abs = next_abs;
        cols = n;
    }
    (cur, abs, cols)
}

fn assert_close(
    what: &str,
    got: &Matrix,
    want: &(Vec<f64>, Vec<f64>, usize),
    ulps: f64,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(got.data().len(), want.0.len());
    for (i, ((&g, &w), &a)) in got.data().iter().zip(&want.0).zip(&want.1).enumerate() {
        let err = (g as f64 - w).abs();
        // plus the smallest normal: products of values near 1e-3 cubed
        prop_assert!(
            err <= ulps * U * a + f32::MIN_POSITIVE as f64,
            "{}: element {}: {} vs exact {} (error {:.2} u of {})",
            what,
            i,
            g,
            w,
            err / (U * a.max(f64::MIN_POSITIVE)),
            a
        );
    }
    Ok(())
}

fn chain(be: &dyn Backend, ops: &[&Matrix]) -> Matrix {
    let names = ["A", "B", "C", "D"];
    let named: Vec<(&str, &Matrix)> = ops
        .iter()
        .enumerate()
        .map(|(i, m)| (names[i], *m))
        .collect();
    let mut sink = CollectSink::new();
    multiply_chain_into(be, &named, &mut sink).unwrap();
    sink.into_matrix().unwrap()
}

/// The cheapest cost of `dims[i..=j]` over all associations (brute force).
fn brute_cost(dims: &[(usize, usize)], i: usize, j: usize) -> u128 {
    if i == j {
        return 0;
    }
    (i..j)
        .map(|s| {
            brute_cost(dims, i, s)
                + brute_cost(dims, s + 1, j)
                + dims[i].0 as u128 * dims[s].1 as u128 * dims[j].1 as u128
        })
        .min()
        .unwrap()
}

/// The cost of the association chain_order chose.
fn split_cost(dims: &[(usize, usize)], split: &[Vec<usize>], i: usize, j: usize) -> u128 {
    if i == j {
        return 0;
    }
    let s = split[i][j];
    split_cost(dims, split, i, s)
        + split_cost(dims, split, s + 1, j)
        + dims[i].0 as u128 * dims[s].1 as u128 * dims[j].1 as u128
}

fn three() -> impl Strategy<Value = (Matrix, Matrix, Matrix)> {
    (1usize..6, 1usize..24, 1usize..24, 1usize..40)
        .prop_flat_map(|(m, k1, k2, n)| (matrix(m, k1), matrix(k1, k2), matrix(k2, n)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn property_product_is_associative((a, b, c) in three()) {
        let cpu = CpuBackend::new();
        let want = exact(&[&a, &b, &c]);
        let left = cpu.multiply(&cpu.multiply(&a, &b).unwrap(), &c).unwrap();
        let right = cpu.multiply(&a, &cpu.multiply(&b, &c).unwrap()).unwrap();
        assert_close("(A.B).C", &left, &want, 3.0)?;
        assert_close("A.(B.C)", &right, &want, 3.0)?;
        // and the chain, in the order chain_order picks, with small bands
        let banded = CpuBackend::with_band_bytes(64);
        assert_close("chain", &chain(&banded, &[&a, &b, &c]), &want, 3.0)?;
    }

    #[test]
    fn property_chain_of_four_is_any_association(
        (a, b, c, d) in (1usize..5, 1usize..12, 1usize..12, 1usize..12, 1usize..30)
            .prop_flat_map(|(m, k1, k2, k3, n)| (matrix(m, k1), matrix(k1, k2), matrix(k2, k3), matrix(k3, n)))
    ) {
        let cpu = CpuBackend::new();
        let want = exact(&[&a, &b, &c, &d]);
        let mul = |x: &Matrix, y: &Matrix| cpu.multiply(x, y).unwrap();
        assert_close("chain", &chain(&cpu, &[&a, &b, &c, &d]), &want, 4.0)?;
        assert_close("((AB)C)D", &mul(&mul(&mul(&a, &b), &c), &d), &want, 4.0)?;
        assert_close("A(B(CD))", &mul(&a, &mul(&b, &mul(&c, &d))), &want, 4.0)?;
        assert_close("(AB)(CD)", &mul(&mul(&a, &b), &mul(&c, &d)), &want, 4.0)?;
        assert_close("A((BC)D)", &mul(&a, &mul(&mul(&b, &c), &d)), &want, 4.0)?;
    }

    #[test]
    fn property_chain_order_is_the_cheapest(
        dims in proptest::collection::vec(1usize..9000, 2..7)
    ) {
        let ops: Vec<(usize, usize)> = dims.windows(2).map(|w| (w[0], w[1])).collect();
        let split = chain_order(&ops, None);
        let n = ops.len();
        prop_assert_eq!(split_cost(&ops, &split, 0, n - 1), brute_cost(&ops, 0, n - 1));
    }
}
