//! Tunable parameters of the perception pipeline (docs/design.md §4.5, defaults §4.14 style:
//! ours unless the paper gives them; all configurable).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A parameter set that cannot work.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PerceptionParamsError {
    #[error("perception.{field} = {value} must be finite and ≥ 0")]
    NotNonNegative { field: &'static str, value: f64 },
    #[error("perception.{min_field} ({min}) exceeds perception.{max_field} ({max})")]
    EmptyRange {
        min_field: &'static str,
        max_field: &'static str,
        min: f64,
        max: f64,
    },
}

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
    /// Human filter: the long footprint side at least this. Example: `0.3`.
    pub human_min_side_m: f64,
    /// Human filter: the short footprint side at least this. A person is seen
    /// as the arc of their near side, thinner still when partly hidden by
    /// someone in front: in a crowd of 20 the default 0.2 m of both sides
    /// rejected most visible people's arcs (0.06–0.19 m deep). Example: `0.1`.
    pub human_min_short_side_m: f64,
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
            // 0.3, not the 0.2 of docs/design.md §4.5: with the thin short side allowed, a 0.2 m
            // bollard (0.2 × 0.1 m seen) must still fail on its long side.
            human_min_side_m: 0.3,
            human_min_short_side_m: 0.1,
            human_max_side_m: 1.0,
            human_min_height_m: 0.5,
            human_max_height_m: 2.0,
        }
    }
}

impl PerceptionParams {
    /// Checks that every threshold is finite and non-negative and every range non-empty.
    pub fn validate(&self) -> Result<(), PerceptionParamsError> {
        let fields = [
            (
                "hole_max_neighbour_diff_m",
                f64::from(self.hole_max_neighbour_diff_m),
            ),
            (
                "ground_start_max_alpha_rad",
                f64::from(self.ground_start_max_alpha_rad),
            ),
            (
                "ground_max_delta_alpha_rad",
                f64::from(self.ground_max_delta_alpha_rad),
            ),
            ("segment_theta_rad", f64::from(self.segment_theta_rad)),
            ("human_min_side_m", self.human_min_side_m),
            ("human_min_short_side_m", self.human_min_short_side_m),
            ("human_max_side_m", self.human_max_side_m),
            ("human_min_height_m", self.human_min_height_m),
            ("human_max_height_m", self.human_max_height_m),
        ];
        for (field, value) in fields {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PerceptionParamsError::NotNonNegative { field, value });
            }
        }
        for (min_field, min, max_field, max) in [
            (
                "human_min_side_m",
                self.human_min_side_m,
                "human_max_side_m",
                self.human_max_side_m,
            ),
            (
                "human_min_height_m",
                self.human_min_height_m,
                "human_max_height_m",
                self.human_max_height_m,
            ),
        ] {
            if min > max {
                return Err(PerceptionParamsError::EmptyRange {
                    min_field,
                    max_field,
                    min,
                    max,
                });
            }
        }
        Ok(())
    }

    /// Whether a footprint (full side lengths) and height look like a person.
    /// The two sides may come in either order.
    pub fn is_human_sized(&self, side_a_m: f64, side_b_m: f64, height_m: f64) -> bool {
        self.is_human_sized_seen(side_a_m, side_b_m, height_m, f64::INFINITY)
    }

    /// [`Self::is_human_sized`] for a cluster of which at most `visible_m` of
    /// height can be in the lasers' view (close up): the least height asked
    /// for is then the smaller of the two.
    pub fn is_human_sized_seen(
        &self,
        side_a_m: f64,
        side_b_m: f64,
        height_m: f64,
        visible_m: f64,
    ) -> bool {
        let (long, short) = if side_a_m >= side_b_m {
            (side_a_m, side_b_m)
        } else {
            (side_b_m, side_a_m)
        };
        let min_height_m = self.human_min_height_m.min(visible_m.max(0.0));
        (self.human_min_side_m..=self.human_max_side_m).contains(&long)
            && (self.human_min_short_side_m..=self.human_max_side_m).contains(&short)
            && (min_height_m..=self.human_max_height_m).contains(&height_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        assert!(PerceptionParams::default().validate().is_ok());
        let p = PerceptionParams {
            segment_theta_rad: f32::NAN,
            ..PerceptionParams::default()
        };
        assert!(matches!(
            p.validate(),
            Err(PerceptionParamsError::NotNonNegative {
                field: "segment_theta_rad",
                ..
            })
        ));
        let p = PerceptionParams {
            human_min_height_m: 2.5,
            ..PerceptionParams::default()
        };
        assert!(matches!(
            p.validate(),
            Err(PerceptionParamsError::EmptyRange {
                min_field: "human_min_height_m",
                ..
            })
        ));
    }

    #[test]
    fn toml_rejects_unknown_keys_and_fills_defaults() {
        let p: PerceptionParams = toml::from_str("segment_theta_rad = 0.2").expect("valid");
        assert_eq!(p.segment_theta_rad, 0.2);
        assert_eq!(
            p.min_cluster_points,
            PerceptionParams::default().min_cluster_points
        );
        let err =
            toml::from_str::<PerceptionParams>("segment_theta = 0.2").expect_err("unknown key");
        assert!(err.to_string().contains("segment_theta"), "{err}");
    }

    #[test]
    fn close_clusters_need_only_the_height_in_view() {
        let p = PerceptionParams::default();
        // 0.45 m tall, the lasers see 0.43 × 0.8… at most 0.4 there: a person.
        assert!(!p.is_human_sized(0.4, 0.25, 0.45));
        assert!(p.is_human_sized_seen(0.4, 0.25, 0.45, 0.4));
        // Far away the full 0.5 m is asked for.
        assert!(!p.is_human_sized_seen(0.4, 0.25, 0.45, 5.0));
    }

    #[test]
    fn human_filter_bounds_are_inclusive() {
        let p = PerceptionParams::default();
        assert!(p.is_human_sized(0.5, 0.25, 1.5));
        assert!(p.is_human_sized(1.0, 0.2, 2.0));
        assert!(!p.is_human_sized(1.01, 0.3, 1.5));
        // A thin arc (a partly hidden person) passes; a 4 cm sliver does not.
        assert!(p.is_human_sized(0.5, 0.1, 1.5));
        assert!(p.is_human_sized(0.1, 0.5, 1.5));
        assert!(!p.is_human_sized(0.5, 0.099, 1.5));
        // A bollard's visible arc (0.2 × 0.1 m) is not a person.
        assert!(!p.is_human_sized(0.2, 0.1, 0.9));
        assert!(!p.is_human_sized(0.5, 0.3, 0.49));
    }
}
