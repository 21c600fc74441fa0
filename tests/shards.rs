//! A plan's units in shards on one shared cache (issue 19): `daylight
//! plan --json | --shards N`, `daylight run --shard I/N | --unit KEY`,
//! `daylight status`, two writers of one unit, a killed writer's
//! temporary, and bad input refused with nothing written.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use daylight::Project;
use daylight_testkit::Quiet;

use crate::harness::{daylight, files_in, stderr};

/// The office (five-phase: skies, V, Vd, Cds, D, Dd, D . S, Dd . Sd, the
/// product) on the three-day weather at a cheap setting.
pub(crate) fn office(dir: &Path) -> PathBuf {
    crate::run::office(
        dir,
        &format!("{}[output]\ndirect_sun = true\n", crate::run::FAST),
    )
}

/// Every file under `dir` (relative names) with its bytes, but the cache,
/// the Slurm scripts and logs, and the summaries (they hold timings).
pub(crate) fn results(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().display().to_string();
            if ["cache", "slurm", "summary.json", "summary.txt"].contains(&rel.as_str()) {
                continue;
            }
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// Asserts that two results folders hold the same files, byte for byte
/// (summaries excepted).
pub(crate) fn assert_same_results(ours: &Path, reference: &Path) {
    let (a, b) = (results(ours), results(reference));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    assert!(a.contains_key("desks.ill.mtx"), "{:?}", a.keys());
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{name} differs from the single run's");
    }
}

/// The temporary files left under `dir` (any depth).
pub(crate) fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(temporaries(&p));
        } else if e.file_name().to_string_lossy().ends_with(".tmp") {
            out.push(p);
        }
    }
    out
}

