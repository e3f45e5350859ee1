//! Pivots (`docs/clearance.md`, "Sharp turns beside a narrow place"): a leg
//! that turns sharply beside a narrow place — a doorway off a corridor, a
//! 90° turn into a room — is driven as a stop, a turn in place and a start,
//! not as an arc.
//!
//! The planner's arcs cut a corner: it scores where a trajectory ends, and
//! an arc that turns early ends nearer the path beyond the corner. Beside a
//! doorway whose clear width leaves 0.15 m each side of the footprint, the
//! cut puts the robot's corner against the jamb, where no arc is free and the
//! robot cannot back away from the user behind it. A recording rounds the
//! corner the same way (the pilot drives arcs too).
//!
//! So, when the stack is built, each leg's sharp bends are found on the
//! path simplified to straight runs (Douglas–Peucker, [`SIMPLIFY_M`]): a run
//! of bends closer together than [`BEND_GROUP_M`] that turns by at least
//! [`PIVOT_MIN_TURN_RAD`] in all. Where a wall of the map is within the
//! planner's narrow reach of the path near the bend, and the footprint is
//! free at the corner of the two straight runs (the intersection of their
//! lines) for every heading between them and along both runs to it, the
//! rounded bend is replaced by that sharp corner and a [`Pivot`] is kept.
//! The tick then has the planner stop at the pivot (its braking profile and
//! goal test, on the path up to the corner only, so no arc cuts it), turns
//! in place to the outgoing run (the departure turn's code, checked at every
//! step) and goes on. A bend that fails a check is left as recorded.

use crate::geom::{Pose2, Vec2, point_segment_distance, wrap_angle};
use crate::map::OccupancyGrid;
use crate::planning::costmap::Costmap;
use crate::planning::dwa::Dwa;
use crate::planning::plan::MissionPlan;

/// Tolerance of the simplification into straight runs, m.
const SIMPLIFY_M: f64 = 0.04;
/// Bends of the simplified path closer than this are one bend, m.
const BEND_GROUP_M: f64 = 1.0;
/// A bend that turns by at least this is a pivot candidate, rad (60°).
pub const PIVOT_MIN_TURN_RAD: f64 = 60.0 * std::f64::consts::PI / 180.0;
/// The straight runs before and after a bend are at least this long, m.
const MIN_RUN_M: f64 = 0.5;
/// The sharp corner lies within this of the bend's first and last vertex, m.
const MAX_CORNER_SHIFT_M: f64 = 1.5;
/// A narrow place this close to the corner (along the path) makes a pivot, m.
const NARROW_NEAR_M: f64 = 1.5;
/// No pivot this close to a leg's ends (the stop and the departure turn act there), m.
const END_MARGIN_M: f64 = 0.6;
/// Steps of the footprint checks: along a run, m, and of the turn, rad (3°).
const RUN_STEP_M: f64 = 0.05;
/// The straight runs are checked this far from the corner, m.
const RUN_CHECK_M: f64 = 2.0;
const TURN_STEP_RAD: f64 = 3.0 * std::f64::consts::PI / 180.0;

/// A sharp corner of a leg where the robot stops and turns in place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pivot {
    /// Station of the corner on the leg (as rebuilt with the corner).
    pub station_m: f64,
    /// The corner.
    pub corner: Vec2,
    /// Heading of the run after the corner, rad.
    pub heading_out_rad: f64,
    /// Signed turn at the corner, rad (positive: to the left).
    pub turn_rad: f64,
}

