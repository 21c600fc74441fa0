//! `daylight matrix dc --backend cpu|gpu|auto`: the file each backend
//! writes is exactly the library's trace on that backend with the same
//! seed (so the command adds nothing and loses nothing), and the two
//! backends' files agree in their totals.

use std::path::Path;

use daylight::matrix::io;
use daylight_sky::ReinhartSky;
use daylight_testkit::{demo_room, demo_room_scene};
use daylight_trace::{CpuTracer, GpuTracer, Receivers, Sender, TraceParams};

use crate::harness::{daylight, stderr};

const PARAMS: TraceParams = TraceParams {
    bounces: 2,
    samples: 256,
    weight_limit: 1e-4,
    seed: 3,
    black: false,
};

fn dc_args(dir: &Path, backend: &str) -> (Vec<String>, std::path::PathBuf) {
    let room = demo_room();
    let out = dir.join(format!("dc-{backend}.mtx"));
    let (pts, rad) = (room.join("sensors.pts"), room.join("room.rad"));
    let args = [
        "matrix",
        "dc",
        "--sensors",
        pts.to_str().unwrap(),
        "--ab",
        "2",
        "--ad",
        "256",
        "--seed",
        "3",
        "--backend",
        backend,
        "-o",
        out.to_str().unwrap(),
        rad.to_str().unwrap(),
    ];
    (args.iter().map(|a| a.to_string()).collect(), out)
}

fn run_dc(dir: &Path, backend: &str) -> (daylight::matrix::Matrix, String) {
    let (args, out) = dc_args(dir, backend);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = daylight(dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    (io::read(&out).unwrap().0, stderr(&o))
}

fn library_inputs() -> (daylight_trace::TraceScene, Vec<Sender>, Receivers) {
    let (_, t, senders) = demo_room_scene();
    (t, senders, Receivers::sky(ReinhartSky::new(1).unwrap()))
}

#[test]
fn each_backend_writes_its_library_trace() {
    let dir = tempfile::tempdir().unwrap();
    let (t, senders, rec) = library_inputs();
    let (cpu, err) = run_dc(dir.path(), "cpu");
    assert!(err.contains("on cpu"), "{err}");
    assert_eq!(
        cpu.data(),
        CpuTracer.trace(&t, &senders, &rec, &PARAMS).data()
    );
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
        return;
    };
    let (gpu, err) = run_dc(dir.path(), "gpu");
    assert!(err.contains("on gpu ("), "{err}");
    let want = GpuTracer::new(&ctx)
        .unwrap()
        .trace_from(&t, 0, &senders, &rec, &PARAMS)
        .unwrap();
    assert_eq!(gpu.data(), want.data());
    // auto picks a hardware GPU without a notice; a software adapter
    // (lavapipe on CI) it skips for the faster CPU, saying so once.
    let (auto, err) = run_dc(dir.path(), "auto");
    if ctx.is_software() {
        assert_eq!(auto.data(), cpu.data());
        assert!(err.contains("only a software GPU adapter"), "{err}");
        assert_eq!(err.lines().filter(|l| l.contains("on the CPU")).count(), 1);
    } else {
        assert_eq!(auto.data(), gpu.data());
        assert!(
            !err.contains("using the CPU") && !err.contains("on the CPU"),
            "{err}"
        );
    }
    // The two backends' grand totals agree (3072 paths each: a few percent).
    let total = |m: &daylight::matrix::Matrix| m.data().iter().map(|&v| v as f64).sum::<f64>();
    let (a, b) = (total(&cpu), total(&gpu));
    assert!((a - b).abs() < 0.1 * a, "cpu {a} gpu {b}");
}

