//! Files written atomically: a temporary file in the target's folder,
//! renamed when complete, created with the mode a plain file gets (0666
//! less the umask; tempfile's own default is 0600).
//!
//! The folder may be shared (the cache on NFS, written by the shards of a
//! run on several hosts at once): each temporary is named
//! `.daylight-<host>-<pid>-<random>.tmp`, unique per writer, so two
//! writers of one file never share a temporary, and the rename leaves one
//! whole file (the last writer's; a unit's writers write the same
//! values). A reader sees the old file, the new one, or none, never a
//! partial one. [`remove_stale_temporaries`] removes what a killed writer
//! left: a temporary of this host whose process is gone, or any older
//! than [`STALE_AFTER`].

use std::path::{Path, PathBuf};
use std::time::Duration;

/// A temporary file older than this is stale whoever wrote it: writing
/// one file takes seconds, not an hour (a unit is computed first, then
/// written).
pub const STALE_AFTER: Duration = Duration::from_secs(3600);

/// This host's name as temporary names carry it: letters, digits, `.`,
/// `-` and `_` kept, anything else `_`.
pub fn host_name() -> String {
    #[cfg(unix)]
    let name = rustix::system::uname()
        .nodename()
        .to_string_lossy()
        .into_owned();
    #[cfg(not(unix))]
    let name = std::env::var("COMPUTERNAME").unwrap_or_else(|_| "host".into());
    let name: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if name.is_empty() {
        "host".into()
    } else {
        name
    }
}

/// The prefix of this process's temporary files: `.daylight-<host>-<pid>-`.
fn temp_prefix() -> String {
    format!(".daylight-{}-{}-", host_name(), std::process::id())
}

/// The host and process id a temporary name carries
/// (`.daylight-<host>-<pid>-<random>.tmp`); `None` for another name, or a
/// temporary of an older version (`.daylight-<random>.tmp`).
pub fn temporary_writer(name: &str) -> Option<(&str, u32)> {
    let inner = name.strip_prefix(".daylight-")?.strip_suffix(".tmp")?;
    let mut parts = inner.rsplitn(3, '-');
    let _random = parts.next()?;
    let pid = parts.next()?.parse().ok()?;
    let host = parts.next().filter(|h| !h.is_empty())?;
    Some((host, pid))
}

/// Whether `name` is a daylight temporary file (`.daylight-*.tmp`).
pub fn is_temporary(name: &str) -> bool {
    name.starts_with(".daylight-") && name.ends_with(".tmp")
}

/// Whether process `pid` of this host runs: /proc on Linux; elsewhere
/// assumed so (its temporaries then go when they are an hour old).
pub fn process_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.exists() || proc.join(pid.to_string()).exists()
}

/// Removes the temporary files of `dir` that no writer will rename: those
/// of this host whose process is gone, and any older than `max_age`.
/// Returns the files removed. A temporary of a live writer (this process
/// included) that is younger is kept.
pub fn remove_stale_temporaries(dir: &Path, max_age: Duration) -> Result<Vec<PathBuf>, FileError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let host = host_name();
    let mut removed = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if !is_temporary(&name) {
            continue;
        }
        let dead =
            matches!(temporary_writer(&name), Some((h, pid)) if h == host && !process_alive(pid));
        let old = e
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age > max_age);
        if dead || old {
            let p = e.path();
            match std::fs::remove_file(&p) {
                Ok(()) => removed.push(p),
                // Renamed or removed by its writer or another cleaner meanwhile.
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(error) => return Err(FileError { path: p, error }),
            }
        }
    }
    Ok(removed)
}

/// A temporary `.daylight-<host>-<pid>-<random>.tmp` file in `dir` (the
/// name the next run's clean-up recognises), with a plain file's mode.
pub(crate) fn temp_in(dir: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let prefix = temp_prefix();
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir)
}

/// Writing a file failed: the file, and the operating system's error
/// (in the message, not as a source, so that a printed chain says it
/// once).
#[derive(Debug, thiserror::Error)]
#[error("{}: {error}", path.display())]
pub struct FileError {
    /// The file being written.
    pub path: std::path::PathBuf,
    /// What failed.
    pub error: std::io::Error,
}

