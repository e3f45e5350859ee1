//! Bresenham ray tracing over the rolling window, used by the obstacle layer
//! to clear cells seen free between the LiDAR and each return (docs/design.md §4.9).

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
    let inside = |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h;
    if inside(x0, y0) && inside(x1, y1) {
        // The line stays in the bounding box of its ends, so in the window:
        // walk cell indices with no per-cell window test.
        // In range by the checks above, so the casts are exact.
        let k0 = y0 as usize * w as usize + x0 as usize;
        for_each_index_before_end((x1 - x0, y1 - y0), k0, w as usize, visit);
        return;
    }
    let dx = (x1 - x0).abs();
    let dy = -(y1 - y0).abs();
    let sx = if x0 < x1 { 1 } else { -1 };
    let sy = if y0 < y1 { 1 } else { -1 };
    let mut err = dx + dy;
    let (mut x, mut y) = (x0, y0);
    while (x, y) != (x1, y1) {
        if inside(x, y) {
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

/// The same steps as the loop above for a line of offset `(ddx, ddy)` from
/// the cell of index `k0` in rows of `w`, both ends inside the window. Each
/// step moves along the major axis, so there are `max(|ddx|, |ddy|)` of them.
fn for_each_index_before_end(
    (ddx, ddy): (i64, i64),
    k0: usize,
    w: usize,
    mut visit: impl FnMut(usize),
) {
    let dx = ddx.abs();
    let dy = -ddy.abs();
    let mut err = dx + dy;
    let mut k = k0;
    for _ in 0..dx.max(-dy) {
        visit(k);
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            // The line stays inside, so k never steps below 0.
            k = if ddx > 0 { k + 1 } else { k.wrapping_sub(1) };
        }
        if e2 <= dx {
            err += dx;
            k = if ddy > 0 { k + w } else { k.wrapping_sub(w) };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The straightforward walk: stop at the end cell, test every cell.
    fn reference(a: (i64, i64), b: (i64, i64), w: i64, h: i64) -> Vec<usize> {
        let (dx, dy) = ((b.0 - a.0).abs(), -(b.1 - a.1).abs());
        let (sx, sy) = (
            if a.0 < b.0 { 1 } else { -1 },
            if a.1 < b.1 { 1 } else { -1 },
        );
        let (mut err, (mut x, mut y), mut out) = (dx + dy, a, Vec::new());
        while (x, y) != b {
            if x >= 0 && y >= 0 && x < w && y < h {
                out.push((y * w + x) as usize);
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
        out
    }

    #[test]
    fn index_walk_visits_the_same_cells_as_the_reference_for_every_offset() {
        // Every end cell within 60 cells of a start inside a 130-cell window,
        // and ends off the window (the checked path); exact equality.
        let (w, h) = (130, 125);
        let mut inside_rays = 0;
        for start in [(65, 62), (0, 0), (129, 3), (7, 124)] {
            for ex in -70..=70 {
                for ey in -70..=70 {
                    let end = (start.0 + ex, start.1 + ey);
                    let mut got = Vec::new();
                    for_each_cell_before_end(start, end, w, h, |k| got.push(k));
                    assert_eq!(got, reference(start, end, w, h), "{start:?} → {end:?}");
                    inside_rays += usize::from(end.0 >= 0 && end.1 >= 0 && end.0 < w && end.1 < h);
                }
            }
        }
        assert!(inside_rays > 20_000, "{inside_rays}");
    }
}
