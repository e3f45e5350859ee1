//! Tunable parameters of the perception pipeline (SPEC §4.5, defaults §4.14 style:
//! ours unless the paper gives them; all configurable).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Perception pipeline parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PerceptionParams {
    /// Largest range difference of the two neighbours for a single-pixel hole to
    /// be filled with their mean. Example: `0.3`.
    pub hole_max_neighbour_diff_m: f32,
    /// Ground BFS starts at a column's lowest return only if its α is below
    /// this. Example: `0.5236` (30°).
    pub ground_start_max_alpha_rad: f32,
    /// Ground BFS joins a neighbour while |Δα| is below this. Example: `0.0873` (5°).
    pub ground_max_delta_alpha_rad: f32,
    /// Segmentation joins neighbours when β exceeds θ. Example: `0.1745` (10°).
    pub segment_theta_rad: f32,
    /// Segments with fewer points are dropped as noise. Example: `10`.
    pub min_cluster_points: usize,
    /// Human filter: both footprint sides at least this. Example: `0.2`.
    pub human_min_side_m: f64,
    /// Human filter: both footprint sides at most this. Example: `1.0`.
    pub human_max_side_m: f64,
    /// Human filter: height (max z − min z) at least this. Example: `0.5`.
    pub human_min_height_m: f64,
    /// Human filter: height at most this. Example: `2.0`.
    pub human_max_height_m: f64,
}

impl Default for PerceptionParams {
    fn default() -> Self {
        Self {
            hole_max_neighbour_diff_m: 0.3,
            ground_start_max_alpha_rad: 30f32.to_radians(),
            ground_max_delta_alpha_rad: 5f32.to_radians(),
            segment_theta_rad: 10f32.to_radians(),
            min_cluster_points: 10,
            human_min_side_m: 0.2,
            human_max_side_m: 1.0,
            human_min_height_m: 0.5,
            human_max_height_m: 2.0,
        }
    }
}

impl PerceptionParams {
    /// Whether a footprint (full side lengths) and height look like a person.
    pub fn is_human_sized(&self, long_side_m: f64, short_side_m: f64, height_m: f64) -> bool {
        let side_ok = |s: f64| (self.human_min_side_m..=self.human_max_side_m).contains(&s);
        side_ok(long_side_m)
            && side_ok(short_side_m)
            && (self.human_min_height_m..=self.human_max_height_m).contains(&height_m)
    }
}
