//! The local costmap (docs/design.md §4.9): a robot-centred rolling grid in the map frame
//! with Nav2's cost values. Layers, combined on every [`Costmap::update`]:
//!
//! - **static**: the navigability map under the window (occupied → LETHAL;
//!   unknown, the between-thresholds band and off-map → LETHAL or
//!   NO_INFORMATION per [`CostmapParams::unknown_is_lethal`]; free → FREE);
//! - **obstacle**: LiDAR non-ground returns marked LETHAL, optionally cleared
//!   along the free ray from the sensor (only earlier obstacle marks, never the
//!   static layer). The layer persists between scans and is shifted with the
//!   window when it rolls, so marks stay at their world positions;
//! - **inflation**: Nav2's `InflationLayer::computeCost`
//!   (nav2_costmap_2d/include/nav2_costmap_2d/inflation_layer.hpp,
//!   ros-navigation/navigation2): INSCRIBED (253) within the inscribed radius,
//!   `⌊252 · exp(−factor · (d − inscribed))⌋` out to the inflation radius, with
//!   `d` the distance between cell centres, from an exact distance transform.
//!
//! - **keep-out** (ours, `docs/clearance.md`): the cells the footprint may
//!   not touch, [`Costmap::blocked`]: every LETHAL or NO_INFORMATION cell,
//!   the cells within `wall_margin_m` of a wall of the map, and every cell within `sensed_keepout_m` of a LiDAR mark that is not on
//!   a wall of the map (farther than `on_map_tolerance_m` from it). The
//!   inflation is a cost the planner scores, never a wall.
//!
//! The window is axis-aligned with the map frame (like Nav2's rolling window)
//! and its origin snaps to multiples of the resolution, so rolling is a whole-cell
//! shift. All buffers are allocated in [`Costmap::new`]; an update allocates nothing.

mod edt;
mod params;
mod rays;
mod raytrace;
mod static_layer;

#[cfg(test)]
mod parallel_tests;
#[cfg(test)]
mod reference_tests;
#[cfg(test)]
mod tests;

pub use params::{CostmapError, CostmapParams, MAX_CELLS_PER_SIDE};

use crate::geom::{Pose2, Vec2};
use crate::map::OccupancyGrid;
use rayon::prelude::*;

/// Free space.
pub const FREE_SPACE: u8 = 0;
/// Highest inflated cost outside the inscribed radius.
pub const MAX_NON_OBSTACLE: u8 = 252;
/// The footprint's centre here means a collision.
pub const INSCRIBED_INFLATED_OBSTACLE: u8 = 253;
/// An obstacle.
pub const LETHAL_OBSTACLE: u8 = 254;
/// Unknown.
pub const NO_INFORMATION: u8 = 255;

/// Lowest map value of map_saver's occupied class (occupied_thresh 0.65).
const MAP_OCCUPIED_MIN: i8 = 65;

/// Slack on distance comparisons, metres, so that a cell exactly at the
/// inscribed or inflation radius (e.g. 6 cells × 0.05 m) is not lost to rounding.
const DISTANCE_SLACK_M: f64 = 1e-9;

/// The rolling costmap.
#[derive(Debug, Clone)]
pub struct Costmap {
    params: CostmapParams,
    n: usize,
    /// Lattice index (multiples of the resolution) of cell (0, 0); `None` before the first update.
    origin_cells: Option<(i64, i64)>,
    static_layer: Vec<u8>,
    obstacle_layer: Vec<u8>,
    scratch: Vec<u8>,
    costs: Vec<u8>,
    is_source: Vec<bool>,
    dist2_cells: Vec<f64>,
    /// Cells the footprint may not touch (the keep-out layer).
    blocked: Vec<bool>,
    /// Cell offsets within `sensed_keepout_m` of a cell centre (a disk).
    keepout_disk: Vec<(i64, i64)>,
    /// Cell offsets within `wall_margin_m` of a cell centre (a disk).
    wall_disk: Vec<(i64, i64)>,
    /// Cells within `on_map_tolerance_m` of a mark, as a square's half side.
    on_map_cells: i64,
    edt: edt::Edt,
    /// Inflated cost by squared centre distance in cells (beyond the end: FREE).
    cost_by_dist2: Vec<u8>,
    /// Per cell, the pass of the ray clearing (`rays.rs`) that last traced a ray
    /// ending there: rays from one sensor cell to one end cell trace the same
    /// line, so each is traced once (a wall's column of returns shares a cell).
    ray_end_pass: Vec<u32>,
    pass: u32,
    /// Start-row cells cleared by upward rays when the rays run split (`rays.rs`).
    start_row_cleared: Vec<bool>,
    /// End-cell stamps of the upward rays in the start row, by column (`rays.rs`).
    start_row_stamps: Vec<u32>,
}

