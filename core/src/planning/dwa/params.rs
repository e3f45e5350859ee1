//! DWA parameters (docs/design.md §4.10, defaults §4.14 and the robot's limits).

/// Parameters of the modified DWA.
#[derive(Debug, Clone, PartialEq)]
pub struct DwaParams {
    /// Speed samples across the window. Example: 20
    pub v_samples: usize,
    /// Yaw-rate samples across the window. Example: 40
    pub omega_samples: usize,
    /// Forward-simulation horizon, seconds. Example: 1.0
    pub horizon_s: f64,
    /// Simulation step (poses recorded and scored), seconds. Example: 0.1
    pub step_s: f64,
    /// Control period the window is reachable in, seconds (Ts). Example: 0.1
    pub control_period_s: f64,
    /// Speed cap while guiding, m/s (paper: 1.5). Example: 1.5
    pub v_max_mps: f64,
    /// Yaw-rate cap, rad/s. Example: 1.0
    pub omega_max_rps: f64,
    /// Highest acceleration, m/s². Example: 0.8
    pub accel_max_mps2: f64,
    /// Highest deceleration (positive), m/s². Example: 1.2
    pub decel_max_mps2: f64,
    /// Highest yaw acceleration, rad/s². Example: 2.0
    pub yaw_accel_max_rps2: f64,
    /// Weight of the squared lateral offset of the end point, 1/m². Example: 4.0
    pub w_path: f64,
    /// Weight of the station progress of the end point, 1/m. Example: 1.0
    pub w_goal: f64,
    /// Weight of the mean normalised cost under the centre. Example: 0.5
    pub w_clearance: f64,
    /// Weight of the closest predicted approach to a walking person (see
    /// [`MovingObstacle::approach_cost`](super::MovingObstacle::approach_cost)). Example: 1.0
    pub w_people: f64,
    /// Gap beyond a walking person's kept radius under which an approach
    /// costs, metres (the cost rises from 0 here to 1 at the radius). Example: 0.6
    pub people_comfort_m: f64,
    /// Footprint length (along x), metres. Example: 0.6
    pub footprint_length_m: f64,
    /// Footprint width, metres. Example: 0.6
    pub footprint_width_m: f64,
    /// Least travel over the horizon for a trajectory to count as viable, metres. Example: 0.05
    pub min_travel_m: f64,
    /// Distance before the final station at which the goal is reached, metres. Example: 0.1
    pub goal_tolerance_m: f64,
    /// Speed under which the robot counts as stopped at the goal, m/s. Example: 0.05
    pub stopped_speed_mps: f64,
    /// Deceleration of the braking profile into the goal, m/s². Example: 0.4
    pub goal_decel_mps2: f64,
    /// Distance the robot needs to stop from speed v, over v, seconds: the
    /// footprint is checked at least `v_measured · stop_time_s` along every
    /// trajectory. For a plant (1 + T s)/(1 + α s + β s²) at steady speed
    /// given a zero reference, the distance rolled is v·(α − T) (the integral
    /// of its step error). Example: 1.04
    pub stop_time_s: f64,
    /// A place of the plan whose gap (distance from the centre to the
    /// nearest wall cell of the map, less half the footprint's width) is
    /// under this is narrow: a doorway, a jamb, metres. Example: 0.2
    pub narrow_gap_m: f64,
    /// Speed cap in a narrow place; before one the speed follows the
    /// braking profile `√(narrow² + 2 · goal_decel_mps2 · distance)`, m/s. Example: 0.5
    pub narrow_speed_mps: f64,
    /// Lateral acceleration allowed through the plan's turns, m/s²: where the
    /// plan turns with radius `r` (its heading change over `turn_window_m`)
    /// the speed is capped at `√(turn_lateral_accel · r)` and at
    /// `omega_max · r`, with the braking profile of `goal_decel_mps2` before
    /// the turn. Example: 0.5
    pub turn_lateral_accel_mps2: f64,
    /// Length of plan over which a turn's heading change is measured, metres. Example: 1.0
    pub turn_window_m: f64,
}

