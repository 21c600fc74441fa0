//! Files written atomically: a temporary file in the target's folder,
//! renamed when complete, created with the mode a plain file gets (0666
//! less the umask; tempfile's own default is 0600).

use std::path::Path;

/// A temporary `.daylight-*.tmp` file in `dir` (the name the next run's
/// clean-up recognises), with a plain file's mode.
pub(crate) fn temp_in(dir: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let mut builder = tempfile::Builder::new();
    builder.prefix(".daylight-").suffix(".tmp");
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
    fn a_missing_folder_is_named() {
        let p = Path::new("/nonexistent-daylight/out.txt");
        let e = write_atomic::<FileError>(p, |_| Ok(())).unwrap_err();
        assert!(
            e.to_string().starts_with("/nonexistent-daylight/out.txt: "),
            "{e}"
        );
    }
}
