//! The DWA's speed caps (`docs/clearance.md`): through the narrow places of
//! the plan and through its turns, each with a braking profile before the
//! place that starts a lag early.

use super::DwaParams;
use crate::geom::Pose2;
use crate::planning::costmap::Costmap;
use crate::planning::plan::MissionPlan;

#[cfg(test)]
#[path = "caps_tests.rs"]
mod caps_tests;

/// Spacing of the plan points checked for narrow places, metres.
const NARROW_STEP_M: f64 = 0.1;

/// The speed cap from the narrow places ahead on the plan (and the robot's
/// own place), where a wall of the map comes within half the footprint's
/// width plus `narrow_gap_m` of the plan: `√(narrow² + 2 · goal_decel · d)` for the nearest narrow
/// place `d` metres ahead, as far as that cap binds (∞ when none).
pub(super) fn narrow_cap_mps(
    p: &DwaParams,
    costmap: &Costmap,
    plan: &MissionPlan,
    pose: Pose2,
    station_m: f64,
    lag_m: f64,
) -> f64 {
    let vn = p.narrow_speed_mps;
    let look_m = ((p.v_max_mps.powi(2) - vn * vn) / (2.0 * p.goal_decel_mps2)).max(0.0) + lag_m;
    // Walls of the map only: beside a person the planner's people terms act.
    let reach_m = 0.5 * p.footprint_width_m + p.narrow_gap_m;
    let narrow = |q: crate::geom::Vec2| costmap.static_wall_within(q, reach_m);
    if narrow(pose.position()) {
        return vn;
    }
    let end_m = plan.length_m().min(station_m + look_m);
    let steps = ((end_m - station_m) / NARROW_STEP_M).ceil().max(0.0) as usize;
    (0..=steps)
        .map(|k| (k as f64 * NARROW_STEP_M).min(end_m - station_m))
        .filter_map(|d| {
            let q = plan.point_at(station_m + d);
            narrow(q).then(|| braking_cap(p, vn, approach_m(pose, q, d), lag_m))
        })
        .fold(f64::INFINITY, f64::min)
}

/// How far the robot is from a place `along_m` ahead on the plan at `q`: the
/// plan's distance, or the straight line if shorter (a robot that cuts a
/// corner reaches the place sooner), metres.
fn approach_m(pose: Pose2, q: crate::geom::Vec2, along_m: f64) -> f64 {
    along_m.min((q - pose.position()).norm())
}

/// The braking profile into a place `d_m` away with speed cap `cap` there:
/// `√(cap² + 2 · goal_decel · (d − lag))`, the lag the distance rolled before
/// a lower command takes hold.
fn braking_cap(p: &DwaParams, cap: f64, d_m: f64, lag_m: f64) -> f64 {
    (cap * cap + 2.0 * p.goal_decel_mps2 * (d_m - lag_m).max(0.0)).sqrt()
}

/// The plan's turn radius centred at `station_m`: half the window's length
/// over the angle between the chords of its two halves (∞ on a straight),
/// metres. Chords, not segment headings, so a recorded route's small wiggles
/// do not read as turns.
fn turn_radius_m(plan: &MissionPlan, station_m: f64, window_m: f64) -> f64 {
    let half = 0.5 * window_m;
    if station_m - half < 0.0 || station_m + half > plan.length_m() {
        return f64::INFINITY; // the plan's very ends: no turn to measure
    }
    let (a, m, b) = (
        plan.point_at(station_m - half),
        plan.point_at(station_m),
        plan.point_at(station_m + half),
    );
    let (u, w) = (m - a, b - m);
    let turn = crate::geom::wrap_angle(w.y.atan2(w.x) - u.y.atan2(u.x)).abs();
    if turn < 1e-6 {
        f64::INFINITY
    } else {
        half / turn
    }
}

/// The speed cap from the plan's turns ahead (and at the robot's station):
/// `min(√(a_lat · r), ω_max · r)` at a turn of radius `r`, and
/// `√(cap² + 2 · goal_decel · d)` for a turn `d` metres ahead (∞ when none binds).
pub(super) fn turn_cap_mps(
    p: &DwaParams,
    plan: &MissionPlan,
    pose: Pose2,
    station_m: f64,
    lag_m: f64,
) -> f64 {
    let at = |r: f64| {
        (p.turn_lateral_accel_mps2 * r)
            .sqrt()
            .min(p.omega_max_rps * r)
    };
    let look_m = p.v_max_mps.powi(2) / (2.0 * p.goal_decel_mps2) + lag_m;
    let end_m = plan.length_m().min(station_m + look_m);
    let steps = ((end_m - station_m) / NARROW_STEP_M).ceil().max(0.0) as usize;
    (0..=steps)
        .map(|k| (k as f64 * NARROW_STEP_M).min((end_m - station_m).max(0.0)))
        .map(|d| {
            let cap = at(turn_radius_m(plan, station_m + d, p.turn_window_m));
            if cap.is_finite() {
                let q = plan.point_at(station_m + d);
                braking_cap(p, cap, approach_m(pose, q, d), lag_m)
            } else {
                f64::INFINITY
            }
        })
        .fold(f64::INFINITY, f64::min)
}
