//! Ray clearing of the obstacle layer (docs/design.md §4.9): every cell on the free ray
//! from the sensor to a return (or to the max range) is cleared, each ray end
//! cell traced once per update.
//!
//! Clearing only ever writes FREE_SPACE, so the cleared set is the union of
//! the rays' cells whatever their order, and the set of end cells traced is
//! the same too. That lets the rays run on two threads with no atomics, split
//! by the sign of the ray's `y` step: a return not above the sensor ends in
//! a row ≤ the start row (floating-point addition and the floor are
//! monotone) and its Bresenham line, monotone in y, touches only rows ≤ it;
//! one above ends in a row ≥ it and touches only rows ≥ it. The layer and the
//! end-cell stamps split after the start row; the upward rays' cells and end
//! stamps in the start row itself, which belong to the lower half, go to row
//! buffers applied after the join. Traced cells, cleared cells and stamps
//! are those of the serial walk (an end cell of the start row may be traced
//! from both sides: the same line, cleared twice).

use super::raytrace::for_each_cell_before_end;
use super::static_layer::StaticRows;
use super::{Costmap, FREE_SPACE};
use crate::geom::Vec2;

/// What a ray needs from the window, copied so the two halves can share it.
#[derive(Clone, Copy)]
pub(super) struct RayWindow {
    origin: Vec2,
    resolution_m: f64,
    max_range_m: f64,
    sensor: Vec2,
    n: i64,
}

/// The ray geometry of `costmap`'s current window seen from `sensor`.
pub(super) fn window_for(costmap: &Costmap, sensor: Vec2) -> RayWindow {
    RayWindow {
        origin: costmap.origin(),
        resolution_m: costmap.params.resolution_m,
        max_range_m: costmap.params.obstacle_max_range_m,
        sensor,
        n: costmap.n as i64,
    }
}

impl RayWindow {
    /// The sensor's cell, where every ray starts (maybe outside the window).
    pub(super) fn start(&self) -> (i64, i64) {
        self.cell_coords(self.sensor)
    }

    /// End cell (window cell units, maybe outside) of the ray to `p`; `None` for NaN.
    #[inline]
    fn end_cell(&self, p: Vec2) -> Option<(i64, i64)> {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return None;
        }
        let d = p - self.sensor;
        let range = d.norm();
        // A far return still proves the ray free up to the max range.
        let end_point = if range > self.max_range_m {
            self.sensor + d * (self.max_range_m / range)
        } else {
            p
        };
        Some(self.cell_coords(end_point))
    }

    /// Continuous position in cell units relative to the window origin, floored.
    #[inline]
    fn cell_coords(&self, p: Vec2) -> (i64, i64) {
        let r = self.resolution_m;
        (
            super::floor_i64((p.x - self.origin.x) / r),
            super::floor_i64((p.y - self.origin.y) / r),
        )
    }

    /// Index of end cell `end` when it lies in the window.
    #[inline]
    pub(super) fn index_inside(&self, end: (i64, i64)) -> Option<usize> {
        let n = self.n;
        // In the window by the check, so the index is in range.
        ((0..n).contains(&end.0) && (0..n).contains(&end.1)).then(|| (end.1 * n + end.0) as usize)
    }
}

/// Whether the end cell `k` (an index into `stamps` after `offset`) was traced
/// this pass; stamps it if not. Ends outside the window are always traced.
#[inline]
fn first_this_pass(stamps: &mut [u32], k: Option<usize>, offset: usize, pass: u32) -> bool {
    match k
        .and_then(|k| k.checked_sub(offset))
        .and_then(|i| stamps.get_mut(i))
    {
        Some(stamp) if *stamp == pass => false,
        Some(stamp) => {
            *stamp = pass;
            true
        }
        None => true,
    }
}

impl Costmap {
    /// Clears the obstacle layer along the rays from `sensor` to every point
    /// of each set and reads the static layer with `reader`: on two threads
    /// when the pool has them and the sensor is in the window, each with half
    /// the static rows (the same cells either way).
    pub(super) fn clear_rays_and_read_static(
        &mut self,
        sets: [&[Vec2]; 2],
        sensor: Vec2,
        reader: &StaticRows<'_>,
    ) {
        let window = window_for(self, sensor);
        let start = window.start();
        let rays: usize = sets.iter().map(|s| s.len()).sum();
        match window.index_inside(start) {
            Some(_) if rays >= PARALLEL_MIN_RAYS && rayon::current_num_threads() > 1 => {
                self.clear_rays_split(sets, window, start, Some(reader));
            }
            _ => {
                self.clear_rays_serial(sets, window, start);
                self.read_static(reader);
            }
        }
    }

