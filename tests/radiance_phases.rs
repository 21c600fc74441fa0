//! `daylight run` of scenes/office (blinds as a Klems BSDF, the Oakland
//! year, -ab 6 -ad 65536 at MF:1 like Radiance's runs, the former high
//! preset: about 2.5 minutes on 2 cores in the dev profile)
//! against the same pipeline run with Radiance
//! (scenes/office/reference/make_five_phase.sh): three- and five-phase
//! annual illuminance, and the occupant's view luminance for sun hours:
//! the means, and Radiance's five-phase pictures of those hours
//! (scenes/office/reference/view5/, make_view5.sh) pixel by pixel and
//! through evalglare. The view is traced with pixel jitter 0.7, as
//! Radiance's `vwrays -pj .7`.
//! Measured: three-phase 1.70% relative RMSE (V and D alone: 1.7% each,
//! crates/trace/tests/radiance.rs; Radiance's V is converged, so this is
//! our noise); view means +1.2% to +3.2% of Radiance's for six sun hours
//! without jitter (Radiance's view matrix at -c 16 -ad 256 averages 4096
//! pixels), +1.6% to +3.1% with it; the pictures: the constants above
//! the picture test.
//!
//! The reference is Radiance's result itself (dctimestep and rcontrib
//! outputs reduced to lux), for every 7th hour of the year: 7 is prime to
//! 24, so the kept hours cover every clock hour and season. One project
//! run serves every test: five-phase with the view, then three-phase in the
//! same folder, which finds V and D in the cache.

use std::sync::OnceLock;

use daylight::matrix::{io, Matrix};
use daylight::metrics::glare::{evaluate_image, low_light_correction, GlareOptions};
use daylight::metrics::hdr::HdrImage;
use daylight::Project;
use daylight_testkit::{copy_office, office, Quiet, Weather};

/// Hours kept in the reference files (make_five_phase.sh's EVERY).
const EVERY: usize = 7;
/// The view's sun hours, as make_five_phase.sh's VIEW_HOURS.
const VIEW_HOURS: [&str; 6] = [
    "1/21 10", "3/21 12", "10/21 11", "11/21 13", "12/21 9", "12/21 15",
];

/// Bounds of the five-phase picture comparison, measured on the six
/// VIEW_HOURS (view_five_phase_pictures_and_glare_agree_with_radiance):
/// mean luminance +1.5% to +4.4% of Radiance's (ours is always brighter,
/// likely the bounces: -ab 6 here, -ab 4 in Radiance's view matrix).
const MEAN_BOUND: f64 = 0.05;
/// Per-pixel relative RMSE over the lit pixels: 8.6% to 25.1% (the most
/// at 12/21 15, the sun's stripes through the slats on the floor).
const PIXEL_BOUND: f64 = 0.30;
/// The same after averaging 8 x 8 blocks: 1.9% to 5.2%, about the mean's
/// bias: what the pixels add is noise (it falls as 1 / block side).
const BLOCK_BOUND: f64 = 0.07;
/// Vertical eye illuminance of our table against evalglare's on
/// Radiance's picture: +0.4% to +3.2%.
const EV_BOUND: f64 = 0.04;
/// DGP of our table against evalglare's (low-light corrected): at most
/// 0.0039 apart (1/21 10, 200 lux, where the correction's slope turns
/// Ev's +2% into that).
const DGP_BOUND: f64 = 0.005;

struct Runs {
    _dir: tempfile::TempDir,
    /// Hours x sensors, lux.
    three: Matrix,
    five: Matrix,
    /// Mean luminance (cd/m2) of each VIEW_HOURS image, five-phase.
    view_five: Vec<f64>,
    /// The same, three-phase.
    view_three: Vec<f64>,
    /// Luminance (cd/m2) of every pixel of each VIEW_HOURS image,
    /// five-phase, top scanline first.
    view_five_pixels: Vec<Vec<f64>>,
    /// `occupant.glare.csv` of the five-phase run (the hourly table).
    view_five_table: String,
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
                 jitter = 0.7\n\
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
            // Read now: the three-phase run writes the same names.
            let pixels: Vec<Vec<f64>> = images
                .iter()
                .map(|p| HdrImage::read(p).unwrap().luminances())
                .collect();
            let table =
                std::fs::read_to_string(dir.path().join("results/occupant.glare.csv")).unwrap();
            (ill, mean_luminance(&images), pixels, table, summary)
        };
        let (five, view_five, view_five_pixels, view_five_table, _) = run("five-phase");
        let (three, view_three, _, _, summary) = run("three-phase");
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
            view_five_pixels,
            view_five_table,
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

/// One row of scenes/office/reference/view5/evalglare.csv: Radiance's
/// five-phase picture of an hour and evalglare 3.06's numbers of it.
struct RadianceView {
    /// Luminance of every pixel (cd/m2), top scanline first.
    pixels: Vec<f64>,
    picture: HdrImage,
    mean: f64,
    dgp: f64,
    ev: f64,
}

/// Radiance's five-phase pictures of VIEW_HOURS (make_view5.sh), in order.
fn radiance_views() -> Vec<RadianceView> {
    let dir = office().join("reference/view5");
    let text = std::fs::read_to_string(dir.join("evalglare.csv")).unwrap();
    let rows: Vec<RadianceView> = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let num = |i: usize| -> f64 { f[i].parse().unwrap() };
            let name = format!(
                "occupant_{:02}{:02}_{:02}00.hdr",
                num(0) as u32,
                num(1) as u32,
                num(2) as u32
            );
            let picture = HdrImage::read(dir.join(name)).unwrap();
            RadianceView {
                pixels: picture.luminances(),
                picture,
                mean: num(3),
                dgp: num(4),
                ev: num(5),
            }
        })
        .collect();
    assert_eq!(rows.len(), VIEW_HOURS.len());
    rows
}

