//! Route clearance (issue 2 item 6): every edge, swept with the robot's
//! footprint plus a margin along its heading, must stay on navigable cells of
//! the site's navigability map. Stairs and grass are not navigable there.

use crate::geom::Vec2;
use crate::map::OccupancyGrid;
use crate::planning::routes::RouteEdge;

/// The first place where an edge's swept footprint leaves the navigable cells.
#[derive(Debug, Clone, PartialEq)]
pub struct ClearanceViolation {
    /// Where the robot's centre is when its footprint first touches a bad cell.
    pub robot_at: Vec2,
    /// The centre of the offending cell.
    pub cell_at: Vec2,
    /// Arc length along the edge, metres.
    pub station_m: f64,
    /// What the cell holds: occupied, unknown or outside the map.
    pub cell: CellProblem,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellProblem {
    Occupied,
    Unknown,
    OutsideMap,
}

impl std::fmt::Display for CellProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CellProblem::Occupied => "a non-navigable cell",
            CellProblem::Unknown => "an unknown cell",
            CellProblem::OutsideMap => "outside the map",
        })
    }
}

/// Sweeps `edge` with a `length × width` rectangle grown by `margin_m` on
/// every side, sampled at half a cell along the edge and across the rectangle.
pub fn check_edge(
    map: &OccupancyGrid,
    edge: &RouteEdge,
    length_m: f64,
    width_m: f64,
    margin_m: f64,
) -> Option<ClearanceViolation> {
    let step = map.resolution_m / 2.0;
    let half_l = length_m / 2.0 + margin_m;
    let half_w = width_m / 2.0 + margin_m;
    // Offsets of the footprint's sample points, in the robot frame.
    let nl = (2.0 * half_l / step).ceil().max(1.0) as usize;
    let nw = (2.0 * half_w / step).ceil().max(1.0) as usize;
    let mut offsets = Vec::with_capacity((nl + 1) * (nw + 1));
    for i in 0..=nl {
        for j in 0..=nw {
            offsets.push(Vec2::new(
                -half_l + 2.0 * half_l * i as f64 / nl as f64,
                -half_w + 2.0 * half_w * j as f64 / nw as f64,
            ));
        }
    }
    let mut station_m = 0.0;
    for seg in edge.polyline.windows(2) {
        let d = seg[1] - seg[0];
        let len = d.norm();
        if len <= f64::EPSILON {
            continue;
        }
        let heading = d / len;
        let normal = Vec2::new(-heading.y, heading.x);
        let n = (len / step).ceil().max(1.0) as usize;
        for k in 0..=n {
            let s = len * k as f64 / n as f64;
            let centre = seg[0] + heading * s;
            for o in &offsets {
                let p = centre + heading * o.x + normal * o.y;
                let problem = match map.world_to_cell(p) {
                    None => Some(CellProblem::OutsideMap),
                    Some((cx, cy)) => match map.get(cx, cy) {
                        Some(0) => None,
                        Some(-1) => Some(CellProblem::Unknown),
                        Some(_) | None => Some(CellProblem::Occupied),
                    },
                };
                if let Some(cell) = problem {
                    let cell_at = map
                        .world_to_cell(p)
                        .map_or(p, |(cx, cy)| map.cell_center(cx, cy));
                    return Some(ClearanceViolation {
                        robot_at: centre,
                        cell_at,
                        station_m: station_m + s,
                        cell,
                    });
                }
            }
        }
        station_m += len;
    }
    None
}
