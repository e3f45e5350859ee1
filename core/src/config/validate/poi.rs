//! Where a POI can be (docs/site-setup.md, "POIs"): the robot's footprint
//! free at the POI, and room behind it for the user, who stands d0 behind
//! the robot at the start of a mission along the way out. The same check runs
//! when a technician places a POI (`budde site poi add`) and in `validate`
//! for each mission's start, where the way out is the plan's first heading.

use super::clearance::{CellProblem, check_pose, check_rect};
use crate::geom::Vec2;
use crate::map::OccupancyGrid;

/// Half the depth (along the tether) and half the width of the room a
/// standing user takes, metres: a person's footprint with a hand's room.
pub const USER_HALF_DEPTH_M: f64 = 0.3;
pub const USER_HALF_WIDTH_M: f64 = 0.3;

/// Headings tried for a POI placed without one.
const HEADINGS_TRIED: u32 = 32;

/// The robot's footprint and the user's distance behind it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoiRule {
    pub length_m: f64,
    pub width_m: f64,
    /// Kept around the footprint, as on the routes (the site's `route_margin_m`).
    pub margin_m: f64,
    /// The largest robot–user distance of the profiles that may start here.
    pub d0_m: f64,
}

/// A POI that fits: the heading it was checked at and where the user stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoiFit {
    pub heading_rad: f64,
    pub user_at: Vec2,
}

/// Why a POI does not fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoiProblem {
    /// The robot's footprint (with the margin) covers a bad cell.
    Footprint { cell_at: Vec2, cell: CellProblem },
    /// The user's place d0 behind the robot, or the tether's way to it,
    /// covers a bad cell.
    UserRoom {
        heading_rad: f64,
        user_at: Vec2,
        cell_at: Vec2,
        cell: CellProblem,
    },
}

impl std::fmt::Display for PoiProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PoiProblem::Footprint { cell_at, cell } => write!(
                f,
                "the robot's footprint covers {cell} at ({:.2}, {:.2}) m",
                cell_at.x, cell_at.y
            ),
            PoiProblem::UserRoom {
                heading_rad,
                user_at,
                cell_at,
                cell,
            } => write!(
                f,
                "no room for the user behind the robot (heading {:.0}°): the user would stand at ({:.2}, {:.2}) m, and {cell} is at ({:.2}, {:.2}) m",
                heading_rad.to_degrees(),
                user_at.x,
                user_at.y,
                cell_at.x,
                cell_at.y
            ),
        }
    }
}

/// Checks a POI at `at` for a robot leaving along `heading_rad`; with no
/// heading, every heading in steps of 360/32° is tried and the first that
/// fits is returned.
pub fn check_poi(
    map: &OccupancyGrid,
    at: Vec2,
    heading_rad: Option<f64>,
    rule: &PoiRule,
) -> Result<PoiFit, PoiProblem> {
    match heading_rad {
        Some(h) => check_at_heading(map, at, h, rule),
        None => {
            let mut first_problem = None;
            for k in 0..HEADINGS_TRIED {
                let h = std::f64::consts::TAU * f64::from(k) / f64::from(HEADINGS_TRIED);
                match check_at_heading(map, at, h, rule) {
                    Ok(fit) => return Ok(fit),
                    Err(p) => {
                        first_problem.get_or_insert(p);
                    }
                }
            }
            // `first_problem` holds heading 0's problem: the loop ran at least once.
            Err(first_problem.unwrap_or(PoiProblem::Footprint {
                cell_at: at,
                cell: CellProblem::OutsideMap,
            }))
        }
    }
}

fn check_at_heading(
    map: &OccupancyGrid,
    at: Vec2,
    heading_rad: f64,
    rule: &PoiRule,
) -> Result<PoiFit, PoiProblem> {
    if let Some((cell_at, cell)) = check_pose(
        map,
        at,
        heading_rad,
        rule.length_m,
        rule.width_m,
        rule.margin_m,
    ) {
        return Err(PoiProblem::Footprint { cell_at, cell });
    }
    let back = Vec2::new(heading_rad.cos(), heading_rad.sin());
    let user_at = at - back * rule.d0_m;
    let (u0, u1) = user_room_span(rule);
    if u1 > u0
        && let Some((cell_at, cell)) = check_rect(map, at, heading_rad, u0, u1, USER_HALF_WIDTH_M)
    {
        return Err(PoiProblem::UserRoom {
            heading_rad,
            user_at,
            cell_at,
            cell,
        });
    }
    Ok(PoiFit {
        heading_rad,
        user_at,
    })
}