/// Relative RMSE of `ours` against `theirs` (side x side pictures) after
/// averaging blocks of `k` x `k` pixels, over the blocks Radiance lights
/// (inside the fisheye's circle, where the view sees anything). Noise
/// independent from pixel to pixel falls as 1 / k; a bias stays.
fn block_rmse(ours: &[f64], theirs: &[f64], side: usize, k: usize) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    assert_eq!(ours.len(), side * side);
    let block = |img: &[f64], bx: usize, by: usize| -> f64 {
        (0..k)
            .flat_map(|y| (0..k).map(move |x| (x, y)))
            .map(|(x, y)| img[(by * k + y) * side + bx * k + x])
            .sum::<f64>()
    };
    let (mut num, mut den) = (0f64, 0f64);
    for by in 0..side / k {
        for bx in 0..side / k {
            let (a, b) = (block(ours, bx, by), block(theirs, bx, by));
            if b > 0.0 {
                num += (a - b).powi(2);
                den += b * b;
            }
        }
    }
    (num / den).sqrt()
}

/// The five-phase pictures pixel by pixel against Radiance's (both with
/// pixel jitter 0.7, `vwrays -pj .7` there, `jitter = 0.7` here), and
/// their DGP: ours from the hourly table against evalglare on Radiance's
/// picture, and our evaluator on Radiance's picture against evalglare on
/// the same picture.
#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn view_five_phase_pictures_and_glare_agree_with_radiance() {
    let r = runs();
    let theirs = radiance_views();
    // The hourly table: month,day,hour,ev_lux,dgp,... in VIEW_HOURS order.
    let table: Vec<Vec<f64>> = r
        .view_five_table
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(table.len(), VIEW_HOURS.len(), "{}", r.view_five_table);
    let no_correction = GlareOptions {
        low_light_correction: false,
        ..GlareOptions::default()
    };
    for (i, h) in VIEW_HOURS.iter().enumerate() {
        let t = &theirs[i];
        let n = t.pixels.len() as f64;
        let ours_mean = r.view_five_pixels[i].iter().sum::<f64>() / n;
        let theirs_mean = t.pixels.iter().sum::<f64>() / n;
        // The recorded mean is the picture's (pvalue of the RGBE file).
        assert!((theirs_mean - t.mean).abs() < 1e-3 * t.mean + 1e-3);
        let rel = (ours_mean - theirs_mean) / theirs_mean;
        let side = t.picture.width;
        let rmse: Vec<f64> = [1, 2, 4, 8]
            .iter()
            .map(|&k| block_rmse(&r.view_five_pixels[i], &t.pixels, side, k))
            .collect();
        let px = rmse[0];
        // Ours (the table, low-light corrected) against evalglare's DGP
        // of Radiance's picture with the same correction (evalglare 3.06
        // prints it without).
        let (ev, dgp) = (table[i][3], table[i][4]);
        let their_dgp = low_light_correction(t.ev) * t.dgp;
        let cross = evaluate_image(&t.picture, None, &no_correction).unwrap();
        eprintln!(
            "{h}: mean {ours_mean:.1} cd/m2, Radiance {theirs_mean:.1} ({:+.1}%); \
             relative RMSE per pixel {:.1}%, 2x2 {:.1}%, 4x4 {:.1}%, 8x8 {:.1}%; Ev {ev:.0} lux, Radiance {:.0}; \
             DGP {dgp:.4}, Radiance {their_dgp:.4}; our evaluator on Radiance's \
             picture: DGP {:.4} Ev {:.0} (evalglare {:.4} {:.0})",
            100.0 * rel,
            100.0 * px,
            100.0 * rmse[1],
            100.0 * rmse[2],
            100.0 * rmse[3],
            t.ev,
            cross.dgp,
            cross.ev,
            t.dgp,
            t.ev
        );
        assert!(rel.abs() < MEAN_BOUND, "{h}: mean {:+.1}%", 100.0 * rel);
        assert!(px < PIXEL_BOUND, "{h}: per-pixel RMSE {:.1}%", 100.0 * px);
        assert!(
            rmse[3] < BLOCK_BOUND,
            "{h}: 8x8 block RMSE {:.1}%",
            100.0 * rmse[3]
        );
        // Monte Carlo noise, independent per pixel, falls as 1 / k with
        // k x k blocks (a factor 4 from 1 to 4 x 4 were it all noise; 2.5
        // to 3.5 measured, a bias of a few percent under it); an error
        // in where things are (a flipped or shifted picture, edges of the
        // sun's patches in other places) would not.
        assert!(
            px > 2.0 * rmse[2],
            "{h}: RMSE {:.1}% per pixel, {:.1}% in 4x4 blocks: not noise",
            100.0 * px,
            100.0 * rmse[2]
        );
        assert!(
            (ev - t.ev).abs() < EV_BOUND * t.ev,
            "{h}: Ev {ev:.0} against {:.0}",
            t.ev
        );
        assert!(
            (dgp - their_dgp).abs() < DGP_BOUND,
            "{h}: DGP {dgp:.4} against {their_dgp:.4}"
        );
        // The evaluators on one picture: evalglare prints 6 digits.
        assert!(
            (cross.dgp - t.dgp).abs() < 1e-3,
            "{h}: DGP {:.5} against evalglare {:.5}",
            cross.dgp,
            t.dgp
        );
        assert!(
            (cross.ev - t.ev).abs() < 1e-3 * t.ev,
            "{h}: Ev {:.1} against evalglare {:.1}",
            cross.ev,
            t.ev
        );
    }
}
