//! The project's one way of replacing a file: write a fresh temporary file in
//! the same folder, fsync it, rename it over the target, fsync the folder. A
//! reader (or a robot that loses power mid-save) sees the old file or the new
//! one, never half of one. Every saver goes through here: the map writer, the
//! route graph, the recorder's store and undo history, the profile form, the
//! gains `budde design` writes into a robot file, the twin's hardware file,
//! generated floors (docs/style.md "Errors and bad input").

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where a test makes the write stop, as a crash there would.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FailPoint {
    #[default]
    Never,
    /// After the temporary file is written and fsynced, before the rename:
    /// the target is untouched and the temporary file is left behind.
    BeforeRename,
}

/// Why a file could not be replaced.
#[derive(Debug, thiserror::Error)]
pub enum AtomicWriteError {
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        path: PathBuf,
        action: &'static str,
        source: std::io::Error,
    },
    #[error("injected failure {0:?} (a test's simulated crash)")]
    Injected(FailPoint),
}

impl AtomicWriteError {
    /// The file the failed step was acting on (the temporary file or the target).
    pub fn path(&self) -> Option<&Path> {
        match self {
            Self::Io { path, .. } => Some(path),
            Self::Injected(_) => None,
        }
    }
}

impl From<AtomicWriteError> for std::io::Error {
    fn from(e: AtomicWriteError) -> Self {
        match e {
            AtomicWriteError::Io { source, .. } => source,
            injected => std::io::Error::other(injected.to_string()),
        }
    }
}

/// Replaces `path` with `bytes` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), AtomicWriteError> {
    write_atomic_failing(path, bytes, FailPoint::Never)
}

/// [`write_atomic`] that stops at `fail`, for the tests of what a crash leaves.
pub fn write_atomic_failing(
    path: &Path,
    bytes: &[u8],
    fail: FailPoint,
) -> Result<(), AtomicWriteError> {
    let io = |path: &Path, action| {
        let path = path.to_path_buf();
        move |source| AtomicWriteError::Io {
            path,
            action,
            source,
        }
    };
    let folder = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let (tmp, mut file) = create_temporary(&folder, path)?;
    let written = file.write_all(bytes).and_then(|()| file.sync_all());
    drop(file);
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(&tmp, "write")(e));
    }
    if fail == FailPoint::BeforeRename {
        return Err(AtomicWriteError::Injected(fail));
    }
    if let Err(e) = std::fs::rename(&tmp, path) {
        // Best effort: the temporary file is ours and useless now.
        let _ = std::fs::remove_file(&tmp);
        return Err(io(path, "rename into place")(e));
    }
    // Persist the rename itself. Best effort: not every platform opens a
    // folder as a file, and the data is already on disk.
    if let Ok(d) = File::open(&folder) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Prefix of every temporary file beside `path` (`.NAME.tmp`), for a caller
/// that lists what a crash left.
pub fn temporary_prefix_for(path: &Path) -> String {
    let name = path
        .file_name()
        .map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
    format!(".{name}.tmp")
}

/// A temporary file that did not exist before (the process id and a counter
/// in its name), so two writers never share one.
fn create_temporary(folder: &Path, path: &Path) -> Result<(PathBuf, File), AtomicWriteError> {
    let prefix = temporary_prefix_for(path);
    let mut attempt = 0u32;
    loop {
        let candidate = folder.join(format!("{prefix}-{}-{attempt}", std::process::id()));
        match OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&candidate)
        {
            Ok(f) => return Ok((candidate, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 1000 => {
                attempt += 1;
            }
            Err(source) => {
                return Err(AtomicWriteError::Io {
                    path: candidate,
                    action: "create",
                    source,
                });
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;

    fn leftovers(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp"))
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_write_replaces_the_file_and_leaves_nothing_beside_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("routes.geojson");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert!(leftovers(dir.path()).is_empty());
    }

    #[test]
    fn a_crash_before_the_rename_keeps_the_old_file_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("routes.geojson");
        write_atomic(&path, b"saved before").unwrap();
        let err = write_atomic_failing(&path, b"half a graph", FailPoint::BeforeRename);
        assert!(matches!(
            err,
            Err(AtomicWriteError::Injected(FailPoint::BeforeRename))
        ));
        assert_eq!(std::fs::read(&path).unwrap(), b"saved before");
        // The crash left its temporary file, with the new bytes, as a real
        // one would; the next write is not blocked by it.
        let left = leftovers(dir.path());
        assert_eq!(left.len(), 1, "{left:?}");
        assert!(left[0].starts_with(&temporary_prefix_for(&path)));
        assert_eq!(
            std::fs::read(dir.path().join(&left[0])).unwrap(),
            b"half a graph"
        );
        write_atomic(&path, b"after").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"after");
    }

    #[test]
    fn an_unwritable_folder_is_an_error_naming_the_file_and_the_target_is_kept() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no-such-folder/routes.geojson");
        let err = write_atomic(&missing, b"x").unwrap_err();
        assert!(matches!(
            err,
            AtomicWriteError::Io {
                action: "create",
                ..
            }
        ));
        assert!(err.to_string().contains("no-such-folder"), "{err}");
        // A target that is a folder: the rename fails, the temporary file is
        // removed, the folder is intact.
        let target = dir.path().join("a-folder");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("inside"), b"kept").unwrap();
        let err = write_atomic(&target, b"x").unwrap_err();
        assert!(
            matches!(
                err,
                AtomicWriteError::Io {
                    action: "rename into place",
                    ..
                }
            ),
            "{err}"
        );
        assert!(leftovers(dir.path()).is_empty());
        assert_eq!(std::fs::read(target.join("inside")).unwrap(), b"kept");
    }

    #[test]
    fn two_writers_never_share_a_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("map.pgm");
        let (a, _fa) = create_temporary(dir.path(), &path).unwrap();
        let (b, _fb) = create_temporary(dir.path(), &path).unwrap();
        assert_ne!(a, b);
    }
}