/// Runs the single-machine reference of `cfg` and moves its results to
/// `reference/` beside it.
pub(crate) fn single_run(cfg: &Path) -> PathBuf {
    let dir = cfg.parent().unwrap();
    let o = daylight(dir, &["run", "-q", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = dir.join("reference");
    std::fs::rename(dir.join("results"), &reference).unwrap();
    reference
}

#[test]
fn four_shards_and_a_plain_run_give_the_single_runs_results_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let reference = single_run(&cfg);
    let c = cfg.to_str().unwrap();
    for i in 1..=4 {
        let o = daylight(dir.path(), &["run", "-q", "--shard", &format!("{i}/4"), c]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // The shards published nothing: the results folder holds the cache only.
    assert_eq!(files_in(&dir.path().join("results")), ["cache"]);
    // Every independent unit is cached, each exactly once.
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let independent: Vec<_> = plan
        .units()
        .iter()
        .filter(|u| daylight::project::is_independent(&u.kind))
        .collect();
    assert!(independent.len() >= 7, "{}", independent.len());
    assert!(independent.iter().all(|u| u.cached));
    let mut dealt: Vec<usize> = plan.shard_assignment(4).concat();
    dealt.sort_unstable();
    let want: Vec<usize> = (0..plan.units().len())
        .filter(|&i| daylight::project::is_independent(&plan.units()[i].kind))
        .collect();
    assert_eq!(dealt, want, "the shards cover every independent unit once");
    // The final run traces nothing: only D . S and the products run.
    let o = daylight(dir.path(), &["run", "--json", c]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for st in summary["stages"].as_array().unwrap() {
        let stage = st["stage"].as_str().unwrap();
        let computed = !st["cached"].as_bool().unwrap();
        let gather = stage.starts_with("D . S")
            || stage.starts_with("Dd . Sd")
            || stage.starts_with("annual illuminance");
        assert!(!computed || gather, "{stage} computed by the final run");
    }
    assert_same_results(&dir.path().join("results"), &reference);
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn the_plan_as_json_names_every_unit_its_inputs_and_costs() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let o = daylight(dir.path(), &["plan", "--json", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["schema"], "daylight-plan");
    assert_eq!(j["version"], daylight::project::PLAN_JSON_VERSION);
    assert_eq!(j["method"], "five-phase");
    let units = j["units"].as_array().unwrap();
    let by_key: BTreeMap<&str, &serde_json::Value> = units
        .iter()
        .map(|u| (u["key"].as_str().unwrap(), u))
        .collect();
    assert_eq!(by_key.len(), units.len(), "keys are unique");
    let of_kind =
        |k: &str| -> Vec<&serde_json::Value> { units.iter().filter(|u| u["kind"] == k).collect() };
    // D . S reads D and S; the product reads the grid's V, Vd, Cds and
    // both D . S; independent units read nothing.
    let ds = of_kind("ds")[0];
    let inputs: Vec<&str> = ds["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| by_key[k.as_str().unwrap()]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(inputs, ["sky", "d"]);
    let product = of_kind("product")[0];
    let mut kinds: Vec<&str> = product["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| by_key[k.as_str().unwrap()]["kind"].as_str().unwrap())
        .collect();
    kinds.sort_unstable();
    assert_eq!(kinds, ["cds", "ds", "dsd", "v", "vd"]);
    // Its dependencies reach the skies and D behind D . S.
    assert_eq!(product["dependencies"].as_array().unwrap().len(), 9);
    for u in units {
        let independent = u["independent"].as_bool().unwrap();
        assert_eq!(independent, u["inputs"].as_array().unwrap().is_empty());
        assert!(u["cost_s"].as_f64().unwrap() > 0.0, "{u}");
        if u["kind"] != "product" {
            let out = u["outputs"][0].as_str().unwrap();
            let key = u["key"].as_str().unwrap();
            assert!(
                out.ends_with(&format!("cache/{}-{key}.mtx", u["kind"].as_str().unwrap())),
                "{out}"
            );
        }
    }
    // The totals are the units' costs.
    let sum: f64 = units.iter().map(|u| u["cost_s"].as_f64().unwrap()).sum();
    assert!((j["total_s"].as_f64().unwrap() - sum).abs() < 1e-9);
}

#[test]
fn plan_shards_prints_the_speed_up_of_one_to_n_shards() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let o = daylight(
        dir.path(),
        &["plan", "--shards", "64", cfg.to_str().unwrap()],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .map(|l| {
            l.split_whitespace()
                .map(|w| w.trim_end_matches('x').parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 64, "{text}");
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let total: f64 = plan.units().iter().map(|u| u.cost_s).sum();
    let largest = plan
        .units()
        .iter()
        .filter(|u| daylight::project::is_independent(&u.kind))
        .map(|u| u.cost_s)
        .fold(0.0, f64::max);
    let independent: f64 = plan
        .units()
        .iter()
        .filter(|u| daylight::project::is_independent(&u.kind))
        .map(|u| u.cost_s)
        .sum();
    let table = plan.speedups(64);
    for (n, (r, x)) in rows.iter().zip(&table).enumerate() {
        // The printed line is the library's row, to its printed digits.
        assert_eq!(r[0] as usize, n + 1);
        assert_eq!(x.shards, n + 1);
        for (printed, value) in [
            (r[1], x.makespan_s),
            (r[2], x.gather_s),
            (r[3], x.wall_s),
            (r[4], x.speedup),
        ] {
            assert!(
                (printed - value).abs() <= 0.005 + 1e-9,
                "{r:?} against {x:?}"
            );
        }
        // wall = the largest shard + the gather; speed-up = total / wall;
        // no shard below the largest unit; more shards never slower.
        assert!((x.makespan_s + x.gather_s - x.wall_s).abs() < 1e-12);
        assert!((total / x.wall_s - x.speedup).abs() < 1e-12);
        assert!(x.makespan_s >= largest - 1e-12 && x.makespan_s <= independent + 1e-12);
        if n > 0 {
            assert!(x.wall_s <= table[n - 1].wall_s + 1e-12, "{x:?}");
        }
    }
    assert!(
        (table[0].makespan_s - independent).abs() < 1e-9,
        "one shard does all"
    );
    assert!(
        (table[0].speedup - 1.0).abs() < 1e-9,
        "one shard is one machine"
    );
    let cp = plan.plan_json().critical_path_s;
    assert!(
        (rows[63][3] - cp).abs() < 0.02,
        "{} against {cp}",
        rows[63][3]
    );
}

#[test]
fn status_counts_the_cached_units_per_kind() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let c = cfg.to_str().unwrap();
    let o = daylight(dir.path(), &["run", "-q", "--shard", "1/2", c]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = daylight(dir.path(), &["status", "--json", c]);
    assert!(o.status.success(), "{}", stderr(&o));
    let st: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
    // Shard 1 of 2's units, by kind, against the cache folder itself.
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let mine = &plan.shard_assignment(2)[0];
    let cache = dir.path().join("results/cache");
    let files = files_in(&cache);
    for k in &st {
        let kind = k["kind"].as_str().unwrap();
        let want = mine
            .iter()
            .filter(|&&i| daylight::project::kind_name(&plan.units()[i].kind) == kind)
            .count();
        assert_eq!(k["cached"].as_u64().unwrap() as usize, want, "{kind}");
        let on_disk = files
            .iter()
            .filter(|f| f.starts_with(&format!("{kind}-")))
            .count();
        assert_eq!(on_disk, want, "{kind}: {files:?}");
    }
    let o = daylight(dir.path(), &["status", c]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("independent units to compute"), "{text}");
}

/// Two writers of one unit at once, as two shards that overlap (a
/// resubmitted array beside the first): threads of one process, then two
/// processes, each leave one whole cache file, the one a single writer
/// leaves, and no temporary.
#[test]
fn two_writers_of_one_unit_leave_one_valid_cache_file() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let cds = plan
        .units()
        .iter()
        .find(|u| daylight::project::kind_name(&u.kind) == "cds")
        .unwrap()
        .clone();
    let file = dir
        .path()
        .join(format!("results/cache/cds-{}.mtx", cds.key));
    // One writer alone: the reference bytes.
    plan.run_unit(&cds.key, &mut Quiet).unwrap();
    let alone = std::fs::read(&file).unwrap();
    std::fs::remove_file(&file).unwrap();

    // Two threads, each with its own plan (so neither sees the other's
    // file as cached when it starts), released together.
    let barrier = std::sync::Barrier::new(2);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                let p = Project::from_config(&cfg).unwrap().plan().unwrap();
                barrier.wait();
                let r = p.run_unit(&cds.key, &mut Quiet).unwrap();
                assert_eq!(r.stages.len(), 1);
            });
        }
    });
    assert_eq!(std::fs::read(&file).unwrap(), alone);
    assert!(temporaries(dir.path()).is_empty());
    std::fs::remove_file(&file).unwrap();

    // Two processes.
    let spawn = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_daylight"))
            .args(["run", "-q", "--unit", &cds.key, cfg.to_str().unwrap()])
            .spawn()
            .unwrap()
    };
    let (mut a, mut b) = (spawn(), spawn());
    assert!(a.wait().unwrap().success());
    assert!(b.wait().unwrap().success());
    assert_eq!(std::fs::read(&file).unwrap(), alone);
    let (m, _) = daylight::matrix::io::read(&file).unwrap();
    assert_eq!(m.cols(), plan.suns().len() + 1);
    assert!(temporaries(dir.path()).is_empty());
}

/// A writer killed before its rename leaves its temporary; the next run
/// (a shard, or the plain run) removes it, as its process is gone, and
/// keeps a live writer's.
#[test]
fn a_killed_writers_temporary_is_removed_by_a_later_run() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let cache = dir.path().join("results/cache");
    std::fs::create_dir_all(&cache).unwrap();
    let host = daylight::files::host_name();
    // A process that writes half a temporary file under its own name and
    // is killed (SIGKILL: no clean-up of its own).
    let mut child = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "printf '#?RADIANCE\\nNROWS=' > {}/.daylight-{host}-$$-k1ll3d.tmp; exec sleep 60",
            cache.display()
        ))
        .spawn()
        .unwrap();
    let killed = cache.join(format!(".daylight-{host}-{}-k1ll3d.tmp", child.id()));
    let t0 = std::time::Instant::now();
    while !killed.exists() {
        assert!(t0.elapsed().as_secs() < 10, "the writer never wrote");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // A live writer's (this test process).
    let live = cache.join(format!(".daylight-{host}-{}-l1v3.tmp", std::process::id()));
    std::fs::write(&live, "x").unwrap();
    let o = daylight(
        dir.path(),
        &["run", "-q", "--shard", "1/4", cfg.to_str().unwrap()],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!killed.exists(), "the killed writer's temporary is removed");
    assert!(live.exists(), "a live writer's temporary is kept");
    std::fs::remove_file(&live).unwrap();
    // The plain run cleans too.
    std::fs::write(&killed, "x").unwrap();
    let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn bad_shards_unknown_units_and_an_unwritable_cache_are_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let c = cfg.to_str().unwrap();
    let before = files_in(dir.path());
    let cases: &[(&[&str], &str)] = &[
        (
            &["--shard", "5/4"],
            "--shard \"5/4\": I must be from 1 to N = 4",
        ),
        (&["--shard", "0/0"], "--shard \"0/0\": N must be at least 1"),
        (&["--shard", "0/4"], "shards are counted from 1"),
        (&["--shard", "two"], "expected I/N"),
        (&["--shard", "auto"], "not in an array job"),
        (
            &["--unit", "0123456789abcdef"],
            "no unit has the key \"0123456789abcdef\"",
        ),
        (&["--unit", "abc"], "no unit has the key \"abc\""),
    ];
    for (args, want) in cases {
        let mut a = vec!["run"];
        a.extend_from_slice(args);
        a.push(c);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_daylight"))
            .args(&a)
            .current_dir(dir.path())
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("AWS_BATCH_JOB_ARRAY_INDEX")
            .env_remove("JOB_COMPLETION_INDEX")
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?}");
        let err = stderr(&o);
        assert!(err.contains(want), "{args:?}: expected {want:?} in {err}");
        assert_eq!(files_in(dir.path()), before, "{args:?}: nothing is written");
    }
    // A product is made by the whole run only.
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let product = &plan.units().last().unwrap().key;
    let o = daylight(dir.path(), &["run", "--unit", product, c]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("the products are made by"),
        "{}",
        stderr(&o)
    );
    assert_eq!(files_in(dir.path()), before);

    // A cache folder that cannot be written: read-only; as root (where
    // permissions do not stop a write) a file where the folder should be.
    let results = dir.path().join("results");
    std::fs::create_dir_all(results.join("cache")).unwrap();
    let cache = results.join("cache");
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&cache, std::fs::Permissions::from_mode(0o555)).unwrap();
    }
    let root = std::fs::write(cache.join("probe"), "x").is_ok();
    if root {
        std::fs::remove_file(cache.join("probe")).unwrap();
        std::fs::remove_dir(&cache).unwrap();
        std::fs::write(&cache, "not a folder").unwrap();
    }
    let before = (files_in(dir.path()), files_in(&results));
    let o = daylight(dir.path(), &["run", "--shard", "1/4", c]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains(&format!(
            "{}: the cache folder is not writable",
            cache.display()
        )),
        "{err}"
    );
    assert_eq!((files_in(dir.path()), files_in(&results)), before);
    if !root {
        assert!(files_in(&cache).is_empty());
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&cache, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}

