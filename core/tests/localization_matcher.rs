//! Correlative scan matcher (docs/design.md §4.7): the coarse-to-fine search returns the
//! brute-force optimum, recovers a known offset, and its covariance reflects the
//! shape of the score surface (long along a featureless corridor).

mod localization_support;

use budde_core::geom::{Pose2, Vec2};
use budde_core::localization::{LikelihoodField, MatcherParams, match_scan};
use localization_support::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Independent reference: every pose of the window scored through the public
/// map-frame lookup (`Pose2::transform_point` + `likelihood_at`).
fn brute_force(field: &LikelihoodField, scan: &[Vec2], pred: Pose2, p: &MatcherParams) -> f64 {
    let res = field.resolution_m();
    let n_xy = (p.window_xy_m / res).round() as i64;
    let n_yaw = (p.window_yaw_rad / p.yaw_step_rad).round() as i64;
    let mut best = f64::NEG_INFINITY;
    for j in -n_yaw..=n_yaw {
        for dx in -n_xy..=n_xy {
            for dy in -n_xy..=n_xy {
                let pose = Pose2::new(
                    pred.x_m + dx as f64 * res,
                    pred.y_m + dy as f64 * res,
                    pred.yaw_rad + j as f64 * p.yaw_step_rad,
                );
                let s: f64 = scan
                    .iter()
                    .map(|q| field.likelihood_at(pose.transform_point(*q)))
                    .sum();
                best = best.max(s / scan.len() as f64);
            }
        }
    }
    best
}

#[test]
fn coarse_to_fine_finds_the_brute_force_optimum() {
    let grid = indoor_map();
    let field = grid.field();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let params = MatcherParams {
        window_xy_m: 0.2,
        window_yaw_rad: 0.05,
        ..MatcherParams::default()
    };
    for &truth in &[
        Pose2::new(9.0, 3.2, 0.1),
        Pose2::new(28.8, 10.0, 1.6),
        Pose2::new(16.5, 8.0, -2.0),
        Pose2::new(10.0, 18.8, 3.1),
    ] {
        let scan = grid.scan(truth, 360, 12.0, 0.02, &mut rng);
        let pred = Pose2::new(
            truth.x_m + rng.random_range(-0.15..0.15),
            truth.y_m + rng.random_range(-0.15..0.15),
            truth.yaw_rad + rng.random_range(-0.04..0.04),
        );
        let m = match_scan(&field, &scan, pred, &params).expect("enough points");
        let reference = brute_force(&field, &scan, pred, &params);
        // Cell rounding may flip a handful of the 360 points on a boundary: 0.01 tolerance.
        assert!(
            (m.score - reference).abs() < 0.01,
            "{truth:?}: {} vs brute force {reference}",
            m.score
        );
    }
}

#[test]
fn recovers_a_known_offset() {
    let grid = indoor_map();
    let field = grid.field();
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let truth = Pose2::new(16.5, 8.0, 0.7);
    let scan = grid.scan(truth, 360, 12.0, 0.02, &mut rng);
    let pred = Pose2::new(16.5 + 0.12, 8.0 - 0.08, 0.7 + 0.04);
    let m = match_scan(&field, &scan, pred, &MatcherParams::default()).expect("enough points");
    let err = (m.pose.position() - truth.position()).norm();
    // One cell (0.05 m) of discretisation, refined by the surface mean: 0.03 m, 0.01 rad.
    assert!(err < 0.03, "position error {err:.3} m");
    assert!(
        (m.pose.yaw_rad - truth.yaw_rad).abs() < 0.01,
        "yaw error {:.4}",
        m.pose.yaw_rad - truth.yaw_rad
    );
    assert!(m.score > 0.8 && m.n_points > 300);
    let sx = m.covariance[(0, 0)].sqrt();
    assert!(sx > 0.01 && sx < 0.05, "σx {sx}");
}

#[test]
fn covariance_is_long_along_a_featureless_corridor() {
    // A 40 m corridor, 2 m wide, 8 m range: nothing constrains x.
    let mut grid = Grid::new(40.0, 4.0, true);
    grid.rect(0.0, 1.0, 40.0, 3.0, false);
    let field = grid.field();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let truth = Pose2::new(20.0, 2.0, 0.0);
    let scan = grid.scan(truth, 360, 8.0, 0.02, &mut rng);
    let m = match_scan(&field, &scan, truth, &MatcherParams::default()).expect("enough points");
    let (vx, vy) = (m.covariance[(0, 0)], m.covariance[(1, 1)]);
    assert!(vx > 10.0 * vy, "along {vx:.2e} vs across {vy:.2e}");
    assert!((m.pose.y_m - 2.0).abs() < 0.03);
}

#[test]
fn too_few_or_non_finite_points_give_no_match() {
    let grid = indoor_map();
    let field = grid.field();
    let p = MatcherParams::default();
    let pose = Pose2::new(9.0, 3.2, 0.0);
    assert!(match_scan(&field, &[], pose, &p).is_none());
    let nan = vec![Vec2::new(f64::NAN, 0.0); 500];
    assert!(match_scan(&field, &nan, pose, &p).is_none());
    let few = vec![Vec2::new(1.0, 0.0); p.min_points - 1];
    assert!(match_scan(&field, &few, pose, &p).is_none());
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let scan = grid.scan(pose, 360, 12.0, 0.02, &mut rng);
    assert!(match_scan(&field, &scan, Pose2::new(f64::NAN, 0.0, 0.0), &p).is_none());
}
