//! The localization map derived from a SLAM map (docs/floor-generator.md,
//! "Localization map"). The stack's scan matcher builds its likelihood field
//! from the cells at or above 65 only (`stack::SiteMaps::new`): what the LiDAR
//! sees. So the derived map keeps those cells occupied and makes every other
//! cell, free or unknown, free: the same picture as `maps/niguarda/localization.png`,
//! and one that saves and reloads unchanged.

use crate::map::{OCC_GRID_FREE, OCC_GRID_OCCUPIED, OccupancyGrid};

/// Cells at or above this value are what the LiDAR sees.
const SEEN_AT: i8 = 65;

/// `grid` with occupied cells (≥ 65) at 100 and every other cell free (0).
pub fn localization_grid_from_map(grid: &OccupancyGrid) -> OccupancyGrid {
    OccupancyGrid {
        cells: grid
            .cells
            .iter()
            .map(|&c| {
                if c >= SEEN_AT {
                    OCC_GRID_OCCUPIED
                } else {
                    OCC_GRID_FREE
                }
            })
            .collect(),
        ..grid.clone()
    }
}
