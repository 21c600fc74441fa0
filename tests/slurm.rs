//! `daylight submit slurm` on a real one-node Slurm cluster
//! (tests/slurm/cluster.sh: slurmctld, slurmd and munged on loopback, in a
//! temporary folder): the office in 4 shards and a gather job gives the
//! single-machine run's results byte for byte; a shard cancelled midway
//! and the run submitted again gives them too, with no temporary left.
//!
//! Needs Debian's slurm-wlm and munge, and root (slurmd). Without them the
//! tests print a skip line and pass, unless `DAYLIGHT_REQUIRE_SLURM=1`
//! (CI), which makes a missing cluster a failure.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use daylight::cluster::{JobId, Slurm};

use crate::harness::stderr;
use crate::shards::{assert_same_results, office, single_run, temporaries};

/// One cluster at a time: its ports are fixed.
static CLUSTER: Mutex<()> = Mutex::new(());

/// A running test cluster, stopped when dropped.
struct Cluster {
    dir: tempfile::TempDir,
    conf: PathBuf,
    _one: std::sync::MutexGuard<'static, ()>,
}

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/slurm/cluster.sh")
}

impl Cluster {
    /// Starts the cluster, or says why not: `None` (a skip) unless
    /// DAYLIGHT_REQUIRE_SLURM=1, which panics instead.
    fn start_or_skip(test: &str) -> Option<Cluster> {
        let missing: Vec<&str> = ["slurmctld", "slurmd", "sbatch", "munged", "mungekey"]
            .into_iter()
            .filter(|p| {
                !Command::new("sh")
                    .args(["-c", &format!("command -v {p}")])
                    .output()
                    .is_ok_and(|o| o.status.success())
            })
            .collect();
        let root = Command::new("id")
            .arg("-u")
            .output()
            .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
        let why = if !missing.is_empty() {
            Some(format!(
                "{} not installed (apt-get install -y slurm-wlm munge)",
                missing.join(", ")
            ))
        } else if !root {
            Some("not root (slurmd must start the jobs)".to_string())
        } else {
            None
        };
        if let Some(why) = why {
            if std::env::var("DAYLIGHT_REQUIRE_SLURM").as_deref() == Ok("1") {
                panic!("{test}: DAYLIGHT_REQUIRE_SLURM=1 but {why}");
            }
            eprintln!("{test}: skipped: {why}");
            return None;
        }
        let one = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
        let dir = tempfile::tempdir().unwrap();
        let o = Command::new("bash")
            .arg(script())
            .arg("start")
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "cluster.sh start: {}{}",
            String::from_utf8_lossy(&o.stdout),
            stderr(&o)
        );
        let conf = dir.path().join("slurm.conf");
        Some(Cluster {
            dir,
            conf,
            _one: one,
        })
    }

    /// The library's client of this cluster.
    fn slurm(&self) -> Slurm {
        Slurm {
            conf: Some(self.conf.clone()),
        }
    }

    /// Each job's (array task's) id and state.
    fn states(&self, id: &str) -> Vec<(String, String)> {
        self.slurm()
            .job_states(&JobId(id.to_string()))
            .unwrap()
            .into_iter()
            .map(|(j, s)| (j.0, s))
            .collect()
    }

    /// Waits until every job of `id` has ended; their states.
    fn wait(&self, id: &str, limit: Duration) -> Vec<(String, String)> {
        let t0 = Instant::now();
        loop {
            let st = self.states(id);
            let done = st.iter().all(|(_, s)| {
                !matches!(
                    s.as_str(),
                    "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING"
                )
            });
            if done && !st.is_empty() {
                return st;
            }
            assert!(
                t0.elapsed() < limit,
                "job {id} still running after {limit:?}: {st:?}\n{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(250));
        }
    }

    fn logs(&self) -> String {
        let log = self.dir.path().join("log");
        ["slurmctld.log", "slurmd.log"]
            .iter()
            .map(|f| {
                let t = std::fs::read_to_string(log.join(f)).unwrap_or_default();
                let tail: Vec<&str> = t.lines().rev().take(15).collect();
                format!(
                    "{f}:\n{}",
                    tail.into_iter().rev().collect::<Vec<_>>().join("\n")
                )
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// `daylight submit slurm CFG --shards N`: the array's and the gather's ids.
    fn submit(&self, cfg: &Path, shards: usize) -> (String, String) {
        let o = Command::new(env!("CARGO_BIN_EXE_daylight"))
            .args(["submit", "slurm", cfg.to_str().unwrap(), "--shards"])
            .arg(shards.to_string())
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap();
        assert!(o.status.success(), "daylight submit: {}", stderr(&o));
        let text = String::from_utf8(o.stdout).unwrap();
        let id = |what: &str| -> String {
            text.lines()
                .find_map(|l| l.strip_prefix(what))
                .and_then(|l| l.split_whitespace().next())
                .unwrap_or_else(|| panic!("no {what:?} in {text}"))
                .to_string()
        };
        (id("shards: job "), id("gather: job "))
    }
}

impl Cluster {
    /// Stops the cluster and checks that its daemons are gone and its
    /// runtime files removed.
    fn stop_and_check(self) {
        let pids: Vec<u32> = ["munged", "slurmctld", "slurmd"]
            .iter()
            .map(|d| {
                std::fs::read_to_string(self.dir.path().join(format!("{d}.pid")))
                    .unwrap_or_else(|e| panic!("{d}.pid: {e}"))
                    .trim()
                    .parse()
                    .unwrap()
            })
            .collect();
        let o = Command::new("bash")
            .arg(script())
            .arg("stop")
            .arg(self.dir.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "cluster.sh stop: {}", stderr(&o));
        for p in pids {
            assert!(
                !Path::new(&format!("/proc/{p}")).exists(),
                "process {p} still runs"
            );
        }
        for d in [
            "state",
            "spool",
            "munge",
            "munged.pid",
            "slurmctld.pid",
            "slurmd.pid",
        ] {
            assert!(!self.dir.path().join(d).exists(), "{d} left");
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(script())
            .arg("stop")
            .arg(self.dir.path())
            .status();
    }
}

/// The logs of the shards and the gather, for a failure's message.
fn job_logs(cfg: &Path) -> String {
    let dir = cfg.parent().unwrap().join("results/slurm");
    let mut s = String::new();
    for f in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
        if f.file_name().to_string_lossy().ends_with(".log") {
            s += &format!(
                "{}:\n{}\n",
                f.file_name().to_string_lossy(),
                std::fs::read_to_string(f.path()).unwrap_or_default()
            );
        }
    }
    s
}

fn assert_completed(states: &[(String, String)], cfg: &Path) {
    assert!(
        states.iter().all(|(_, s)| s == "COMPLETED"),
        "{states:?}\n{}",
        job_logs(cfg)
    );
}

const LIMIT: Duration = Duration::from_secs(600);

#[test]
fn slurm_four_shards_and_a_gather_give_the_single_runs_results_byte_for_byte() {
    let Some(cluster) = Cluster::start_or_skip("slurm_four_shards") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let reference = single_run(&cfg);
    let (array, gather) = cluster.submit(&cfg, 4);
    let gathered = cluster.wait(&gather, LIMIT);
    assert_completed(&gathered, &cfg);
    let shards = cluster.states(&array);
    assert_eq!(shards.len(), 4, "{shards:?}");
    assert_completed(&shards, &cfg);
    assert_same_results(&dir.path().join("results"), &reference);
    assert!(temporaries(dir.path()).is_empty());
    cluster.stop_and_check();
}

#[test]
fn slurm_a_shard_cancelled_midway_and_resubmitted_gives_the_same_results() {
    let Some(cluster) = Cluster::start_or_skip("slurm_cancelled_shard") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(dir.path());
    let reference = single_run(&cfg);
    let (array, gather) = cluster.submit(&cfg, 4);
    // The first task seen running is cancelled at once (mid-plan or
    // mid-trace: a shard of the office takes a second or two here).
    let t0 = Instant::now();
    let victim = loop {
        if let Some((job, _)) = cluster
            .states(&array)
            .into_iter()
            .find(|(_, s)| s == "RUNNING")
        {
            break job;
        }
        assert!(
            t0.elapsed() < LIMIT,
            "no shard ever ran\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    cluster.slurm().scancel(&JobId(victim.clone())).unwrap();
    let shards = cluster.wait(&array, LIMIT);
    let cancelled: Vec<_> = shards.iter().filter(|(_, s)| s != "COMPLETED").collect();
    eprintln!("cancelled {victim}: {shards:?}");
    if cancelled.is_empty() {
        eprintln!("note: {victim} finished before scancel reached it");
    } else {
        // The gather never starts (afterok): cancel it.
        let g = cluster.states(&gather);
        assert!(
            g.iter().all(|(_, s)| s == "PENDING" || s == "CANCELLED"),
            "{g:?}"
        );
        cluster.slurm().scancel(&JobId(gather.clone())).unwrap();
        assert!(!dir.path().join("results/desks.ill.mtx").exists());
    }
    // Submitted again: the finished shards' units are cached, the
    // cancelled shard's are computed, the gather runs.
    let (_, gather) = cluster.submit(&cfg, 4);
    let gathered = cluster.wait(&gather, LIMIT);
    assert_completed(&gathered, &cfg);
    assert_same_results(&dir.path().join("results"), &reference);
    assert_eq!(temporaries(dir.path()), Vec::<PathBuf>::new());
}