/// The leg with its pivots' corners in place of the rounded bends, and the
/// pivots in station order. `reach_m` is the planner's narrow reach (half the
/// footprint's width plus its narrow gap); `dwa` gives the footprint test and
/// `costmap` is a scratch costmap for the checks (its contents are replaced).
pub fn sharpen(
    leg: &MissionPlan,
    map: &OccupancyGrid,
    costmap: &mut Costmap,
    dwa: &mut Dwa,
    reach_m: f64,
) -> (MissionPlan, Vec<Pivot>) {
    let points = &leg.polyline;
    let keep = simplify(points, SIMPLIFY_M);
    let simple: Vec<Vec2> = keep.iter().map(|&i| points[i]).collect();
    let length = leg.length_m();
    // Replacements: (first original index dropped, last dropped, corner).
    let mut cuts: Vec<(usize, usize, Vec2, f64, f64)> = Vec::new();
    let mut a = 1;
    while a + 1 < simple.len() {
        // The group of bends a..=b: consecutive simplified vertices closer than BEND_GROUP_M.
        let mut b = a;
        while b + 2 < simple.len() && (simple[b + 1] - simple[b]).norm() < BEND_GROUP_M {
            b += 1;
        }
        let (p0, p1) = (simple[a - 1], simple[a]);
        let (q0, q1) = (simple[b], simple[b + 1]);
        let next = b + 1;
        let runs_long = (p1 - p0).norm() >= MIN_RUN_M && (q1 - q0).norm() >= MIN_RUN_M;
        let h_in = (p1 - p0).y.atan2((p1 - p0).x);
        let h_out = (q1 - q0).y.atan2((q1 - q0).x);
        let turn = wrap_angle(h_out - h_in);
        let candidate = runs_long && turn.abs() >= PIVOT_MIN_TURN_RAD;
        if candidate
            && let Some(corner) = corner_of(p0, p1, q0, q1)
            && (corner - p1).norm() <= MAX_CORNER_SHIFT_M
            && (corner - q0).norm() <= MAX_CORNER_SHIFT_M
        {
            let station = leg.project(corner, None).map_or(f64::NAN, |p| p.station_m);
            let inside = station > END_MARGIN_M && station < length - END_MARGIN_M;
            if inside
                && narrow_near(leg, map, costmap, station, corner, reach_m)
                && pivot_free(map, costmap, dwa, p0, corner, q1, h_in, turn)
            {
                cuts.push((keep[a - 1] + 1, keep[b + 1] - 1, corner, h_out, turn));
                // The next bend's incoming run starts past this one's outgoing run.
                a = next + 1;
                continue;
            }
        }
        a = next;
    }
    if cuts.is_empty() {
        return (leg.clone(), Vec::new());
    }
    let mut polyline = Vec::with_capacity(points.len());
    let mut i = 0;
    for &(first, last, corner, _, _) in &cuts {
        if first < i || last + 1 < first {
            return (leg.clone(), Vec::new()); // cuts overlap: cannot happen, keep the recording
        }
        polyline.extend_from_slice(&points[i..first]);
        polyline.push(corner);
        i = last + 1;
    }
    polyline.extend_from_slice(&points[i..]);
    let Some(sharp) = leg.with_polyline(polyline) else {
        return (leg.clone(), Vec::new());
    };
    let pivots = cuts
        .iter()
        .filter_map(|&(_, _, corner, heading_out_rad, turn_rad)| {
            let station_m = sharp.project(corner, None)?.station_m;
            Some(Pivot {
                station_m,
                corner,
                heading_out_rad,
                turn_rad,
            })
        })
        .collect();
    (sharp, pivots)
}

/// Intersection of the line through `p0`→`p1` with the line through
/// `q0`→`q1`, if it lies ahead of `p0` on the first and behind `q1` on the
/// second (`None` for parallel lines).
fn corner_of(p0: Vec2, p1: Vec2, q0: Vec2, q1: Vec2) -> Option<Vec2> {
    let (d, e) = (p1 - p0, q1 - q0);
    let den = d.x * e.y - d.y * e.x;
    if den.abs() < 1e-9 * d.norm() * e.norm() {
        return None;
    }
    let w = q0 - p0;
    let t = (w.x * e.y - w.y * e.x) / den;
    let c = p0 + d * t;
    (t > 0.0 && (q1 - c).dot(&e) > 0.0).then_some(c)
}