#[test]
fn auto_without_an_adapter_traces_on_the_cpu_with_a_notice() {
    let dir = tempfile::tempdir().unwrap();
    let (args, out) = dc_args(dir.path(), "auto");
    // No Vulkan driver to load: no adapter.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_daylight"))
        .args(&args)
        .current_dir(dir.path())
        .env("VK_ICD_FILENAMES", dir.path().join("none.json"))
        .env("VK_DRIVER_FILES", dir.path().join("none.json"))
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("tracing on the CPU"), "{err}");
    assert_eq!(err.lines().filter(|l| l.contains("on the CPU")).count(), 1);
    let (t, senders, rec) = library_inputs();
    assert_eq!(
        io::read(&out).unwrap().0.data(),
        CpuTracer.trace(&t, &senders, &rec, &PARAMS).data()
    );
    // gpu without an adapter is an error that says what to do.
    let (args, _) = dc_args(dir.path(), "gpu");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_daylight"))
        .args(&args)
        .current_dir(dir.path())
        .env("VK_ICD_FILENAMES", dir.path().join("none.json"))
        .env("VK_DRIVER_FILES", dir.path().join("none.json"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--backend cpu"), "{}", stderr(&o));
}

#[test]
fn matrix_sun_on_the_gpu_writes_the_librarys_gpu_coefficients() {
    let Some(ctx) = daylight_testkit::gpu_or_skip() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let room = demo_room();
    let (pts, rad) = (room.join("sensors.pts"), room.join("room.rad"));
    let mut got = Vec::new();
    for backend in ["cpu", "gpu"] {
        let out = dir.path().join(format!("cds-{backend}.mtx"));
        let o = daylight(
            dir.path(),
            &sun_args(&pts, &rad, &out, &["--backend", backend]),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("Cds on {backend}")),
            "{}",
            stderr(&o)
        );
        got.push(io::read(&out).unwrap().0);
    }
    let (t, senders, _) = library_inputs();
    let suns = mf2_suns();
    assert_eq!(
        got[0].data(),
        CpuTracer.sun_coefficients(&t, &senders, &suns).data()
    );
    let want = GpuTracer::new(&ctx)
        .unwrap()
        .sun_coefficients(&t, &senders, &suns)
        .unwrap();
    assert_eq!(got[1].data(), want.data());
}

#[test]
fn matrix_sun_disk_samples_each_sun_on_the_cpu_and_refuses_the_gpu() {
    let dir = tempfile::tempdir().unwrap();
    let room = demo_room();
    let (pts, rad) = (room.join("sensors.pts"), room.join("room.rad"));
    let out = dir.path().join("cds-disk.mtx");
    let run = |backend: &str| {
        daylight(
            dir.path(),
            &sun_args(&pts, &rad, &out, &["--disk", "16", "--backend", backend]),
        )
    };
    let o = run("cpu");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("16 rays per sun disk"),
        "{}",
        stderr(&o)
    );
    let (t, senders, _) = library_inputs();
    let suns = mf2_suns();
    let got = io::read(&out).unwrap().0;
    assert_eq!(
        got.data(),
        CpuTracer
            .sun_coefficients_disk(&t, &senders, &suns, 16)
            .data()
    );
    let o = run("gpu");
    assert!(!o.status.success());
    assert!(stderr(&o).contains("CPU only"), "{}", stderr(&o));
}

/// `daylight matrix sun -m 2`'s sun directions: one per MF:2 patch centre,
/// a zero direction for the ground column.
fn mf2_suns() -> Vec<[f64; 3]> {
    let sky = ReinhartSky::new(2).unwrap();
    (0..sky.len())
        .map(|p| if p == 0 { [0.0; 3] } else { sky.direction(p) })
        .collect()
}

/// `daylight matrix sun -m 2` of the demo room's sensors, with `extra`.
fn sun_args<'a>(pts: &'a Path, rad: &'a Path, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "matrix",
        "sun",
        "--sensors",
        pts.to_str().unwrap(),
        "-m",
        "2",
    ];
    v.extend_from_slice(extra);
    v.extend(["-o", out.to_str().unwrap(), rad.to_str().unwrap()]);
    v
}
