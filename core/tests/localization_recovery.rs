//! Kidnap and bad input (docs/design.md §4.7): a 3 m kidnap makes the quality
//! drop within 1 s and the wide search relocalizes within 10 s standing still;
//! empty scans, NaN points and NaN odometry leave the state finite and lower
//! the quality.

mod localization_support;

use budde_core::geom::{Pose2, Vec2};
use budde_core::localization::{
    LocalizationInput, LocalizationOutput, LocalizationParams, Localizer,
};
use localization_support::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn still_input(scan: &[Vec2]) -> LocalizationInput<'_> {
    LocalizationInput {
        dt_s: 0.1,
        odom_v_mps: 0.0,
        odom_yaw_rate_rps: 0.0,
        imu_yaw_rate_rps: 0.01,
        scan_points: scan,
        gnss: None,
    }
}

#[test]
fn kidnap_of_3m_is_detected_within_1s_and_recovered_within_10s() {
    // 3 m north, through the wall into the first room.
    kidnap(Pose2::new(9.0, 3.2, 0.3), Pose2::new(9.0, 6.2, 0.3), 11);
}

#[test]
fn kidnap_with_a_turn_is_recovered() {
    // 3 m along the right corridor and turned by 100°.
    kidnap(
        Pose2::new(28.8, 8.0, 1.57),
        Pose2::new(28.6, 11.0, 3.32),
        12,
    );
}

fn kidnap(before: Pose2, after: Pose2, seed: u64) {
    let grid = indoor_map();
    let field = grid.field();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut loc = Localizer::new(LocalizationParams::default(), before);
    for _ in 0..20 {
        let scan = grid.scan(before, 360, 12.0, 0.02, &mut rng);
        let out = loc.step(&still_input(&scan), &field);
        assert!(out.quality > 0.9 && !out.is_lost);
    }
    let mut dropped_at = None;
    let mut recovered_at = None;
    let mut outs: Vec<LocalizationOutput> = Vec::new();
    for tick in 0..100 {
        let scan = grid.scan(after, 360, 12.0, 0.02, &mut rng);
        let out = loc.step(&still_input(&scan), &field);
        if dropped_at.is_none() && out.quality < 0.3 {
            dropped_at = Some(tick + 1);
        }
        let err = (out.pose.position() - after.position()).norm();
        if recovered_at.is_none() && dropped_at.is_some() && out.relocalized {
            recovered_at = Some((tick + 1, err));
        }
        outs.push(out);
    }
    println!("dropped after {dropped_at:?} ticks, relocalized after {recovered_at:?}");
    let dropped = dropped_at.expect("quality never dropped");
    assert!(dropped <= 10, "quality dropped after {dropped} ticks");
    assert!(outs[..10].iter().any(|o| o.is_lost), "LOST within 1 s");
    let (ticks, err) = recovered_at.expect("never relocalized");
    assert!(
        ticks <= 100 && err < 0.1,
        "relocalized after {ticks} ticks, error {err:.3} m"
    );
    let last = outs.last().expect("100 outputs");
    let final_err = (last.pose.position() - after.position()).norm();
    assert!(
        final_err < 0.05 && !last.relocalizing,
        "final error {final_err:.3} m"
    );
    assert!(!last.is_lost, "quality good again for 1 s before the end");
}

fn settle(
    loc: &mut Localizer,
    grid: &Grid,
    field: &budde_core::localization::LikelihoodField,
    pose: Pose2,
    rng: &mut ChaCha8Rng,
) -> f64 {
    let mut q = 0.0;
    for _ in 0..10 {
        let scan = grid.scan(pose, 360, 12.0, 0.02, rng);
        q = loc.step(&still_input(&scan), field).quality;
    }
    q
}

fn finite(o: &LocalizationOutput) -> bool {
    o.pose.x_m.is_finite()
        && o.pose.y_m.is_finite()
        && o.pose.yaw_rad.is_finite()
        && o.covariance.iter().all(|v| v.is_finite())
        && o.quality.is_finite()
}