impl Costmap {
    /// A costmap with every cell NO_INFORMATION until the first update.
    pub fn new(params: CostmapParams) -> Result<Self, CostmapError> {
        params.validate()?;
        let n = params.cells_per_side();
        let cells = n * n;
        let cost_by_dist2 = inflation_table(&params);
        let keepout_disk = disk_offsets(params.sensed_keepout_m / params.resolution_m);
        let wall_disk = disk_offsets(params.wall_margin_m / params.resolution_m);
        let on_map_cells =
            (params.on_map_tolerance_m / params.resolution_m + DISTANCE_SLACK_M).floor() as i64;
        Ok(Costmap {
            n,
            origin_cells: None,
            static_layer: vec![NO_INFORMATION; cells],
            obstacle_layer: vec![FREE_SPACE; cells],
            scratch: vec![FREE_SPACE; cells],
            costs: vec![NO_INFORMATION; cells],
            is_source: vec![false; cells],
            // Every cell is NO_INFORMATION, so every cell is its own nearest
            // source: the distance field agrees with the costs (the DWA's
            // distance bounds rely on it).
            dist2_cells: vec![0.0; cells],
            blocked: vec![true; cells],
            keepout_disk,
            wall_disk,
            on_map_cells,
            edt: edt::Edt::default(),
            cost_by_dist2,
            ray_end_pass: vec![0; cells],
            pass: 0,
            start_row_cleared: vec![false; n],
            start_row_stamps: vec![0; n],
            params,
        })
    }

    /// Rolls the window to `robot`, reads the static layer from `map`, clears and
    /// marks the obstacle layer with `obstacle_points` (map frame) seen from
    /// `sensor_origin`, then inflates. Non-finite points are ignored; a non-finite
    /// sensor origin skips the scan (range and rays are unknowable); a
    /// non-finite robot pose makes every cell NO_INFORMATION (degraded, safe).
    pub fn update(
        &mut self,
        robot: Pose2,
        map: &OccupancyGrid,
        obstacle_points: &[Vec2],
        sensor_origin: Vec2,
    ) {
        self.update_clearing(robot, map, obstacle_points, &[], sensor_origin);
    }

    /// As [`Costmap::update`], also clearing along the rays to `free_points`
    /// (returns from the ground: the ray crossed free space to reach them, so
    /// a door that has opened stops blocking once the LiDAR sees through it).
    pub fn update_clearing(
        &mut self,
        robot: Pose2,
        map: &OccupancyGrid,
        obstacle_points: &[Vec2],
        free_points: &[Vec2],
        sensor_origin: Vec2,
    ) {
        if !(robot.x_m.is_finite() && robot.y_m.is_finite()) {
            self.costs.fill(NO_INFORMATION);
            self.dist2_cells.fill(0.0); // every cell a source, as the costs say
            self.blocked.fill(true);
            return;
        }
        self.roll_to(robot.position());
        let reader = self.static_rows(map);
        let sensor_known = sensor_origin.x.is_finite() && sensor_origin.y.is_finite();
        if sensor_known && self.params.clear_along_rays {
            self.next_pass();
            // The static layer does not depend on the obstacle layer: it is
            // read on the same threads as the rays.
            self.clear_rays_and_read_static([free_points, obstacle_points], sensor_origin, &reader);
        } else {
            self.read_static(&reader);
        }
        if sensor_known {
            self.mark(obstacle_points, sensor_origin);
        }
        self.combine_and_inflate();
        self.keep_out();
    }

    /// Cost under map-frame point `p`; NO_INFORMATION outside the window.
    pub fn cost_at(&self, p: Vec2) -> u8 {
        self.world_to_cell(p)
            .map_or(NO_INFORMATION, |(ix, iy)| self.costs[iy * self.n + ix])
    }

    /// Cost of cell (ix, iy); NO_INFORMATION outside the window.
    pub fn cost_cell(&self, ix: usize, iy: usize) -> u8 {
        if ix < self.n && iy < self.n {
            self.costs[iy * self.n + ix]
        } else {
            NO_INFORMATION
        }
    }

