//! Batch schedulers, driven through their own commands: today Slurm
//! (`sbatch`, `scontrol`, `scancel`), against the cluster the environment
//! names or a given `slurm.conf` ([`Slurm`]).
//!
//! A run in shards is two jobs: an array job of N tasks, each running one
//! shard's command (`daylight run --shard auto CONFIG`, which reads its
//! index from `SLURM_ARRAY_TASK_ID`), and a gather job that starts only
//! when every task succeeded (`--dependency=afterok:<array id>`) and runs
//! the final command (`daylight run CONFIG`). [`SlurmJobs`] writes the
//! two batch scripts and submits them; nothing here knows what the
//! commands compute.
//!
//! Errors are typed ([`ClusterError`]): a command that is not installed,
//! one that failed (with its standard error), an answer that could not be
//! read, a script that could not be written.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What went wrong talking to the scheduler.
#[derive(Debug, thiserror::Error)]
pub enum ClusterError {
    /// The command is not on PATH.
    #[error("{program}: not found (is Slurm installed, and its client commands on PATH?)")]
    NotInstalled {
        /// The command.
        program: String,
    },
    /// The command ran and failed.
    #[error("{command}: exit status {status}: {stderr}")]
    Failed {
        /// The command line.
        command: String,
        /// Its exit status (-1: killed by a signal).
        status: i32,
        /// What it printed on standard error.
        stderr: String,
    },
    /// Its output could not be read.
    #[error("{command}: unexpected output {output:?}")]
    Parse {
        /// The command line.
        command: String,
        /// What it printed.
        output: String,
    },
    /// A batch script could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The job asked for is not one Slurm can run.
    #[error("{0}")]
    Invalid(String),
}

/// A Slurm job id as `sbatch --parsable` prints it (the cluster name, if
/// any, dropped).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JobId(pub String);

impl std::fmt::Display for JobId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The resources of each task, as sbatch's options; `None` leaves the
/// cluster's default.
#[derive(Clone, Debug, Default)]
pub struct Resources {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (`MM`, `HH:MM:SS`, `D-HH`, ...).
    pub time: Option<String>,
    /// `--mem` (`4G`, `500M`).
    pub mem: Option<String>,
    /// `--cpus-per-task`.
    pub cpus: Option<u32>,
}

/// An array job of shards and its gather job.
#[derive(Clone, Debug)]
pub struct SlurmJobs {
    /// The jobs' name (`--job-name`; the gather's is `<name>-gather`).
    pub name: String,
    /// Tasks of the array (`--array=1-N`: `SLURM_ARRAY_TASK_MIN` is 1).
    pub shards: usize,
    /// The command line of each task (program first), run in `workdir`.
    pub shard_command: Vec<String>,
    /// The command line of the gather job.
    pub gather_command: Vec<String>,
    /// Where the tasks run (`--chdir`).
    pub workdir: PathBuf,
    /// Where the scripts and the jobs' logs go.
    pub dir: PathBuf,
    /// Each task's resources (the gather job's too).
    pub resources: Resources,
}

/// The scripts written by [`SlurmJobs::write`].
#[derive(Clone, Debug)]
pub struct Scripts {
    /// The array job's script.
    pub array: PathBuf,
    /// The gather job's script.
    pub gather: PathBuf,
}

/// The ids of a submitted run.
#[derive(Clone, Debug)]
pub struct Submitted {
    /// The array job.
    pub array: JobId,
    /// The gather job, after it.
    pub gather: JobId,
}

