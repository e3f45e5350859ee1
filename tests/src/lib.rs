//! Helpers shared by the end-to-end tests: where the project and the shared
//! conformance data live.

use std::path::PathBuf;

/// The workspace root (the folder holding `missions/` and `maps/`).
pub fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_default()
}
