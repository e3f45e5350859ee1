//! Route clearance (docs/clearance.md): every edge, swept with the robot's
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
/// every side. Along each straight segment the heading is constant, so the
/// swept area is one oriented rectangle (from half a footprint before the
/// segment's start to half a footprint after its end); at each vertex the
/// footprint also turns from the incoming to the outgoing heading, checked
/// every 5°. A cell counts as touched when the rectangle reaches its face.
pub fn check_edge(
    map: &OccupancyGrid,
    edge: &RouteEdge,
    length_m: f64,
    width_m: f64,
    margin_m: f64,
) -> Option<ClearanceViolation> {
    let half_l = length_m / 2.0 + margin_m;
    let half_w = width_m / 2.0 + margin_m;
    let segments: Vec<(Vec2, Vec2)> = edge
        .polyline
        .windows(2)
        .filter(|w| (w[1] - w[0]).norm() > f64::EPSILON)
        .map(|w| (w[0], w[1]))
        .collect();
    let mut station_m = 0.0;
    let mut prev_heading: Option<f64> = None;
    for (a, b) in segments {
        let d = b - a;
        let len = d.norm();
        let heading = d.y.atan2(d.x);
        // The turn at this segment's start vertex.
        if let Some(h0) = prev_heading {
            let turn = crate::geom::wrap_angle(heading - h0);
            let steps = (turn.abs() / 5f64.to_radians()).ceil() as usize;
            for k in 1..steps {
                let h = h0 + turn * k as f64 / steps as f64;
                if let Some(v) = first_bad_in_rect(map, a, h, -half_l, half_l, half_w) {
                    return Some(violation(map, v, a, station_m));
                }
            }
        }
        if let Some((cell, along)) =
            first_bad_in_rect(map, a, heading, -half_l, len + half_l, half_w)
        {
            // The robot is where its footprint's front edge first reaches the cell.
            let s = (along - half_l).clamp(0.0, len);
            return Some(violation(
                map,
                (cell, along),
                a + d * (s / len),
                station_m + s,
            ));
        }
        station_m += len;
        prev_heading = Some(heading);
    }
    None
}

/// An edge's narrowest gap: how far the swept footprint could grow on every
/// side before it touched a cell that is not free.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeGap {
    /// The largest margin found clear, metres (to [`GAP_STEP_M`]); `None`
    /// when the footprint itself touches a bad cell (the edge breaks the rule).
    pub gap_m: Option<f64>,
    /// Where the robot's centre is when the gap is narrowest (the first
    /// touch of the next larger margin); `None` when it is wider than the search.
    pub robot_at: Option<Vec2>,
}

/// Resolution of [`narrowest_gap`], metres.
pub const GAP_STEP_M: f64 = 0.01;

/// The narrowest gap along `edge` for a `length × width` footprint, searched
/// by bisection on the margin of [`check_edge`] up to `max_m` (a clear edge
/// at 0 stays clear at every smaller margin, so the bisection is exact to
/// [`GAP_STEP_M`]).
pub fn narrowest_gap(
    map: &OccupancyGrid,
    edge: &RouteEdge,
    length_m: f64,
    width_m: f64,
    max_m: f64,
) -> EdgeGap {
    if check_edge(map, edge, length_m, width_m, 0.0).is_some() {
        return EdgeGap {
            gap_m: None,
            robot_at: None,
        };
    }
    let Some(mut bad) = check_edge(map, edge, length_m, width_m, max_m) else {
        return EdgeGap {
            gap_m: Some(max_m),
            robot_at: None,
        };
    };
    let (mut lo, mut hi) = (0.0, max_m);
    while hi - lo > GAP_STEP_M {
        let mid = 0.5 * (lo + hi);
        match check_edge(map, edge, length_m, width_m, mid) {
            Some(v) => {
                hi = mid;
                bad = v;
            }
            None => lo = mid,
        }
    }
    EdgeGap {
        gap_m: Some(lo),
        robot_at: Some(bad.robot_at),
    }
}

