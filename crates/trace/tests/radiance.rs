//! V and D of the office against Radiance's rfluxmtx on the same scene,
//! and the daylight coefficients (make_dc.sh) and sun coefficients
//! (make_cds.sh) of a sensor grid in the two-phase office against rcontrib
//! (scenes/office/reference/make_three_phase.sh: V at -ab 5 -ad 262144, D
//! at -c 2000 -ab 2). Each of ours replaces Radiance's in the chain
//! V . T . D . S with the blinds' T and a year of Oakland skies; the
//! annual illuminance must stay within 2% relative RMSE of Radiance's
//! chain at the high preset's samples (V: 65536 paths per sensor).

use std::path::PathBuf;

use daylight_matrix::product::{Backend, CpuBackend};
use daylight_matrix::{io, Matrix};
use daylight_sky::{sky_matrix, weather, ReinhartSky, SkyOptions};
use daylight_testkit::{office_scene, sensors as sensors_of, weather_year};
use daylight_trace::{bsdf_windows, CpuTracer, Receivers, Sender, TraceParams, TraceScene};

fn rmse(a: &Matrix, b: &Matrix) -> f64 {
    let (a, b) = (a.to_photometric().unwrap(), b.to_photometric().unwrap());
    let (mut num, mut den) = (0f64, 0f64);
    for (x, y) in a.data().iter().zip(b.data()) {
        num += (*x as f64 - *y as f64).powi(2);
        den += (*y as f64).powi(2);
    }
    (num / den).sqrt()
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn view_and_daylight_matrices_agree_with_rfluxmtx() {
    let office = daylight_testkit::office();
    let (scene, tracer) = office_scene(&["office.rad", "window_blinds_bsdf.rad"]);
    let window = bsdf_windows(&scene).unwrap().remove(0);
    let sensors = sensors_of(&office.join("sensors.pts"));
    let (rec, _) = Receivers::none().with_window(window.clone());
    let v = CpuTracer.trace(
        &tracer,
        &sensors,
        &rec,
        &TraceParams {
            bounces: 5,
            samples: 65536,
            weight_limit: 1e-6,
            ..TraceParams::default()
        },
    );
    let d = CpuTracer.trace_window(
        &tracer,
        &window,
        &Receivers::sky(ReinhartSky::new(1).unwrap()),
        &TraceParams {
            bounces: 2,
            samples: 4000,
            weight_limit: 1e-5,
            ..TraceParams::default()
        },
    );
    let (v_rad, _) = io::read(office.join("reference/v.mtx")).unwrap();
    let (d_rad, _) = io::read(office.join("reference/d.mtx")).unwrap();
    let t = daylight_bsdf::klems_transmission_matrix(office.join("blinds30.xml")).unwrap();
    let w = weather::read(weather_year()).unwrap();
    let s = sky_matrix(&w, &SkyOptions::default())
        .unwrap()
        .into_matrix();
    let cpu = CpuBackend::default();
    let chain = |v: &Matrix, d: &Matrix| {
        let vtd = cpu.multiply(v, &cpu.multiply(&t, d).unwrap()).unwrap();
        cpu.multiply(&vtd, &s).unwrap()
    };
    let reference = chain(&v_rad, &d_rad);
    let with_our_v = rmse(&chain(&v, &d_rad), &reference);
    let with_our_d = rmse(&chain(&v_rad, &d), &reference);
    // Measured: 1.7% and 1.7% (Radiance's own noise is part of both).
    assert!(with_our_v < 0.02, "V: relative RMSE {with_our_v:.4}");
    assert!(with_our_d < 0.02, "D: relative RMSE {with_our_d:.4}");
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn daylight_coefficients_of_a_sensor_grid_agree_with_rcontrib() {
    // The two-phase office: the blinds as geometry (45 slats), 192 desk
    // sensors, ground + MF:1 bins, -ab 4 -lw 1e-6; Radiance at -ad 524288
    // (its noise about 0.65%), ours at 2^18 paths per sensor.
    let (office, tracer, sensors) = two_phase_office();
    assert_eq!(sensors.len(), 192);
    let dc = CpuTracer.trace(
        &tracer,
        &sensors,
        &Receivers::sky(ReinhartSky::new(1).unwrap()),
        &TraceParams {
            bounces: 4,
            samples: 1 << 18,
            weight_limit: 1e-6,
            ..TraceParams::default()
        },
    );
    let (dc_rad, _) = io::read(office.join("reference/dc192.mtx")).unwrap();
    let w = weather::read(weather_year()).unwrap();
    let s = sky_matrix(&w, &SkyOptions::default())
        .unwrap()
        .into_matrix();
    let cpu = CpuBackend::default();
    let ours = cpu.multiply(&dc, &s).unwrap();
    let reference = cpu.multiply(&dc_rad, &s).unwrap();
    let e = rmse(&ours, &reference);
    // Measured 1.1% (Radiance's own noise, about 0.65%, included).
    assert!(e < 0.02, "DC: relative RMSE of annual illuminance {e:.4}");
    // The test can fail: a DC 3% too bright is caught.
    let mut bright = dc.clone();
    bright.data_mut().iter_mut().for_each(|v| *v *= 1.03);
    assert!(rmse(&cpu.multiply(&bright, &s).unwrap(), &reference) > 0.02);
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn sun_coefficients_through_slats_agree_with_rcontrib() {
    // The two-phase office with every plastic black (the slats block the
    // beam), 192 desk sensors, one sun per MF:1 patch centre: rcontrib with
    // 8192 jittered shadow rays per sun (-dj 1), ours 1024 stratified over
    // the disk. Where a slat edge cuts a disk only the disk's samples see
    // how much shows: one ray to the centre is far off (checked below).
    let (office, tracer, sensors) = two_phase_office();
    let sky = ReinhartSky::new(1).unwrap();
    let suns: Vec<[f64; 3]> = (0..sky.len())
        .map(|p| if p == 0 { [0.0; 3] } else { sky.direction(p) })
        .collect();
    // rcontrib's reinhartb.cal bins no ground: put the zero column first.
    let (rad, _) = io::read(office.join("reference/cds192.mtx")).unwrap();
    assert_eq!((rad.rows(), rad.cols()), (192, 145));
    let mut reference = Matrix::zeros(192, 146, 3);
    for r in 0..192 {
        for c in 0..145 {
            reference
                .element_mut(r, c + 1)
                .copy_from_slice(rad.element(r, c));
        }
    }
    let w = weather::read(weather_year()).unwrap();
    let ssun = sky_matrix(
        &w,
        &SkyOptions::default().sun_only().five_phase(0.533).unwrap(),
    )
    .unwrap()
    .into_matrix();
    let cpu = CpuBackend::default();
    let annual = |m: &Matrix| cpu.multiply(m, &ssun).unwrap();
    let want = annual(&reference);
    let ours = CpuTracer.sun_coefficients_disk(&tracer, &sensors, &suns, 1024);
    let e = rmse(&annual(&ours), &want);
    // Measured 2.7% (2.9% at 256 rays, 2.6% at 4096: converged, so not
    // noise; rcontrib's 8192 rays leave about 1%). rcontrib's jittered sun
    // acts slightly wider than the 0.533-degree disk: ours with a 5% larger
    // radius is 1.4% from it, 5% smaller 4.5%; an equal-area square gives
    // the disk's 2.6%. Our disk itself is exact (analytic.rs).
    assert!(e < 0.03, "Cds: relative RMSE of annual direct sun {e:.4}");
    let centre = rmse(
        &annual(&CpuTracer.sun_coefficients(&tracer, &sensors, &suns)),
        &want,
    );
    assert!(centre > 0.1, "one ray per sun centre: {centre:.4}");
}

/// The office folder, the two-phase office (the blinds as geometry) and
/// the 192 desk sensors of reference/grid192.pts.
fn two_phase_office() -> (PathBuf, TraceScene, Vec<Sender>) {
    let office = daylight_testkit::office();
    let (_, tracer) = office_scene(&["office.rad", "window_blinds_geometry.rad"]);
    let sensors = sensors_of(&office.join("reference/grid192.pts"));
    (office, tracer, sensors)
}