/// Writes `path` through `write`, atomically: into a temporary file in
/// the same folder, renamed over `path` only when `write` succeeded, so
/// that a failure or an interruption leaves no partial file (and an
/// existing `path` untouched).
pub fn write_atomic<E: From<FileError>>(
    path: &Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> Result<(), E>,
) -> Result<(), E> {
    let err = |source| FileError {
        path: path.to_path_buf(),
        error: plain(source),
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = temp_in(dir).map_err(err)?;
    write(tmp.as_file_mut())?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

/// As [`write_atomic`], for a folder that other processes and hosts read
/// and write at once (the cache): the data are flushed to the disk before
/// the rename, so that a reader on another host that sees the name sees
/// the whole file.
pub fn write_shared<E: From<FileError>>(
    path: &Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> Result<(), E>,
) -> Result<(), E> {
    let err = |source| FileError {
        path: path.to_path_buf(),
        error: plain(source),
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = temp_in(dir).map_err(err)?;
    {
        let mut w = std::io::BufWriter::with_capacity(1 << 20, tmp.as_file_mut());
        write(&mut w)?;
        std::io::Write::flush(&mut w).map_err(err)?;
    }
    tmp.as_file().sync_all().map_err(err)?;
    // rename(2) replaces an existing file atomically: a second writer of
    // the same unit leaves its own whole file, never a mix.
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

/// The operating system's error alone: tempfile appends the temporary
/// file's path ("... at path \"/x/.daylight-1a2b.tmp\""), a file the user
/// never named.
fn plain(e: std::io::Error) -> std::io::Error {
    let text = e.to_string();
    match text.split_once(" at path ") {
        Some((os, _)) => std::io::Error::new(e.kind(), os.to_string()),
        None => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_no_file_and_keeps_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        std::fs::write(&p, "old").unwrap();
        let r: Result<(), FileError> = write_atomic(&p, |f| {
            f.write_all(b"half").unwrap();
            Err(FileError {
                path: p.clone(),
                error: std::io::Error::other("stopped"),
            })
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        write_atomic::<FileError>(&p, |f| {
            f.write_all(b"new").map_err(|error| FileError {
                path: p.clone(),
                error,
            })
        })
        .unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    }

    #[test]
    fn temporaries_name_their_writer() {
        let dir = tempfile::tempdir().unwrap();
        let t = temp_in(dir.path()).unwrap();
        let name = t.path().file_name().unwrap().to_string_lossy().into_owned();
        assert!(is_temporary(&name), "{name}");
        let host = host_name();
        assert_eq!(
            temporary_writer(&name),
            Some((host.as_str(), std::process::id()))
        );
        assert_eq!(
            temporary_writer(".daylight-a-b-c-17-x1y2.tmp"),
            Some(("a-b-c", 17))
        );
        assert_eq!(temporary_writer(".daylight-x1y2.tmp"), None);
        assert_eq!(temporary_writer("dc-1234.mtx"), None);
    }

    #[test]
    fn stale_temporaries_go_and_live_ones_stay() {
        let dir = tempfile::tempdir().unwrap();
        let host = host_name();
        // A process that has ended: its pid is free (until reused).
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let names = [
            format!(".daylight-{host}-{dead}-aaaa.tmp"),
            format!(".daylight-{host}-{}-bbbb.tmp", std::process::id()),
            ".daylight-otherhost-1-cccc.tmp".to_string(),
            ".daylight-otherhost-1-dddd.tmp".to_string(),
            ".daylight-eeee.tmp".to_string(),
            "dc-0123.mtx".to_string(),
        ];
        for n in &names {
            std::fs::write(dir.path().join(n), "x").unwrap();
        }
        // Another host's temporary two hours old, and an old-style one.
        let two_hours = std::time::SystemTime::now() - Duration::from_secs(7200);
        for n in [&names[3], &names[4]] {
            std::fs::File::options()
                .write(true)
                .open(dir.path().join(n))
                .unwrap()
                .set_modified(two_hours)
                .unwrap();
        }
        let mut removed: Vec<String> = remove_stale_temporaries(dir.path(), STALE_AFTER)
            .unwrap()
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        removed.sort();
        let mut want = vec![names[0].clone(), names[3].clone(), names[4].clone()];
        want.sort();
        assert_eq!(removed, want);
        for n in [&names[1], &names[2], &names[5]] {
            assert!(dir.path().join(n).exists(), "{n} kept");
        }
    }

    #[test]
    fn a_missing_folder_is_named() {
        let p = Path::new("/nonexistent-daylight/out.txt");
        let e = write_atomic::<FileError>(p, |_| Ok(())).unwrap_err();
        assert!(
            e.to_string().starts_with("/nonexistent-daylight/out.txt: "),
            "{e}"
        );
    }
}
