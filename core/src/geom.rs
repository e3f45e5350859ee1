//! The geometry kernel shared by every stage: poses and points in the map
//! frame, segment distance and the even-odd polygon test (here), the convex
//! hull (`hull`) and WGS-84 ↔ ECEF (`wgs84`). Perception, the simulator, the
//! costmap, localization and the recorder use these copies, not their own.

use serde::{Deserialize, Serialize};

pub mod hull;
pub mod wgs84;

/// A point or vector in the plane, metres.
pub type Vec2 = nalgebra::Vector2<f64>;

/// A planar pose: position in metres, heading in radians (counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    pub x_m: f64,
    pub y_m: f64,
    pub yaw_rad: f64,
}

impl Pose2 {
    pub const fn new(x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
        Self { x_m, y_m, yaw_rad }
    }

    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x_m, self.y_m)
    }

    /// Maps a point given in this pose's frame into the parent frame.
    pub fn transform_point(&self, local: Vec2) -> Vec2 {
        self.to_parent().apply(local)
    }

    /// This pose as a transform into the parent frame with its sine and
    /// cosine taken once, for mapping many points.
    pub fn to_parent(&self) -> ToParent {
        let (sin, cos) = self.yaw_rad.sin_cos();
        ToParent {
            x_m: self.x_m,
            y_m: self.y_m,
            sin,
            cos,
        }
    }

    /// Maps a point given in the parent frame into this pose's frame.
    pub fn inverse_transform_point(&self, world: Vec2) -> Vec2 {
        let (s, c) = self.yaw_rad.sin_cos();
        let d = world - self.position();
        Vec2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }
}

/// [`Pose2::transform_point`] with the heading's sine and cosine kept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToParent {
    x_m: f64,
    y_m: f64,
    sin: f64,
    cos: f64,
}

impl ToParent {
    /// Maps a point given in the pose's frame into the parent frame.
    #[inline]
    pub fn apply(&self, local: Vec2) -> Vec2 {
        let (s, c) = (self.sin, self.cos);
        Vec2::new(
            self.x_m + c * local.x - s * local.y,
            self.y_m + s * local.x + c * local.y,
        )
    }
}

/// Distance from a point to segment `a`–`b` (to `a` if the segment is a point).
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    (p - closest_on_segment(p, a, b).0).norm()
}

/// The point of segment `a`–`b` closest to `p` and its parameter in [0, 1]
/// (`a` and 0 if the segment is a point).
pub fn closest_on_segment(p: Vec2, a: Vec2, b: Vec2) -> (Vec2, f64) {
    let e = b - a;
    let len_sq = e.norm_squared();
    let s = if len_sq > 0.0 {
        ((p - a).dot(&e) / len_sq).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + e * s, s)
}

/// Whether `p` lies inside the polygon `verts` (even-odd rule; points on the
/// boundary may go either way).
pub fn point_in_polygon(p: Vec2, verts: &[Vec2]) -> bool {
    let mut inside = false;
    let n = verts.len();
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (verts[i], verts[j]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Wraps an angle to (-π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut r = a.rem_euclid(std::f64::consts::TAU);
    if r > std::f64::consts::PI {
        r -= std::f64::consts::TAU;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_round_trip() {
        let p = Pose2::new(1.0, -2.0, 0.7);
        let q = Vec2::new(0.3, 4.0);
        let back = p.inverse_transform_point(p.transform_point(q));
        assert!((back - q).norm() < 1e-12);
    }

    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-12);
    }
}
