//! `daylight run` of scenes/office (blinds as a Klems BSDF, the Oakland
//! year, -ab 6 -ad 65536 at MF:1 like Radiance's runs, the former high
//! preset: about 2.5 minutes on 2 cores in the dev profile)
//! against the same pipeline run with Radiance
//! (scenes/office/reference/make_five_phase.sh): three- and five-phase
//! annual illuminance, and the occupant's view luminance for sun hours.
//! Measured: three-phase 1.70% relative RMSE (V and D alone: 1.7% each,
//! crates/trace/tests/radiance.rs; Radiance's V is converged, so this is
//! our noise); view means +1.2% to +3.2% of Radiance's for six sun hours
//! (Radiance's view matrix at -c 16 -ad 256 averages 4096 pixels).
//!
//! The reference is Radiance's result itself (dctimestep and rcontrib
//! outputs reduced to lux), for every 7th hour of the year: 7 is prime to
//! 24, so the kept hours cover every clock hour and season. One project
//! run serves every test: five-phase with the view, then three-phase in the
//! same folder, which finds V and D in the cache.

use std::sync::OnceLock;

use daylight::matrix::{io, Matrix};
use daylight::Project;
use daylight_testkit::{copy_office, office, Quiet, Weather};

/// Hours kept in the reference files (make_five_phase.sh's EVERY).
const EVERY: usize = 7;
/// The view's sun hours, as make_five_phase.sh's VIEW_HOURS.
const VIEW_HOURS: [&str; 6] = [
    "1/21 10", "3/21 12", "10/21 11", "11/21 13", "12/21 9", "12/21 15",
];

struct Runs {
    _dir: tempfile::TempDir,
    /// Hours x sensors, lux.
    three: Matrix,
    five: Matrix,
    /// Mean luminance (cd/m2) of each VIEW_HOURS image, five-phase.
    view_five: Vec<f64>,
    /// The same, three-phase.
    view_three: Vec<f64>,
}

fn mean_luminance(paths: &[String]) -> Vec<f64> {
    paths
        .iter()
        .map(|p| {
            let img = image::open(p).unwrap().to_rgb32f();
            let n = (img.width() * img.height()) as f64;
            img.pixels()
                .map(|px| {
                    let [r, g, b] = px.0;
                    179.0 * (0.265 * r as f64 + 0.670 * g as f64 + 0.065 * b as f64)
                })
                .sum::<f64>()
                / n
        })
        .collect()
}

fn runs() -> &'static Runs {
    static RUNS: OnceLock<Runs> = OnceLock::new();
    RUNS.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        copy_office(dir.path(), Weather::Year);
        let hours: Vec<String> = VIEW_HOURS.iter().map(|h| format!("{h:?}")).collect();
        let config = |method: &str| {
            format!(
                "[site]\nweather = \"oakland.epw\"\n\
                 [scene]\nfiles = [\"office.rad\", \"window_blinds_bsdf.rad\"]\n\
                 [[sensors]]\nname = \"desks\"\nfile = \"sensors.pts\"\n\
                 [[views]]\nname = \"occupant\"\nfile = \"occupant.vf\"\nresolution = [64, 64]\n\
                 hours = [{}]\n\
                 [simulation]\nmethod = \"{method}\"\nbounces = 6\nsamples = 65536\nsky_subdivision = 1\nbackend = \"cpu\"\n",
                hours.join(", ")
            )
        };
        let cfg = dir.path().join("daylight.toml");
        let run = |method: &str| {
            std::fs::write(&cfg, config(method)).unwrap();
            let summary = Project::from_config(&cfg)
                .unwrap()
                .plan()
                .unwrap()
                .run(&mut Quiet)
                .unwrap();
            let (ill, _) = io::read(dir.path().join("results/desks.ill.mtx")).unwrap();
            let images: Vec<String> = summary
                .outputs
                .iter()
                .filter(|o| o.ends_with(".hdr"))
                .cloned()
                .collect();
            assert_eq!(images.len(), VIEW_HOURS.len(), "{}", summary.text());
            (ill, mean_luminance(&images), summary)
        };
        let (five, view_five, _) = run("five-phase");
        let (three, view_three, summary) = run("three-phase");
        assert!(
            summary
                .stages
                .iter()
                .filter(|s| s.stage.starts_with("V ") || s.stage.starts_with("D "))
                .all(|s| s.cached),
            "{}",
            summary.text()
        );
        Runs {
            _dir: dir,
            three,
            five,
            view_five,
            view_three,
        }
    })
}

