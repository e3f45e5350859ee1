//! The costmap's static layer (SPEC §4.9): the navigability map read under
//! the window, one cost per cell centre (occupied → LETHAL; unknown, the band
//! between the thresholds and off the map → the unknown cost; free → FREE).

use super::{Costmap, FREE_SPACE, LETHAL_OBSTACLE, MAP_OCCUPIED_MIN, NO_INFORMATION};
use crate::geom::Vec2;
use crate::map::{FREE_CELL_MAX, OccupancyGrid};

impl Costmap {
    /// Fills the static layer from `map` for the current window.
    pub(super) fn read_static(&mut self, map: &OccupancyGrid) {
        let unknown = if self.params.unknown_is_lethal {
            LETHAL_OBSTACLE
        } else {
            NO_INFORMATION
        };
        let r = self.params.resolution_m;
        let map_r = map.resolution_m;
        if !(map_r.is_finite() && map_r > 0.0) {
            self.static_layer.fill(unknown);
            return;
        }
        // The layer's cost of every map value (by its bits).
        let cost_of: [u8; 256] = std::array::from_fn(|b| match b as u8 as i8 {
            v if (0..=FREE_CELL_MAX).contains(&v) => FREE_SPACE,
            v if v >= MAP_OCCUPIED_MIN => LETHAL_OBSTACLE,
            // Unknown, the band between the thresholds.
            _ => unknown,
        });
        // Map-local coordinates are affine in (i, j): step along both axes.
        let base = map.origin.inverse_transform_point(self.cell_center(0, 0));
        let (s, c) = map.origin.yaw_rad.sin_cos();
        let step_i = Vec2::new(c * r, -s * r);
        let step_j = Vec2::new(s * r, c * r);
        let (w, h) = (f64::from(map.width), f64::from(map.height));
        let width = map.width as usize;
        for j in 0..self.n {
            let row = base + step_j * j as f64;
            let out = &mut self.static_layer[j * self.n..(j + 1) * self.n];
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
                    continue;
                }
                if !(fy >= 0.0 && fy < h) {
                    out.fill(unknown); // the row is off the map
                    continue;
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
}
