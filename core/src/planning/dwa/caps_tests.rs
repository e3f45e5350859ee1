//! The speed caps of the plan's turns against closed forms (`docs/clearance.md`).

use super::*;
use crate::geom::Vec2;

fn plan_through(points: &[Vec2]) -> MissionPlan {
    let mut stations_m = vec![0.0];
    for w in points.windows(2) {
        let s = stations_m[stations_m.len() - 1] + (w[1] - w[0]).norm();
        stations_m.push(s);
    }
    MissionPlan {
        legs: vec![],
        polyline: points.to_vec(),
        stations_m,
        pois: vec![],
        cues: vec![],
    }
}

/// `straight_m` along +x ending at the origin, then a left quarter circle of
/// `radius_m`, then 10 m straight up; 1 cm chords on the arc.
fn straight_arc_straight(straight_m: f64, radius_m: f64) -> MissionPlan {
    let mut points = vec![Vec2::new(-straight_m, 0.0)];
    let n = (radius_m * std::f64::consts::FRAC_PI_2 / 0.01).ceil() as usize;
    points.extend((0..=n).map(|k| {
        let a = std::f64::consts::FRAC_PI_2 * k as f64 / n as f64;
        Vec2::new(radius_m * a.sin(), radius_m * (1.0 - a.cos()))
    }));
    points.push(Vec2::new(radius_m, radius_m + 10.0));
    plan_through(&points)
}

#[test]
fn the_turn_radius_is_read_from_chords() {
    // On the arc (both chords on it) the radius is exact up to the 1 cm chords.
    let plan = straight_arc_straight(10.0, 2.0);
    let on_arc = 10.0 + 2.0 * std::f64::consts::FRAC_PI_4;
    let r = turn_radius_m(&plan, on_arc, 1.0);
    assert!((r - 2.0).abs() < 0.02, "r = {r}");
    // On the straights: no turn.
    assert_eq!(turn_radius_m(&plan, 5.0, 1.0), f64::INFINITY);
    assert_eq!(
        turn_radius_m(&plan, plan.length_m() - 3.0, 1.0),
        f64::INFINITY
    );
    // At a sharp 90° corner: half the window over π/2.
    let corner = plan_through(&[
        Vec2::new(-5.0, 0.0),
        Vec2::new(0.0, 0.0),
        Vec2::new(0.0, 5.0),
    ]);
    let r = turn_radius_m(&corner, 5.0, 1.0);
    assert!(
        (r - 0.5 / std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "r = {r}"
    );
}

#[test]
fn on_a_circle_the_cap_is_the_lateral_acceleration_limit() {
    // min(√(a · r), ω_max · r): √(0.5 · 2) = 1 for r = 2, ω_max · r = 0.3 for r = 0.3.
    let p = DwaParams::default();
    let plan = straight_arc_straight(10.0, 2.0);
    let s = 10.0 + 2.0 * std::f64::consts::FRAC_PI_4;
    let a = std::f64::consts::FRAC_PI_4;
    let pose = Pose2::new(2.0 * a.sin(), 2.0 * (1.0 - a.cos()), a);
    let cap = turn_cap_mps(&p, &plan, pose, s, 0.0);
    assert!((cap - 1.0).abs() < 0.01, "cap = {cap}");
    let tight = straight_arc_straight(10.0, 0.3);
    let s = 10.0 + 0.3 * std::f64::consts::FRAC_PI_4;
    let r = turn_radius_m(&tight, s, p.turn_window_m);
    let cap = turn_cap_mps(&p, &tight, Pose2::new(0.2, 0.1, 0.8), s, 0.0);
    assert!(
        cap <= p.omega_max_rps * r + 1e-9,
        "cap {cap} above ω_max · r = {}",
        p.omega_max_rps * r
    );
}

#[test]
fn the_lag_brings_the_braking_forward() {
    // 2 m before a quarter circle of 1 m (cap √0.5 once the whole window is
    // on the arc, 2.5 m ahead). With the lag of 1.2 m/s (1.2 · 1.0442 m) the
    // cap is at most √(0.5 + 0.8 · (2.5 − 1.253)) = 1.224; without it every
    // station is ≥ 1.5 m away along the plan or in a straight line and has a
    // cap² ≥ 0.5, so the cap is at least √(0.5 + 0.8 · 1.5) = 1.304.
    let p = DwaParams::default();
    let plan = straight_arc_straight(10.0, 1.0);
    let pose = Pose2::new(-2.0, 0.0, 0.0);
    let lag = 1.2 * p.stop_time_s;
    let with_lag = turn_cap_mps(&p, &plan, pose, 8.0, lag);
    let without = turn_cap_mps(&p, &plan, pose, 8.0, 0.0);
    let upper = (0.5_f64 + 0.8 * (2.5 - lag)).sqrt();
    assert!(
        with_lag <= upper + 1e-9,
        "with the lag {with_lag} > {upper}"
    );
    // (0.01: the radius read from 1 cm chords.)
    assert!(without >= 1.7_f64.sqrt() - 0.01, "without {without}");
    assert!(
        without <= (0.5_f64 + 0.8 * 2.5).sqrt() + 1e-9,
        "without {without}"
    );
    // Far before the turn (beyond the look-ahead) nothing binds.
    let far = turn_cap_mps(&p, &plan, Pose2::new(-9.0, 0.0, 0.0), 1.0, 0.0);
    assert_eq!(far, f64::INFINITY);
}

#[test]
fn braking_cap_is_the_profile() {
    let p = DwaParams::default();
    let v = braking_cap(&p, 0.5, 2.0, 0.94);
    assert!((v - (0.25_f64 + 0.8 * 1.06).sqrt()).abs() < 1e-12);
    assert_eq!(braking_cap(&p, 0.5, 0.5, 0.94), 0.5);
}
