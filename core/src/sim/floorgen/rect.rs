//! Axis-aligned rectangles of grid cells, the unit the floor generator lays
//! out in (docs/floor-generator.md, "Cells"): every wall, corridor, room and
//! doorway edge falls on a cell boundary, so widths measured on the written
//! map are exact multiples of the resolution.

/// Cells `x0..x1` × `y0..y1` (exclusive ends), in building cell coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Rect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

impl Rect {
    pub fn new(x0: i32, y0: i32, x1: i32, y1: i32) -> Rect {
        Rect { x0, y0, x1, y1 }
    }

    pub fn w(&self) -> i32 {
        self.x1 - self.x0
    }

    pub fn h(&self) -> i32 {
        self.y1 - self.y0
    }

    pub fn is_empty(&self) -> bool {
        self.x1 <= self.x0 || self.y1 <= self.y0
    }

    /// Grown by `t` cells on every side.
    pub fn grown(&self, t: i32) -> Rect {
        Rect::new(self.x0 - t, self.y0 - t, self.x1 + t, self.y1 + t)
    }

    /// Whether the two share at least one cell.
    pub fn overlaps(&self, o: &Rect) -> bool {
        !self.is_empty()
            && !o.is_empty()
            && self.x0 < o.x1
            && o.x0 < self.x1
            && self.y0 < o.y1
            && o.y0 < self.y1
    }

    /// Whether `o` lies inside this one.
    pub fn contains(&self, o: &Rect) -> bool {
        o.x0 >= self.x0 && o.x1 <= self.x1 && o.y0 >= self.y0 && o.y1 <= self.y1
    }

    /// Whether the point (in cell units) lies inside or on the boundary.
    pub fn contains_point(&self, p: [f64; 2]) -> bool {
        p[0] >= f64::from(self.x0)
            && p[0] <= f64::from(self.x1)
            && p[1] >= f64::from(self.y0)
            && p[1] <= f64::from(self.y1)
    }

    /// Centre in cell units.
    pub fn center(&self) -> [f64; 2] {
        [
            0.5 * f64::from(self.x0 + self.x1),
            0.5 * f64::from(self.y0 + self.y1),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touching_rectangles_do_not_overlap() {
        let a = Rect::new(0, 0, 10, 10);
        assert!(!a.overlaps(&Rect::new(10, 0, 20, 10)));
        assert!(a.overlaps(&Rect::new(9, 9, 20, 20)));
        assert!(a.grown(1).overlaps(&Rect::new(10, 0, 20, 10)));
        assert!(!a.overlaps(&Rect::new(3, 3, 3, 8)), "empty never overlaps");
        assert!(a.contains(&Rect::new(0, 2, 10, 3)));
        assert!(!a.contains(&Rect::new(-1, 2, 10, 3)));
    }
}
