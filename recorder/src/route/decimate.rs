//! Decimation of the accepted pose stream by travelled distance and heading
//! change (docs/design.md §4.8: routes are recorded by driving), before simplification.

use budde_core::geom::{Pose2, wrap_angle};

/// Indices of the poses to keep: the first, every pose at least
/// `distance_m` from the last kept one or turned at least `heading_rad` from
/// it, and the last. Heading keeps corners: a pivot turn moves little but
/// changes the route's direction.
pub fn decimate(poses: &[Pose2], distance_m: f64, heading_rad: f64) -> Vec<usize> {
    let Some(last_index) = poses.len().checked_sub(1) else {
        return Vec::new();
    };
    let mut kept = vec![0];
    let mut anchor = poses[0];
    for (i, pose) in poses.iter().enumerate().skip(1) {
        let moved_m = (pose.position() - anchor.position()).norm();
        let turned_rad = wrap_angle(pose.yaw_rad - anchor.yaw_rad).abs();
        if moved_m >= distance_m || turned_rad >= heading_rad {
            kept.push(i);
            anchor = *pose;
        }
    }
    if kept.last() != Some(&last_index) {
        kept.push(last_index);
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_keeps_one_pose_per_distance_step() {
        // 0.1 m steps over 10 m: every 5th pose at 0.5 m, i.e. 21 poses (0 and 100 included).
        let poses: Vec<Pose2> = (0..=100)
            .map(|i| Pose2::new(i as f64 * 0.1, 0.0, 0.0))
            .collect();
        let kept = decimate(&poses, 0.5 - 1e-9, 1.0);
        assert_eq!(kept, (0..=100).step_by(5).collect::<Vec<_>>());
    }

    #[test]
    fn pivot_turn_is_kept_by_heading() {
        // In place, 3° per pose: 10° is first reached at pose 4 (12°), then 8 (24°).
        let poses: Vec<Pose2> = (0..=9)
            .map(|i| Pose2::new(0.0, 0.0, (3.0 * i as f64).to_radians()))
            .collect();
        assert_eq!(decimate(&poses, 0.5, 10f64.to_radians()), vec![0, 4, 8, 9]);
    }

    #[test]
    fn empty_and_single() {
        assert!(decimate(&[], 0.5, 0.1).is_empty());
        assert_eq!(decimate(&[Pose2::default()], 0.5, 0.1), vec![0]);
    }
}
