//! From the cell plan to a SLAM-style occupancy grid (docs/floor-generator.md,
//! "What the map shows"), and the plan-view checks the generator and the tests
//! share: whether a disc or a swept disc stays on free cells.

use std::collections::VecDeque;

use crate::geom::Pose2;
use crate::localization::distance::squared_distance_cells;
use crate::map::{OCC_GRID_FREE, OCC_GRID_OCCUPIED, OCC_GRID_UNKNOWN, OccupancyGrid};

use super::layout::CellLayout;
use super::rect::Rect;

/// Which cells of a rectangular window are free floor; cell `(x, y)` covers
/// `[x, x + 1] × [y, y + 1]` in cell units.
#[derive(Debug, Clone)]
pub(crate) struct Mask {
    pub w: i32,
    pub h: i32,
    pub free: Vec<bool>,
}

impl Mask {
    pub fn is_free(&self, x: i32, y: i32) -> bool {
        x >= 0 && y >= 0 && x < self.w && y < self.h && self.free[(y * self.w + x) as usize]
    }

    fn set(&mut self, r: &Rect, value: bool) {
        for y in r.y0.max(0)..r.y1.min(self.h) {
            for x in r.x0.max(0)..r.x1.min(self.w) {
                self.free[(y * self.w + x) as usize] = value;
            }
        }
    }

    #[cfg(test)]
    /// The free mask of a map: cells of value 0..=`FREE_CELL_MAX`.
    pub fn of_grid(grid: &OccupancyGrid) -> Mask {
        Mask {
            w: grid.width as i32,
            h: grid.height as i32,
            free: grid
                .cells
                .iter()
                .map(|&v| (0..=crate::map::FREE_CELL_MAX).contains(&v))
                .collect(),
        }
    }

    /// Whether every cell closer than `r` (cell units) to the axis-aligned
    /// segment `a`–`b` is free; a point is a segment of length 0. `false` for
    /// a segment that is not axis-aligned (the generator makes none).
    pub fn capsule_free(&self, a: [f64; 2], b: [f64; 2], r: f64) -> bool {
        if a[0] != b[0] && a[1] != b[1] {
            return false;
        }
        let (lx, hx) = (a[0].min(b[0]), a[0].max(b[0]));
        let (ly, hy) = (a[1].min(b[1]), a[1].max(b[1]));
        let x0 = (lx - r).floor() as i32 - 1;
        let x1 = (hx + r).ceil() as i32 + 1;
        let y0 = (ly - r).floor() as i32 - 1;
        let y1 = (hy + r).ceil() as i32 + 1;
        for y in y0..=y1 {
            let fy = f64::from(y);
            let dy = (ly - (fy + 1.0)).max(fy - hy).max(0.0);
            if dy >= r {
                continue;
            }
            for x in x0..=x1 {
                let fx = f64::from(x);
                let dx = (lx - (fx + 1.0)).max(fx - hx).max(0.0);
                if dx * dx + dy * dy < r * r && !self.is_free(x, y) {
                    return false;
                }
            }
        }
        true
    }

    /// Free cells 4-connected to `start`.
    pub fn flood(&self, start: (i32, i32)) -> Vec<bool> {
        let mut seen = vec![false; self.free.len()];
        if !self.is_free(start.0, start.1) {
            return seen;
        }
        let mut queue = VecDeque::from([start]);
        seen[(start.1 * self.w + start.0) as usize] = true;
        while let Some((x, y)) = queue.pop_front() {
            for (nx, ny) in [(x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)] {
                if self.is_free(nx, ny) {
                    let i = (ny * self.w + nx) as usize;
                    if !seen[i] {
                        seen[i] = true;
                        queue.push_back((nx, ny));
                    }
                }
            }
        }
        seen
    }
}

/// Occupied cells farther than this from the floor the robot saw are unknown
/// (a LiDAR sees a wall's face, not what is behind it), metres.
pub(crate) const WALL_SEEN_DEPTH_M: f64 = 0.35;

