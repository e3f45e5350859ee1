//! The scan-matching slice's per-point geometry (docs/design.md §4.7), used by
//! [`super::front::LocalizationFront`]'s split: the deskew of a point over the
//! LiDAR's sweep, its azimuth bin, and the grown human boxes whose points are
//! left out of the slice. Each fast form is proven equal, bit for bit, to the
//! straightforward one in the tests.

use super::io::Inputs;
use crate::geom::Vec2;
use crate::perception::OrientedBox;

/// The robot's motion over the LiDAR's revolution, to bring every point of the
/// scan matcher's slice into the robot frame at the end of the sweep (the time
/// the localizer estimates). The RS16 turns once per tick (10 Hz) and clockwise
/// from straight ahead, so the column at azimuth `a` fired a fraction
/// `frac(−a / 2π)` into the sweep; the motion is taken as constant over the
/// tick, at the odometry's speed and the IMU's yaw rate. Without it a turn at
/// 1 rad/s smears a wall 10 m away by up to 1 m (0.1 rad × 10 m) and the match
/// disagrees with the prediction enough to be gated (without it the turns in the
/// wide halls of Blocco Sud went LOST).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SweepMotion {
    pub speed_mps: f64,
    pub yaw_rate_rps: f64,
    pub sweep_s: f64,
}

impl SweepMotion {
    /// From this tick's odometry and IMU (implausible readings: no correction).
    pub fn from_inputs(inputs: &Inputs, sweep_s: f64) -> Self {
        let speed_mps = Some(inputs.odometry.v_mps)
            .filter(|v| v.is_finite() && v.abs() <= 5.0)
            .unwrap_or(0.0);
        let yaw_rate_rps = [inputs.imu.yaw_rate_rps, inputs.odometry.yaw_rate_rps]
            .into_iter()
            .find(|w| w.is_finite() && w.abs() <= std::f64::consts::TAU)
            .unwrap_or(0.0);
        Self {
            speed_mps,
            yaw_rate_rps,
            sweep_s: if sweep_s.is_finite() && sweep_s > 0.0 {
                sweep_s
            } else {
                0.0
            },
        }
    }

    /// `q`, seen in the robot frame of its column's instant, in the robot
    /// frame at the end of the sweep.
    pub fn deskew(&self, q: Vec2) -> Vec2 {
        if self.sweep_s == 0.0 {
            return q;
        }
        let fraction = (-q.y.atan2(q.x) / std::f64::consts::TAU).rem_euclid(1.0);
        let before_end_s = self.sweep_s * (1.0 - fraction);
        // The end pose in the column's frame: a circular arc.
        let turn = self.yaw_rate_rps * before_end_s;
        let run = self.speed_mps * before_end_s;
        // `sin_cos` is `(sin, cos)`: computed once here and reused for the
        // inverse transform (as `Pose2::inverse_transform_point` does it).
        let (sin_turn, cos_turn) = turn.sin_cos();
        let (dx, dy) = if turn.abs() > 1e-9 {
            (run * sin_turn / turn, run * (1.0 - cos_turn) / turn)
        } else {
            (run, 0.0)
        };
        let d = q - Vec2::new(dx, dy);
        Vec2::new(
            cos_turn * d.x + sin_turn * d.y,
            -sin_turn * d.x + cos_turn * d.y,
        )
    }
}

/// The slice bin of azimuth atan2(y, x): `⌊(az + π) / 2π · bins⌋ mod bins`.
pub(super) fn slice_bin_exact(q: Vec2, bins: usize) -> usize {
    let az = q.y.atan2(q.x);
    (((az + std::f64::consts::PI) / std::f64::consts::TAU) * bins as f64) as usize % bins
}

/// Angle from a bin edge beyond which the f32 azimuth decides the bin, rad:
/// f32 `atan2f` (a few 1e-7 rad) on coordinates rounded to f32 (≈ 1e-7
/// rad) is at most ~1e-6 rad from the f64 azimuth.
const BIN_EDGE_MARGIN_RAD: f64 = 1e-5;

/// [`slice_bin_exact`] with the cheaper f32 `atan2f` wherever the azimuth is
/// farther than [`BIN_EDGE_MARGIN_RAD`] from a bin edge (the same bin
/// then); at the edges, and for points too small or too large for f32, the
/// f64 azimuth as before. The result is the exact one.
pub(super) fn slice_bin(q: Vec2, bins: usize) -> usize {
    let (x, y) = (q.x as f32, q.y as f32);
    let size = x.abs().max(y.abs());
    if size.is_finite() && size >= 1e-30 {
        let az = f64::from(y.atan2(x));
        let t = ((az + std::f64::consts::PI) / std::f64::consts::TAU) * bins as f64;
        let floor = t.floor();
        let edge_rad = (t - floor).min(floor + 1.0 - t) * std::f64::consts::TAU / bins as f64;
        if floor >= 0.0 && edge_rad > BIN_EDGE_MARGIN_RAD {
            return floor as usize % bins;
        }
    }
    slice_bin_exact(q, bins)
}

