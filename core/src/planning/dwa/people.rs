//! The cheap rejection of walking people in the DWA's scoring loop
//! (docs/design.md §4.10, our [`MovingObstacle`] addition): most people in a hall are too far
//! from anything the window can reach to touch the footprint or to cost, and
//! the exact gap (a rotation and a square root per person and step) is then
//! wasted work.
//!
//! Two bounds, both exact in effect (a person is only skipped where the exact
//! gap would exceed the comfort gap, so they neither touch nor cost: the
//! approach cost is exactly 0 there and `max` with 0 changes nothing):
//! - per plan, people whose predicted path stays farther from the start than
//!   the fastest sample can roll in the horizon, plus the bound below, are
//!   dropped ([`people_in_reach`]);
//! - per step, a kept person whose centre is farther than the footprint's
//!   circumscribed radius + their kept radius + the comfort gap is skipped
//!   ([`NearPerson::is_beyond`]).

use super::MovingObstacle;
use crate::geom::Vec2;

/// Slack on the per-step bound, metres: covers the rounding of the gap's own
/// arithmetic (a few ulps of positions of at most kilometres, and the heading
/// recurrence's drift of `c² + s²` from 1, ≈ 10⁻¹³) many times over.
const STEP_SLACK_M: f64 = 1e-6;

/// Slack on the per-plan bound, metres, besides the arcs' rounding: generous,
/// since a kept person only costs the per-step test.
const PLAN_SLACK_M: f64 = 0.01;

/// A walking person as the scoring loop sees them.
#[derive(Debug, Clone, Copy)]
pub(super) struct NearPerson {
    pub obstacle: MovingObstacle,
    /// Beyond this squared centre distance the person neither touches the
    /// footprint nor costs anything, m².
    beyond_sq_m2: f64,
}

impl NearPerson {
    /// The person with the bound for this footprint and comfort gap.
    pub fn new(obstacle: MovingObstacle, circumscribed_m: f64, comfort_m: f64) -> Self {
        let within_m = matter_within_m(&obstacle, circumscribed_m, comfort_m);
        NearPerson {
            obstacle,
            beyond_sq_m2: within_m * within_m,
        }
    }

    /// The person without a bound: always given the exact test.
    pub fn exact(obstacle: MovingObstacle) -> Self {
        NearPerson {
            obstacle,
            beyond_sq_m2: f64::INFINITY,
        }
    }

    /// Whether the person, at `t_s`, is too far from a footprint centred at
    /// (x, y) to matter (the exact gap is then beyond the comfort gap).
    #[inline]
    pub fn is_beyond(&self, t_s: f64, x: f64, y: f64) -> bool {
        let m = &self.obstacle;
        let qx = m.position.x + m.velocity.x * t_s - x;
        let qy = m.position.y + m.velocity.y * t_s - y;
        // NaN compares false: such a person goes to the exact test, as before.
        qx * qx + qy * qy > self.beyond_sq_m2
    }
}

/// The reach within which a person matters, metres: the gap from a
/// footprint to a kept radius is at least the centre distance less the
/// circumscribed radius and the kept radius.
fn matter_within_m(m: &MovingObstacle, circumscribed_m: f64, comfort_m: f64) -> f64 {
    (circumscribed_m + m.radius_m + comfort_m + STEP_SLACK_M).max(0.0)
}

