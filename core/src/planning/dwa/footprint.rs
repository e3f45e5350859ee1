//! Collision check of the rectangular footprint against the costmap (SPEC
//! §4.10): a pose is rejected when any footprint sample lands on a cell of cost
//! ≥ INSCRIBED (253) or outside the window (NO_INFORMATION).
//!
//! Samples run along the outline at ≤ one cell (a ≥ 253 cell the outline only
//! clips at a corner may be missed: the inscribed band still keeps lethal cells
//! ≥ inscribed − one cell diagonal away); the interior is sampled too
//! only when the inscribed radius is under half the footprint's smaller side,
//! because otherwise a lethal cell inside the footprint already puts a ≥ 253
//! cell on the outline. A distance bound from the costmap's distance field
//! skips poses that are provably clear (the circumscribed circle plus the
//! inscribed band is free), which is most poses in open space.

use crate::geom::Vec2;
use crate::planning::costmap::{Costmap, INSCRIBED_INFLATED_OBSTACLE};

/// Slack on the skip bound, metres.
const SKIP_SLACK_M: f64 = 1e-6;

#[derive(Debug, Clone)]
pub struct Footprint {
    /// Sample points in the robot frame (x forward, y left), centre included.
    points: Vec<Vec2>,
    /// Half-diagonal, metres.
    pub circumscribed_radius_m: f64,
}

impl Footprint {
    /// Samples for a `length_m × width_m` rectangle centred on the pose, for `costmap`'s cells.
    pub fn new(length_m: f64, width_m: f64, costmap: &Costmap) -> Self {
        let res = costmap.resolution_m();
        let spacing = res;
        let (hl, hw) = (0.5 * length_m.max(0.0), 0.5 * width_m.max(0.0));
        let steps = |extent: f64| ((2.0 * extent / spacing).ceil() as usize).max(1);
        let (nl, nw) = (steps(hl), steps(hw));
        let interior = costmap.params().inscribed_radius_m < hl.min(hw);
        let mut points = vec![Vec2::zeros()];
        for i in 0..=nl {
            let x = -hl + 2.0 * hl * i as f64 / nl as f64;
            for j in 0..=nw {
                let on_outline = i == 0 || i == nl || j == 0 || j == nw;
                if on_outline || interior {
                    points.push(Vec2::new(x, -hw + 2.0 * hw * j as f64 / nw as f64));
                }
            }
        }
        Footprint {
            points,
            circumscribed_radius_m: hl.hypot(hw),
        }
    }

    /// Whether the footprint at (x, y) with heading (cos, sin) touches no cell ≥ 253.
    pub fn is_free(&self, costmap: &Costmap, x: f64, y: f64, c: f64, s: f64) -> bool {
        let o = costmap.origin();
        let inv_res = 1.0 / costmap.resolution_m();
        let n = costmap.size_cells();
        let nf = n as f64;
        let costs = costmap.costs();
        self.points.iter().all(|p| {
            let fx = (x + c * p.x - s * p.y - o.x) * inv_res;
            let fy = (y + s * p.x + c * p.y - o.y) * inv_res;
            // NaN or off the window: NO_INFORMATION, rejected. On [0, n) the
            // cast truncates as `floor` would (and needs no libm call).
            fx >= 0.0
                && fy >= 0.0
                && fx < nf
                && fy < nf
                && costs[fy as usize * n + fx as usize] < INSCRIBED_INFLATED_OBSTACLE
        })
    }

    /// How far the centre can move from (x, y), in any direction and with any
    /// heading, before the footprint could touch a cell ≥ 253 or leave the
    /// window; ≤ 0 when a full check is needed.
    pub fn clear_distance_m(&self, costmap: &Costmap, x: f64, y: f64) -> f64 {
        let Some((ix, iy)) = costmap.world_to_cell(Vec2::new(x, y)) else {
            return 0.0;
        };
        let res = costmap.resolution_m();
        let half_diag = res * std::f64::consts::FRAC_1_SQRT_2;
        let reach = self.circumscribed_radius_m + costmap.params().inscribed_radius_m;
        // The distance field is between cell centres: the pose is ≤ half a
        // diagonal from its cell's centre, a sample ≤ half a diagonal from the
        // centre of the cell it lands in.
        let obstacle = costmap.obstacle_distance_m(ix, iy).unwrap_or(0.0)
            - 2.0 * half_diag
            - reach
            - SKIP_SLACK_M;
        let o = costmap.origin();
        let size = costmap.size_cells() as f64 * res;
        let border = (x - o.x)
            .min(o.x + size - x)
            .min(y - o.y)
            .min(o.y + size - y)
            - self.circumscribed_radius_m
            - res;
        obstacle.min(border)
    }
}