#[test]
fn empty_scans_and_nan_points_lower_quality_but_keep_state_finite() {
    let grid = indoor_map();
    let field = grid.field();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let pose = Pose2::new(9.0, 3.2, 0.0);
    let mut loc = Localizer::new(LocalizationParams::default(), pose);
    let good_q = settle(&mut loc, &grid, &field, pose, &mut rng);

    // Empty scans: no evidence, quality decays.
    let mut q_empty = 1.0;
    for _ in 0..3 {
        let out = loc.step(&still_input(&[]), &field);
        assert!(finite(&out));
        q_empty = out.quality;
    }
    assert!(q_empty < 0.5 * good_q, "empty: {q_empty} vs {good_q}");
    settle(&mut loc, &grid, &field, pose, &mut rng);

    // Half the points NaN: the match still works on the rest, quality lower.
    let mut q_nan = 1.0;
    for _ in 0..10 {
        let mut scan = grid.scan(pose, 360, 12.0, 0.02, &mut rng);
        for p in scan.iter_mut().step_by(2) {
            *p = Vec2::new(f64::NAN, p.y);
        }
        let out = loc.step(&still_input(&scan), &field);
        assert!(finite(&out));
        assert!((out.pose.position() - pose.position()).norm() < 0.05);
        q_nan = out.quality;
    }
    assert!(q_nan < good_q - 0.2, "NaN points: {q_nan} vs {good_q}");

    // All points NaN, NaN/inf odometry, NaN dt: finite state, low quality.
    let nan_scan = vec![Vec2::new(f64::NAN, f64::INFINITY); 360];
    let mut out = None;
    for _ in 0..5 {
        let input = LocalizationInput {
            dt_s: f64::NAN,
            odom_v_mps: f64::NAN,
            odom_yaw_rate_rps: f64::INFINITY,
            imu_yaw_rate_rps: f64::NAN,
            scan_points: &nan_scan,
            gnss: None,
        };
        out = Some(loc.step(&input, &field));
    }
    let out = out.expect("five steps");
    assert!(finite(&out) && out.quality < 0.2, "{out:?}");
}

#[test]
fn nan_odometry_while_driving_keeps_tracking() {
    // Odometry missing every other tick for 5 s while driving: the map match carries it.
    let grid = indoor_map();
    let field = grid.field();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let start = Pose2::new(3.2, 3.2, 0.0);
    let truth = drive(start, &[Vec2::new(28.8, 3.2)], 1.0, 0.1, 5.0);
    let mut loc = Localizer::new(LocalizationParams::default(), start);
    let mut worst = 0.0f64;
    for (i, &(t, v, w)) in truth.iter().enumerate() {
        let scan = grid.scan(t, 360, 12.0, 0.02, &mut rng);
        let v_meas = if i % 2 == 0 { f64::NAN } else { v };
        let input = LocalizationInput {
            dt_s: 0.1,
            odom_v_mps: v_meas,
            odom_yaw_rate_rps: w,
            imu_yaw_rate_rps: w,
            scan_points: &scan,
            gnss: None,
        };
        let out = loc.step(&input, &field);
        assert!(finite(&out));
        worst = worst.max((out.pose.position() - t.position()).norm());
    }
    assert!(worst < 0.15, "worst error {worst:.3} m");
}

fn wild() -> impl proptest::strategy::Strategy<Value = f64> {
    use proptest::prelude::*;
    prop_oneof![
        -20.0..20.0f64,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e300),
        Just(-1e300),
        Just(0.0),
    ]
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    #[test]
    fn hostile_input_never_panics_and_keeps_the_state_finite(
        ticks in proptest::collection::vec((wild(), wild(), wild(), wild(), proptest::collection::vec((wild(), wild()), 0..60), proptest::option::of((wild(), wild(), wild()))), 1..8)
    ) {
        let grid = indoor_map();
        let field = grid.field();
        let mut loc = Localizer::new(LocalizationParams::default(), Pose2::new(9.0, 3.2, 0.0));
        for (dt, v, w, imu, pts, gnss) in &ticks {
            let scan: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
            let gnss = gnss.map(|(x, y, hdop)| budde_core::localization::Fix { x_m: x, y_m: y, hdop, quality: budde_core::localization::FixQuality::Gps });
            let input = LocalizationInput { dt_s: *dt, odom_v_mps: *v, odom_yaw_rate_rps: *w, imu_yaw_rate_rps: *imu, scan_points: &scan, gnss };
            let out = loc.step(&input, &field);
            proptest::prop_assert!(finite(&out), "{:?}", out);
            proptest::prop_assert!((0.0..=1.0).contains(&out.quality));
            // Implausible odometry is ignored, not integrated: the pose stays on the site.
            proptest::prop_assert!(out.pose.x_m.abs() < 1e3 && out.pose.y_m.abs() < 1e3, "{:?}", out.pose);
        }
    }
}
