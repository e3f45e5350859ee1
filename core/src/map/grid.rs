//! The occupancy grid (nav_msgs/OccupancyGrid layout) and its geometry
//! (docs/design.md §3 "Maps").
//!
//! Cells are row-major, `cells[y * width + x]`, with y = 0 the **bottom** row (the
//! row at the origin), as map_server publishes them. The origin is the pose of the
//! lower-left corner of cell (0, 0) in the map frame; unlike Nav2's costmaps, which
//! ignore the origin's yaw, `world_to_cell` and `cell_center` apply it, so a map
//! saved rotated (e.g. Nav2's test map, yaw 1.0 rad) is placed where it belongs.

use crate::geom::{Pose2, Vec2};

/// Highest cell value that counts as free: map_saver's free class for
/// free_thresh 0.196 (`rint(0.196 · 100)` = 20), the same cells `save_map` writes
/// as free (254).
pub const FREE_CELL_MAX: i8 = 20;

/// An occupancy grid: 100 occupied, 0 free, −1 unknown (scale/raw maps use 0..=100).
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    pub width: u32,
    pub height: u32,
    /// Edge length of one cell, metres.
    pub resolution_m: f64,
    /// Pose of the lower-left corner of cell (0, 0) in the map frame.
    pub origin: Pose2,
    /// Row-major values, `cells[y * width + x]`, y = 0 the bottom row.
    pub cells: Vec<i8>,
}

impl OccupancyGrid {
    /// A grid of `width × height` cells all set to `value`.
    pub fn filled(width: u32, height: u32, resolution_m: f64, origin: Pose2, value: i8) -> Self {
        OccupancyGrid {
            width,
            height,
            resolution_m,
            origin,
            cells: vec![value; width as usize * height as usize],
        }
    }

    fn index(&self, x: u32, y: u32) -> Option<usize> {
        (x < self.width && y < self.height).then(|| y as usize * self.width as usize + x as usize)
    }

    /// The value of cell (x, y), `None` outside the grid.
    pub fn get(&self, x: u32, y: u32) -> Option<i8> {
        self.index(x, y).and_then(|i| self.cells.get(i).copied())
    }

    /// Sets cell (x, y); returns false (and changes nothing) outside the grid.
    pub fn set(&mut self, x: u32, y: u32, value: i8) -> bool {
        match self.index(x, y).and_then(|i| self.cells.get_mut(i)) {
            Some(cell) => {
                *cell = value;
                true
            }
            None => false,
        }
    }

    /// Width of the map in metres.
    pub fn width_m(&self) -> f64 {
        f64::from(self.width) * self.resolution_m
    }

    /// Height of the map in metres.
    pub fn height_m(&self) -> f64 {
        f64::from(self.height) * self.resolution_m
    }

    /// The cell containing map-frame point `p` (origin position and yaw applied);
    /// `None` outside the grid or for a non-finite point.
    pub fn world_to_cell(&self, p: Vec2) -> Option<(u32, u32)> {
        let local = self.origin.inverse_transform_point(p);
        let fx = (local.x / self.resolution_m).floor();
        let fy = (local.y / self.resolution_m).floor();
        // NaN fails both comparisons, so it is rejected here too.
        let inside =
            fx >= 0.0 && fy >= 0.0 && fx < f64::from(self.width) && fy < f64::from(self.height);
        inside.then_some((fx as u32, fy as u32))
    }

    /// Map-frame centre of cell (x, y) (origin position and yaw applied).
    pub fn cell_center(&self, x: u32, y: u32) -> Vec2 {
        let local = Vec2::new(
            (f64::from(x) + 0.5) * self.resolution_m,
            (f64::from(y) + 0.5) * self.resolution_m,
        );
        self.origin.transform_point(local)
    }

    /// Whether the cell under `p` is known free: value in 0..=`FREE_CELL_MAX`.
    /// Unknown (−1), the band between the trinary thresholds (21..=64) and
    /// occupied (≥ 65, map_saver's occupied class) are not free, nor is any point
    /// off the map.
    pub fn is_free_at(&self, p: Vec2) -> bool {
        self.world_to_cell(p)
            .and_then(|(x, y)| self.get(x, y))
            .is_some_and(|v| (0..=FREE_CELL_MAX).contains(&v))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;

    fn grid(origin: Pose2) -> OccupancyGrid {
        let mut g = OccupancyGrid::filled(4, 3, 0.5, origin, 0);
        g.set(3, 2, 100);
        g.set(0, 1, -1);
        g.set(1, 1, 20);
        g.set(2, 1, 21);
        g
    }

    #[test]
    fn get_is_row_major_bottom_up() {
        let g = grid(Pose2::default());
        assert_eq!(g.cells[2 * 4 + 3], 100);
        assert_eq!(g.get(3, 2), Some(100));
        assert_eq!(g.get(4, 0), None);
        assert_eq!(g.get(0, 3), None);
        assert_eq!((g.width_m(), g.height_m()), (2.0, 1.5));
    }

    #[test]
    fn world_to_cell_without_yaw() {
        let g = grid(Pose2::new(-1.0, 2.0, 0.0));
        assert_eq!(g.world_to_cell(Vec2::new(-1.0, 2.0)), Some((0, 0)));
        assert_eq!(g.world_to_cell(Vec2::new(0.74, 3.1)), Some((3, 2)));
        assert_eq!(g.world_to_cell(Vec2::new(1.0, 2.0)), None);
        assert_eq!(g.world_to_cell(Vec2::new(-1.01, 2.0)), None);
        assert_eq!(g.world_to_cell(Vec2::new(f64::NAN, 2.0)), None);
        assert_eq!(g.world_to_cell(Vec2::new(f64::INFINITY, 2.0)), None);
    }

    #[test]
    fn yaw_rotates_the_grid_about_the_origin() {
        // Yaw π/2: the grid's +x runs along the map's +y. Cell (3, 2)'s centre is
        // local (1.75, 1.25) → map (x0 − 1.25, y0 + 1.75) by hand.
        let g = grid(Pose2::new(1.0, 1.0, std::f64::consts::FRAC_PI_2));
        let c = g.cell_center(3, 2);
        assert!((c - Vec2::new(-0.25, 2.75)).norm() < 1e-12, "{c}");
        assert_eq!(g.world_to_cell(Vec2::new(-0.25, 2.75)), Some((3, 2)));
        // A point right of the origin in the map frame is off this rotated grid.
        assert_eq!(g.world_to_cell(Vec2::new(1.5, 1.1)), None);
    }

    #[test]
    fn cell_center_round_trips_for_any_yaw() {
        for yaw in [0.0, 1.0, -2.5, 3.1] {
            let g = grid(Pose2::new(2.0, 3.0, yaw));
            for y in 0..g.height {
                for x in 0..g.width {
                    assert_eq!(
                        g.world_to_cell(g.cell_center(x, y)),
                        Some((x, y)),
                        "yaw {yaw}"
                    );
                }
            }
        }
    }

    #[test]
    fn is_free_at_classes() {
        let g = grid(Pose2::default());
        let at = |x: u32, y: u32| g.is_free_at(g.cell_center(x, y));
        assert!(at(0, 0));
        assert!(at(1, 1), "20 is free");
        assert!(!at(2, 1), "21 is not free");
        assert!(!at(0, 1), "unknown is not free");
        assert!(!at(3, 2), "occupied is not free");
        assert!(
            !g.is_free_at(Vec2::new(-0.1, 0.1)),
            "off the map is not free"
        );
    }
}