/// The building's free mask: everything solid, then corridors, rooms, waiting
/// areas, doorways and the entrance carved free, then furniture put back.
pub(crate) fn building_mask(plan: &CellLayout) -> Mask {
    let mut m = Mask {
        w: plan.w,
        h: plan.h,
        free: vec![false; (plan.w * plan.h) as usize],
    };
    for c in &plan.corridors {
        m.set(&c.rect, true);
    }
    for r in &plan.rooms {
        m.set(&r.rect, true);
    }
    for d in &plan.doorways {
        m.set(&d.rect, true);
    }
    for a in &plan.waiting {
        m.set(&a.rect, true);
    }
    m.set(&plan.opening, true);
    for a in &plan.waiting {
        for f in &a.furniture {
            m.set(f, false);
        }
    }
    m
}

/// The SLAM-style grid: the building placed `margin` cells inside an unknown
/// border; free floor reached from the entrance is free, walls within
/// [`WALL_SEEN_DEPTH_M`] of it occupied, everything else unknown. `origin`
/// is the map-frame pose of the grid's lower-left corner.
pub(crate) fn slam_grid(
    plan: &CellLayout,
    mask: &Mask,
    margin: i32,
    resolution_m: f64,
    origin: Pose2,
) -> OccupancyGrid {
    let entry = (plan.opening.x0 + plan.opening.w() / 2, plan.opening.y1);
    let seen = mask.flood(entry);
    let (gw, gh) = (plan.w + 2 * margin, plan.h + 2 * margin);
    let mut seen_grid = vec![false; (gw * gh) as usize];
    for y in 0..plan.h {
        for x in 0..plan.w {
            if seen[(y * plan.w + x) as usize] {
                seen_grid[((y + margin) * gw + x + margin) as usize] = true;
            }
        }
    }
    let sq = squared_distance_cells(gw as usize, gh as usize, &seen_grid);
    let depth_cells = WALL_SEEN_DEPTH_M / resolution_m;
    let mut grid =
        OccupancyGrid::filled(gw as u32, gh as u32, resolution_m, origin, OCC_GRID_UNKNOWN);
    for y in 0..plan.h {
        for x in 0..plan.w {
            let gi = ((y + margin) * gw + x + margin) as usize;
            grid.cells[gi] = if seen_grid[gi] {
                OCC_GRID_FREE
            } else if !mask.free[(y * plan.w + x) as usize] && sq[gi].sqrt() <= depth_cells {
                OCC_GRID_OCCUPIED
            } else {
                OCC_GRID_UNKNOWN
            };
        }
    }
    grid
}

#[cfg(test)]
mod tests {
    use super::*;

    fn open_box(w: i32, h: i32) -> Mask {
        let mut m = Mask {
            w,
            h,
            free: vec![false; (w * h) as usize],
        };
        m.set(&Rect::new(1, 1, w - 1, h - 1), true);
        m
    }

    #[test]
    fn capsule_touching_a_wall_is_free_overlapping_is_not() {
        // Free cells x, y in 1..9; walls at x = 0 and x = 9 (cell units).
        let m = open_box(10, 10);
        // A disc of radius 2 at x = 3 touches the wall face x = 1.
        assert!(m.capsule_free([3.0, 5.0], [3.0, 5.0], 2.0));
        assert!(!m.capsule_free([2.9, 5.0], [2.9, 5.0], 2.0));
        assert!(m.capsule_free([3.0, 3.0], [7.0, 3.0], 2.0));
        assert!(!m.capsule_free([3.0, 3.0], [7.5, 3.0], 2.0));
        assert!(!m.capsule_free([3.0, 3.0], [4.0, 4.0], 0.5), "diagonal");
    }

    #[test]
    fn flood_stays_inside() {
        let m = open_box(6, 5);
        let seen = m.flood((2, 2));
        assert_eq!(seen.iter().filter(|&&s| s).count(), 4 * 3);
        assert!(m.flood((0, 0)).iter().all(|&s| !s));
    }
}