/// A human box grown by the margin, for the test "is this point inside":
/// in the box's frame, |x| ≤ half length + margin and |y| ≤ half width +
/// margin. The yaw's sine and cosine and the grown half extents are computed
/// once per box, not per point, with the same float operations as
/// `Pose2::inverse_transform_point` (the reference in the tests).
#[derive(Debug, Clone, Copy)]
pub(super) struct HumanBox {
    center: Vec2,
    sin_yaw: f64,
    cos_yaw: f64,
    limit_x_m: f64,
    limit_y_m: f64,
    /// Squared radius of a circle holding the grown box, widened well past
    /// the rounding of the rotation (≈ 1e-16 relative): a point outside it
    /// is outside the box, without the rotation.
    reject_sq_m2: f64,
}

impl HumanBox {
    pub(super) fn new(b: &OrientedBox, margin: f64) -> Self {
        // `Pose2::inverse_transform_point` takes `sin_cos` of the yaw.
        let (sin_yaw, cos_yaw) = b.yaw_rad.sin_cos();
        let limit_x_m = b.half_extents_m.x + margin;
        let limit_y_m = b.half_extents_m.y + margin;
        Self {
            center: b.center,
            sin_yaw,
            cos_yaw,
            limit_x_m,
            limit_y_m,
            reject_sq_m2: (limit_x_m * limit_x_m + limit_y_m * limit_y_m) * (1.0 + 1e-6) + 1e-9,
        }
    }

    pub(super) fn contains(&self, p: Vec2) -> bool {
        let d = p - self.center;
        // NaN boxes fail this reject and the exact test below, as in `inside_box`.
        if d.x * d.x + d.y * d.y > self.reject_sq_m2 {
            return false;
        }
        let (s, c) = (self.sin_yaw, self.cos_yaw);
        let local = Vec2::new(c * d.x + s * d.y, -s * d.x + c * d.y);
        local.x.abs() <= self.limit_x_m && local.y.abs() <= self.limit_y_m
    }
}

