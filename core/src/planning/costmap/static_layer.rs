//! The costmap's static layer (docs/design.md §4.9): the navigability map read under
//! the window, one cost per cell centre (occupied → LETHAL; unknown, the band
//! between the thresholds and off the map → the unknown cost; free → FREE).

use super::{Costmap, FREE_SPACE, LETHAL_OBSTACLE, MAP_OCCUPIED_MIN, NO_INFORMATION};
use crate::geom::Vec2;
use crate::map::{FREE_CELL_MAX, OccupancyGrid};

/// Reads rows of the static layer: the map lookup set up once per update, so
/// rows can be read in any order, on any thread (each row depends only on its
/// index).
pub(super) struct StaticRows<'a> {
    map: &'a OccupancyGrid,
    /// The layer's cost of every map value (by its bits).
    cost_of: [u8; 256],
    unknown: u8,
    /// Map-local coordinates of cell (0, 0), and their steps along i and j.
    base: Vec2,
    step_i: Vec2,
    step_j: Vec2,
    /// `None` for a map whose resolution is not a positive number.
    map_r: Option<f64>,
}

impl Costmap {
    /// The static layer's reader of `map` for the current window.
    pub(super) fn static_rows<'a>(&self, map: &'a OccupancyGrid) -> StaticRows<'a> {
        let unknown = if self.params.unknown_is_lethal {
            LETHAL_OBSTACLE
        } else {
            NO_INFORMATION
        };
        let r = self.params.resolution_m;
        let map_r = map.resolution_m;
        let cost_of: [u8; 256] = std::array::from_fn(|b| match b as u8 as i8 {
            v if (0..=FREE_CELL_MAX).contains(&v) => FREE_SPACE,
            v if v >= MAP_OCCUPIED_MIN => LETHAL_OBSTACLE,
            // Unknown, the band between the thresholds.
            _ => unknown,
        });
        // Map-local coordinates are affine in (i, j): step along both axes.
        let base = map.origin.inverse_transform_point(self.cell_center(0, 0));
        let (s, c) = map.origin.yaw_rad.sin_cos();
        StaticRows {
            map,
            cost_of,
            unknown,
            base,
            step_i: Vec2::new(c * r, -s * r),
            step_j: Vec2::new(s * r, c * r),
            map_r: (map_r.is_finite() && map_r > 0.0).then_some(map_r),
        }
    }
}

impl StaticRows<'_> {
    /// Fills `out` (one window row) with the static layer's row `j`.
    pub(super) fn row(&self, j: usize, out: &mut [u8]) {
        let Some(map_r) = self.map_r else {
            out.fill(self.unknown);
            return;
        };
        let (map, cost_of, unknown) = (self.map, &self.cost_of, self.unknown);
        let (base, step_i, step_j) = (self.base, self.step_i, self.step_j);
        let (w, h) = (f64::from(map.width), f64::from(map.height));
        let width = map.width as usize;
        let row = base + step_j * j as f64;
        // An unrotated map: `row.y + 0 · i` is `row.y` (up to the sign
        // of a zero, which truncates alike), so the map row is fixed.
        if step_i.y == 0.0 {
            let fy = row.y / map_r;
            let map_row = (fy >= 0.0 && fy < h)
                .then(|| {
                    let start = fy as usize * width;
                    map.cells.get(start..start + width)
                })
                .flatten();
            if let Some(map_row) = map_row {
                for (i, cell) in out.iter_mut().enumerate() {
                    let fx = (row.x + step_i.x * i as f64) / map_r;
                    *cell = if fx >= 0.0 && fx < w {
                        // fx < width, so the index is in the row.
                        cost_of[map_row[fx as usize] as u8 as usize]
                    } else {
                        unknown
                    };
                }
                return;
            }
            if !(fy >= 0.0 && fy < h) {
                out.fill(unknown); // the row is off the map
                return;
            }
        }
        for (i, cell) in out.iter_mut().enumerate() {
            let local = row + step_i * i as f64;
            // As in world_to_cell: the checks on v stand for those on ⌊v⌋.
            let fx = local.x / map_r;
            let fy = local.y / map_r;
            let value = if fx >= 0.0 && fy >= 0.0 && fx < w && fy < h {
                map.get(fx as u32, fy as u32)
            } else {
                None
            };
            *cell = value.map_or(unknown, |v| cost_of[v as u8 as usize]);
        }
    }
}