#[test]
fn submit_slurm_dry_run_writes_an_array_and_a_gather_script() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let o = daylight(
        dir.path(),
        &[
            "submit",
            "slurm",
            "daylight.toml",
            "--shards",
            "4",
            "--partition",
            "compute",
            "--time",
            "00:30:00",
            "--mem",
            "4G",
            "--cpus",
            "2",
            "--dry-run",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let slurm = dir.path().join("results/slurm");
    let array = std::fs::read_to_string(slurm.join("shards.sbatch")).unwrap();
    let gather = std::fs::read_to_string(slurm.join("gather.sbatch")).unwrap();
    // The running binary and the config by their absolute paths.
    let exe = std::fs::canonicalize(env!("CARGO_BIN_EXE_daylight")).unwrap();
    let cfg = std::fs::canonicalize(&cfg).unwrap();
    let (exe, cfg) = (exe.display(), cfg.display());
    assert!(
        array.contains(&format!("\nexec {exe} run --quiet --shard auto {cfg}\n")),
        "{array}"
    );
    assert!(
        gather.contains(&format!("\nexec {exe} run --quiet {cfg}\n")),
        "{gather}"
    );
    for want in [
        "#SBATCH --array=1-4\n",
        "#SBATCH --partition=compute\n",
        "#SBATCH --time=00:30:00\n",
        "#SBATCH --mem=4G\n",
        "#SBATCH --cpus-per-task=2\n",
    ] {
        assert!(array.contains(want), "{want:?} in {array}");
    }
    assert!(!gather.contains("--array"), "{gather}");
    // Nothing was submitted, nothing computed.
    assert_eq!(files_in(&dir.path().join("results")), ["slurm"]);
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.contains("--dependency=afterok:$id"), "{out}");
}

