//! Large grids (issue 23): the products run a block of sensors at a time,
//! with the same bytes whatever the block size; the outputs are sized for
//! the grid (no CSV over `output.csv`'s limit); the plan estimates memory
//! and disk per stage and refuses what cannot fit, before tracing.

use std::path::Path;

use daylight::matrix::io;
use daylight::project::{Observer, SensorBlock};
use daylight::Project;
use daylight_testkit::{copy_office, Weather};

/// `n` sensors 0.8 m over the office floor (x 0.5..5.5, y 0.5..7.5), in
/// rows of `per_row`, facing up.
fn floor_grid(n: usize, per_row: usize) -> String {
    let rows = n.div_ceil(per_row);
    let mut s = String::with_capacity(n * 32);
    for i in 0..n {
        let (r, c) = (i / per_row, i % per_row);
        let x = 0.5 + 5.0 * (c as f64 + 0.5) / per_row as f64;
        let y = 0.5 + 7.0 * (r as f64 + 0.5) / rows as f64;
        s += &format!("{x:.4} {y:.4} 0.8 0 0 1\n");
    }
    s
}

/// The office (five-phase, blinds BSDF) in `dir` with a grid of `n`
/// sensors, the three-day test weather and `simulation` / `output` lines.
fn office_grid(dir: &Path, n: usize, simulation: &str, output: &str) -> std::path::PathBuf {
    office_grid_in(dir, Weather::Test, n, simulation, output)
}

/// [`office_grid`] with the test weather or the year of Oakland.
fn office_grid_in(
    dir: &Path,
    weather: Weather,
    n: usize,
    simulation: &str,
    output: &str,
) -> std::path::PathBuf {
    copy_office(dir, weather);
    let wea = match weather {
        Weather::Test => "test.wea",
        _ => "oakland.epw",
    };
    std::fs::write(dir.join("grid.pts"), floor_grid(n, 20)).unwrap();
    let cfg = dir.join("daylight.toml");
    std::fs::write(
        &cfg,
        format!(
            "[site]\nweather = \"{wea}\"\n[scene]\nfiles = [\"office.rad\", \"window_blinds_bsdf.rad\"]\n\
             [[sensors]]\nname = \"floor\"\nfile = \"grid.pts\"\n\
             [simulation]\nbackend = \"cpu\"\ntracer = \"cpu\"\npreset = \"draft\"\nsamples = 64\n{simulation}\n\
             [output]\ndirect_sun = true\n{output}\n"
        ),
    )
    .unwrap();
    cfg
}

/// A block as the observer got it: first sensor, sensors, illuminance,
/// direct sun.
type Seen = (usize, usize, Vec<f32>, Option<Vec<f32>>);

/// Collects the blocks the products hand to the observer.
#[derive(Default)]
struct Blocks {
    seen: Vec<Seen>,
}

impl Observer for Blocks {
    fn sensor_block(&mut self, b: &SensorBlock<'_>) {
        assert_eq!(b.illuminance.len(), b.sensors * b.steps);
        self.seen.push((
            b.first,
            b.sensors,
            b.illuminance.to_vec(),
            b.direct.map(<[f32]>::to_vec),
        ));
    }
}

#[test]
fn each_sensors_results_are_the_same_bit_for_bit_whatever_the_block_size() {
    // 300 sensors are two tracing units (256 + 44): blocks of 70 cut
    // across the units' boundary; one block of 300 does not.
    let dir = tempfile::tempdir().unwrap();
    let cfg = office_grid(dir.path(), 300, "", "csv = \"always\"");
    let mut runs = Vec::new();
    for (block, out) in [(70, "results-70"), (300, "results-300")] {
        let mut p = Project::from_config(&cfg).unwrap();
        p.simulation_mut().block_sensors = Some(block);
        p.set_output_dir(out);
        let plan = p.plan().unwrap();
        assert_eq!(plan.resources().block_sensors, block);
        let text = plan.describe();
        let blocks = 300usize.div_ceil(block);
        assert!(
            text.contains(&format!("{blocks} block")),
            "the plan names its blocks: {text}"
        );
        let mut obs = Blocks::default();
        plan.run(&mut obs).unwrap();
        assert_eq!(obs.seen.len(), blocks);
        runs.push((dir.path().join(out), obs));
    }
    for name in ["floor.ill.mtx", "floor.direct.ill.mtx", "floor.ill.csv"] {
        let a = std::fs::read(runs[0].0.join(name)).unwrap();
        let b = std::fs::read(runs[1].0.join(name)).unwrap();
        assert!(a == b, "{name} differs between blocks of 70 and of 300");
    }
    // The matrix is the one file Radiance's readers read, and the blocks
    // handed on for per-sensor metrics hold its columns.
    let (ill, h) = io::read(runs[0].0.join("floor.ill.mtx")).unwrap();
    let (direct, _) = io::read(runs[0].0.join("floor.direct.ill.mtx")).unwrap();
    assert_eq!(
        (h.rows, h.cols, h.ncomp),
        (Some(ill.rows()), Some(300), Some(1))
    );
    let steps = ill.rows();
    let mut covered = 0;
    for (first, n, values, d) in &runs[0].1.seen {
        assert_eq!(*first, covered);
        covered += n;
        let d = d.as_ref().expect("five-phase hands on the direct sun");
        for s in 0..*n {
            for t in 0..steps {
                assert_eq!(values[s * steps + t], ill.element(t, first + s)[0]);
                assert_eq!(d[s * steps + t], direct.element(t, first + s)[0]);
            }
        }
    }
    assert_eq!(covered, 300);
    let lit = (0..steps).filter(|&t| ill.element(t, 0)[0] > 0.0).count();
    assert!(lit > 0, "daylight reaches the first sensor");
}