impl Default for DwaParams {
    fn default() -> Self {
        DwaParams {
            v_samples: 20,
            omega_samples: 40,
            horizon_s: 3.0,
            step_s: 0.1,
            control_period_s: 0.1,
            v_max_mps: 1.5,
            omega_max_rps: 1.0,
            accel_max_mps2: 0.8,
            decel_max_mps2: 1.2,
            yaw_accel_max_rps2: 2.0,
            w_path: 4.0,
            w_goal: 1.0,
            w_clearance: 0.5,
            w_people: 1.0,
            people_comfort_m: 0.6,
            footprint_length_m: 0.6,
            footprint_width_m: 0.6,
            min_travel_m: 0.05,
            goal_tolerance_m: 0.1,
            stopped_speed_mps: 0.05,
            goal_decel_mps2: 0.4,
            // yape's identified deceleration model (paper §2.3): α − T =
            // 0.6187 + 0.4255 s.
            stop_time_s: 1.0442,
            narrow_gap_m: 0.2,
            narrow_speed_mps: 0.5,
            turn_lateral_accel_mps2: 0.5,
            turn_window_m: 1.0,
        }
    }
}

impl DwaParams {
    /// Whole simulation steps in the horizon (at least one).
    pub(crate) fn steps(&self) -> usize {
        // Validated finite and positive; the small slack keeps 3.0 / 0.1 at 30.
        ((self.horizon_s / self.step_s) - 1e-9).ceil().max(1.0) as usize
    }

    pub fn validate(&self) -> Result<(), DwaError> {
        let fields = [
            ("horizon_s", self.horizon_s),
            ("step_s", self.step_s),
            ("control_period_s", self.control_period_s),
            ("v_max_mps", self.v_max_mps),
            ("omega_max_rps", self.omega_max_rps),
            ("accel_max_mps2", self.accel_max_mps2),
            ("decel_max_mps2", self.decel_max_mps2),
            ("yaw_accel_max_rps2", self.yaw_accel_max_rps2),
            ("footprint_length_m", self.footprint_length_m),
            ("footprint_width_m", self.footprint_width_m),
            ("goal_decel_mps2", self.goal_decel_mps2),
            ("people_comfort_m", self.people_comfort_m),
            ("narrow_speed_mps", self.narrow_speed_mps),
            ("turn_lateral_accel_mps2", self.turn_lateral_accel_mps2),
            ("turn_window_m", self.turn_window_m),
        ];
        for (name, value) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(DwaError::InvalidParameter {
                    name,
                    value,
                    expected: "a finite value > 0",
                });
            }
        }
        let weights = [
            ("w_path", self.w_path),
            ("w_goal", self.w_goal),
            ("w_clearance", self.w_clearance),
            ("w_people", self.w_people),
            ("min_travel_m", self.min_travel_m),
            ("goal_tolerance_m", self.goal_tolerance_m),
            ("stopped_speed_mps", self.stopped_speed_mps),
            ("stop_time_s", self.stop_time_s),
            ("narrow_gap_m", self.narrow_gap_m),
        ];
        for (name, value) in weights {
            if !(value.is_finite() && value >= 0.0) {
                return Err(DwaError::InvalidParameter {
                    name,
                    value,
                    expected: "a finite value ≥ 0",
                });
            }
        }
        if self.v_samples == 0 || self.omega_samples == 0 || self.horizon_s / self.step_s > 1e4 {
            return Err(DwaError::InvalidParameter {
                name: "v_samples/omega_samples/horizon_s",
                value: 0.0,
                expected: "at least one sample of each and at most 10⁴ steps",
            });
        }
        Ok(())
    }
}

/// A planner that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DwaError {
    #[error("DWA parameter {name} = {value}: expected {expected}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
}