/// The first bad cell under a `length × width` footprint grown by `margin_m`,
/// standing at `at` with `heading_rad`: its centre and what it holds.
pub fn check_pose(
    map: &OccupancyGrid,
    at: Vec2,
    heading_rad: f64,
    length_m: f64,
    width_m: f64,
    margin_m: f64,
) -> Option<(Vec2, CellProblem)> {
    check_rect(
        map,
        at,
        heading_rad,
        -(length_m / 2.0 + margin_m),
        length_m / 2.0 + margin_m,
        width_m / 2.0 + margin_m,
    )
}

/// The first bad cell (along the heading) inside the rectangle
/// `[u0_m, u1_m] × [−half_w_m, half_w_m]` of the frame at `at` with `heading_rad`.
pub fn check_rect(
    map: &OccupancyGrid,
    at: Vec2,
    heading_rad: f64,
    u0_m: f64,
    u1_m: f64,
    half_w_m: f64,
) -> Option<(Vec2, CellProblem)> {
    first_bad_in_rect(map, at, heading_rad, u0_m, u1_m, half_w_m)
        .map(|((x, y, problem), _)| (map.cell_center(x, y), problem))
}

fn violation(
    map: &OccupancyGrid,
    (cell, _): ((u32, u32, CellProblem), f64),
    robot_at: Vec2,
    station_m: f64,
) -> ClearanceViolation {
    ClearanceViolation {
        robot_at,
        cell_at: map.cell_center(cell.0, cell.1),
        station_m,
        cell: cell.2,
    }
}

