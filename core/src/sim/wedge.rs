//! The plan wedge of one RS16 column (docs/design.md §5): the 16 lasers of a column fire
//! at one instant in one vertical plane of the sensor, so the plans of their
//! rays lie in the thin wedge spanned by the top and the bottom laser's plans.
//! What no ray of the wedge can meet (people, door panels, solids, ground
//! regions and their edges) is culled once per column; every test here is
//! conservative, so culling never drops a true hit.

use crate::geom::Vec2;

use super::world::DoorPanel;

/// Centre and radius of a circle around a door panel's plan rectangle.
pub(super) fn bounding_circle(panel: &DoorPanel) -> (Vec2, f64) {
    let center = panel.corners.iter().sum::<Vec2>() / panel.corners.len() as f64;
    let radius_m = panel
        .corners
        .iter()
        .map(|c| (c - center).norm())
        .fold(0.0, f64::max);
    // Slack for rounding: culling must never drop a true hit.
    (center, radius_m * (1.0 + 1e-9) + 1e-9)
}

/// The plan wedge swept by one column's rays: apex, unit bisector, tangent of
/// the half-angle. `None` when the wedge is not narrower than 180°.
#[derive(Debug, Clone, Copy)]
pub(super) struct Wedge {
    pub apex: Vec2,
    /// Unit vector.
    pub bisector: Vec2,
    pub tan_half: f64,
}

impl Wedge {
    pub(super) fn new(apex: Vec2, da: Vec2, db: Vec2) -> Option<Wedge> {
        let (na, nb) = (da.norm(), db.norm());
        if !(na > 0.0 && nb > 0.0) {
            return None;
        }
        let (ua, ub) = (da / na, db / nb);
        let sum = ua + ub;
        let len = sum.norm();
        if len < 1e-9 {
            return None;
        }
        let bisector = sum / len;
        let cos_half = ua.dot(&bisector);
        if cos_half <= 1e-9 {
            return None;
        }
        let sin_half = (ua.x * bisector.y - ua.y * bisector.x).abs();
        // A little slack for rounding: culling must never drop a true hit.
        Some(Wedge {
            apex,
            bisector,
            tan_half: sin_half / cos_half * (1.0 + 1e-9) + 1e-12,
        })
    }

    /// Conservative: true whenever the circle `(c, r)` meets the wedge. A point
    /// q of the wedge has |lateral(q)| ≤ τ·along(q); moving by at most r to
    /// the centre gives lateral ≤ r + τ·(along + r) and along ≥ −r.
    #[inline]
    pub(super) fn may_touch(&self, c: Vec2, r: f64) -> bool {
        let w = c - self.apex;
        let along = w.dot(&self.bisector);
        let lateral = (self.bisector.x * w.y - self.bisector.y * w.x).abs();
        along >= -r && lateral <= r + self.tan_half * (along + r) + 1e-9
    }

    /// Distance of `p` from the apex along the bisector: a lower bound on the
    /// plan distance of `p` from the apex.
    #[inline]
    pub(super) fn along(&self, p: Vec2) -> f64 {
        (p - self.apex).dot(&self.bisector)
    }

    /// Conservative: true whenever the convex hull of `points` meets the
    /// wedge. The wedge is the intersection of the two half-planes
    /// `±lateral ≤ τ·along` (and lies ahead of its apex); a hull wholly
    /// outside one of them (by more than
    /// `HULL_SLACK_M`, far above rounding) is disjoint from it.
    pub(super) fn may_touch_hull(&self, points: &[Vec2]) -> bool {
        let (mut left_out, mut right_out, mut behind) = (true, true, true);
        for &p in points {
            let w = p - self.apex;
            let along = w.dot(&self.bisector);
            let lateral = self.bisector.x * w.y - self.bisector.y * w.x;
            left_out &= lateral - self.tan_half * along > HULL_SLACK_M;
            right_out &= -lateral - self.tan_half * along > HULL_SLACK_M;
            behind &= along < -HULL_SLACK_M;
        }
        !points.is_empty() && !left_out && !right_out && !behind
    }
}

/// Slack of the hull test, metres: rounding in the ray tests is ~1e-13 m at
/// site scale, so a solid this far outside a wedge cannot return a hit.
const HULL_SLACK_M: f64 = 1e-6;

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn wedge_culling_is_conservative_and_selective() {
        // Second method: sample rays densely across the wedge; any circle one of
        // them meets must pass the cull.
        let o = Vec2::new(1.0, -2.0);
        let (da, db) = (Vec2::new(1.0, -0.05), Vec2::new(1.0, 0.08));
        let wedge = Wedge::new(o, da, db).unwrap();
        let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(5);
        let mut rejected = 0;
        for _ in 0..5000 {
            let c = o + Vec2::new(
                rand::Rng::random_range(&mut rng, -3.0..20.0),
                rand::Rng::random_range(&mut rng, -4.0..4.0),
            );
            let r = 0.25;
            let touched = (0..=200).any(|k| {
                let s = f64::from(k) / 200.0;
                let d = da * (1.0 - s) + db * s;
                let w = c - o;
                let t = (w.dot(&d) / d.norm_squared()).max(0.0);
                (w - d * t).norm() <= r
            });
            let kept = wedge.may_touch(c, r);
            assert!(kept || !touched, "dropped a touched circle at {c:?}");
            rejected += usize::from(!kept);
        }
        assert!(rejected > 3000, "culls most: {rejected}");
        assert!(Wedge::new(o, da, -da).is_none(), "reflex wedge: no culling");
    }
}