    /// Distance from the centre of cell (ix, iy) to the nearest LETHAL or
    /// NO_INFORMATION cell centre, metres; `None` outside the window. Very
    /// large (≈ 10⁵ cells) when the window holds no such cell.
    pub fn obstacle_distance_m(&self, ix: usize, iy: usize) -> Option<f64> {
        (ix < self.n && iy < self.n)
            .then(|| self.dist2_cells[iy * self.n + ix].sqrt() * self.params.resolution_m)
    }

    /// Squared distances, in cells, from every cell centre to the nearest
    /// LETHAL or NO_INFORMATION cell centre (0 on those cells), row-major like
    /// [`Costmap::costs`]: a cell is ≥ INSCRIBED exactly when this distance is
    /// within the inscribed radius, so bounds on it prove cells free.
    pub fn distance2_cells(&self) -> &[f64] {
        &self.dist2_cells
    }

    /// The cell holding map-frame point `p`, `None` outside the window or for NaN.
    pub fn world_to_cell(&self, p: Vec2) -> Option<(usize, usize)> {
        let o = self.origin();
        let fx = (p.x - o.x) / self.params.resolution_m;
        let fy = (p.y - o.y) / self.params.resolution_m;
        let n = self.n as f64;
        // For v ≥ 0, ⌊v⌋ < n ⟺ v < n and truncation is the floor (no libm
        // call). NaN fails the comparisons; the casts are then in range.
        (fx >= 0.0 && fy >= 0.0 && fx < n && fy < n).then_some((fx as usize, fy as usize))
    }

    /// Map-frame centre of cell (ix, iy).
    pub fn cell_center(&self, ix: usize, iy: usize) -> Vec2 {
        let r = self.params.resolution_m;
        self.origin() + Vec2::new((ix as f64 + 0.5) * r, (iy as f64 + 0.5) * r)
    }

    /// Map-frame position of the lower-left corner of cell (0, 0).
    pub fn origin(&self) -> Vec2 {
        let (ox, oy) = self.origin_cells.unwrap_or((0, 0));
        Vec2::new(ox as f64, oy as f64) * self.params.resolution_m
    }

    pub fn resolution_m(&self) -> f64 {
        self.params.resolution_m
    }

    /// Cells per side of the square window.
    pub fn size_cells(&self) -> usize {
        self.n
    }

    pub fn params(&self) -> &CostmapParams {
        &self.params
    }

    /// All costs, row-major `[iy * size + ix]`, iy = 0 the bottom row.
    pub fn costs(&self) -> &[u8] {
        &self.costs
    }

    /// The keep-out layer, row-major like [`Costmap::costs`]: the cells the
    /// footprint may not touch. Every blocked cell lies within
    /// `sensed_keepout_m` of a LETHAL or NO_INFORMATION cell, so the distance
    /// field bounds it ([`Costmap::distance2_cells`]).
    pub fn blocked(&self) -> &[bool] {
        &self.blocked
    }

    /// Whether a wall of the static layer (a LETHAL or NO_INFORMATION cell
    /// of the map) has its centre within `radius_m` of `p`; the window's
    /// outside counts as a wall.
    pub fn static_wall_within(&self, p: Vec2, radius_m: f64) -> bool {
        let Some((ix, iy)) = self.world_to_cell(p) else {
            return true;
        };
        let res = self.params.resolution_m;
        let r = (radius_m / res).ceil() as i64 + 1;
        let n = self.n as i64;
        let r2 = radius_m * radius_m;
        let (ix, iy) = (ix as i64, iy as i64);
        for y in iy - r..=iy + r {
            for x in ix - r..=ix + r {
                if !((0..n).contains(&x) && (0..n).contains(&y)) {
                    return true;
                }
                if self.static_layer[(y * n + x) as usize] >= LETHAL_OBSTACLE
                    && (self.cell_center(x as usize, y as usize) - p).norm_squared() <= r2
                {
                    return true;
                }
            }
        }
        false
    }

    /// Whether cell (ix, iy) holds a mark of the obstacle layer.
    pub fn has_obstacle_mark(&self, ix: usize, iy: usize) -> bool {
        ix < self.n && iy < self.n && self.obstacle_layer[iy * self.n + ix] == LETHAL_OBSTACLE
    }

