//! Errors of the route recorder (docs/design.md §3 "Route graph", §4.8).

use budde_core::planning::routes::RouteError;

/// Everything that can go wrong while recording or committing a route.
#[derive(Debug, thiserror::Error)]
pub enum RecorderError {
    #[error("recorder parameter `{field}` is invalid: {message}")]
    BadParams {
        field: &'static str,
        message: String,
    },

    #[error("no node with id {id} in the route graph")]
    UnknownNode { id: u64 },

    #[error("no POI named {name:?} in the route graph")]
    UnknownPoi { name: String },

    #[error(
        "a POI named {name:?} already exists (node {id}), {distance_m:.2} m away: outside the snap radius"
    )]
    DuplicatePoi {
        name: String,
        id: u64,
        distance_m: f64,
    },

    #[error("no node within the snap radius {radius_m} m of the end (nearest: {nearest})")]
    NothingToSnap { radius_m: f64, nearest: String },

    #[error(
        "the recording has {accepted} accepted poses and {length_m:.2} m of path: too short for an edge"
    )]
    TooShort { accepted: usize, length_m: f64 },

    #[error("the recording starts and ends at the same node {id}: a loop is not an edge")]
    SameStartAndEnd { id: u64 },

    #[error("the session is already finished")]
    AlreadyFinished,

    #[error("route graph: {0}")]
    Route(#[from] RouteError),

    #[error("cannot {action} {path}: {message}")]
    Io {
        path: String,
        action: &'static str,
        message: String,
    },

    #[error("{path} line {line}: {message}")]
    BadFile {
        path: String,
        line: usize,
        message: String,
    },

    #[error("injected failure at {0:?} (test hook)")]
    InjectedFailure(super::atomic::FailPoint),

    #[error("nothing to undo")]
    NothingToUndo,

    #[error(
        "{path} changed since the last commit (sha256 {found}, undo expects {expected}): undo refused"
    )]
    UndoStale {
        path: String,
        expected: String,
        found: String,
    },

    #[error("{file}:{line}:{column}: {message}")]
    Script {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },

    #[error("simulated drive: {0}")]
    Simulation(String),
}

impl RecorderError {
    pub(crate) fn io(path: &std::path::Path, action: &'static str, e: &std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            action,
            message: e.to_string(),
        }
    }
}
