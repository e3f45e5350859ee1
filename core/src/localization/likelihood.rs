//! Likelihood field of an occupancy grid (docs/design.md §4.7, map-based layer): the exact
//! Euclidean distance transform of `distance.rs`, capped at a maximum distance, turned into a
//! per-cell likelihood `exp(-d² / 2σ²)`, plus max-pooled copies that give the
//! correlative matcher its coarse pass (Olson 2009) and the relocalizer its
//! wide search.

use super::LocalizationError;
use super::distance::squared_distance_cells;
use crate::geom::{Pose2, Vec2};

/// A plain occupancy grid as handed over by the map module.
#[derive(Debug, Clone, Copy)]
pub struct GridView<'a> {
    pub width: u32,
    pub height: u32,
    /// Cell edge, metres.
    pub resolution_m: f64,
    /// Pose of the lower-left corner of cell (0, 0) in the map frame (yaw handled).
    pub origin: Pose2,
    /// Row-major, `y = 0` is the bottom row.
    pub occupied: &'a [bool],
}

/// A max-pooled copy of the likelihood: cell `i` holds the maximum of the fine
/// likelihood over cells `[i - offset, i - offset + window)` in x and in y.
#[derive(Debug, Clone)]
pub struct MaxPooled {
    pub window_cells: usize,
    pub offset_cells: usize,
    values: Vec<f32>,
}

/// Distance and likelihood per cell, in the grid frame (x right, y up, metres
/// from the lower-left corner).
#[derive(Debug, Clone)]
pub struct LikelihoodField {
    width: usize,
    height: usize,
    resolution_m: f64,
    origin: Pose2,
    max_distance_m: f64,
    sigma_m: f64,
    distance_m: Vec<f32>,
    likelihood: Vec<f32>,
    /// Upper bound over a block of `window` translations: the matcher's coarse pass.
    pub tracking_pool: MaxPooled,
    /// Centred, wider pooling used to score relocalization hypotheses.
    pub global_pool: MaxPooled,
}

/// Parameters of the field.
#[derive(Debug, Clone, Copy)]
pub struct FieldParams {
    /// Distances are capped here (cells farther from any obstacle are "free").
    pub max_distance_m: f64,
    /// Width of the likelihood around an obstacle.
    pub sigma_m: f64,
    /// Coarse-pass block of the matcher, in cells.
    pub tracking_pool_cells: usize,
    /// Window of the relocalizer's pooled field, in cells.
    pub global_pool_cells: usize,
}

impl Default for FieldParams {
    fn default() -> Self {
        Self {
            max_distance_m: 1.0,
            sigma_m: 0.10,
            tracking_pool_cells: 4,
            global_pool_cells: 8,
        }
    }
}

/// Sliding-window maximum along one axis, straightforwardly (the reference of
/// [`pool_axis`] in the tests); `stride`/`len`/`count` describe the lines.
#[cfg(test)]
fn pool_axis_direct(
    src: &[f32],
    dst: &mut [f32],
    len: usize,
    lines: usize,
    along: usize,
    across: usize,
    window: usize,
    offset: usize,
) {
    for line in 0..lines {
        for i in 0..len {
            let lo = i.saturating_sub(offset);
            let hi = (i + window).saturating_sub(offset).min(len);
            let mut m = 0.0f32;
            for j in lo..hi {
                m = m.max(src[line * across + j * along]);
            }
            dst[line * across + i * along] = m;
        }
    }
}

