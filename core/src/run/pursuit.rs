//! The technician's hands for the localization dry run (docs/design.md §5): a pure-pursuit
//! driver that steers the robot along a mission plan from the *ground-truth*
//! pose. It stands in for a person driving by teleop, not for the stack: the
//! localizer under test never sees what it uses.

use crate::geom::{Pose2, wrap_angle};
use crate::planning::plan::MissionPlan;

/// How the technician drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PursuitParams {
    /// Cruising speed, m/s.
    pub speed_mps: f64,
    /// Look-ahead along the plan, m.
    pub lookahead_m: f64,
    /// Yaw-rate limit, rad/s (docs/design.md §4.14: 1.0).
    pub yaw_rate_max_rps: f64,
    /// Braking used to slow for the end of the path, m/s².
    pub decel_mps2: f64,
}

impl Default for PursuitParams {
    fn default() -> Self {
        Self {
            speed_mps: 1.0,
            lookahead_m: 1.2,
            yaw_rate_max_rps: 1.0,
            decel_mps2: 0.5,
        }
    }
}

/// One command of the driver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PursuitCommand {
    pub v_mps: f64,
    pub omega_rps: f64,
    /// Arc length of the robot's projection on the plan, m.
    pub station_m: f64,
}

/// Pure pursuit along `plan` up to `end_station_m`.
#[derive(Debug, Clone)]
pub struct PurePursuit {
    params: PursuitParams,
    station_m: f64,
    end_station_m: f64,
}

impl PurePursuit {
    pub fn new(params: PursuitParams, end_station_m: f64) -> Self {
        Self {
            params,
            station_m: 0.0,
            end_station_m,
        }
    }

    /// The curvature that brings a robot at `pose` onto `target` along a
    /// circular arc (the pure-pursuit law κ = 2 sin α / ℓ), 1/m.
    pub fn curvature(pose: Pose2, target: crate::geom::Vec2) -> f64 {
        let local = pose.inverse_transform_point(target);
        let l2 = local.norm_squared();
        if l2 < 1e-12 {
            return 0.0;
        }
        // 2 sin α / ℓ with sin α = y / ℓ.
        2.0 * local.y / l2
    }

    /// The command for a robot at `pose` (ground truth).
    pub fn command(&mut self, plan: &MissionPlan, pose: Pose2) -> PursuitCommand {
        if let Some(p) = plan.project(pose.position(), Some(self.station_m)) {
            self.station_m = p.station_m;
        }
        let remaining_m = (self.end_station_m - self.station_m).max(0.0);
        let target_station = (self.station_m + self.params.lookahead_m).min(plan.length_m());
        let mut target = plan.point_at(target_station);
        if (target - pose.position()).norm() < 0.5 * self.params.lookahead_m {
            // Near the end of the plan: aim past it along its last heading.
            let h = plan.heading_at(target_station);
            target += crate::geom::Vec2::new(h.cos(), h.sin()) * self.params.lookahead_m;
        }
        let kappa = Self::curvature(pose, target);
        // Slow enough for the curve and to stop at the end.
        let mut v = self
            .params
            .speed_mps
            .min((2.0 * self.params.decel_mps2 * remaining_m).sqrt());
        if kappa.abs() > 1e-9 {
            v = v.min(self.params.yaw_rate_max_rps / kappa.abs());
        }
        // Facing away from the target: turn on the spot first.
        let bearing = {
            let l = pose.inverse_transform_point(target);
            wrap_angle(l.y.atan2(l.x))
        };
        let (v, omega) = if bearing.abs() > std::f64::consts::FRAC_PI_2 {
            (0.0, self.params.yaw_rate_max_rps.copysign(bearing))
        } else {
            let w = (v * kappa).clamp(-self.params.yaw_rate_max_rps, self.params.yaw_rate_max_rps);
            (v, w)
        };
        PursuitCommand {
            v_mps: if remaining_m < 0.05 { 0.0 } else { v },
            omega_rps: if remaining_m < 0.05 { 0.0 } else { omega },
            station_m: self.station_m,
        }
    }

    pub fn station_m(&self) -> f64 {
        self.station_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec2;

    #[test]
    fn curvature_of_a_point_on_a_circle_is_its_inverse_radius() {
        // A robot at the origin heading +x is tangent to the circle of radius R
        // centred at (0, R); any point on it must give κ = 1/R (closed form).
        for &r in &[0.5, 2.0, 10.0] {
            for &phi in &[0.1_f64, 0.5, 1.0, 2.0] {
                let target = Vec2::new(r * phi.sin(), r - r * phi.cos());
                let k = PurePursuit::curvature(Pose2::new(0.0, 0.0, 0.0), target);
                assert!((k - 1.0 / r).abs() < 1e-12, "R {r} φ {phi}: κ {k}");
            }
        }
        // Mirrored: the circle to the right gives −1/R.
        let k = PurePursuit::curvature(Pose2::new(0.0, 0.0, 0.0), Vec2::new(1.0, -1.0));
        assert!((k + 1.0).abs() < 1e-12);
    }
}
