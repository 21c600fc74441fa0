//! Rays per second of the tracer on the CPU (rayon) and the GPU (the WGSL
//! kernel; lavapipe where there is no GPU) for a DC of scenes/demo-room,
//! side by side in one run, with a correctness column.
//!
//! `cargo bench -p daylight-trace --bench trace [-- SAMPLES...]`
//! (default 8192 and 65536 paths per sensor, -ab 4 -lw 1e-4, MF:1).
//!
//! Rays are BVH traversals. The GPU kernel counts them; the CPU tracer does
//! not, so its rays per second are its paths per second times the GPU's
//! mean rays per path, which is the same in expectation (the two trace the
//! same path distribution; the agreement tests check that). The checksum is
//! the sum of every coefficient's G component (12 sensors x 146 bins), and
//! "vs cpu" its relative difference from the CPU's, which should be Monte
//! Carlo noise (well under 1% here).

use std::path::Path;
use std::time::Instant;

use daylight_gpu::GpuContext;
use daylight_matrix::Matrix;
use daylight_scene::{sensors::read_pts, ParseOptions};
use daylight_sky::ReinhartSky;
use daylight_trace::{load_scene, CpuTracer, GpuTracer, Receivers, Sender, TraceParams};

fn checksum(m: &Matrix) -> f64 {
    m.data().iter().skip(1).step_by(3).map(|&v| v as f64).sum()
}

/// The best of `n` timings of `f`, and its last result.
fn best<T>(n: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut t = f64::INFINITY;
    let mut out = None;
    for _ in 0..n {
        let s = Instant::now();
        let r = f();
        t = t.min(s.elapsed().as_secs_f64());
        out = Some(r);
    }
    (t, out.expect("n > 0"))
}

fn main() {
    let samples: Vec<u32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let samples = if samples.is_empty() {
        vec![8192, 65536]
    } else {
        samples
    };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/demo-room");
    let (_, scene) = load_scene(&[dir.join("room.rad")], &ParseOptions::default()).unwrap();
    let senders: Vec<Sender> = read_pts(&dir.join("sensors.pts"))
        .unwrap()
        .iter()
        .map(|s| Sender::Sensor {
            origin: s.pos,
            normal: s.dir,
        })
        .collect();
    let rec = Receivers::sky(ReinhartSky::new(1).unwrap());
    let ctx = GpuContext::request().ok().flatten();
    let gpu = ctx.as_ref().map(|c| GpuTracer::new(c).unwrap());
    println!(
        "threads: {}, adapter: {}",
        rayon::current_num_threads(),
        gpu.as_ref().map_or("none", |g| g.adapter_name())
    );
    println!(
        "| who | senders x paths | time (s) | paths/s | rays/path | rays/s | checksum | vs cpu |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for n in samples {
        let p = TraceParams {
            bounces: 4,
            samples: n,
            weight_limit: 1e-4,
            seed: 1,
            black: false,
        };
        let paths = (senders.len() as u64 * n as u64) as f64;
        let (tc, cpu) = best(3, || CpuTracer.trace(&scene, &senders, &rec, &p));
        let cs = checksum(&cpu);
        let mut rays_per_path = f64::NAN;
        let mut gpu_row = None;
        if let Some(g) = &gpu {
            // One untimed run: the driver compiles the pipeline lazily.
            g.trace_counted(&scene, 0, &senders, &rec, &p).unwrap();
            let (tg, (m, st)) = best(3, || {
                g.trace_counted(&scene, 0, &senders, &rec, &p).unwrap()
            });
            rays_per_path = st.rays as f64 / st.paths as f64;
            let gs = checksum(&m);
            gpu_row = Some(format!(
                "| gpu ({}) | {} x {n} | {tg:.3} | {:.3e} | {rays_per_path:.3} | {:.3e} | {gs:.6} | {:+.2e} |",
                g.adapter_name(),
                senders.len(),
                paths / tg,
                st.rays as f64 / tg,
                (gs - cs) / cs
            ));
        }
        println!(
            "| cpu (rayon) | {} x {n} | {tc:.3} | {:.3e} | {rays_per_path:.3} (gpu's) | {:.3e} | {cs:.6} | reference |",
            senders.len(),
            paths / tc,
            paths / tc * rays_per_path
        );
        if let Some(r) = gpu_row {
            println!("{r}");
        }
    }
}