/// The user's room along the robot's axis, `(u0, u1)` in the robot frame,
/// metres: from the far side of the user's place, d0 and half a body behind
/// the robot's centre, to the robot's rear edge.
fn user_room_span(rule: &PoiRule) -> (f64, f64) {
    (-(rule.d0_m + USER_HALF_DEPTH_M), -rule.length_m / 2.0)
}

/// The corners of the rectangle `[u0, u1] × [−half_w, half_w]` of the frame
/// at `at` with `heading_rad`, counter-clockwise, in the map frame.
fn corners(at: Vec2, heading_rad: f64, u0: f64, u1: f64, half_w: f64) -> [Vec2; 4] {
    let (s, c) = heading_rad.sin_cos();
    let to_map = |u: f64, v: f64| at + Vec2::new(c * u - s * v, s * u + c * v);
    [
        to_map(u0, -half_w),
        to_map(u1, -half_w),
        to_map(u1, half_w),
        to_map(u0, half_w),
    ]
}

/// What the check covers at `heading_rad`, for drawing: the robot's
/// footprint (without the margin) and the user's room behind it, as corners
/// in the map frame (the user's room is empty, all corners at `at`, when the
/// robot is longer than d0 and half a body).
pub fn checked_rects(at: Vec2, heading_rad: f64, rule: &PoiRule) -> ([Vec2; 4], [Vec2; 4]) {
    let footprint = corners(
        at,
        heading_rad,
        -rule.length_m / 2.0,
        rule.length_m / 2.0,
        rule.width_m / 2.0,
    );
    let (u0, u1) = user_room_span(rule);
    let room = if u1 > u0 {
        corners(at, heading_rad, u0, u1, USER_HALF_WIDTH_M)
    } else {
        [at; 4]
    };
    (footprint, room)
}

