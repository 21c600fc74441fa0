//! Glare evaluation against evalglare 3.06 (pyradiance 1.3.1): its own test
//! image, and renderings of the example office (tests/fixtures/glare, with
//! the script that made them and evalglare's outputs).

use daylight_metrics::glare::{evaluate_image, GlareOptions, Zones};
use daylight_metrics::hdr::HdrImage;
use daylight_testkit::{fixture, Fixtures::Workspace};

fn close(what: &str, ours: f64, theirs: f64, rel: f64) {
    let err = (ours - theirs).abs() / theirs.abs().max(1e-12);
    assert!(
        err <= rel,
        "{what}: ours {ours}, evalglare {theirs} ({:.3}% off)",
        err * 100.0
    );
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn evalglare_test_image_band_line_and_dgp() {
    let img = HdrImage::read(fixture(Workspace, "glare/testimage.hdr")).unwrap();
    let opts = GlareOptions {
        threshold: 2500.0,
        band: Some(0.4),
        zones: Some(Zones {
            x: 400,
            y: 500,
            inner: 0.6,
            outer: Some(1.2),
        }),
        ..Default::default()
    };
    let r = evaluate_image(&img, None, &opts).unwrap();
    // `evalglare -L 400 500 0.6 1.2 -B 0.4 -b 2500 -d -c out.hdr testimage.hdr`
    // band line: omega, average, median, std, p75, p95, min, max.
    let b = r.band.as_ref().expect("band requested");
    let band = [
        b.omega, b.average, b.median, b.std_dev, b.p75, b.p95, b.min, b.max,
    ];
    let want = [
        2.423399,
        2353.496003,
        1339.703125,
        2218.441248,
        3993.937463,
        5750.375098,
        68.348633,
        37142.499489,
    ];
    let names = [
        "band_omega",
        "band_av_lum",
        "median",
        "std",
        "p75",
        "p95",
        "min",
        "max",
    ];
    for ((n, o), t) in names.iter().zip(band).zip(want) {
        close(n, o, t, 1e-3);
    }
    // The same run's summary line: dgp, av_lum, E_v, lum_backg, E_v_dir, ...,
    // lum_sources, omega_sources.
    close("dgp", r.dgp, 0.531073, 0.01);
    close("av_lum", r.average_luminance, 1729.700668, 1e-4);
    close("E_v", r.ev, 6124.936725, 1e-4);
    close("lum_backg", r.background_luminance, 660.495335, 1e-3);
    close("E_v_dir", r.ev_direct, 4049.929404, 1e-3);
    close("lum_sources", r.source_luminance, 4271.794187, 0.01);
    close("omega_sources", r.source_omega, 1.484850, 0.01);
    // Its zones: z1 omega, average, median, min, max; z2 the same.
    let z1 = r.zone1.as_ref().unwrap();
    close("z1_omega", z1.omega, 0.280601, 1e-3);
    close("z1_av_lum", z1.average, 2955.698354, 1e-3);
    close("z1_median", z1.median, 3054.187530, 1e-3);
    let z2 = r.zone2.as_ref().unwrap();
    close("z2_omega", z2.omega, 0.816834, 1e-3);
    close("z2_av_lum", z2.average, 2642.136631, 1e-3);
    // Its three sources (the zone-split pieces of one): pixels, L, omega.
    let want_sources = [
        (73278, 4334.921176, 0.9765659964, 0u8),
        (21548, 4296.165652, 0.3364290646, 2),
        (10883, 3865.365596, 0.1718553787, 1),
    ];
    assert_eq!(r.sources.len(), 3);
    for (s, (px, l, om, zone)) in r.sources.iter().zip(want_sources) {
        assert_eq!((s.pixels, s.zone), (px, zone));
        close("L_s", s.luminance, l, 1e-3);
        close("Omega_s", s.omega, om, 1e-3);
    }
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn evalglare_test_image_fixed_threshold_and_default() {
    let img = HdrImage::read(fixture(Workspace, "glare/testimage.hdr")).unwrap();
    // `evalglare -d -b 2500 testimage.hdr`: one source.
    let opts = GlareOptions {
        threshold: 2500.0,
        ..Default::default()
    };
    let r = evaluate_image(&img, None, &opts).unwrap();
    close("dgp", r.dgp, 0.531982, 1e-3);
    assert_eq!(r.sources.len(), 1);
    let s = &r.sources[0];
    assert_eq!(s.pixels, 105709);
    close("x-pos", s.x, 224.682412, 1e-3);
    close("y-pos", s.y, 346.104534, 1e-3);
    close("Posindx", s.position_index, 2.368080, 1e-3);
    close("lum_backg", r.background_luminance, 660.495335, 1e-3);
    // `evalglare -d testimage.hdr` (default threshold 2000 cd/m2).
    let r = evaluate_image(&img, None, &GlareOptions::default()).unwrap();
    close("dgp", r.dgp, 0.530615, 1e-3);
    close("E_v_dir", r.ev_direct, 4393.017207, 1e-3);
    close("lum_sources", r.source_luminance, 3901.079700, 1e-3);
    close("omega_sources", r.source_omega, 1.815145, 1e-3);
    let px: Vec<usize> = r.sources.iter().map(|s| s.pixels).collect();
    assert_eq!(px, [130941, 3, 6]);
    // Below the line of sight evalglare 3.06 prints larger position indices
    // than its 2.02 source's Iwata formula gives (5.99 and 4.67 for the two
    // small sources, ours 2.62 and 2.58): a known difference, and these two
    // sources add nothing to DGP at this precision.
    close("Posindx 1", r.sources[0].position_index, 2.545465, 1e-3);
}

#[test]
fn a_picture_without_view_is_an_error() {
    let img = HdrImage::new(8, 8, None);
    let e = evaluate_image(&img, None, &GlareOptions::default()).unwrap_err();
    assert!(e.to_string().contains("VIEW="), "{e}");
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn office_renderings_match_evalglare_dgp_within_0_01() {
    let text = std::fs::read_to_string(fixture(Workspace, "glare/office_evalglare.txt")).unwrap();
    let mut n = 0;
    let mut worst: f64 = 0.0;
    for line in text.lines() {
        // name month day hour sky, then evalglare's -d summary values:
        // dgp av_lum E_v lum_backg E_v_dir dgi ugr vcp cgi lum_sources omega_sources ...
        let w: Vec<&str> = line.split_whitespace().collect();
        let v: Vec<f64> = w[5..].iter().map(|s| s.parse().unwrap()).collect();
        let img = HdrImage::read(fixture(Workspace, &format!("glare/{}.hdr", w[0]))).unwrap();
        // evalglare 3.06 prints DGP without the low-light correction.
        let opts = GlareOptions {
            low_light_correction: false,
            ..Default::default()
        };
        let r = evaluate_image(&img, None, &opts).unwrap();
        let corrected = evaluate_image(&img, None, &GlareOptions::default()).unwrap();
        let factor = daylight_metrics::glare::low_light_correction(r.ev);
        assert!((corrected.dgp - factor * r.dgp).abs() < 1e-12);
        eprintln!(
            "{} dgp {:.6} / {:.6}  Ev {:.2} / {:.2}  Ls {:.1} / {:.1}  ws {:.6} / {:.6}",
            w[0], r.dgp, v[0], r.ev, v[2], r.source_luminance, v[9], r.source_omega, v[10]
        );
        assert!(
            (r.dgp - v[0]).abs() < 0.01,
            "{}: dgp {} vs evalglare {}",
            w[0],
            r.dgp,
            v[0]
        );
        close("E_v", r.ev, v[2], 0.01);
        close("av_lum", r.average_luminance, v[1], 0.01);
        if v[10] > 0.0 {
            close("lum_sources", r.source_luminance, v[9], 0.01);
            close("omega_sources", r.source_omega, v[10], 0.01);
        } else {
            assert!(r.sources.is_empty(), "{}: no sources in evalglare", w[0]);
        }
        worst = worst.max((r.dgp - v[0]).abs());
        n += 1;
    }
    assert_eq!(n, 20);
    eprintln!("worst DGP difference {worst:.6}");
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn evalglare_test_image_threshold_as_a_factor_and_task_zone() {
    let img = HdrImage::read(fixture(Workspace, "glare/testimage.hdr")).unwrap();
    // `evalglare -d -b 5 testimage.hdr`: 5 x the average luminance.
    let opts = GlareOptions {
        threshold: 5.0,
        ..Default::default()
    };
    let r = evaluate_image(&img, None, &opts).unwrap();
    close("threshold", r.threshold, 5.0 * 1729.700668, 1e-6);
    let px: Vec<usize> = r.sources.iter().map(|s| s.pixels).collect();
    assert_eq!(px, [1786, 4, 5, 15, 10]);
    close("E_v_dir", r.ev_direct, 217.366580, 1e-4);
    close("L_s 1", r.sources[0].luminance, 12251.344325, 1e-4);
    close("x-pos 1", r.sources[0].x, 201.432026, 1e-4);
    // `evalglare -d -b 3 -t 393 300 0.5 testimage.hdr`: 3 x the task zone's luminance.
    let opts = GlareOptions {
        threshold: 3.0,
        task: Some((393, 300, 0.5)),
        ..Default::default()
    };
    let r = evaluate_image(&img, None, &opts).unwrap();
    close("dgp", r.dgp, 0.533288, 1e-3);
    close("E_v_dir", r.ev_direct, 5628.770430, 1e-3);
    close("lum_sources", r.source_luminance, 2447.685797, 1e-3);
    close("omega_sources", r.source_omega, 3.985381, 1e-3);
    assert_eq!(r.sources.len(), 5);
}