/// `--unit` of a D . S: its factors (D, S) are computed and cached on the
/// way, and the file is the whole run's, byte for byte.
#[test]
fn a_daylight_sky_unit_alone_computes_its_factors_and_equals_the_runs() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let reference = single_run(&cfg);
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let json = plan.plan_json();
    let ds = json.units.iter().find(|u| u.kind == "ds").unwrap();
    let o = daylight(
        dir.path(),
        &["run", "-q", "--unit", &ds.key[..10], cfg.to_str().unwrap()],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let cache = dir.path().join("results/cache");
    let mut want: Vec<String> = std::iter::once(ds)
        .chain(json.units.iter().filter(|u| ds.inputs.contains(&u.key)))
        .map(|u| format!("{}-{}.mtx", u.kind, u.key))
        .collect();
    want.sort();
    assert_eq!(files_in(&cache), want);
    let name = format!("ds-{}.mtx", ds.key);
    assert_eq!(
        std::fs::read(cache.join(&name)).unwrap(),
        std::fs::read(reference.join("cache").join(&name)).unwrap()
    );
}

/// The results folder's lock names its host: a lock of another host
/// (a gather on a shared file system) is not taken over, one of this
/// host whose process is gone is.
#[test]
fn a_results_lock_of_another_host_holds_and_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let results = dir.path().join("results");
    std::fs::create_dir_all(&results).unwrap();
    let lock = results.join(".daylight.lock");
    std::fs::write(&lock, "4194303999 some-other-host\n").unwrap();
    let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("another daylight run (process 4194303999 on some-other-host)"),
        "{err}"
    );
    assert!(!results.join("desks.ill.mtx").exists());
    let host = daylight::files::host_name();
    std::fs::write(&lock, format!("4194303999 {host}\n")).unwrap();
    let o = daylight(dir.path(), &["run", "-q", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!lock.exists());
}