/// A word for a POSIX shell: as is when it has only safe characters,
/// else in single quotes.
pub fn shell_quote(word: &str) -> String {
    let safe = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if safe {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

impl SlurmJobs {
    fn header(&self, name: &str, log: &str) -> Result<String, ClusterError> {
        let mut s = String::from("#!/bin/sh\n");
        let line = |s: &mut String, opt: &str, v: &str| -> Result<(), ClusterError> {
            if v.contains('\n') {
                return Err(ClusterError::Invalid(format!(
                    "--{opt} {v:?}: a line break in an sbatch option"
                )));
            }
            let _ = writeln!(s, "#SBATCH --{opt}={v}");
            Ok(())
        };
        line(&mut s, "job-name", name)?;
        line(&mut s, "chdir", &self.workdir.display().to_string())?;
        line(&mut s, "output", &self.dir.join(log).display().to_string())?;
        let r = &self.resources;
        if let Some(p) = &r.partition {
            line(&mut s, "partition", p)?;
        }
        if let Some(t) = &r.time {
            line(&mut s, "time", t)?;
        }
        if let Some(m) = &r.mem {
            line(&mut s, "mem", m)?;
        }
        if let Some(c) = r.cpus {
            line(&mut s, "cpus-per-task", &c.to_string())?;
        }
        Ok(s)
    }

    fn command(words: &[String]) -> String {
        let line: Vec<String> = words.iter().map(|w| shell_quote(w)).collect();
        format!("exec {}\n", line.join(" "))
    }

    /// The array job's script: `#SBATCH --array=1-N`, one task per shard.
    pub fn array_script(&self) -> Result<String, ClusterError> {
        if self.shards == 0 {
            return Err(ClusterError::Invalid("--shards must be at least 1".into()));
        }
        let mut s = self.header(&self.name, "shard-%a.log")?;
        let _ = writeln!(s, "#SBATCH --array=1-{}", self.shards);
        s.push_str(
            "# Each task is one shard: the command reads SLURM_ARRAY_TASK_ID,\n\
             # SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT.\n",
        );
        s.push_str(&Self::command(&self.shard_command));
        Ok(s)
    }

    /// The gather job's script (its dependency is given at submission,
    /// once the array's id is known).
    pub fn gather_script(&self) -> Result<String, ClusterError> {
        let mut s = self.header(&format!("{}-gather", self.name), "gather.log")?;
        s.push_str("# Submitted with --dependency=afterok:<the array job>.\n");
        s.push_str(&Self::command(&self.gather_command));
        Ok(s)
    }

    /// Writes both scripts into `dir` (made if missing).
    pub fn write(&self) -> Result<Scripts, ClusterError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| ClusterError::Io { path, source }
        };
        std::fs::create_dir_all(&self.dir).map_err(io(&self.dir))?;
        let scripts = Scripts {
            array: self.dir.join("shards.sbatch"),
            gather: self.dir.join("gather.sbatch"),
        };
        std::fs::write(&scripts.array, self.array_script()?).map_err(io(&scripts.array))?;
        std::fs::write(&scripts.gather, self.gather_script()?).map_err(io(&scripts.gather))?;
        Ok(scripts)
    }

    /// Writes the scripts and submits them to `slurm`: the array, then
    /// the gather with `--dependency=afterok:<array>`.
    pub fn submit(&self, slurm: &Slurm) -> Result<(Scripts, Submitted), ClusterError> {
        let scripts = self.write()?;
        let array = slurm.sbatch(&scripts.array, None)?;
        let gather = match slurm.sbatch(&scripts.gather, Some(&array)) {
            Ok(g) => g,
            Err(e) => {
                // No gather: the array alone would only fill the cache.
                let _ = slurm.scancel(&array);
                return Err(e);
            }
        };
        Ok((scripts, Submitted { array, gather }))
    }
}

/// The Slurm cluster the client commands talk to: the one their
/// environment names (`SLURM_CONF`, else /etc/slurm/slurm.conf), or the
/// configuration file `conf` (a test cluster, tests/slurm/cluster.sh).
#[derive(Clone, Debug, Default)]
pub struct Slurm {
    /// `SLURM_CONF` for the commands; `None` leaves the environment's.
    pub conf: Option<PathBuf>,
}

impl Slurm {
    /// Runs `program args` against this cluster, returning its standard
    /// output.
    fn run(&self, program: &str, args: &[String]) -> Result<String, ClusterError> {
        run(program, args, self.conf.as_deref())
    }

    /// `sbatch --parsable [--dependency=afterok:AFTER] SCRIPT`: the job's id.
    pub fn sbatch(&self, script: &Path, after: Option<&JobId>) -> Result<JobId, ClusterError> {
        let mut args = vec!["--parsable".to_string()];
        if let Some(a) = after {
            args.push(format!("--dependency=afterok:{a}"));
        }
        args.push(script.display().to_string());
        let out = self.run("sbatch", &args)?;
        parse_job_id(&out).ok_or_else(|| ClusterError::Parse {
            command: format!("sbatch {}", args.join(" ")),
            output: out,
        })
    }

    /// `scancel ID` (an array task: `ID_TASK`).
    pub fn scancel(&self, id: &JobId) -> Result<(), ClusterError> {
        self.run("scancel", std::slice::from_ref(&id.0)).map(|_| ())
    }

    /// A job's (or each of an array's tasks') id and state as Slurm names
    /// it (`PENDING`, `RUNNING`, `COMPLETED`, `FAILED`, `CANCELLED`, ...),
    /// from `scontrol -o show job` (which needs no accounting database;
    /// Slurm keeps a finished job for `MinJobAge` seconds). An array's
    /// tasks are `ARRAY_TASK`.
    pub fn job_states(&self, id: &JobId) -> Result<Vec<(JobId, String)>, ClusterError> {
        let out = self.run(
            "scontrol",
            &["-o".into(), "show".into(), "job".into(), id.0.clone()],
        )?;
        parse_job_states(&out).ok_or_else(|| ClusterError::Parse {
            command: format!("scontrol -o show job {id}"),
            output: out,
        })
    }
}

