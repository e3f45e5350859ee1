//! People the tracker sees moving, as the DWA's time-indexed obstacles
//! (docs/design.md §4.10 checks the footprint against the costmap, which only holds where
//! people are now; a person walking head-on closes the gap at the sum of both
//! speeds, so the check must also ask where they will be when the robot gets
//! there).
//!
//! Besides the hard check ([`MovingObstacle::touches`]), the scoring asks for
//! room ([`MovingObstacle::approach_cost`]): a trajectory that passes a walking
//! person just outside the kept radius is viable but costs more than one that
//! gives way early, so the robot eases aside or slows while it still can (a
//! self-balancing robot needs about a second to stop).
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
        self.gap_m(t_s, x, y, c, s, half_length_m, half_width_m) < 0.0
    }

    /// The gap between the footprint (as in [`MovingObstacle::touches`]) and
    /// the person's kept radius at `t_s`, metres; negative when it touches.
    #[inline]
    pub fn gap_m(
        &self,
        t_s: f64,
        x: f64,
        y: f64,
        c: f64,
        s: f64,
        half_length_m: f64,
        half_width_m: f64,
    ) -> f64 {
        let qx = self.position.x + self.velocity.x * t_s - x;
        let qy = self.position.y + self.velocity.y * t_s - y;
        let lx = c * qx + s * qy;
        let ly = -s * qx + c * qy;
        let dx = (lx.abs() - half_length_m).max(0.0);
        let dy = (ly.abs() - half_width_m).max(0.0);
        (dx * dx + dy * dy).sqrt() - self.radius_m
    }

    /// The cost of a gap of `gap_m`, in [0, 1]: `(1 − gap/comfort)²` under
    /// `comfort_m`, 0 beyond (the shape of a costmap's inflation, on the gap).
    #[inline]
    pub fn approach_cost(gap_m: f64, comfort_m: f64) -> f64 {
        let u = (1.0 - gap_m.max(0.0) / comfort_m).max(0.0);
        u * u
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

    #[test]
    fn the_gap_agrees_with_the_hard_check_and_the_cost_falls_with_it() {
        // Closed form: a person 2 m ahead on the axis, radius 0.4, footprint
        // half length 0.3 → gap 2 − 0.3 − 0.4 = 1.3 m; walking at −1 m/s the
        // gap at t is 1.3 − t until it touches.
        let p = MovingObstacle {
            position: Vec2::new(2.0, 0.0),
            velocity: Vec2::new(-1.0, 0.0),
            radius_m: 0.4,
        };
        for (t, want) in [(0.0, 1.3), (0.5, 0.8), (1.0, 0.3)] {
            let got = p.gap_m(t, 0.0, 0.0, 1.0, 0.0, 0.3, 0.3);
            assert!((got - want).abs() < 1e-12, "t {t}: {got} vs {want}");
        }
        // Off a corner: the robot turned 90° at the origin (half length 0.3
        // along y now, half width 0.2 along x), the person at (1.2, 1.3)
        // standing: the corner is (0.2, 0.3), the gap √(1² + 1²) − 0.4.
        let q = MovingObstacle {
            position: Vec2::new(1.2, 1.3),
            velocity: Vec2::zeros(),
            radius_m: 0.4,
        };
        let got = q.gap_m(0.0, 0.0, 0.0, 0.0, 1.0, 0.3, 0.2);
        assert!((got - (2f64.sqrt() - 0.4)).abs() < 1e-12, "{got}");
        // The cost: 1 at or inside the radius, 0 from the comfort gap on,
        // (1 − 0.5)² = 0.25 half way.
        assert_eq!(MovingObstacle::approach_cost(-0.1, 1.0), 1.0);
        assert_eq!(MovingObstacle::approach_cost(0.0, 1.0), 1.0);
        assert!((MovingObstacle::approach_cost(0.5, 1.0) - 0.25).abs() < 1e-12);
        assert_eq!(MovingObstacle::approach_cost(1.0, 1.0), 0.0);
        assert_eq!(MovingObstacle::approach_cost(3.0, 1.0), 0.0);
    }
}