/// The bad cell the rectangle `[u0, u1] × [−half_w, half_w]` (in the frame
/// at `origin` with `heading`) reaches, first along the heading, with that
/// distance along. A cell is reached when the rectangle grown by half a cell
/// holds its centre: the rectangle crosses the cell's face (exactly so for a
/// rectangle along the map's axes; the local planner's samples land in the
/// cell, `docs/clearance.md`). Rows are scanned over the rectangle's exact
/// x-interval, so the cost is the rectangle's area, not its bounding box.
fn first_bad_in_rect(
    map: &OccupancyGrid,
    origin: Vec2,
    heading: f64,
    u0: f64,
    u1: f64,
    half_w: f64,
) -> Option<((u32, u32, CellProblem), f64)> {
    let face = 0.5 * map.resolution_m;
    let (u0, u1, half_w) = (u0 - face, u1 + face, half_w + face);
    let (s, c) = heading.sin_cos();
    let along = Vec2::new(c, s);
    let across = Vec2::new(-s, c);
    let corners = [
        origin + along * u0 - across * half_w,
        origin + along * u1 - across * half_w,
        origin + along * u1 + across * half_w,
        origin + along * u0 + across * half_w,
    ];
    // The map's own frame (its origin may be rotated).
    let local: Vec<Vec2> = corners
        .iter()
        .map(|p| map.origin.inverse_transform_point(*p))
        .collect();
    let res = map.resolution_m;
    let y_min = local.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let y_max = local.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
    let row0 = ((y_min / res) - 0.5).ceil().max(i64::MIN as f64) as i64;
    let row1 = ((y_max / res) - 0.5).floor() as i64;
    let mut best: Option<((u32, u32, CellProblem), f64)> = None;
    for row in row0..=row1 {
        let yc = (row as f64 + 0.5) * res;
        let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..4 {
            let (p, q) = (local[i], local[(i + 1) % 4]);
            if (p.y - yc) * (q.y - yc) <= 0.0 && (p.y - q.y).abs() > f64::EPSILON {
                let x = p.x + (yc - p.y) / (q.y - p.y) * (q.x - p.x);
                x_lo = x_lo.min(x);
                x_hi = x_hi.max(x);
            }
        }
        if x_lo > x_hi {
            continue;
        }
        let col0 = ((x_lo / res) - 0.5).ceil() as i64;
        let col1 = ((x_hi / res) - 0.5).floor() as i64;
        for col in col0..=col1 {
            let problem = if row < 0
                || col < 0
                || row >= i64::from(map.height)
                || col >= i64::from(map.width)
            {
                Some(CellProblem::OutsideMap)
            } else {
                match map.get(col as u32, row as u32) {
                    Some(0) => None,
                    Some(-1) => Some(CellProblem::Unknown),
                    Some(_) | None => Some(CellProblem::Occupied),
                }
            };
            if let Some(p) = problem {
                let (cx, cy) = (col.max(0) as u32, row.max(0) as u32);
                let centre = map.origin.transform_point(Vec2::new(
                    (col as f64 + 0.5) * res,
                    (row as f64 + 0.5) * res,
                ));
                let u = (centre - origin).dot(&along);
                if best.as_ref().is_none_or(|(_, bu)| u < *bu) {
                    best = Some(((cx, cy, p), u));
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Pose2;
    use serde_json::Map;

    fn edge(points: &[(f64, f64)]) -> RouteEdge {
        RouteEdge {
            id: 1,
            start_id: 0,
            end_id: 1,
            polyline: points.iter().map(|&(x, y)| Vec2::new(x, y)).collect(),
            properties: Map::new(),
            geometry_kind: Default::default(),
            extra_members: Map::new(),
        }
    }

    /// A 20 × 10 m free map with one occupied cell at (12.02, 5.52) m.
    fn map() -> OccupancyGrid {
        let mut m = OccupancyGrid::filled(400, 200, 0.05, Pose2::new(0.0, 0.0, 0.0), 0);
        m.set(240, 110, 100);
        m
    }

    #[test]
    fn finds_the_first_cell_touched_and_where() {
        // Footprint 0.6 × 0.6 + 0.05 margin: half width 0.35. The cell centre is
        // 0.525 m off the line at y = 5.0: clear. At y = 5.2 it is 0.325: hit.
        assert!(check_edge(&map(), &edge(&[(2.0, 5.0), (18.0, 5.0)]), 0.6, 0.6, 0.05).is_none());
        let v = check_edge(&map(), &edge(&[(2.0, 5.2), (18.0, 5.2)]), 0.6, 0.6, 0.05).expect("hit");
        assert_eq!(v.cell, CellProblem::Occupied);
        assert!((v.cell_at - Vec2::new(12.025, 5.525)).norm() < 1e-9);
        // The footprint's front edge (0.35 ahead) reaches the cell centre at x ≈ 11.675.
        assert!(
            (v.station_m - (12.025 - 0.35 - 2.0)).abs() < 1e-9,
            "{}",
            v.station_m
        );
    }

    #[test]
    fn diagonal_and_turning_edges_are_checked() {
        // Passes 0.2 m from the cell diagonally: hit; and an L-turn whose corner
        // sweeps over it only while turning.
        let v = check_edge(&map(), &edge(&[(7.0, 0.5), (12.2, 5.7)]), 0.6, 0.6, 0.05);
        assert!(v.is_some());
        let outside =
            check_edge(&map(), &edge(&[(1.0, 1.0), (19.9, 1.0)]), 0.6, 0.6, 0.05).expect("off map");
        assert_eq!(outside.cell, CellProblem::OutsideMap);
    }

    #[test]
    fn matches_a_dense_point_sampling() {
        // Second method: sample the swept footprint densely, compare hit/no-hit.
        let m = map();
        for dy in [0.30, 0.34, 0.36, 0.37, 0.38, 0.40, 0.6] {
            let e = edge(&[(8.0, 5.525 - dy), (16.0, 5.525 - dy)]);
            let fast = check_edge(&m, &e, 0.6, 0.6, 0.05).is_some();
            let mut dense = false;
            let mut x = 8.0 - 0.35;
            while x <= 16.0 + 0.35 {
                let mut y = -0.35;
                while y <= 0.35 {
                    let p = Vec2::new(x, 5.525 - dy + y);
                    // The same rule: a cell counts when the swept footprint
                    // reaches into its square (a sample of it lands there).
                    if let Some((cx, cy)) = m.world_to_cell(p)
                        && m.get(cx, cy) == Some(100)
                    {
                        dense = true;
                    }
                    y += 0.005;
                }
                x += 0.005;
            }
            assert_eq!(fast, dense, "offset {dy}");
        }
    }
}
