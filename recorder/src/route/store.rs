//! The routes file as a store of recordings: atomic commits,
//! re-recording diffs with confirmation, journal clean-up and undo.

use std::path::{Path, PathBuf};

use budde_core::planning::routes::RouteGraph;

use super::RecorderError;
use super::atomic::{FailPoint, write_atomically};
use super::build::RecordedRoute;
use super::diff::{EdgeDiff, edge_diff};
use super::features::{apply, revert};
use super::journal::{journal_path_for, with_suffix};
use super::session::load_or_empty;
use super::undo::{UNDO_DEPTH, UndoEntry, read_undo, sha256_hex, write_undo};

/// The result of [`RouteStore::commit_edge`].
#[derive(Debug, Clone, PartialEq)]
pub enum CommitOutcome {
    /// Written to disk; `replaced` lists the edges the recording superseded.
    Committed {
        added_edge_ids: Vec<u64>,
        replaced: Vec<EdgeDiff>,
        /// False if the undo file could not be written (the commit still stands; undo works until restart).
        undo_persisted: bool,
    },
    /// Edges already join these nodes: nothing was written. Show the diffs
    /// and commit again with `replace = true` to confirm.
    NeedsConfirmation(Vec<EdgeDiff>),
}

/// A `routes.geojson` with its journal and undo files beside it.
#[derive(Debug)]
pub struct RouteStore {
    path: PathBuf,
    graph: RouteGraph,
    undo: Vec<UndoEntry>,
    fail_point: FailPoint,
}

impl RouteStore {
    /// Opens the routes file (an empty graph if it does not exist yet) and its undo stack.
    pub fn open(path: &Path) -> Result<Self, RecorderError> {
        Ok(Self {
            path: path.to_owned(),
            graph: load_or_empty(path)?,
            undo: read_undo(&undo_path_for(path))?,
            fail_point: FailPoint::Never,
        })
    }

    pub fn graph(&self) -> &RouteGraph {
        &self.graph
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Test hook: make the next writes of the routes file fail at `fail`.
    pub fn set_fail_point(&mut self, fail: FailPoint) {
        self.fail_point = fail;
    }

    /// How many commits can be undone.
    pub fn undo_depth(&self) -> usize {
        self.undo.len()
    }

    /// Diffs against the existing edges that `route` would replace (same start and end nodes).
    pub fn diffs(&self, route: &RecordedRoute) -> Vec<EdgeDiff> {
        let mut diffs = Vec::new();
        for new in &route.edges {
            for old in self.graph.edges() {
                if old.start_id == new.start_id && old.end_id == new.end_id {
                    diffs.push(edge_diff(old.id, &old.polyline, new.id, &new.polyline));
                }
            }
        }
        diffs.sort_by_key(|d| (d.new_edge_id, d.old_edge_id));
        diffs
    }

    /// Commits a finished recording. If edges already join the same nodes
    /// and `replace` is false, returns their diffs and writes nothing. On
    /// success the recording's journal is removed and an undo entry pushed.
    pub fn commit_edge(
        &mut self,
        route: &RecordedRoute,
        replace: bool,
    ) -> Result<CommitOutcome, RecorderError> {
        let replaced = self.diffs(route);
        if !replaced.is_empty() && !replace {
            return Ok(CommitOutcome::NeedsConfirmation(replaced));
        }
        let replaced_ids: Vec<u64> = replaced.iter().map(|d| d.old_edge_id).collect();
        let (graph, removed_edges) = apply(&self.graph, route, &replaced_ids)?;
        let text = graph.to_string();
        write_atomically(&self.path, text.as_bytes(), self.fail_point)?;
        self.graph = graph;
        self.undo.push(UndoEntry {
            added_node_ids: route.new_nodes.iter().map(|n| n.id).collect(),
            added_edge_ids: route.edges.iter().map(|e| e.id).collect(),
            removed_edges,
            after_sha256: sha256_hex(text.as_bytes()),
        });
        if self.undo.len() > UNDO_DEPTH {
            self.undo.remove(0);
        }
        let undo_persisted = write_undo(&undo_path_for(&self.path), &self.undo).is_ok();
        // The edge is safe in the routes file: the journal has done its job.
        let journal = journal_path_for(&self.path);
        if let Err(e) = std::fs::remove_file(&journal)
            && e.kind() != std::io::ErrorKind::NotFound
        {
            return Err(RecorderError::io(&journal, "remove journal", &e));
        }
        Ok(CommitOutcome::Committed {
            added_edge_ids: route.edges.iter().map(|e| e.id).collect(),
            replaced,
            undo_persisted,
        })
    }

    /// Undoes the last commit: removes its nodes and edges and restores the
    /// edges it replaced, where they were. Refuses if the routes file was
    /// changed by something else since that commit.
    pub fn undo(&mut self) -> Result<UndoEntry, RecorderError> {
        let entry = self
            .undo
            .last()
            .cloned()
            .ok_or(RecorderError::NothingToUndo)?;
        let on_disk =
            budde_core::limits::read_bounded(&self.path, budde_core::limits::MAX_ROUTES_BYTES)
                .map_err(|e| RecorderError::io(&self.path, "read", &e))?;
        let found = sha256_hex(&on_disk);
        if found != entry.after_sha256 {
            return Err(RecorderError::UndoStale {
                path: self.path.display().to_string(),
                expected: entry.after_sha256,
                found,
            });
        }
        let graph = revert(
            &self.graph,
            &entry.added_node_ids,
            &entry.added_edge_ids,
            &entry.removed_edges,
        )?;
        write_atomically(&self.path, graph.to_string().as_bytes(), self.fail_point)?;
        self.graph = graph;
        self.undo.pop();
        write_undo(&undo_path_for(&self.path), &self.undo)?;
        Ok(entry)
    }
}

/// `routes.geojson` → `routes.geojson.undo`.
pub fn undo_path_for(graph_path: &Path) -> PathBuf {
    with_suffix(graph_path, "undo")
}

/// Applies `route` to a copy of `graph` (validation before a commit).
pub(crate) fn apply_to_clone(
    graph: &RouteGraph,
    route: &RecordedRoute,
) -> Result<RouteGraph, RecorderError> {
    Ok(apply(graph, route, &[])?.0)
}
