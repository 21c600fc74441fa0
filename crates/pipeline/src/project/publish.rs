//! The results folder as a whole: one run at a time writes it (a lock
//! file), outputs are written into a staging folder and published
//! together at the end, and what an interrupted run left (a staging
//! folder, temporary files) is cleaned by the next one.
//!
//! Publishing moves the staged files into the results folder one rename
//! at a time, which no file system makes atomic as a group; so it first
//! writes a marker (`.daylight-staging/.publish`) naming the files, and a
//! run that finds the marker finishes that publication before anything
//! else (roll forward). `.daylight-outputs` lists the files of the run
//! that published last, so the outputs of an earlier run that this one
//! does not write (a renamed grid, fewer images) are removed: the folder
//! never mixes two runs' files. The shards of a run (`daylight run
//! --shard`) write only the cache and never open this folder.

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::{io_err, ProjectError};

/// The lock file in the results folder.
const LOCK: &str = ".daylight.lock";
/// The staging folder inside the results folder.
const STAGING: &str = ".daylight-staging";
/// The marker of a publication in progress, inside the staging folder.
const MARKER: &str = ".publish";
/// The list of the published outputs.
const MANIFEST: &str = ".daylight-outputs";

/// The results folder, held by this run until dropped.
pub(super) struct Results {
    dir: PathBuf,
    staging: PathBuf,
    lock: PathBuf,
    /// Names of the files staged so far.
    staged: Vec<String>,
}

impl Results {
    /// Takes the lock on `dir` (creating it), finishes a publication an
    /// interrupted run left, removes stale staging and temporary files
    /// (in `dir` and in `cache`), and starts an empty staging folder.
    pub fn open(dir: &Path, cache: &Path) -> Result<Results, ProjectError> {
        fs::create_dir_all(dir).map_err(io_err(dir))?;
        let lock = dir.join(LOCK);
        take_lock(&lock)?;
        let r = Results {
            dir: dir.to_path_buf(),
            staging: dir.join(STAGING),
            lock,
            staged: Vec::new(),
        };
        if r.staging.join(MARKER).exists() {
            r.finish_publication()?;
        }
        if r.staging.exists() {
            fs::remove_dir_all(&r.staging).map_err(io_err(&r.staging))?;
        }
        // The results folder is this run's alone (the lock): any
        // temporary there is a killed run's. The cache is shared with the
        // shards of a run (other processes, other hosts): only the stale
        // temporaries go (crate::files::remove_stale_temporaries).
        remove_temporaries(dir)?;
        crate::files::remove_stale_temporaries(cache, crate::files::STALE_AFTER)?;
        fs::create_dir_all(&r.staging).map_err(io_err(&r.staging))?;
        Ok(r)
    }

    /// Where an output named `name` is written during the run.
    pub fn staged(&mut self, name: &str) -> PathBuf {
        if !self.staged.iter().any(|n| n == name) {
            self.staged.push(name.to_string());
        }
        let p = self.staging.join(name);
        if let Some(d) = p.parent() {
            // Results in folders (report/, the honeybee layout): made as
            // named; an error shows when the file is written.
            let _ = fs::create_dir_all(d);
        }
        p
    }

    /// The staging folder itself: where a file written in parts starts,
    /// as a temporary file, before [`Results::staged`] names it.
    pub fn staging_dir(&self) -> &Path {
        &self.staging
    }

    /// Where an output named `name` is once published.
    pub fn published(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Publishes every staged file: the marker, the renames, the removal
    /// of the previous run's other outputs, the new manifest.
    pub fn publish(self) -> Result<(), ProjectError> {
        let marker = self.staging.join(MARKER);
        write_synced(&marker, self.staged.join("\n").as_bytes())?;
        self.finish_publication()?;
        fs::remove_dir_all(&self.staging).map_err(io_err(&self.staging))?;
        Ok(())
    }

    /// The renames of a publication whose marker is written.
    fn finish_publication(&self) -> Result<(), ProjectError> {
        let marker = self.staging.join(MARKER);
        let text = fs::read_to_string(&marker).map_err(io_err(&marker))?;
        let names: Vec<&str> = text.lines().filter(|l| !l.is_empty()).collect();
        let manifest = self.dir.join(MANIFEST);
        if let Ok(old) = fs::read_to_string(&manifest) {
            for n in old.lines().filter(|l| !l.is_empty() && !names.contains(l)) {
                let p = self.dir.join(n);
                if p.exists() {
                    fs::remove_file(&p).map_err(io_err(&p))?;
                }
            }
        }
        for n in &names {
            let from = self.staging.join(n);
            // Missing: already moved before an interruption.
            if from.exists() {
                let to = self.dir.join(n);
                if let Some(d) = to.parent() {
                    fs::create_dir_all(d).map_err(io_err(d))?;
                }
                fs::rename(&from, &to).map_err(io_err(&to))?;
            }
        }
        write_synced(&manifest, text.as_bytes())?;
        fs::remove_file(&marker).map_err(io_err(&marker))?;
        Ok(())
    }
}

impl Drop for Results {
    fn drop(&mut self) {
        // An unpublished staging folder is this run's own: remove it
        // (after a publication it is gone already).
        let _ = fs::remove_dir_all(&self.staging);
        let _ = fs::remove_file(&self.lock);
    }
}

/// Creates the lock file with this process's id and host (`PID HOST`); a
/// lock left by a process of this host that no longer runs is taken over.
/// A lock of another host (the results folder on a shared file system)
/// cannot be checked from here: it holds until removed. A lock of an
/// older version (`PID` alone) is this host's.
fn take_lock(lock: &Path) -> Result<(), ProjectError> {
    let here = crate::files::host_name();
    for _ in 0..2 {
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(lock)
        {
            Ok(mut f) => {
                let _ = writeln!(f, "{} {here}", std::process::id());
                return Ok(());
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let text = fs::read_to_string(lock).unwrap_or_default();
                let mut words = text.split_whitespace();
                let pid = words.next().and_then(|w| w.parse::<u32>().ok());
                let host = words.next().unwrap_or(&here).to_string();
                match pid {
                    Some(pid) if host != here || alive(pid) => {
                        return Err(ProjectError::Busy {
                            path: lock.to_path_buf(),
                            pid,
                            host,
                        })
                    }
                    // Stale: its process is gone (or it never wrote one).
                    _ => {
                        fs::remove_file(lock).map_err(io_err(lock))?;
                    }
                }
            }
            Err(e) => return Err(io_err(lock)(e)),
        }
    }
    Err(ProjectError::Busy {
        path: lock.to_path_buf(),
        pid: 0,
        host: here,
    })
}

/// Whether process `pid` runs: /proc on Linux; elsewhere assumed so (the
/// error then says which file to remove).
fn alive(pid: u32) -> bool {
    if pid == std::process::id() {
        // Our own lock file of an earlier run that crashed in this
        // process is not a live holder; a second run in one process is.
        return true;
    }
    crate::files::process_alive(pid)
}

/// Removes the `.daylight-*.tmp` files a killed writer left in `dir`.
fn remove_temporaries(dir: &Path) -> Result<(), ProjectError> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if crate::files::is_temporary(&name) {
            let p = e.path();
            fs::remove_file(&p).map_err(io_err(&p))?;
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` and flushes them to the disk.
fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), ProjectError> {
    let mut f = fs::File::create(path).map_err(io_err(path))?;
    f.write_all(bytes).map_err(io_err(path))?;
    f.sync_all().map_err(io_err(path))?;
    Ok(())
}
