//! Shared fixtures of the nav_* tests: corridor maps and straight-segment plans.

#![allow(dead_code, clippy::unwrap_used)]

use budde_core::geom::{Pose2, Vec2};
use budde_core::map::OccupancyGrid;
use budde_core::planning::plan::MissionPlan;

pub const RES_M: f64 = 0.05;

/// A plan through the given vertices (no legs, POIs or cues).
pub fn plan_through(points: &[Vec2]) -> MissionPlan {
    let mut stations_m = vec![0.0];
    for w in points.windows(2) {
        let s = stations_m.last().copied().unwrap() + (w[1] - w[0]).norm();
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

/// A map over [x0, x1] × [y0, y1], occupied except where `is_free(p)` holds at cell centres.
pub fn map_where(
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    is_free: impl Fn(Vec2) -> bool,
) -> OccupancyGrid {
    let w = ((x1 - x0) / RES_M).round() as u32;
    let h = ((y1 - y0) / RES_M).round() as u32;
    let mut map = OccupancyGrid::filled(w, h, RES_M, Pose2::new(x0, y0, 0.0), 100);
    for y in 0..h {
        for x in 0..w {
            if is_free(map.cell_center(x, y)) {
                map.set(x, y, 0);
            }
        }
    }
    map
}

/// Dense samples (1 cm) over the whole footprint rectangle at `pose`.
pub fn footprint_samples(pose: Pose2, length_m: f64, width_m: f64) -> Vec<Vec2> {
    let n = 60;
    let mut out = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let local = Vec2::new(
                length_m * (i as f64 / n as f64 - 0.5),
                width_m * (j as f64 / n as f64 - 0.5),
            );
            out.push(pose.transform_point(local));
        }
    }
    out
}