    /// Lattice cell of a map-frame coordinate (floor division by the resolution).
    fn lattice(&self, v: f64) -> i64 {
        floor_i64(v / self.params.resolution_m)
    }

    /// Starts a ray-clearing pass: end cells traced in earlier passes count again.
    fn next_pass(&mut self) {
        self.pass = self.pass.wrapping_add(1);
        if self.pass == 0 {
            // Wrapped after 2³² updates: forget every stamp once.
            self.ray_end_pass.fill(0);
            self.start_row_stamps.fill(0);
            self.pass = 1;
        }
    }

    /// Moves the window so the robot sits in its centre cell, shifting the obstacle layer.
    fn roll_to(&mut self, robot: Vec2) {
        let half = (self.n / 2) as i64;
        let new = (self.lattice(robot.x) - half, self.lattice(robot.y) - half);
        match self.origin_cells {
            Some(old) if old != new => self.shift_obstacles(new.0 - old.0, new.1 - old.1),
            _ => {}
        }
        self.origin_cells = Some(new);
    }

    /// New cell (i, j) takes old cell (i + dx, j + dy); cells rolled in are free.
    fn shift_obstacles(&mut self, dx: i64, dy: i64) {
        let n = self.n as i64;
        self.scratch.fill(FREE_SPACE);
        if dx.abs() < n && dy.abs() < n {
            let (i0, i1) = ((-dx).max(0), (n - dx).min(n));
            for j in 0..n {
                let oj = j + dy;
                if !(0..n).contains(&oj) {
                    continue;
                }
                // 0 ≤ i0 < i1 ≤ n and 0 ≤ oj < n, so every index is in range.
                let dst = (j * n + i0) as usize..(j * n + i1) as usize;
                let src = (oj * n + i0 + dx) as usize..(oj * n + i1 + dx) as usize;
                self.scratch[dst].copy_from_slice(&self.obstacle_layer[src]);
            }
        }
        std::mem::swap(&mut self.scratch, &mut self.obstacle_layer);
    }

    fn mark(&mut self, points: &[Vec2], sensor: Vec2) {
        let max_range = self.params.obstacle_max_range_m;
        for &p in points {
            // NaN fails the range test too.
            if (p - sensor).norm() <= max_range
                && let Some((ix, iy)) = self.world_to_cell(p)
            {
                self.obstacle_layer[iy * self.n + ix] = LETHAL_OBSTACLE;
            }
        }
    }

    /// Reads every row of the static layer, on rayon's threads (rows are independent).
    fn read_static(&mut self, reader: &static_layer::StaticRows<'_>) {
        self.static_layer
            .par_chunks_mut(self.n)
            .enumerate()
            .with_min_len(ROWS_PER_JOB)
            .for_each(|(j, row)| reader.row(j, row));
    }

    /// Combines the static and obstacle layers and inflates; the inflated
    /// costs are set row by row in the distance transform's row pass, on its
    /// threads.
    fn combine_and_inflate(&mut self) {
        let n = self.n;
        for k in 0..self.costs.len() {
            let (s, o) = (self.static_layer[k], self.obstacle_layer[k]);
            let cost = if s == LETHAL_OBSTACLE || o == LETHAL_OBSTACLE {
                LETHAL_OBSTACLE
            } else {
                s
            };
            self.costs[k] = cost;
            self.is_source[k] = cost >= LETHAL_OBSTACLE;
        }
        let (is_source, table) = (&self.is_source, &self.cost_by_dist2);
        self.edt.transform_then(
            n,
            n,
            is_source,
            &mut self.dist2_cells,
            &mut self.costs,
            |y, d_row, c_row| {
                let src_row = &is_source[y * n..(y + 1) * n];
                for ((c, &d2), &src) in c_row.iter_mut().zip(d_row).zip(src_row) {
                    if !src {
                        // Squared distances of cell centres are exact integers in f64.
                        *c = table.get(d2 as usize).copied().unwrap_or(FREE_SPACE);
                    }
                }
            },
        );
    }
}