    /// The rays one after the other (also when the sensor is off the window:
    /// the rays may then cross the start row's line anywhere).
    pub(super) fn clear_rays_serial(
        &mut self,
        sets: [&[Vec2]; 2],
        window: RayWindow,
        start: (i64, i64),
    ) {
        let n = window.n;
        let pass = self.pass;
        let layer = &mut self.obstacle_layer;
        for &p in sets.iter().flat_map(|s| s.iter()) {
            let Some(end) = window.end_cell(p) else {
                continue;
            };
            if first_this_pass(&mut self.ray_end_pass, window.index_inside(end), 0, pass) {
                for_each_cell_before_end(start, end, n, n, |k| layer[k] = FREE_SPACE);
            }
        }
    }

    /// Rays ending at or below the start row on one thread, those ending
    /// above on another, each then reading half the static rows with
    /// `reader` if given; `start` is in the window.
    pub(super) fn clear_rays_split(
        &mut self,
        sets: [&[Vec2]; 2],
        window: RayWindow,
        start: (i64, i64),
        reader: Option<&StaticRows<'_>>,
    ) {
        let n = window.n;
        let pass = self.pass;
        // The start row is in the window, so these are in range.
        let row_start = start.1 as usize * self.n;
        let split = row_start + self.n;
        let (layer_low, layer_high) = self.obstacle_layer.split_at_mut(split);
        let (stamps_low, stamps_high) = self.ray_end_pass.split_at_mut(split);
        let sensor = window.sensor;
        let start_row = &mut self.start_row_cleared;
        start_row.fill(false);
        // Stamps of earlier passes differ from `pass`: no reset needed.
        let start_row_stamps = &mut self.start_row_stamps;
        let half_rows = self.n / 2;
        let (static_low, static_high) = self.static_layer.split_at_mut(half_rows * self.n);
        let n_cells = self.n;
        let read_rows = |rows: &mut [u8], first_row: usize| {
            if let Some(reader) = reader {
                for (j, row) in rows.chunks_mut(n_cells).enumerate() {
                    reader.row(first_row + j, row);
                }
            }
        };
        let points = || sets.iter().flat_map(|s| s.iter());
        rayon::join(
            || {
                for &p in points() {
                    // Not above the sensor (NaN: neither side; see the header).
                    let is_down = p.y - sensor.y <= 0.0;
                    if !is_down {
                        continue;
                    }
                    let Some(end) = window.end_cell(p) else {
                        continue;
                    };
                    // End rows ≤ the start row: every index is < split.
                    if first_this_pass(stamps_low, window.index_inside(end), 0, pass) {
                        for_each_cell_before_end(start, end, n, n, |k| {
                            if let Some(c) = layer_low.get_mut(k) {
                                *c = FREE_SPACE;
                            }
                        });
                    }
                }
                read_rows(static_low, 0);
            },
            || {
                for &p in points() {
                    let is_up = p.y - sensor.y > 0.0;
                    if !is_up {
                        continue;
                    }
                    let Some(end) = window.end_cell(p) else {
                        continue;
                    };
                    // End rows ≥ the start row, visited cells ≥ row_start;
                    // ends in the start row are stamped in the row buffer.
                    let is_first = match window.index_inside(end) {
                        Some(k) if k >= split => first_this_pass(stamps_high, Some(k), split, pass),
                        k => first_this_pass(start_row_stamps, k, row_start, pass),
                    };
                    if is_first {
                        for_each_cell_before_end(start, end, n, n, |k| {
                            if let Some(i) = k.checked_sub(split) {
                                if let Some(c) = layer_high.get_mut(i) {
                                    *c = FREE_SPACE;
                                }
                            } else if let Some(c) =
                                k.checked_sub(row_start).and_then(|i| start_row.get_mut(i))
                            {
                                *c = true;
                            }
                        });
                    }
                }
                read_rows(static_high, half_rows);
            },
        );
        for (c, &cleared) in layer_low[row_start..]
            .iter_mut()
            .zip(&self.start_row_cleared)
        {
            if cleared {
                *c = FREE_SPACE;
            }
        }
        for (stamp, &b_stamp) in stamps_low[row_start..]
            .iter_mut()
            .zip(&self.start_row_stamps)
        {
            if b_stamp == pass {
                *stamp = pass;
            }
        }
    }
}

/// Fewer rays than this are traced on one thread (a few µs of work each side
/// would not pay for the join).
const PARALLEL_MIN_RAYS: usize = 64;
