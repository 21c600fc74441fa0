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
