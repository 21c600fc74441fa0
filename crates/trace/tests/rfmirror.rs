//! Radiance's rfluxmtx regression scene (the scene crate's
//! tests/fixtures/rfluxmtx_scene, and rfmirror.mtx in the workspace's
//! tests/fixtures/radiance, where rfmirror_check.sh reruns it): a Klems
//! sender on a mirror polygon, a diorama whose end wall has a bevelled
//! round portal cut by antimatter and glazed with blue glass, the ground
//! and the Tregenza sky as receivers. Our D matrix of the mirror must pass
//! the check Radiance applies to its own reruns, `radcompare -max .4 -rms
//! .05 -rel 1e-4` against rfmirror.mtx, and its totals must agree more
//! tightly than that rule asks.
//!
//! Two things this scene pins down: light the portal's bevel reflects
//! leaves through the hole (the reflection stays inside the antimatter;
//! before, it met the cut wall again and the north and zenith patches got
//! nothing), and the floor's rough specular (0.02) is traced by us but not
//! by rcontrib, whose -st threshold skips specular samples that weak: the
//! few sky patches it mirrors into (e.g. 77 and 101) are up to 1.6 times
//! Radiance's, all below radcompare's 1e-4 relative floor.

use std::path::PathBuf;

use daylight_matrix::{io, Matrix};
use daylight_scene::{parse_files, ParseOptions};
use daylight_sky::ReinhartSky;
use daylight_testkit::{fixture, Fixtures};
use daylight_trace::{load_scene, CpuTracer, Receivers, TraceParams, Window};

/// The scene's folder.
fn fixtures() -> PathBuf {
    fixture(Fixtures::Scene, "rfluxmtx_scene")
}

/// Radiance's D matrix of the mirror.
fn golden() -> PathBuf {
    fixture(Fixtures::Workspace, "radiance/rfmirror.mtx")
}

/// radcompare's comparison of two real numbers (radcompare.c real_check):
/// the squared difference, relative to the pair's mean magnitude where
/// that exceeds `rel_min`, absolute below.
fn radcompare_diff2(a: f64, b: f64, rel_min: f64) -> f64 {
    let d2 = (a - b) * (a - b);
    let av2 = 0.25 * (a * a + 2.0 * (a * b).abs() + b * b);
    if av2 > rel_min * rel_min {
        d2 / av2
    } else {
        d2
    }
}

/// The worst value's difference and the RMS over all values, as
/// radcompare reports them for two ASCII matrices.
fn radcompare(reference: &Matrix, test: &Matrix, rel_min: f64) -> (f64, f64) {
    let (mut worst, mut sum) = (0f64, 0f64);
    for (&a, &b) in reference.data().iter().zip(test.data()) {
        let d2 = radcompare_diff2(a as f64, b as f64, rel_min);
        worst = worst.max(d2);
        sum += d2;
    }
    (worst.sqrt(), (sum / reference.data().len() as f64).sqrt())
}

fn mirror_sender() -> Window {
    let s = parse_files(&[fixtures().join("mirror.rad")], &ParseOptions::default()).unwrap();
    let polygons: Vec<_> = s
        .primitives
        .iter()
        .filter(|p| p.kind == "polygon")
        .map(|p| (u32::MAX, p.name.clone(), p.vertices().collect::<Vec<_>>()))
        .collect();
    assert_eq!(polygons.len(), 1);
    // #@rfluxmtx h=kf u=+Z
    Window::new("mirror", &polygons, [0.0, 0.0, 1.0]).unwrap()
}

fn trace(samples: u32, seed: u64) -> Matrix {
    let f = fixtures();
    let files: Vec<PathBuf> = [
        "basic.mat",
        "diorama_walls.rad",
        "closed_end.rad",
        "front_cap.rad",
        "glass_pane.rad",
        "antimatter_portal.rad",
    ]
    .iter()
    .map(|n| f.join(n))
    .collect();
    let (_, tracer) = load_scene(&files, &ParseOptions::default()).unwrap();
    CpuTracer.trace_window(
        &tracer,
        &mirror_sender(),
        &Receivers::sky(ReinhartSky::new(1).unwrap()),
        &TraceParams {
            bounces: 2,
            samples,
            weight_limit: 1e-4,
            seed,
            black: false,
        },
    )
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn mirror_daylight_matrix_passes_radcompare_against_rfmirror() {
    let (reference, _) = io::read(golden()).unwrap();
    // rfluxmtx used -c 10000, but rcontrib splits each path at every
    // diffuse bounce (about 500 rays at the first here): 400,000 paths
    // per patch bring our noise below the rule's -max .4 (worst 0.27).
    let ours = trace(400_000, 1);
    // For tests/fixtures/radiance/rfmirror_check.sh: RFMIRROR_OUT=ours.mtx.
    if let Ok(out) = std::env::var("RFMIRROR_OUT") {
        io::write(out, &ours, &io::Header::default(), io::Format::Ascii).unwrap();
    }
    assert_eq!(
        (ours.rows(), ours.cols()),
        (reference.rows(), reference.cols())
    );
    let (worst, rms) = radcompare(&reference, &ours, 1e-4);
    assert!(worst <= 0.4, "worst relative difference {worst:.3} > 0.4");
    assert!(rms <= 0.05, "RMS difference {rms:.4} > 0.05");

    // Tighter than radcompare: the ground's column and the sky's total,
    // summed over the 145 sender patches, within 2% (both are within 0.2%
    // with this seed; a rerun of rfluxmtx 6.0a is within 0.2% too).
    let total = |m: &Matrix, cols: std::ops::Range<usize>| -> f64 {
        (0..m.rows())
            .map(|r| cols.clone().map(|c| m.element(r, c)[1] as f64).sum::<f64>())
            .sum()
    };
    for (what, cols) in [("ground", 0..1), ("sky", 1..146)] {
        let (a, b) = (total(&reference, cols.clone()), total(&ours, cols));
        assert!(
            (b / a - 1.0).abs() < 0.02,
            "{what}: ours {b:.4e}, rfluxmtx {a:.4e}"
        );
    }
}

#[test]
fn radcompare_rule_fails_a_matrix_that_is_off() {
    // The rule above can fail: the reference scaled by 1.5 breaks -max .4
    // on every value above 1e-4.
    let (reference, _) = io::read(golden()).unwrap();
    let mut scaled = reference.clone();
    scaled.data_mut().iter_mut().for_each(|v| *v *= 1.5);
    let (worst, _) = radcompare(&reference, &scaled, 1e-4);
    assert!(worst > 0.4, "{worst}");
}
