//! What re-recording an edge changes: lengths and the
//! Hausdorff distance between the old and new polylines, shown to the
//! technician before the old edge is replaced.

use budde_core::geom::Vec2;

use super::polyline::{hausdorff_m, length_m};

/// Polylines are sampled this finely for the Hausdorff distance.
pub const DIFF_SAMPLE_STEP_M: f64 = 0.02;

/// The change from an existing edge to its re-recording between the same nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeDiff {
    pub old_edge_id: u64,
    pub new_edge_id: u64,
    pub old_length_m: f64,
    pub new_length_m: f64,
    /// Symmetric Hausdorff distance: the farthest any point of one polyline is from the other.
    pub max_deviation_m: f64,
}

pub fn edge_diff(old_edge_id: u64, old: &[Vec2], new_edge_id: u64, new: &[Vec2]) -> EdgeDiff {
    EdgeDiff {
        old_edge_id,
        new_edge_id,
        old_length_m: length_m(old),
        new_length_m: length_m(new),
        max_deviation_m: hausdorff_m(old, new, DIFF_SAMPLE_STEP_M),
    }
}