/// Sliding-window maximum along one axis: cell `i` of a line gets the maximum
/// of the line over `[i - offset, i - offset + window)` (0 where nothing is in
/// the grid). Van Herk / Gil–Werman: per line, running maxima forward and
/// backward inside blocks of `window` cells, one max of two per cell, in
/// O(len) instead of O(len · window). The likelihood is finite and ≥ 0, so
/// the lines are padded with 0 (the direct version's starting value) and the
/// maxima are the same values.
fn pool_axis(
    src: &[f32],
    dst: &mut [f32],
    len: usize,
    lines: usize,
    along: usize,
    across: usize,
    window: usize,
    offset: usize,
) {
    let window = window.max(1);
    // Padded line: `offset` zeros before, up to `window` after, rounded to whole blocks.
    let padded = (offset + len + window).div_ceil(window) * window;
    let (mut line_buf, mut forward, mut backward) = (
        vec![0.0f32; padded],
        vec![0.0f32; padded],
        vec![0.0f32; padded],
    );
    for line in 0..lines {
        line_buf.fill(0.0);
        for i in 0..len {
            line_buf[offset + i] = src[line * across + i * along];
        }
        for block in line_buf.chunks(window).enumerate() {
            let (b, values) = block;
            let start = b * window;
            let mut m = 0.0f32;
            for (k, &v) in values.iter().enumerate() {
                m = m.max(v);
                forward[start + k] = m;
            }
            let mut m = 0.0f32;
            for (k, &v) in values.iter().enumerate().rev() {
                m = m.max(v);
                backward[start + k] = m;
            }
        }
        // Cell i's window is padded [i, i + window): the suffix of its block
        // and the prefix of the next one.
        for i in 0..len {
            dst[line * across + i * along] = backward[i].max(forward[i + window - 1]);
        }
    }
}

impl MaxPooled {
    fn build(fine: &[f32], width: usize, height: usize, window: usize, offset: usize) -> Self {
        let window = window.max(1);
        let mut tmp = vec![0.0f32; fine.len()];
        let mut values = vec![0.0f32; fine.len()];
        pool_axis(fine, &mut tmp, width, height, 1, width, window, offset);
        pool_axis(&tmp, &mut values, height, width, width, 1, window, offset);
        Self {
            window_cells: window,
            offset_cells: offset,
            values,
        }
    }

    /// The pooled values, row-major like the grid (for the matcher's
    /// in-bounds fast path).
    pub(crate) fn values(&self) -> &[f32] {
        &self.values
    }

    /// Pooled value of cell (ix, iy); 0 outside the grid.
    #[inline]
    pub fn at(&self, width: usize, height: usize, ix: i64, iy: i64) -> f32 {
        cell_value(&self.values, width, height, ix, iy)
    }
}

#[inline]
fn cell_value(values: &[f32], width: usize, height: usize, ix: i64, iy: i64) -> f32 {
    if ix < 0 || iy < 0 || ix >= width as i64 || iy >= height as i64 {
        return 0.0;
    }
    values[iy as usize * width + ix as usize]
}

