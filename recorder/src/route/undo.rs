//! The undo stack of committed recordings, in memory and in `<routes>.undo`
//! (JSON) so an undo survives a restart of `budde record`.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::RecorderError;
use super::atomic::{FailPoint, write_atomically};
use super::features::RemovedFeature;

/// Undo file format version.
pub const UNDO_VERSION: u32 = 1;
/// Older entries are dropped beyond this depth, to keep the file small.
pub const UNDO_DEPTH: usize = 32;

/// What one commit did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UndoEntry {
    pub added_node_ids: Vec<u64>,
    pub added_edge_ids: Vec<u64>,
    /// Replaced edges' features, verbatim, with their pre-commit positions.
    pub removed_edges: Vec<RemovedFeature>,
    /// SHA-256 of the routes file the commit wrote: undo refuses if the file changed since.
    pub after_sha256: String,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct UndoFile {
    version: u32,
    entries: Vec<UndoEntry>,
}

pub(crate) fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Reads the undo stack (empty if there is no file).
pub(crate) fn read_undo(path: &Path) -> Result<Vec<UndoEntry>, RecorderError> {
    let text = match budde_core::limits::read_to_string_bounded(
        path,
        budde_core::limits::MAX_ROUTES_BYTES,
    ) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(RecorderError::io(path, "read undo file", &e)),
    };
    let file: UndoFile = serde_json::from_str(&text).map_err(|e| RecorderError::BadFile {
        path: path.display().to_string(),
        line: e.line(),
        message: e.to_string(),
    })?;
    if file.version != UNDO_VERSION {
        return Err(RecorderError::BadFile {
            path: path.display().to_string(),
            line: 1,
            message: format!(
                "undo file version {}, expected {UNDO_VERSION}",
                file.version
            ),
        });
    }
    Ok(file.entries)
}

/// Writes the undo stack atomically; an empty stack removes the file.
pub(crate) fn write_undo(path: &Path, entries: &[UndoEntry]) -> Result<(), RecorderError> {
    if entries.is_empty() {
        return match std::fs::remove_file(path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                Err(RecorderError::io(path, "remove undo file", &e))
            }
            _ => Ok(()),
        };
    }
    let file = UndoFile {
        version: UNDO_VERSION,
        entries: entries.to_vec(),
    };
    let text = serde_json::to_string_pretty(&file).map_err(|e| RecorderError::BadFile {
        path: path.display().to_string(),
        line: 0,
        message: e.to_string(),
    })?;
    write_atomically(path, text.as_bytes(), FailPoint::Never)
}