#[test]
fn csv_auto_leaves_out_large_grids_with_a_notice_and_never_writes_none() {
    let dir = tempfile::tempdir().unwrap();
    // Auto, over the limit: the plan says so and lists no CSV.
    let cfg = office_grid(dir.path(), 10_001, "", "");
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let text = plan.describe();
    assert!(
        text.contains("10001 sensors, more than output.csv = \"auto\" writes as CSV (10000)"),
        "{text}"
    );
    assert!(!text.contains("floor.ill.csv"), "{text}");
    assert!(text.contains("floor.ill.mtx"), "{text}");
    // The estimate of the results is the two float matrices alone.
    let steps = plan.weather().records.len() as u64;
    let products = plan
        .resources()
        .stages
        .iter()
        .find(|s| s.name.starts_with("products of floor"))
        .unwrap();
    assert_eq!(products.results, 2 * (10_001 * steps * 4 + 256));

    // Never, on a small grid: the run writes the matrices only.
    let dir = tempfile::tempdir().unwrap();
    let cfg = office_grid(dir.path(), 30, "", "csv = \"never\"");
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    plan.run(&mut Blocks::default()).unwrap();
    let results = dir.path().join("results");
    assert!(results.join("floor.ill.mtx").exists());
    assert!(!results.join("floor.ill.csv").exists());
}

#[test]
fn peak_memory_does_not_grow_with_the_grid() {
    // With 0.75 GB the products take blocks of what fits: a grid ten
    // times larger has ten times the results and cache, not the memory.
    // (A year of weather: 8760 hours a sensor. The grids stay small
    // enough, 3 GB of estimated cache and results, that the plan's disk
    // check passes on a small test machine.)
    let mut peaks = Vec::new();
    for n in [1_000, 10_000] {
        let dir = tempfile::tempdir().unwrap();
        let cfg = office_grid_in(
            dir.path(),
            Weather::Year,
            n,
            "max_memory_gb = 0.75",
            "csv = \"never\"",
        );
        let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
        let r = plan.resources().clone();
        assert!(r.peak_memory <= r.memory_limit, "{r:?}");
        assert!(r.block_sensors > 0 && r.block_sensors < 1_000, "{r:?}");
        assert_eq!(r.block_sensors % 256, 0, "whole tracing units: {r:?}");
        let text = plan.describe();
        assert!(text.contains("estimates per stage"), "{text}");
        assert!(text.contains("tracing floor"), "{text}");
        peaks.push(r);
    }
    // Only the list of senders grows (tens of bytes a sensor), not the
    // hourly values (hundreds of kB a sensor).
    let growth = peaks[1].peak_memory - peaks[0].peak_memory;
    assert!(
        growth <= 100 * 9_000,
        "{growth} bytes more for 9,000 sensors"
    );
    assert_eq!(peaks[0].block_sensors, peaks[1].block_sensors);
    assert!(peaks[1].results > 9 * peaks[0].results);
    assert!(peaks[1].cache > 5 * peaks[0].cache);
}