impl LikelihoodField {
    /// Builds the field; rejects grids whose size, resolution or origin are unusable.
    pub fn new(grid: &GridView<'_>, params: &FieldParams) -> Result<Self, LocalizationError> {
        let (width, height) = (grid.width as usize, grid.height as usize);
        if width == 0 || height == 0 {
            return Err(LocalizationError::InvalidGrid("grid has no cells".into()));
        }
        if width.checked_mul(height) != Some(grid.occupied.len()) {
            return Err(LocalizationError::InvalidGrid(format!(
                "{} cells given for a {width} x {height} grid",
                grid.occupied.len()
            )));
        }
        if !(grid.resolution_m.is_finite() && grid.resolution_m > 0.0) {
            return Err(LocalizationError::InvalidGrid(
                "resolution must be positive".into(),
            ));
        }
        let o = grid.origin;
        if !(o.x_m.is_finite() && o.y_m.is_finite() && o.yaw_rad.is_finite()) {
            return Err(LocalizationError::InvalidGrid(
                "origin is not finite".into(),
            ));
        }
        if !(params.sigma_m > 0.0 && params.max_distance_m > 0.0) {
            return Err(LocalizationError::InvalidGrid(
                "sigma and max distance must be positive".into(),
            ));
        }
        let res = grid.resolution_m;
        let sq = squared_distance_cells(width, height, grid.occupied);
        let distance_m: Vec<f32> = sq
            .iter()
            .map(|&d2| (d2.sqrt() * res).min(params.max_distance_m) as f32)
            .collect();
        let inv_two_sigma_sq = 1.0 / (2.0 * params.sigma_m * params.sigma_m);
        let likelihood: Vec<f32> = distance_m
            .iter()
            .map(|&d| {
                // Capped cells are "no obstacle near": likelihood 0, not exp(-cap²/2σ²).
                if f64::from(d) >= params.max_distance_m {
                    0.0
                } else {
                    (-f64::from(d) * f64::from(d) * inv_two_sigma_sq).exp() as f32
                }
            })
            .collect();
        let tracking_pool =
            MaxPooled::build(&likelihood, width, height, params.tracking_pool_cells, 0);
        let g = params.global_pool_cells;
        let global_pool = MaxPooled::build(&likelihood, width, height, g, g / 2);
        Ok(Self {
            width,
            height,
            resolution_m: res,
            origin: o,
            max_distance_m: params.max_distance_m,
            sigma_m: params.sigma_m,
            distance_m,
            likelihood,
            tracking_pool,
            global_pool,
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
    }
    pub fn max_distance_m(&self) -> f64 {
        self.max_distance_m
    }
    pub fn sigma_m(&self) -> f64 {
        self.sigma_m
    }

    /// Fine likelihood of cell (ix, iy); 0 outside the grid.
    #[inline]
    pub fn cell_likelihood(&self, ix: i64, iy: i64) -> f32 {
        cell_value(&self.likelihood, self.width, self.height, ix, iy)
    }

    /// The fine likelihood, row-major like the grid (for the matcher's
    /// in-bounds fast path).
    pub(crate) fn likelihood_values(&self) -> &[f32] {
        &self.likelihood
    }

    /// Capped distance (m) of cell (ix, iy) to the nearest obstacle; the cap outside.
    pub fn cell_distance_m(&self, ix: i64, iy: i64) -> f64 {
        if ix < 0 || iy < 0 || ix >= self.width as i64 || iy >= self.height as i64 {
            return self.max_distance_m;
        }
        f64::from(self.distance_m[iy as usize * self.width + ix as usize])
    }

    /// The cell holding a map-frame point; `None` for non-finite points.
    fn cell_of(&self, map_point: Vec2) -> Option<(i64, i64)> {
        if !(map_point.x.is_finite() && map_point.y.is_finite()) {
            return None;
        }
        let g = self.origin.inverse_transform_point(map_point);
        Some((
            (g.x / self.resolution_m).floor() as i64,
            (g.y / self.resolution_m).floor() as i64,
        ))
    }

    /// Likelihood at a map-frame point (nearest cell); 0 for non-finite points.
    pub fn likelihood_at(&self, map_point: Vec2) -> f64 {
        self.cell_of(map_point)
            .map_or(0.0, |(ix, iy)| f64::from(self.cell_likelihood(ix, iy)))
    }

    /// Capped distance (m) from a map-frame point (nearest cell) to the
    /// nearest mapped obstacle; 0 for non-finite points.
    pub fn distance_at_m(&self, map_point: Vec2) -> f64 {
        self.cell_of(map_point)
            .map_or(0.0, |(ix, iy)| self.cell_distance_m(ix, iy))
    }

    /// Expresses a map-frame pose in the grid frame.
    pub fn grid_from_map(&self, map_pose: Pose2) -> Pose2 {
        let p = self.origin.inverse_transform_point(map_pose.position());
        Pose2::new(p.x, p.y, map_pose.yaw_rad - self.origin.yaw_rad)
    }

    /// Expresses a grid-frame pose in the map frame.
    pub fn map_from_grid(&self, grid_pose: Pose2) -> Pose2 {
        let p = self.origin.transform_point(grid_pose.position());
        Pose2::new(
            p.x,
            p.y,
            crate::geom::wrap_angle(grid_pose.yaw_rad + self.origin.yaw_rad),
        )
    }

    /// Yaw of the grid in the map frame (to rotate covariances back).
    pub fn origin_yaw_rad(&self) -> f64 {
        self.origin.yaw_rad
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_caps_and_pools() {
        // One obstacle in the middle of a 21x21 grid at 0.1 m.
        let mut occ = vec![false; 21 * 21];
        occ[10 * 21 + 10] = true;
        let grid = GridView {
            width: 21,
            height: 21,
            resolution_m: 0.1,
            origin: Pose2::default(),
            occupied: &occ,
        };
        let params = FieldParams {
            max_distance_m: 0.5,
            sigma_m: 0.1,
            tracking_pool_cells: 3,
            global_pool_cells: 4,
        };
        let f = LikelihoodField::new(&grid, &params).expect("valid grid");
        assert_eq!(f.cell_likelihood(10, 10), 1.0);
        // Three cells away = 0.3 m: exp(-0.09/0.02), f32 rounding 1e-6.
        assert!((f64::from(f.cell_likelihood(13, 10)) - (-4.5f64).exp()).abs() < 1e-6);
        assert_eq!(f.cell_distance_m(0, 0), 0.5);
        assert_eq!(f.cell_likelihood(0, 0), 0.0);
        // Tracking pool covers [i, i+3): cell 8 sees cell 10, cell 7 does not.
        assert_eq!(f.tracking_pool.at(21, 21, 8, 8), 1.0);
        assert!(f.tracking_pool.at(21, 21, 7, 10) < 1.0);
        // Map-frame lookup of the obstacle's centre.
        assert_eq!(f.likelihood_at(Vec2::new(1.05, 1.05)), 1.0);
        assert_eq!(f.likelihood_at(Vec2::new(f64::NAN, 1.0)), 0.0);
    }

    #[test]
    fn pooling_equals_the_direct_window_maximum() {
        // Exact equality with the window scan, for several windows and
        // offsets (centred, larger than the line), along x and along y.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let (w, h) = (23usize, 17usize);
        let src: Vec<f32> = (0..w * h)
            .map(|_| {
                if rng.random_bool(0.3) {
                    0.0
                } else {
                    rng.random_range(0.0..1.0)
                }
            })
            .collect();
        for (window, offset) in [(1, 0), (4, 0), (8, 4), (3, 1), (5, 2), (30, 15), (7, 0)] {
            for (len, lines, along, across) in [(w, h, 1, w), (h, w, w, 1)] {
                let (mut fast, mut direct) = (vec![9.0f32; w * h], vec![9.0f32; w * h]);
                pool_axis(&src, &mut fast, len, lines, along, across, window, offset);
                pool_axis_direct(&src, &mut direct, len, lines, along, across, window, offset);
                assert_eq!(fast, direct, "window {window} offset {offset}");
            }
        }
    }

    #[test]
    fn rotated_origin_round_trips() {
        let occ = vec![true; 4];
        let grid = GridView {
            width: 2,
            height: 2,
            resolution_m: 0.5,
            origin: Pose2::new(3.0, -1.0, 0.4),
            occupied: &occ,
        };
        let f = LikelihoodField::new(&grid, &FieldParams::default()).expect("valid grid");
        let p = Pose2::new(1.0, 2.0, 0.3);
        let back = f.map_from_grid(f.grid_from_map(p));
        assert!((back.x_m - p.x_m).abs() < 1e-12 && (back.y_m - p.y_m).abs() < 1e-12);
        assert!((back.yaw_rad - p.yaw_rad).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_grids() {
        let occ = vec![false; 5];
        let base = GridView {
            width: 2,
            height: 2,
            resolution_m: 0.05,
            origin: Pose2::default(),
            occupied: &occ,
        };
        assert!(LikelihoodField::new(&base, &FieldParams::default()).is_err());
        let occ4 = vec![false; 4];
        let nan_res = GridView {
            resolution_m: f64::NAN,
            occupied: &occ4,
            ..base
        };
        assert!(LikelihoodField::new(&nan_res, &FieldParams::default()).is_err());
        let empty = GridView {
            width: 0,
            height: 0,
            occupied: &[],
            ..base
        };
        assert!(LikelihoodField::new(&empty, &FieldParams::default()).is_err());
    }
}
