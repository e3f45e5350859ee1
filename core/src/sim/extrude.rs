//! A world for sites without a `world.toml` (docs/design.md §3 "World"): the occupancy
//! map's occupied cells extruded into walls. Cells are merged into rectangles
//! first (runs along each row, then runs of identical extent stacked across
//! rows), so a 2000 × 2000 map becomes thousands of boxes, not millions.

use crate::geom::Vec2;

use super::error::WorldError;
use super::ground::Ground;
use super::primitives::OrientedBox;
use super::raycast::{HitKind, Solids};
use super::world::World;

/// A merged rectangle of cells: columns `x0..x1`, rows `y0..y1` (exclusive ends).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct CellRect {
    pub x0: usize,
    pub x1: usize,
    pub y0: usize,
    pub y1: usize,
}

/// Greedy merge of occupied cells into disjoint rectangles covering exactly them.
pub(crate) fn merge_cells(width: usize, height: usize, occupied: &[bool]) -> Vec<CellRect> {
    let mut done = Vec::new();
    // Open rectangles from the previous row, sorted by x0 (rows are scanned in order).
    let mut open: Vec<CellRect> = Vec::new();
    for y in 0..height {
        let row = occupied.get(y * width..(y + 1) * width).unwrap_or(&[]);
        let mut runs = Vec::new();
        let mut x = 0;
        while x < row.len() {
            if row[x] {
                let start = x;
                while x < row.len() && row[x] {
                    x += 1;
                }
                runs.push((start, x));
            } else {
                x += 1;
            }
        }
        // Two-pointer match of this row's runs with the open rectangles.
        let mut next_open = Vec::with_capacity(runs.len());
        let mut j = 0;
        for (x0, x1) in runs {
            while j < open.len() && open[j].x0 < x0 {
                done.push(open[j]);
                j += 1;
            }
            if j < open.len() && open[j].x0 == x0 && open[j].x1 == x1 {
                let mut r = open[j];
                r.y1 = y + 1;
                next_open.push(r);
                j += 1;
            } else {
                next_open.push(CellRect {
                    x0,
                    x1,
                    y0: y,
                    y1: y + 1,
                });
            }
        }
        done.extend_from_slice(open.get(j..).unwrap_or(&[]));
        open = next_open;
    }
    done.extend(open);
    done
}

/// Occupancy at or above this (Nav2's lethal threshold on 0–100 cells) is a
/// wall when a site has no world file.
const EXTRUDE_OCCUPIED_AT: i8 = 65;
/// Height of the walls extruded from a map, metres (docs/design.md §3).
const EXTRUDE_WALL_HEIGHT_M: f64 = 2.0;

impl World {
    /// The world of a site without a world file: its navigability map's
    /// occupied cells extruded into 2 m walls (docs/design.md §3).
    pub fn extruded_from_map(map: &crate::map::OccupancyGrid) -> Result<World, WorldError> {
        let occupied: Vec<bool> = map
            .cells
            .iter()
            .map(|&c| c >= EXTRUDE_OCCUPIED_AT)
            .collect();
        World::extruded_from_grid(
            map.width as usize,
            map.height as usize,
            map.resolution_m,
            map.origin.x_m,
            map.origin.y_m,
            &occupied,
            EXTRUDE_WALL_HEIGHT_M,
        )
    }

    /// Extrudes the occupied cells of a grid (row-major, row `y = 0` at the
    /// bottom, the cell `(0, 0)` with its lower-left corner at the origin) into
    /// walls `wall_height_m` tall over a flat floor at z = 0; the site's
    /// default is 2 m (docs/design.md §3).
    pub fn extruded_from_grid(
        width: usize,
        height: usize,
        resolution_m: f64,
        origin_x_m: f64,
        origin_y_m: f64,
        occupied: &[bool],
        wall_height_m: f64,
    ) -> Result<World, WorldError> {
        if width.checked_mul(height) != Some(occupied.len()) {
            return Err(WorldError::Grid(format!(
                "{} cells given for a {width} × {height} grid",
                occupied.len()
            )));
        }
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(WorldError::Grid(format!(
                "resolution_m must be finite and > 0, got {resolution_m}"
            )));
        }
        if !(origin_x_m.is_finite() && origin_y_m.is_finite()) {
            return Err(WorldError::Grid("origin must be finite".into()));
        }
        if !(wall_height_m.is_finite() && wall_height_m > 0.0) {
            return Err(WorldError::Grid(format!(
                "wall_height_m must be finite and > 0, got {wall_height_m}"
            )));
        }
        let mut solids = Solids::default();
        let o = Vec2::new(origin_x_m, origin_y_m);
        for r in merge_cells(width, height, occupied) {
            let min = o + Vec2::new(r.x0 as f64, r.y0 as f64) * resolution_m;
            let max = o + Vec2::new(r.x1 as f64, r.y1 as f64) * resolution_m;
            let b = OrientedBox {
                center: (min + max) * 0.5,
                u: Vec2::new(1.0, 0.0),
                half_u_m: 0.5 * (max.x - min.x),
                half_n_m: 0.5 * (max.y - min.y),
            };
            solids.push_box(b, wall_height_m, HitKind::Wall);
        }
        Ok(World::assemble(
            solids,
            Ground::new(0.0, Vec::new()),
            Vec::new(),
        ))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn merged_rectangles_cover_exactly_the_occupied_cells() {
        // Second method: repaint the rectangles and compare cell by cell.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (w, h) = (37, 23);
        let occ: Vec<bool> = (0..w * h).map(|_| rng.random_bool(0.3)).collect();
        let rects = merge_cells(w, h, &occ);
        let mut paint = vec![0u8; w * h];
        for r in &rects {
            for y in r.y0..r.y1 {
                for x in r.x0..r.x1 {
                    paint[y * w + x] += 1;
                }
            }
        }
        for i in 0..w * h {
            assert_eq!(paint[i], u8::from(occ[i]), "cell {i}");
        }
    }

    #[test]
    fn solid_block_merges_into_one_box() {
        let occ = vec![true; 50 * 40];
        assert_eq!(merge_cells(50, 40, &occ).len(), 1);
    }
}
