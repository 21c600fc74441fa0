//! The matrix layer against Radiance: golden files from its test suite and
//! outputs of the real dctimestep (see tests/fixtures/radiance/make_fixtures.sh).

use daylight::matrix::{io, Backend, CpuBackend, Matrix};

use daylight_testkit::{fixture, Fixtures::Workspace};

fn load(name: &str) -> Matrix {
    io::read(fixture(Workspace, &format!("radiance/{name}")))
        .unwrap()
        .0
}

/// Largest |a - b| relative to the largest |b| of the same row.
fn max_row_relative_error(a: &Matrix, b: &Matrix) -> f64 {
    assert_eq!(
        (a.rows(), a.cols(), a.ncomp()),
        (b.rows(), b.cols(), b.ncomp())
    );
    let mut worst = 0f64;
    for r in 0..a.rows() {
        let scale = b.row(r).iter().fold(0f64, |m, &v| m.max(v.abs() as f64));
        for (x, y) in a.row(r).iter().zip(b.row(r)) {
            if scale > 0.0 {
                worst = worst.max((*x as f64 - *y as f64).abs() / scale);
            }
        }
    }
    worst
}

#[test]
fn rcontrib_output_loads_with_its_header() {
    let (m, h) = io::read(fixture(Workspace, "radiance/rfmirror.mtx")).unwrap();
    assert_eq!((m.rows(), m.cols(), m.ncomp()), (145, 146, 3));
    assert!(
        h.lines.iter().any(|l| l.starts_with("rcontrib ")),
        "{:?}",
        h.lines
    );
    assert_eq!(m.element(0, 0), &[3.946279e-03, 5.181563e-03, 5.684813e-03]);
}

#[test]
fn rcollate_transpose_matches_golden() {
    // test.mtx is `rcollate -t rfmirror.mtx`.
    assert_eq!(load("rfmirror.mtx").transpose(), load("test.mtx"));
}

#[test]
fn rmtxop_product_matches_golden() {
    // rmtxop -ff -c .3 .9 .2 test.mtx -c .7 .2 .3 -t test.mtx
    let t = load("test.mtx");
    let weigh = |m: &Matrix, w: [f64; 3]| {
        let data = m
            .data()
            .chunks_exact(3)
            .map(|c| (w[0] * c[0] as f64 + w[1] * c[1] as f64 + w[2] * c[2] as f64) as f32)
            .collect();
        Matrix::from_vec(m.rows(), m.cols(), 1, data).unwrap()
    };
    let a = weigh(&t, [0.3, 0.9, 0.2]);
    let b = weigh(&t.transpose(), [0.7, 0.2, 0.3]);
    let got = CpuBackend::new().multiply(&a, &b).unwrap();
    let want = load("rmtxop.mtx");
    assert_eq!(want.ncomp(), 1);
    let err = max_row_relative_error(&got, &want);
    assert!(err < 1e-6, "relative error {err}");
}

#[test]
fn dctimestep_golden_is_reproduced() {
    // dctimestep.mtx = transpose(test.mtx) . sky vector; the vector was
    // rebuilt with today's gensky, which differs from the 2019 build by
    // about 0.04%: exact against today's dctimestep, 0.1% against 2019.
    let dc = load("test.mtx").transpose();
    let sky = load("golden_sky.vec");
    let got = CpuBackend::new().multiply(&dc, &sky).unwrap();
    let today = load("golden_sky.dctimestep.mtx");
    assert!(max_row_relative_error(&got, &today) < 1e-6);
    let golden = load("dctimestep.mtx");
    let err = max_row_relative_error(&got, &golden);
    assert!(err < 1e-3, "relative error against the 2019 golden: {err}");
}

#[test]
fn float_output_of_dctimestep_loads_equal_to_ascii() {
    let a = load("dc_sky.dctimestep.mtx");
    let f = load("dc_sky.dctimestep.float.mtx");
    assert!(max_row_relative_error(&f, &a) < 1e-6);
}
