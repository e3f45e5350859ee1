//! Bresenham ray tracing over the rolling window, used by the obstacle layer
//! to clear cells seen free between the LiDAR and each return (SPEC §4.9).

/// Visits the cells of the integer line from `(x0, y0)` to `(x1, y1)`, the end
/// cell excluded (it holds the return itself), calling `visit` for those inside
/// the `w × h` window. Cells may start or end outside the window.
pub fn for_each_cell_before_end(
    (x0, y0): (i64, i64),
    (x1, y1): (i64, i64),
    w: i64,
    h: i64,
    mut visit: impl FnMut(usize),
) {
    let dx = (x1 - x0).abs();
    let dy = -(y1 - y0).abs();
    let sx = if x0 < x1 { 1 } else { -1 };
    let sy = if y0 < y1 { 1 } else { -1 };
    let mut err = dx + dy;
    let (mut x, mut y) = (x0, y0);
    while (x, y) != (x1, y1) {
        if x >= 0 && y >= 0 && x < w && y < h {
            // In range by the check above, so the casts are exact.
            visit(y as usize * w as usize + x as usize);
        }
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            x += sx;
        }
        if e2 <= dx {
            err += dx;
            y += sy;
        }
    }
}
