//! A `world.toml` from an occupancy map (docs/floor-generator.md, "The world
//! from a map"): the occupied cells merged into rectangles as the extruder
//! merges them, each written as one wall.
//!
//! The simulator builds a wall segment `a`–`b` of thickness `t` as a box
//! `|ab| + t` long and `t` wide, centred on the segment (the half-thickness
//! caps close polyline corners). So a rectangle `L` long and `T` wide is the
//! segment along its long axis through its middle, inset `T / 2` from both
//! ends, with thickness `T`: the box is then exactly the rectangle. A square
//! would need a segment of length 0, which the simulator drops, so a square is
//! written as two overlapping pieces, each as long as the square and 0.6 of
//! it thick, one against each side.

use std::fmt::Write;

use crate::geom::Vec2;
use crate::map::OccupancyGrid;
use crate::sim::extrude::merge_cells;

/// Height of the walls extruded here, metres.
pub const WORLD_WALL_HEIGHT_M: f64 = 2.5;

/// Cells at or above this value are walls (map_saver's occupied class).
const OCCUPIED_AT: i8 = 65;

const HEADER_EXAMPLES: &str = "\
# Automatic doors and crowds are not in a SLAM map; add them by hand, e.g.
# (coordinates in the map frame, metres):
#
# [[doors]]
# name = \"corridor-door\"
# a = [12.0, 4.0]          # one end of the door line, on a wall face
# b = [12.0, 6.4]          # the other end, across the corridor
# height_m = 2.2
# trigger_radius_m = 2.0   # opens when anyone is this close to its centre
# open_time_s = 1.0
# hold_open_s = 2.0
#
# [[crowd.flows]]
# name = \"main-corridor-east\"
# from = [[2.0, 4.5], [3.5, 6.0]]    # spawn box: two corners
# to = [[40.0, 4.5], [41.5, 6.0]]    # sink box
# rate_per_min = 3.0
# speed_mps = [0.8, 1.4]
#
# [[crowd.wanderers]]
# area = [[20.0, 8.0], [28.0, 13.0]]
# count = 4
# speed_mps = [0.3, 1.0]
";

/// The world file text of `grid`'s occupied cells as 2.5 m walls, with a
/// `#:schema` line and commented examples of doors and crowds. It parses with
/// [`crate::sim::WorldConfig::from_toml_str`]; the origin's yaw is applied.
pub fn world_toml_from_map(grid: &OccupancyGrid, site_name: &str) -> String {
    let (w, h) = (grid.width as usize, grid.height as usize);
    let occupied: Vec<bool> = grid.cells.iter().map(|&c| c >= OCCUPIED_AT).collect();
    let rects = if occupied.len() == w * h {
        merge_cells(w, h, &occupied)
    } else {
        Vec::new()
    };
    let name = serde_json::to_string(site_name).unwrap_or_else(|_| "\"site\"".into());
    let mut out = String::with_capacity(120 * rects.len() + 2048);
    out.push_str("#:schema ../../schemas/world.schema.json\n");
    let _ = writeln!(
        out,
        "# The simulator's world of {name}, extruded from its occupancy map: each\n\
         # rectangle of occupied cells ({} here) is one {WORLD_WALL_HEIGHT_M} m wall along its long\n\
         # axis, as thick as the rectangle is wide.\n",
        rects.len()
    );
    let _ = writeln!(out, "name = {name}\n\n[ground]\nheight_m = 0.0\n");
    out.push_str(HEADER_EXAMPLES);
    out.push('\n');
    let res = grid.resolution_m;
    let corner = |x: usize, y: usize| Vec2::new(x as f64 * res, y as f64 * res);
    for r in rects {
        let (lo, hi) = (corner(r.x0, r.y0), corner(r.x1, r.y1));
        let (len_x, len_y) = (hi.x - lo.x, hi.y - lo.y);
        // (segment end a, end b, thickness) in the grid's own frame.
        let mut pieces: Vec<(Vec2, Vec2, f64)> = Vec::with_capacity(2);
        if r.x1 - r.x0 > r.y1 - r.y0 {
            let (t, y) = (len_y, 0.5 * (lo.y + hi.y));
            pieces.push((
                Vec2::new(lo.x + t / 2.0, y),
                Vec2::new(hi.x - t / 2.0, y),
                t,
            ));
        } else if r.y1 - r.y0 > r.x1 - r.x0 {
            let (t, x) = (len_x, 0.5 * (lo.x + hi.x));
            pieces.push((
                Vec2::new(x, lo.y + t / 2.0),
                Vec2::new(x, hi.y - t / 2.0),
                t,
            ));
        } else {
            // A square: two pieces along x, each 0.6 of its side thick, one
            // against each side; they overlap in the middle, so no seam
            // runs through the solid.
            let t = 0.6 * len_y;
            for y in [lo.y + t / 2.0, hi.y - t / 2.0] {
                pieces.push((
                    Vec2::new(lo.x + t / 2.0, y),
                    Vec2::new(hi.x - t / 2.0, y),
                    t,
                ));
            }
        }
        for (a, b, t) in pieces {
            let (a, b) = (
                grid.origin.transform_point(a),
                grid.origin.transform_point(b),
            );
            let _ = writeln!(
                out,
                "[[walls]]\npolyline = [[{:?}, {:?}], [{:?}, {:?}]]\nheight_m = {WORLD_WALL_HEIGHT_M:?}\nthickness_m = {:?}\n",
                clean(a.x),
                clean(a.y),
                clean(b.x),
                clean(b.y),
                clean(t)
            );
        }
    }
    out
}

/// `x` rounded to 1e-9 m: drops the float dust of `origin + i · resolution`
/// (`-5.924999999999999` → `-5.925`) and moves no wall face by more than
/// 0.5 nm.
fn clean(x: f64) -> f64 {
    let r = (x * 1e9).round() / 1e9;
    if r == 0.0 { 0.0 } else { r }
}
