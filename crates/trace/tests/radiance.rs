//! V and D of the office against Radiance's rfluxmtx on the same scene
//! (scenes/office/reference/make_three_phase.sh: V at -ab 5 -ad 262144, D
//! at -c 2000 -ab 2). Each of ours replaces Radiance's in the chain
//! V . T . D . S with the blinds' T and a year of Oakland skies; the
//! annual illuminance must stay within 2% relative RMSE of Radiance's
//! chain at the high preset's samples (V: 65536 paths per sensor).

use std::path::Path;

use daylight_matrix::product::{Backend, CpuBackend};
use daylight_matrix::{io, Matrix};
use daylight_scene::ParseOptions;
use daylight_sky::{sky_matrix, weather, ReinhartSky, SkyOptions};
use daylight_trace::{bsdf_windows, load_scene, Receivers, Sender, TraceParams};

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
fn view_and_daylight_matrices_agree_with_rfluxmtx() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let office = root.join("scenes/office");
    let (scene, tracer) = load_scene(
        &[
            office.join("office.rad"),
            office.join("window_blinds_bsdf.rad"),
        ],
        &ParseOptions::default(),
    )
    .unwrap();
    let window = bsdf_windows(&scene).unwrap().remove(0);
    let sensors: Vec<Sender> = daylight_scene::sensors::read_pts(&office.join("sensors.pts"))
        .unwrap()
        .iter()
        .map(|s| Sender::Sensor {
            origin: s.pos,
            normal: s.dir,
        })
        .collect();
    let (rec, _) = Receivers::none().with_window(window.clone());
    let v = tracer.trace(
        &sensors,
        &rec,
        &TraceParams {
            bounces: 5,
            samples: 65536,
            weight_limit: 1e-6,
            ..TraceParams::default()
        },
    );
    let d = tracer.trace_window(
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
    let w = weather::read(root.join("scenes/demo-room/oakland.epw")).unwrap();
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