#[cfg(test)]
/// The straightforward box test the split used to make per point.
pub(super) fn inside_box(b: &OrientedBox, p: Vec2, margin: f64) -> bool {
    let local =
        crate::geom::Pose2::new(b.center.x, b.center.y, b.yaw_rad).inverse_transform_point(p);
    local.x.abs() <= b.half_extents_m.x + margin && local.y.abs() <= b.half_extents_m.y + margin
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Pose2;

    /// The deskew as first written: `sin`, `cos`, then a `Pose2` transform.
    fn deskew_reference(m: &SweepMotion, q: Vec2) -> Vec2 {
        if m.sweep_s == 0.0 {
            return q;
        }
        let fraction = (-q.y.atan2(q.x) / std::f64::consts::TAU).rem_euclid(1.0);
        let before_end_s = m.sweep_s * (1.0 - fraction);
        let turn = m.yaw_rate_rps * before_end_s;
        let run = m.speed_mps * before_end_s;
        let (dx, dy) = if turn.abs() > 1e-9 {
            (run * turn.sin() / turn, run * (1.0 - turn.cos()) / turn)
        } else {
            (run, 0.0)
        };
        Pose2::new(dx, dy, turn).inverse_transform_point(q)
    }

    #[test]
    fn the_fast_box_and_deskew_equal_the_straightforward_ones() {
        // Exact equality (bits) against the reference on random boxes and
        // points, many of them on or near the grown box's edges and corners.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let mut inside = 0usize;
        for _ in 0..2_000 {
            let b = OrientedBox {
                center: Vec2::new(rng.random_range(-20.0..20.0), rng.random_range(-20.0..20.0)),
                half_extents_m: Vec2::new(rng.random_range(0.0..0.6), rng.random_range(0.0..0.4)),
                yaw_rad: rng.random_range(-1.6..1.6),
            };
            let margin = [0.15, 0.0, -0.05][rng.random_range(0..3)];
            let fast = HumanBox::new(&b, margin);
            let (s, c) = b.yaw_rad.sin_cos();
            for _ in 0..200 {
                // A point at a random local position, or on an edge / corner.
                let lx = b.half_extents_m.x + margin;
                let ly = b.half_extents_m.y + margin;
                let (u, v) = match rng.random_range(0..3) {
                    0 => (rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)),
                    1 => (
                        lx * [-1.0, 1.0][rng.random_range(0..2)],
                        rng.random_range(-ly..=ly.abs()),
                    ),
                    _ => (lx, ly),
                };
                let p = b.center + Vec2::new(c * u - s * v, s * u + c * v);
                let want = inside_box(&b, p, margin);
                assert_eq!(fast.contains(p), want, "{b:?} {margin} {p:?}");
                inside += usize::from(want);
            }
        }
        assert!(inside > 10_000, "{inside}");
        let nan = OrientedBox {
            center: Vec2::new(f64::NAN, 0.0),
            half_extents_m: Vec2::new(0.3, 0.3),
            yaw_rad: 0.0,
        };
        assert!(!HumanBox::new(&nan, 0.15).contains(Vec2::new(0.0, 0.0)));

        for _ in 0..20_000 {
            let m = SweepMotion {
                speed_mps: rng.random_range(-1.5..1.5),
                yaw_rate_rps: [0.0, 1e-12, rng.random_range(-1.0..1.0)][rng.random_range(0..3)],
                sweep_s: [0.0, 0.1][rng.random_range(0..2)],
            };
            let q = Vec2::new(rng.random_range(-30.0..30.0), rng.random_range(-30.0..30.0));
            let (got, want) = (m.deskew(q), deskew_reference(&m, q));
            assert_eq!(
                (got.x.to_bits(), got.y.to_bits()),
                (want.x.to_bits(), want.y.to_bits()),
                "{m:?} {q:?}"
            );
        }
    }

    #[test]
    fn the_slice_bin_is_the_exact_one() {
        // Reference: the f64 atan2 bin, exact equality, on random points and on
        // points placed within 1e-6 rad of bin edges, for several bin counts.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(29);
        for bins in [360usize, 1, 7, 1000, 3600] {
            for k in 0..100_000 {
                let r: f64 =
                    [rng.random_range(0.1..60.0), 1e-35, 1e-300, 1e39][k % 20 / 17 * (k % 4)];
                let az = if k % 2 == 0 {
                    rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI)
                } else {
                    let edge = rng.random_range(0..=bins) as f64;
                    -std::f64::consts::PI
                        + edge * std::f64::consts::TAU / bins as f64
                        + rng.random_range(-1e-6..1e-6)
                };
                let q = Vec2::new(r * az.cos(), r * az.sin());
                assert_eq!(slice_bin(q, bins), slice_bin_exact(q, bins), "{q:?} {bins}");
            }
            for q in [
                Vec2::new(-1.0, 0.0),
                Vec2::new(-1.0, -0.0),
                Vec2::new(0.0, 0.0),
            ] {
                assert_eq!(slice_bin(q, bins), slice_bin_exact(q, bins), "{q:?}");
            }
        }
    }

    #[test]
    fn deskew_undoes_the_motion_between_a_column_and_the_sweep_end() {
        // A point straight left (azimuth +π/2) fires 3/4 into the sweep, 0.025 s
        // before its end. Driving straight at 1 m/s the robot then moves 0.025 m
        // forward: the point ends 0.025 m behind where it was seen (closed form).
        let m = SweepMotion {
            speed_mps: 1.0,
            yaw_rate_rps: 0.0,
            sweep_s: 0.1,
        };
        let q = m.deskew(Vec2::new(0.0, 5.0));
        assert!((q - Vec2::new(-0.025, 5.0)).norm() < 1e-12, "{q:?}");
        // Straight right (azimuth −π/2) fires 1/4 in: 0.075 s before the end.
        let q = m.deskew(Vec2::new(0.0, -5.0));
        assert!((q - Vec2::new(-0.075, -5.0)).norm() < 1e-12, "{q:?}");
        // Turning on the spot at 1 rad/s: a point ahead-left (azimuth +π/4,
        // fired 7/8 in, 0.0125 s before the end) rotates by −0.0125 rad.
        let m = SweepMotion {
            speed_mps: 0.0,
            yaw_rate_rps: 1.0,
            sweep_s: 0.1,
        };
        let a = std::f64::consts::FRAC_PI_4;
        let q = m.deskew(Vec2::new(10.0 * a.cos(), 10.0 * a.sin()));
        let b = a - 0.0125;
        assert!(
            (q - Vec2::new(10.0 * b.cos(), 10.0 * b.sin())).norm() < 1e-12,
            "{q:?}"
        );
    }

    #[test]
    fn deskew_matches_an_exact_arc_for_a_static_world_point() {
        // Second method: the robot drives an arc (v, ω) and sees a fixed world
        // point w from its pose at the column's instant; deskewed, the point
        // must equal w in the end pose's frame, to 1e-9 m.
        let (v, w_rate, sweep) = (1.2, 0.8, 0.1);
        let m = SweepMotion {
            speed_mps: v,
            yaw_rate_rps: w_rate,
            sweep_s: sweep,
        };
        let pose_at = |t: f64| {
            let th = w_rate * t;
            Pose2::new(v / w_rate * th.sin(), v / w_rate * (1.0 - th.cos()), th)
        };
        let end = pose_at(sweep);
        for k in 0..36 {
            let az = f64::from(k) * 10.0_f64.to_radians() - 3.0;
            // A point at azimuth `az` from the column pose; its column fired at:
            let fraction = (-az / std::f64::consts::TAU).rem_euclid(1.0);
            let column_pose = pose_at(sweep * fraction);
            let seen = Vec2::new(7.0 * az.cos(), 7.0 * az.sin());
            let world = column_pose.transform_point(seen);
            let expected = end.inverse_transform_point(world);
            let got = m.deskew(seen);
            assert!(
                (got - expected).norm() < 1e-9,
                "az {az}: {got:?} vs {expected:?}"
            );
        }
    }
}