impl Costmap {
    /// The keep-out layer from this update's costs and layers: the walls
    /// (LETHAL, NO_INFORMATION), the cells within `wall_margin_m` of a wall
    /// of the map, and a disk of `sensed_keepout_m` around each
    /// mark with no LETHAL or NO_INFORMATION cell of the static layer within
    /// `on_map_tolerance_m` (a square of that half side, so a little more).
    fn keep_out(&mut self) {
        let n = self.n as i64;
        for (b, &c) in self.blocked.iter_mut().zip(&self.costs) {
            *b = c >= LETHAL_OBSTACLE;
        }
        // The map's walls grown by the wall margin (a LiDAR mark on a wall's
        // face already stands a part of a cell off it).
        for iy in 0..n {
            for ix in 0..n {
                if self.static_layer[(iy * n + ix) as usize] < LETHAL_OBSTACLE {
                    continue;
                }
                for &(dx, dy) in &self.wall_disk {
                    let (x, y) = (ix + dx, iy + dy);
                    if (0..n).contains(&x) && (0..n).contains(&y) {
                        self.blocked[(y * n + x) as usize] = true;
                    }
                }
            }
        }
        let t = self.on_map_cells;
        for iy in 0..n {
            for ix in 0..n {
                let k = (iy * n + ix) as usize;
                if self.obstacle_layer[k] != LETHAL_OBSTACLE
                    || self.static_layer[k] >= LETHAL_OBSTACLE
                {
                    continue;
                }
                let (x0, x1) = ((ix - t).max(0), (ix + t).min(n - 1));
                let (y0, y1) = ((iy - t).max(0), (iy + t).min(n - 1));
                let on_map = (y0..=y1).any(|y| {
                    let row = (y * n) as usize;
                    self.static_layer[row + x0 as usize..=row + x1 as usize]
                        .iter()
                        .any(|&c| c >= LETHAL_OBSTACLE)
                });
                if on_map {
                    continue;
                }
                for &(dx, dy) in &self.keepout_disk {
                    let (x, y) = (ix + dx, iy + dy);
                    if (0..n).contains(&x) && (0..n).contains(&y) {
                        self.blocked[(y * n + x) as usize] = true;
                    }
                }
            }
        }
    }
}

/// Offsets of the cells whose centres lie within `radius_cells` of a cell's centre.
fn disk_offsets(radius_cells: f64) -> Vec<(i64, i64)> {
    let r2 = radius_cells * radius_cells + DISTANCE_SLACK_M;
    let r = radius_cells.floor() as i64;
    let mut out = Vec::new();
    for dy in -r..=r {
        for dx in -r..=r {
            if ((dx * dx + dy * dy) as f64) <= r2 {
                out.push((dx, dy));
            }
        }
    }
    out
}

/// Rows of the window per rayon job in the per-row loops: a 200-cell row is
/// well under a microsecond of work.
const ROWS_PER_JOB: usize = 8;

/// `⌊v⌋` as an integer, saturating like `as`; inlined (the baseline x86-64
/// target has no SSE4.1 rounding, so `f64::floor` is a libm call).
#[inline]
fn floor_i64(v: f64) -> i64 {
    let t = v as i64;
    if (t as f64) > v {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// Nav2's cost by squared centre distance (cells) out to the inflation radius.
fn inflation_table(p: &CostmapParams) -> Vec<u8> {
    let radius_cells = (p.inflation_radius_m + DISTANCE_SLACK_M) / p.resolution_m;
    let max_d2 = (radius_cells * radius_cells).floor() as usize;
    (0..=max_d2)
        .map(|d2| {
            let d_m = (d2 as f64).sqrt() * p.resolution_m;
            if d2 == 0 {
                LETHAL_OBSTACLE
            } else if d_m > p.inflation_radius_m + DISTANCE_SLACK_M {
                FREE_SPACE
            } else {
                nav2_inflation_cost(d_m, p.inscribed_radius_m, p.cost_scaling_factor)
            }
        })
        .collect()
}

/// Nav2's `computeCost` for a cell `distance_m` from the nearest obstacle (> 0).
pub fn nav2_inflation_cost(
    distance_m: f64,
    inscribed_radius_m: f64,
    cost_scaling_factor: f64,
) -> u8 {
    if distance_m <= inscribed_radius_m + DISTANCE_SLACK_M {
        INSCRIBED_INFLATED_OBSTACLE
    } else {
        let factor = (-cost_scaling_factor * (distance_m - inscribed_radius_m)).exp();
        // Truncation as Nav2's `(unsigned char)` cast; factor ∈ (0, 1].
        (f64::from(MAX_NON_OBSTACLE) * factor) as u8
    }
}
