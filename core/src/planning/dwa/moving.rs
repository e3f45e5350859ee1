//! People the tracker sees moving, as the DWA's time-indexed obstacles (SPEC
//! §4.10 checks the footprint against the costmap, which only holds where
//! people are now; a person walking head-on closes the gap at the sum of both
//! speeds, so the check must also ask where they will be when the robot gets
//! there).
//!
//! Simplification (ours): each person keeps their tracked velocity over the
//! horizon (constant-velocity prediction, as the tracker's own motion model).

use crate::geom::Vec2;

/// A moving person, predicted at constant velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingObstacle {
    /// Position in the map frame now, metres.
    pub position: Vec2,
    /// Velocity in the map frame, m/s.
    pub velocity: Vec2,
    /// Radius kept clear around the person's predicted centre, metres
    /// (the person's half-width plus the wanted clearance).
    pub radius_m: f64,
}

impl MovingObstacle {
    /// Whether a `2·half_length × 2·half_width` footprint centred at (x, y)
    /// with heading (c, s) comes within `radius_m` of the person at `t_s`.
    #[inline]
    pub fn touches(
        &self,
        t_s: f64,
        x: f64,
        y: f64,
        c: f64,
        s: f64,
        half_length_m: f64,
        half_width_m: f64,
    ) -> bool {
        let qx = self.position.x + self.velocity.x * t_s - x;
        let qy = self.position.y + self.velocity.y * t_s - y;
        // Into the robot frame, then the distance to the rectangle.
        let lx = c * qx + s * qy;
        let ly = -s * qx + c * qy;
        let dx = (lx.abs() - half_length_m).max(0.0);
        let dy = (ly.abs() - half_width_m).max(0.0);
        dx * dx + dy * dy < self.radius_m * self.radius_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_on_person_meets_the_footprint_when_the_gap_closes() {
        // Robot at the origin facing +x, 0.6 × 0.6; a person 5 m ahead walking
        // at −1 m/s with radius 0.3: the gap 5 − 0.3 − 0.3 = 4.4 m closes at
        // t = 4.4 s (the robot standing still).
        let p = MovingObstacle {
            position: Vec2::new(5.0, 0.0),
            velocity: Vec2::new(-1.0, 0.0),
            radius_m: 0.3,
        };
        assert!(!p.touches(4.39, 0.0, 0.0, 1.0, 0.0, 0.3, 0.3));
        assert!(p.touches(4.41, 0.0, 0.0, 1.0, 0.0, 0.3, 0.3));
        // The same person beside a robot turned 90°: the rectangle's half
        // width is along x now, same numbers by symmetry.
        assert!(p.touches(4.41, 0.0, 0.0, 0.0, 1.0, 0.3, 0.3));
        // Diagonal: corner (0.3, 0.3); a point at (0.3 + 0.2, 0.3 + 0.2) is
        // 0.2828 from the corner: inside 0.3, outside 0.28.
        let q = MovingObstacle {
            position: Vec2::new(0.5, 0.5),
            velocity: Vec2::zeros(),
            radius_m: 0.3,
        };
        assert!(q.touches(0.0, 0.0, 0.0, 1.0, 0.0, 0.3, 0.3));
        let q = MovingObstacle {
            radius_m: 0.28,
            ..q
        };
        assert!(!q.touches(0.0, 0.0, 0.0, 1.0, 0.0, 0.3, 0.3));
    }
}
