//! The recorder's saves through the project's one atomic writer
//! (`budde_core::atomic_write`: a temporary file in the same folder, fsynced,
//! renamed, the folder fsynced), with the recorder's error.

use std::path::Path;

pub use budde_core::atomic_write::FailPoint;
use budde_core::atomic_write::{AtomicWriteError, write_atomic_failing};

use super::RecorderError;

/// Replaces `path` with `bytes` atomically. On an injected failure the
/// temporary file is left behind, as after a real crash.
pub fn write_atomically(path: &Path, bytes: &[u8], fail: FailPoint) -> Result<(), RecorderError> {
    write_atomic_failing(path, bytes, fail).map_err(|e| match e {
        AtomicWriteError::Injected(f) => RecorderError::InjectedFailure(f),
        AtomicWriteError::Io {
            path,
            action,
            source,
        } => RecorderError::io(&path, action, &source),
    })
}