/// The ids and states of `scontrol -o show job`'s lines (one a job).
pub fn parse_job_states(output: &str) -> Option<Vec<(JobId, String)>> {
    let mut states = Vec::new();
    for line in output.lines().filter(|l| !l.trim().is_empty()) {
        let field = |key: &str| {
            line.split_whitespace()
                .find_map(|w| w.strip_prefix(key))
                .map(str::to_string)
        };
        let job = match (field("ArrayJobId="), field("ArrayTaskId=")) {
            (Some(a), Some(t)) => format!("{a}_{t}"),
            _ => field("JobId=")?,
        };
        states.push((JobId(job), field("JobState=")?));
    }
    Some(states)
}

/// Runs `program args` (with `SLURM_CONF=conf` where given), returning its
/// standard output.
fn run(program: &str, args: &[String], conf: Option<&Path>) -> Result<String, ClusterError> {
    let command = std::iter::once(program.to_string())
        .chain(args.iter().map(|a| shell_quote(a)))
        .collect::<Vec<_>>()
        .join(" ");
    let mut cmd = Command::new(program);
    cmd.args(args);
    if let Some(c) = conf {
        cmd.env("SLURM_CONF", c);
    }
    let out = cmd.output().map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            ClusterError::NotInstalled {
                program: program.to_string(),
            }
        } else {
            ClusterError::Failed {
                command: command.clone(),
                status: -1,
                stderr: e.to_string(),
            }
        }
    })?;
    if !out.status.success() {
        return Err(ClusterError::Failed {
            command,
            status: out.status.code().unwrap_or(-1),
            stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The job id of `sbatch --parsable`'s answer: `ID` or `ID;CLUSTER`.
pub fn parse_job_id(output: &str) -> Option<JobId> {
    let id = output.trim().split(';').next()?.trim();
    (!id.is_empty() && id.chars().all(|c| c.is_ascii_digit())).then(|| JobId(id.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jobs(dir: &Path) -> SlurmJobs {
        SlurmJobs {
            name: "daylight".into(),
            shards: 4,
            shard_command: vec![
                "/opt/bin/daylight".into(),
                "run".into(),
                "--shard".into(),
                "auto".into(),
                "/data/my project/daylight.toml".into(),
            ],
            gather_command: vec!["/opt/bin/daylight".into(), "run".into(), "x.toml".into()],
            workdir: "/data".into(),
            dir: dir.to_path_buf(),
            resources: Resources {
                partition: Some("compute".into()),
                time: Some("01:00:00".into()),
                mem: Some("4G".into()),
                cpus: Some(8),
            },
        }
    }

    #[test]
    fn the_array_script_has_one_task_per_shard() {
        let dir = tempfile::tempdir().unwrap();
        let j = jobs(dir.path());
        let s = j.array_script().unwrap();
        for want in [
            "#!/bin/sh\n",
            "#SBATCH --array=1-4\n",
            "#SBATCH --partition=compute\n",
            "#SBATCH --time=01:00:00\n",
            "#SBATCH --mem=4G\n",
            "#SBATCH --cpus-per-task=8\n",
            "#SBATCH --chdir=/data\n",
            "exec /opt/bin/daylight run --shard auto '/data/my project/daylight.toml'\n",
        ] {
            assert!(s.contains(want), "{want:?} in\n{s}");
        }
        let g = j.gather_script().unwrap();
        assert!(g.contains("#SBATCH --job-name=daylight-gather\n"), "{g}");
        assert!(!g.contains("--array"), "{g}");
        let w = j.write().unwrap();
        assert_eq!(std::fs::read_to_string(w.array).unwrap(), s);
        let mut none = j.clone();
        none.shards = 0;
        assert!(none.array_script().is_err());
    }

    #[test]
    fn job_ids_and_quotes() {
        assert_eq!(parse_job_id("1234\n"), Some(JobId("1234".into())));
        assert_eq!(parse_job_id("77;cluster\n"), Some(JobId("77".into())));
        assert_eq!(parse_job_id("Submitted batch job 5"), None);
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote("/x/y.toml"), "/x/y.toml");
    }

    #[test]
    fn job_states_of_an_array_and_a_job() {
        let out = "JobId=8 ArrayJobId=7 ArrayTaskId=2 JobName=d JobState=RUNNING Reason=None\n\
                   JobId=9 JobName=g UserId=root(0) JobState=PENDING Reason=Dependency\n";
        assert_eq!(
            parse_job_states(out).unwrap(),
            [
                (JobId("7_2".into()), "RUNNING".to_string()),
                (JobId("9".into()), "PENDING".to_string())
            ]
        );
        assert_eq!(parse_job_states("JobId=3 Name=x\n"), None);
    }

    #[test]
    fn a_missing_command_is_named() {
        let e = run("daylight-no-such-sbatch", &[], None).unwrap_err();
        assert!(matches!(e, ClusterError::NotInstalled { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("daylight-no-such-sbatch: not found"),
            "{e}"
        );
        let e = run("false", &[], None).unwrap_err();
        assert!(matches!(e, ClusterError::Failed { status: 1, .. }), "{e}");
    }
}