#[test]
fn a_million_sensors_are_refused_for_disk_or_fit() {
    // Five-phase over a year: two float matrices of 8760 x 1,000,000,
    // 70 GB of results. Refused with the estimate where the disk is
    // smaller, planned within the memory setting where it is not.
    let dir = tempfile::tempdir().unwrap();
    copy_office(dir.path(), Weather::Year);
    std::fs::write(dir.path().join("grid.pts"), floor_grid(1_000_000, 1000)).unwrap();
    let cfg = dir.path().join("daylight.toml");
    std::fs::write(
        &cfg,
        "[site]\nweather = \"oakland.epw\"\n[scene]\nfiles = [\"office.rad\", \"window_blinds_bsdf.rad\"]\n\
         [[sensors]]\nname = \"floor\"\nfile = \"grid.pts\"\n\
         [simulation]\nbackend = \"cpu\"\npreset = \"draft\"\n[output]\ndirect_sun = true\n",
    )
    .unwrap();
    let results: u64 = 2 * (1_000_000 * 8760 * 4 + 256);
    let free = daylight::project::free_disk(dir.path()).expect("statvfs on Linux");
    match Project::from_config(&cfg).unwrap().plan() {
        Err(e) => {
            let e = e.to_string();
            assert!(free < results, "refused with {free} bytes free: {e}");
            assert!(e.contains("GB of disk"), "{e}");
            assert!(
                e.contains(&format!("results {:.1} GB", results as f64 / 1e9)),
                "{e}"
            );
            assert!(e.contains("output.dir"), "{e}");
        }
        Ok(plan) => {
            let r = plan.resources();
            assert!(r.disk_needed >= results && r.disk_needed <= free, "{r:?}");
            assert!(r.peak_memory <= r.memory_limit, "{r:?}");
            assert!(r.block_sensors < 1_000_000, "{r:?}");
        }
    }
    // Nothing was traced or written.
    assert!(!dir.path().join("results").exists());
}

#[test]
fn a_grid_whose_shared_part_does_not_fit_is_refused_naming_the_setting() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office_grid(dir.path(), 50, "max_memory_gb = 0.05", "");
    let e = Project::from_config(&cfg).unwrap().plan().err().unwrap();
    let e = e.to_string();
    assert!(e.contains("simulation.max_memory_gb"), "{e}");
    assert!(
        e.contains("not even one sensor") && e.contains("B of memory"),
        "{e}"
    );
}

#[test]
fn a_half_precision_cache_rounds_far_below_the_monte_carlo_noise() {
    // The same grid three times: float cache, half cache (same seed), and
    // float with another seed. Half precision must move the results by a
    // small fraction of what another seed moves them.
    let dir = tempfile::tempdir().unwrap();
    let cfg = office_grid(dir.path(), 40, "", "csv = \"never\"");
    let run = |out: &str, half: bool, seed: u64| -> Vec<f32> {
        let mut p = Project::from_config(&cfg).unwrap();
        if half {
            p.simulation_mut().cache_precision = daylight::project::config::CachePrecision::Half;
        }
        p.simulation_mut().seed = Some(seed);
        p.set_output_dir(out);
        let plan = p.plan().unwrap();
        plan.run(&mut Blocks::default()).unwrap();
        let (m, _) = io::read(dir.path().join(out).join("floor.ill.mtx")).unwrap();
        m.data().to_vec()
    };
    let float = run("float", false, 1);
    let half = run("half", true, 1);
    let other = run("seed2", false, 2);
    let rms = |a: &[f32], b: &[f32]| -> f64 {
        let s: f64 = a.iter().zip(b).map(|(x, y)| ((x - y) as f64).powi(2)).sum();
        (s / a.len() as f64).sqrt()
    };
    let (rounding, noise) = (rms(&half, &float), rms(&other, &float));
    assert!(noise > 0.0, "another seed changes the results");
    assert!(rounding > 0.0, "half precision is not float");
    assert!(
        rounding < 0.02 * noise,
        "half precision moves E by {rounding} lux rms, another seed by {noise}"
    );
    // The half cache files say so and are half the size.
    let size = |out: &str, stem: &str| -> u64 {
        std::fs::read_dir(dir.path().join(out).join("cache"))
            .unwrap()
            .map(|e| e.unwrap())
            .filter(|e| e.file_name().to_string_lossy().starts_with(stem))
            .map(|e| e.metadata().unwrap().len())
            .sum()
    };
    for stem in ["v-", "vd-", "cds-"] {
        let (f, h) = (size("float", stem), size("half", stem));
        // Half the data; the headers are the same.
        assert!(
            h * 100 <= f * 55 && h * 2 > f * 9 / 10,
            "{stem}: {h} bytes half, {f} float"
        );
    }
}
