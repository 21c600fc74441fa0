//! daylight: annual, climate-based daylight simulation, as a library.
//!
//! This crate is the one an embedding tool depends on. It re-exports every
//! engine crate under one name, and the pipeline that ties them together:
//!
//! | module | what it offers |
//! |---|---|
//! | [`project`] | a project from its config file: [`Project::from_config`], [`project::Plan`] (the work units, cached or not, with estimates), [`project::Plan::run`] with an [`project::Observer`] for progress; its units as data ([`project::Plan::plan_json`]) and in shards on a shared cache ([`project::Plan::run_shard`]) |
//! | [`matrices`] | what `daylight matrix dc\|view\|daylight\|sun` does: coefficient matrices traced from sensors or a view |
//! | [`backend`] | the one place that picks the GPU or the CPU: [`backend::Engines`] (products, tracer and one shared device), the `auto` policy |
//! | [`sky`] | weather files (EPW, .wea, TMY3) and Perez sky matrices, as gendaymtx |
//! | [`scene`] | Radiance scenes, views and sensor files |
//! | [`accel`] | triangles and the BVH |
//! | [`bsdf`] | LBNL WINDOW XML BSDFs: Klems matrices and tensor trees |
//! | [`trace`] | contribution tracing (the CPU engine and, with `gpu`, the WGSL one) |
//! | [`matrix`] | Radiance matrix files and the hourly products |
//! | [`metrics`] | annual metrics (DA, UDI, sDA, ASE), compliance (LM-83 operated blinds, LEED v4.1 Option 1, EN 17037), glare as evalglare, pictures |
//! | [`study`] | what accuracy costs in time |
//! | [`cluster`] | batch schedulers: Slurm array jobs of a plan's shards and their gather job |
//! | [`images`] | luminance images out (.hdr, .exr) |
//! | [`bench`] | the products' benchmark harness |
//! | [`viewer`] | `daylight view`: the local web viewer of a results folder |
//! | `gpu` | the wgpu device and kernels (feature `gpu`, on by default) |
//!
//! Without the default `gpu` feature (`default-features = false`) nothing
//! of wgpu is built, and every engine is the CPU's.
//!
//! ```
//! use daylight::matrix::Matrix;
//! use daylight::backend::{Choice, Engines};
//! let dc = Matrix::from_fn(2, 3, |r, c| [r as f32, c as f32, 1.0]);
//! let sky = Matrix::from_fn(3, 4, |_, t| [t as f32; 3]);
//! let engines = Engines::open(Choice::Cpu, Choice::Cpu).unwrap();
//! let e = engines.products().multiply(&dc, &sky).unwrap();
//! assert_eq!(e.shape(), "2x4");
//! ```

pub use daylight_pipeline::{backend, bench, files, images, matrices, project, Project};

/// BVH and triangles of a scene.
pub use daylight_accel as accel;
/// WINDOW XML BSDFs: Klems matrices, tensor trees, evaluation.
pub use daylight_bsdf as bsdf;
/// Batch schedulers (Slurm): array jobs of shards and a gather job.
pub use daylight_cluster as cluster;
/// The GPU device and kernels (wgpu).
#[cfg(feature = "gpu")]
pub use daylight_gpu as gpu;
/// Matrices, Radiance matrix files and the CPU products.
pub use daylight_matrix as matrix;
/// Annual metrics, glare and pictures.
pub use daylight_metrics as metrics;
/// Radiance scenes, views and sensors.
pub use daylight_scene as scene;
/// Weather files and sky matrices.
pub use daylight_sky as sky;
/// The accuracy study.
pub use daylight_study as study;
/// Contribution tracing: the CPU engine and (feature `gpu`) the WGSL one.
pub use daylight_trace as trace;
/// The local web viewer of a results folder (`daylight view`).
pub use daylight_viewer as viewer;
