//! Integration tests of the `daylight` workspace: one binary, one module per area.

// Running the built `daylight` binary in a temporary folder.
mod harness;
// Radiance's golden matrix files and the real dctimestep's outputs.
mod golden;
// `daylight timestep` end to end, including its error messages.
mod timestep;
// The product backends: GPU against CPU against a naive f64 product.
mod product;
// `daylight run`: the pipeline against Radiance, its plan, cache and errors.
mod run;
// Three-, five-phase and view luminance of the office against Radiance's pipeline.
mod radiance_phases;
// WGSL kernels of other crates on the GPU against their CPU references.
mod gpu_kernels;
// `daylight bsdf info | klems | eval` against the fixtures.
mod bsdf_cli;
// Numerical stability suite of issue 9, cross-crate cases (`stability_*`).
mod stability;
// Numerically hard cases of issue 22: any unit, any coordinates (`hard_*`).
mod hard_cases;
// `daylight metrics | glare | report` against evalglare and hand counts.
mod metrics_cli;
// `daylight matrix dc` on the CPU and GPU tracers.
mod matrix_dc;
// `daylight matrix view --images`: one picture per Klems patch.
mod matrix_cli;
// The accuracy study on a tiny ladder (`daylight study accuracy`).
mod study;
// Annual luminance of views (issue 16): hours, streaming, the hourly table.
mod views;
// The office's outputs against those of the code before the library split.
mod outputs;
// The programs under examples/, run.
mod examples;
// Meaningless or oversized settings refused before tracing (issue 20).
mod reliability;
// Sensor grids generated from the model's floors, scene.units (issue 17).
mod sensor_grids;
// Large grids: block-by-block products, outputs sized for them, the plan's estimates (issue 23).
mod grids;
// `[metrics]` in a run: LM-83 blinds, LEED, EN 17037, the honeybee layout and the report.
mod compliance;
// `[[point_in_time]]`: CIE and Perez skies of one moment, daylight factors, against rtrace.
mod point_in_time;
// A closed standard output ends commands quietly (`daylight ... | head -1`).
mod pipe;
// Fuzz corpus of the configuration, replayed (issue 20).
mod fuzz_corpus;
// A plan's units in shards on one shared cache: plan --json, run --shard, status (issue 19).
mod shards;
// `daylight submit slurm` on a real one-node Slurm cluster (issue 19).
mod slurm;
// `daylight view` in a headless chromium, its bind warning and Ctrl-C (issue 18).
mod viewer;