/// Distance from `from` to the person's predicted positions over
/// `[0, horizon_s]` (a segment), metres.
fn distance_to_path_m(m: &MovingObstacle, from: Vec2, horizon_s: f64) -> f64 {
    let a = m.position - from;
    let d = m.velocity * horizon_s;
    let dd = d.dot(&d);
    let u = if dd > 0.0 {
        (-a.dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * u).norm()
}

/// The people who may touch or cost for some sample of a window whose
/// fastest sample is `v_abs_max_mps`, from a start at `from`, over
/// `horizon_s`. A centre at `t` is within `|v|·t` of the start (an arc is no
/// shorter than its chord), less the arcs' rounding `arc_rounding_m`.
pub(super) fn people_in_reach(
    moving: &[MovingObstacle],
    from: Vec2,
    v_abs_max_mps: f64,
    horizon_s: f64,
    arc_rounding_m: f64,
    circumscribed_m: f64,
    comfort_m: f64,
    into: &mut Vec<NearPerson>,
) {
    into.clear();
    let rolled_m = v_abs_max_mps * horizon_s + arc_rounding_m + PLAN_SLACK_M;
    for m in moving {
        let within_m = matter_within_m(m, circumscribed_m, comfort_m);
        // NaN compares false: kept, so the exact test sees it as before.
        if distance_to_path_m(m, from, horizon_s) - rolled_m > within_m {
            continue;
        }
        into.push(NearPerson::new(*m, circumscribed_m, comfort_m));
    }
}

/// Every person, each given the exact test (the reference for both bounds).
pub(super) fn all_people(moving: &[MovingObstacle], into: &mut Vec<NearPerson>) {
    into.clear();
    into.extend(moving.iter().copied().map(NearPerson::exact));
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn a_person_beyond_the_bound_has_a_gap_beyond_the_comfort_gap() {
        // Random footprints, poses and people: whenever the cheap test skips,
        // the exact gap exceeds the comfort gap (so the cost is exactly 0);
        // and the test skips often enough to be worth it.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut skipped, mut near, mut close_calls) = (0, 0, 0);
        for _ in 0..200_000 {
            let (hl, hw): (f64, f64) = (rng.random_range(0.1..0.6), rng.random_range(0.1..0.6));
            let comfort = rng.random_range(0.05..1.0);
            let m = MovingObstacle {
                position: Vec2::new(rng.random_range(-4.0..4.0), rng.random_range(-4.0..4.0)),
                velocity: Vec2::new(rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)),
                radius_m: rng.random_range(0.0..0.6),
            };
            let person = NearPerson::new(m, hl.hypot(hw), comfort);
            let (x, y) = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            let (s, c) = rng.random_range(-4.0..4.0_f64).sin_cos();
            let t = rng.random_range(0.0..3.0);
            let gap = m.gap_m(t, x, y, c, s, hl, hw);
            if person.is_beyond(t, x, y) {
                skipped += 1;
                assert!(gap > comfort, "gap {gap} ≤ comfort {comfort}");
                assert_eq!(MovingObstacle::approach_cost(gap, comfort), 0.0);
                if gap < comfort + 0.02 {
                    close_calls += 1;
                }
            } else {
                near += 1;
            }
        }
        // Skips within 2 cm of the comfort gap: the bound is tight somewhere.
        assert!(
            skipped > 100_000 && near > 10_000 && close_calls > 20,
            "{skipped} {near} {close_calls}"
        );
    }

    #[test]
    fn the_path_distance_matches_a_dense_sampling() {
        // Second method: the minimum over 10⁵ samples of the path, within
        // the sampling's spacing (≤ 5·10⁻⁵ m here).
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..50 {
            let m = MovingObstacle {
                position: Vec2::new(rng.random_range(-4.0..4.0), rng.random_range(-4.0..4.0)),
                velocity: Vec2::new(rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)),
                radius_m: 0.4,
            };
            let from = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
            let got = distance_to_path_m(&m, from, 3.0);
            let n = 100_000;
            let want = (0..=n)
                .map(|i| (m.position + m.velocity * (3.0 * i as f64 / n as f64) - from).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(got <= want + 1e-12 && want - got < 5e-5, "{got} vs {want}");
        }
        // Standing still: the distance to the point.
        let m = MovingObstacle {
            position: Vec2::new(3.0, 4.0),
            velocity: Vec2::zeros(),
            radius_m: 0.4,
        };
        assert_eq!(distance_to_path_m(&m, Vec2::zeros(), 3.0), 5.0);
    }
}
