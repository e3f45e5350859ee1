//! Crash-safe file replacement: write a temporary file in the same directory,
//! fsync it, rename it over the target, fsync the directory. A reader sees
//! the old file or the new one, never half of one. `RouteGraph::save` renames
//! but does not fsync and has no test hook, hence this writer.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use super::RecorderError;

/// Where a test makes the write fail, as a crash would there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FailPoint {
    #[default]
    Never,
    /// After the temporary file is written and fsynced, before the rename.
    BeforeRename,
}

/// The temporary file used while replacing `path`.
pub fn temporary_path_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "routes".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp"))
}

/// Replaces `path` with `bytes` atomically. On an injected failure the
/// temporary file is left behind, as after a real crash.
pub fn write_atomically(path: &Path, bytes: &[u8], fail: FailPoint) -> Result<(), RecorderError> {
    let tmp = temporary_path_for(path);
    let mut file = OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(&tmp)
        .map_err(|e| RecorderError::io(&tmp, "create", &e))?;
    file.write_all(bytes)
        .and_then(|()| file.sync_all())
        .map_err(|e| RecorderError::io(&tmp, "write", &e))?;
    drop(file);
    if fail == FailPoint::BeforeRename {
        return Err(RecorderError::InjectedFailure(fail));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        RecorderError::io(path, "rename into place", &e)
    })?;
    // Persist the rename itself; best effort (not every platform can open a directory).
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && let Ok(d) = File::open(dir)
    {
        let _ = d.sync_all();
    }
    Ok(())
}