/// Relative RMSE of ours (hours x sensors) against Radiance's reference
/// (sensors x every EVERY-th hour), both lux.
fn rmse_against(ours: &Matrix, reference: &str) -> f64 {
    let (theirs, _) = io::read(office().join("reference").join(reference)).unwrap();
    assert_eq!(theirs.rows(), ours.cols(), "{reference}: sensors");
    assert_eq!(
        theirs.cols(),
        ours.rows().div_ceil(EVERY),
        "{reference}: hours"
    );
    let (mut num, mut den) = (0f64, 0f64);
    for s in 0..theirs.rows() {
        for j in 0..theirs.cols() {
            let a = ours.element(j * EVERY, s)[0] as f64;
            let b = theirs.element(s, j)[0] as f64;
            num += (a - b).powi(2);
            den += b * b;
        }
    }
    (num / den).sqrt()
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn three_phase_annual_illuminance_agrees_with_dctimestep() {
    let e = rmse_against(&runs().three, "ill3.mtx");
    eprintln!("three-phase relative RMSE {e:.4}");
    assert!(e < 0.02, "three-phase: relative RMSE {e:.4}");
}

/// Measured 1.95% (2% wanted by issue 7). History: 36.5% before the
/// shared-edge fix in accel; 6.1% with ours at 1024 Cds samples and
/// Radiance's at -ad 1024; 5.0% with Radiance's at -ad 4096; 2.65% with
/// ours at 8192 cosine-weighted samples; 1.95% since ours samples each
/// window patch's cone on its own (8x less error for the same samples)
/// and Radiance's per-sun rtrace runs at -ad 16384
/// (make_five_phase.sh). The blinds' f peaks at 5.5/sr in one Klems patch
/// for the low south-east and south-west suns that carry most of the sun
/// term, so hemisphere samples (Radiance's) find it by chance; what is
/// left is mostly the three-phase part both share (1.70% above) and the
/// reference's Cds noise. Deterministic: both sides use fixed seeds.
#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn five_phase_annual_illuminance_agrees_with_radiance() {
    let e = rmse_against(&runs().five, "ill5.mtx");
    eprintln!("five-phase relative RMSE {e:.4}");
    assert!(e < 0.02, "five-phase: relative RMSE {e:.4}");
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn view_luminance_of_sun_hours_agrees_with_radiance() {
    let read = |name: &str| -> Vec<f64> {
        let text = std::fs::read_to_string(office().join("reference").join(name)).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
            .collect()
    };
    let (theirs3, theirs5) = (read("view3.csv"), read("view5.csv"));
    assert_eq!(theirs3.len(), VIEW_HOURS.len());
    assert_eq!(theirs5.len(), VIEW_HOURS.len());
    let r = runs();
    for (i, h) in VIEW_HOURS.iter().enumerate() {
        // Like with like: three-phase images (the sun spread over sky and
        // Klems patches) against Radiance's three-phase, five-phase (the
        // sun in its own direction, through the blinds' BSDF at the
        // sun's angle) against Radiance's five-phase.
        for (what, ours, theirs) in [
            ("three-phase", r.view_three[i], theirs3[i]),
            ("five-phase", r.view_five[i], theirs5[i]),
        ] {
            let rel = (ours - theirs) / theirs;
            eprintln!(
                "{h}: {what} {ours:.1} cd/m2, Radiance {theirs:.1} ({:+.1}%)",
                100.0 * rel
            );
            assert!(
                rel.abs() < 0.05,
                "{h}: {what} mean {ours:.1} cd/m2, Radiance {theirs:.1} ({:+.1}%)",
                100.0 * rel
            );
        }
    }
}