/// The nearest place to `at` (within `search_m`, on a 0.05 m lattice) where
/// the POI fits with the same heading rule, for a hint.
pub fn nearest_fit(
    map: &OccupancyGrid,
    at: Vec2,
    heading_rad: Option<f64>,
    rule: &PoiRule,
    search_m: f64,
) -> Option<(Vec2, PoiFit)> {
    const STEP_M: f64 = 0.05;
    let rings = (search_m / STEP_M).ceil().clamp(0.0, 200.0) as i32;
    for ring in 1..=rings {
        let mut best: Option<(f64, Vec2, PoiFit)> = None;
        for i in -ring..=ring {
            for j in -ring..=ring {
                if i.abs().max(j.abs()) != ring {
                    continue;
                }
                let p = at + Vec2::new(f64::from(i) * STEP_M, f64::from(j) * STEP_M);
                if let Ok(fit) = check_poi(map, p, heading_rad, rule) {
                    let d = (p - at).norm();
                    if best.as_ref().is_none_or(|(bd, _, _)| d < *bd) {
                        best = Some((d, p, fit));
                    }
                }
            }
        }
        if let Some((_, p, fit)) = best {
            return Some((p, fit));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Pose2;

    /// A 10 × 6 m room (0.05 m cells) with walls 0.1 m thick on every side.
    fn room() -> OccupancyGrid {
        let mut g = OccupancyGrid::filled(200, 120, 0.05, Pose2::new(0.0, 0.0, 0.0), 0);
        for y in 0..120 {
            for x in 0..200 {
                if !(2..198).contains(&x) || !(2..118).contains(&y) {
                    g.set(x, y, 100);
                }
            }
        }
        g
    }

    const RULE: PoiRule = PoiRule {
        length_m: 0.6,
        width_m: 0.6,
        margin_m: 0.05,
        d0_m: 1.5,
    };

    #[test]
    fn the_user_needs_d0_and_half_a_body_behind_the_robot() {
        let g = room();
        // Facing +x, the user stands 1.5 m behind; the wall's inner face is at x = 0.1.
        // Free cells start at x = 0.1: the user's far edge at x − 1.8 must be ≥ 0.1.
        assert!(check_poi(&g, Vec2::new(1.95, 3.0), Some(0.0), &RULE).is_ok());
        let err = check_poi(&g, Vec2::new(1.0, 3.0), Some(0.0), &RULE).unwrap_err();
        assert!(matches!(err, PoiProblem::UserRoom { .. }), "{err}");
        // Turned around, the same spot has room: the user stands on the open side.
        assert!(check_poi(&g, Vec2::new(1.0, 3.0), Some(std::f64::consts::PI), &RULE).is_ok());
        let fit = check_poi(&g, Vec2::new(1.0, 3.0), None, &RULE).expect("some heading fits");
        // Heading 0 does not fit, so another was found; it fits on its own.
        assert!(fit.heading_rad > 0.0, "{fit:?}");
        assert!(check_poi(&g, Vec2::new(1.0, 3.0), Some(fit.heading_rad), &RULE).is_ok());
        assert!(g.is_free_at(fit.user_at), "{fit:?}");
    }

    #[test]
    fn the_drawn_rectangles_are_the_checked_ones() {
        // Facing +y at (2, 3): the footprint spans y 2.7..3.3, the user's room
        // from the rear edge (y = 2.7) to d0 + 0.3 = 1.8 m behind (y = 1.2),
        // 0.6 m wide. Exact up to rounding of sin/cos (1e-12).
        let (fp, room) = checked_rects(Vec2::new(2.0, 3.0), std::f64::consts::FRAC_PI_2, &RULE);
        let near = |a: Vec2, x: f64, y: f64| (a.x - x).abs() < 1e-12 && (a.y - y).abs() < 1e-12;
        assert!(near(fp[0], 2.3, 2.7) && near(fp[2], 1.7, 3.3), "{fp:?}");
        assert!(
            near(room[0], 2.3, 1.2) && near(room[2], 1.7, 2.7),
            "{room:?}"
        );
        // A wall cell just inside the drawn room fails the check; just outside, not.
        let mut g = room_map_with_cell(Vec2::new(2.0, 1.25));
        assert!(
            check_poi(
                &g,
                Vec2::new(2.0, 3.0),
                Some(std::f64::consts::FRAC_PI_2),
                &RULE
            )
            .is_err()
        );
        g = room_map_with_cell(Vec2::new(2.0, 1.1));
        assert!(
            check_poi(
                &g,
                Vec2::new(2.0, 3.0),
                Some(std::f64::consts::FRAC_PI_2),
                &RULE
            )
            .is_ok()
        );
    }

    /// [`room`] with one more occupied cell, the one holding `at`.
    fn room_map_with_cell(at: Vec2) -> OccupancyGrid {
        let mut g = room();
        let x = (at.x / 0.05).floor() as u32;
        let y = (at.y / 0.05).floor() as u32;
        g.set(x, y, 100);
        g
    }

    #[test]
    fn a_footprint_on_the_wall_is_reported_and_the_hint_is_the_nearest_fit() {
        let g = room();
        let err = check_poi(&g, Vec2::new(5.0, 0.3), Some(0.0), &RULE).unwrap_err();
        assert!(matches!(err, PoiProblem::Footprint { .. }), "{err}");
        let (p, _) = nearest_fit(&g, Vec2::new(5.0, 0.3), Some(0.0), &RULE, 1.0).expect("a fit");
        // The footprint's lower edge with margin (0.35 m below the centre) must
        // clear the wall's face at y = 0.1: the centre at y ≥ 0.45, to the lattice.
        assert!((p.x - 5.0).abs() < 1e-9, "{p:?}");
        assert!(p.y >= 0.45 - 1e-9 && p.y <= 0.5 + 1e-9, "{p:?}");
        assert!(check_poi(&g, p, Some(0.0), &RULE).is_ok());
    }
}