/// Whether a wall of the map is within `reach_m` of the path within
/// [`NARROW_NEAR_M`] of the corner (or of the corner itself).
fn narrow_near(
    leg: &MissionPlan,
    map: &OccupancyGrid,
    costmap: &mut Costmap,
    station_m: f64,
    corner: Vec2,
    reach_m: f64,
) -> bool {
    costmap.update(
        Pose2::new(corner.x, corner.y, 0.0),
        map,
        &[],
        Vec2::new(f64::NAN, f64::NAN),
    );
    if costmap.static_wall_within(corner, reach_m) {
        return true;
    }
    let steps = (2.0 * NARROW_NEAR_M / RUN_STEP_M).ceil() as usize;
    (0..=steps).any(|k| {
        let s = station_m - NARROW_NEAR_M + k as f64 * RUN_STEP_M;
        costmap.static_wall_within(leg.point_at(s), reach_m)
    })
}

/// Whether the footprint is free along `p0`→`corner` at heading `h_in`, at
/// the corner for every heading of the turn, and along `corner`→`q1`.
#[allow(clippy::too_many_arguments)]
fn pivot_free(
    map: &OccupancyGrid,
    costmap: &mut Costmap,
    dwa: &mut Dwa,
    p0: Vec2,
    corner: Vec2,
    q1: Vec2,
    h_in: f64,
    turn: f64,
) -> bool {
    let h_out = h_in + turn;
    let run_free = |costmap: &Costmap, dwa: &mut Dwa, a: Vec2, b: Vec2, yaw: f64| {
        let n = ((b - a).norm() / RUN_STEP_M).ceil().max(1.0) as usize;
        (0..=n).all(|k| {
            let p = a + (b - a) * (k as f64 / n as f64);
            dwa.pose_free(costmap, Pose2::new(p.x, p.y, yaw))
        })
    };
    // The runs are checked near the corner only: farther on they are the
    // recording's own straight runs, which the robot drove.
    let near = |from: Vec2, to: Vec2| {
        let d = to - from;
        let len = d.norm();
        if len > RUN_CHECK_M {
            to - d * (RUN_CHECK_M / len)
        } else {
            from
        }
    };
    let (p0, q1) = (near(p0, corner), near(q1, corner));
    // One window around the corner holds both runs' checked parts (the
    // costmap's window is 10 m; they reach 2 m and a footprint from it).
    let pose = Pose2::new(corner.x, corner.y, h_in);
    costmap.update(pose, map, &[], Vec2::new(f64::NAN, f64::NAN));
    if !run_free(costmap, dwa, p0, corner, h_in) || !run_free(costmap, dwa, corner, q1, h_out) {
        return false;
    }
    let n = (turn.abs() / TURN_STEP_RAD).ceil().max(1.0) as usize;
    (0..=n).all(|k| {
        let yaw = h_in + turn * k as f64 / n as f64;
        dwa.pose_free(costmap, Pose2::new(corner.x, corner.y, yaw))
    })
}

/// Indices of the points Douglas–Peucker keeps at `tolerance_m` (the ends
/// always), in order.
fn simplify(points: &[Vec2], tolerance_m: f64) -> Vec<usize> {
    if points.len() < 3 {
        return (0..points.len()).collect();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let mut stack = vec![(0, points.len() - 1)];
    while let Some((i, j)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let (a, b) = (points[i], points[j]);
        let (far, dist) = (i + 1..j)
            .map(|k| (k, point_segment_distance(points[k], a, b)))
            .fold((i, -1.0), |best, c| if c.1 > best.1 { c } else { best });
        if dist > tolerance_m {
            keep[far] = true;
            stack.push((i, far));
            stack.push((far, j));
        }
    }
    keep.iter()
        .enumerate()
        .filter_map(|(k, &on)| on.then_some(k))
        .collect()
}

#[cfg(test)]
#[path = "pivot_tests.rs"]
mod tests;
