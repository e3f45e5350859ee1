//! Correlative scan matching (docs/design.md §4.7, map-based layer; Olson 2009, "Real-time
//! correlative scan matching"): an exhaustive search of a window of
//! (x, y, yaw) around the predicted pose, scored by the mean likelihood of the
//! transformed points. Coarse-to-fine: for each yaw, blocks of `k × k`
//! translations are scored on the max-pooled field (an upper bound of every
//! fine score in the block), visited best first, and refined at full
//! resolution until no block can beat the best fine score — the same optimum
//! as the brute-force search. The pose and its covariance are then the
//! score-weighted mean and second moment of the surface around the peak.

use super::likelihood::LikelihoodField;
use crate::geom::{Pose2, Vec2, wrap_angle};
use nalgebra::{Matrix2, Matrix3, Vector3};

/// Search window and surface parameters of the matcher.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields)]
pub struct MatcherParams {
    /// Half-width of the translation window, metres. Example: 0.3
    pub window_xy_m: f64,
    /// Half-width of the yaw window, radians. Example: 0.1
    pub window_yaw_rad: f64,
    /// Yaw step of the search, radians. Example: 0.01
    pub yaw_step_rad: f64,
    /// Fewer valid points than this: no match. Example: 20
    pub min_points: usize,
    /// More points than this are subsampled evenly (cost bound). Example: 400
    pub max_points: usize,
    /// Sharpness of the surface weights `exp(gain · n · (s − s_best))`. Example: 0.3
    pub surface_gain: f64,
    /// Half-size, in cells, of the neighbourhood used for the covariance. Example: 3
    pub surface_half_cells: usize,
    /// Half-size, in yaw steps, of that neighbourhood. Example: 2
    pub surface_half_yaw_steps: usize,
}

impl Default for MatcherParams {
    fn default() -> Self {
        Self {
            window_xy_m: 0.3,
            window_yaw_rad: 0.1,
            yaw_step_rad: 0.01,
            min_points: 20,
            max_points: 400,
            surface_gain: 0.3,
            surface_half_cells: 3,
            surface_half_yaw_steps: 2,
        }
    }
}

/// The best pose of a match, in the map frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchResult {
    pub pose: Pose2,
    /// Covariance of (x_m, y_m, yaw_rad) in the map frame.
    pub covariance: Matrix3<f64>,
    /// Mean likelihood of the points at the best discrete pose, in [0, 1].
    pub score: f64,
    /// Points actually used (finite, after subsampling).
    pub n_points: usize,
}

/// Points farther than this are corrupt (the RS16 reaches 150 m); also keeps
/// cell indices far from integer overflow.
pub const MAX_POINT_RANGE_M: f64 = 200.0;

/// Poses farther than this from the map origin are not searched (overflow guard).
const MAX_POSE_ABS_M: f64 = 1.0e6;

/// Whether a scan point is usable: finite and within [`MAX_POINT_RANGE_M`].
pub fn is_usable_point(p: &Vec2) -> bool {
    p.x.is_finite()
        && p.y.is_finite()
        && p.x.abs() <= MAX_POINT_RANGE_M
        && p.y.abs() <= MAX_POINT_RANGE_M
}

/// Usable points of the scan, evenly subsampled down to `max_points`.
pub fn usable_points(scan: &[Vec2], max_points: usize) -> Vec<Vec2> {
    let finite: Vec<Vec2> = scan.iter().copied().filter(is_usable_point).collect();
    if finite.len() <= max_points || max_points == 0 {
        return finite;
    }
    // i · stride ≤ (max − 1) · len / max < len − 1: the index stays in bounds.
    let stride = finite.len() as f64 / max_points as f64;
    (0..max_points)
        .map(|i| finite[(i as f64 * stride) as usize])
        .collect()
}

/// Points of one yaw candidate as base cell indices (pose translation included).
struct YawCandidate {
    yaw_rad: f64,
    cells: CandidateCells,
}

/// A candidate's cells, with their bounding box and row-major indices so that
/// a shift that keeps every cell inside the grid is scored without the
/// per-cell bounds test (same values, same summation order).
struct CandidateCells {
    cells: Vec<(i64, i64)>,
    /// `y · width + x` of every cell, valid where the cell is in the grid.
    flat: Vec<i64>,
    min: (i64, i64),
    max: (i64, i64),
}

impl CandidateCells {
    fn new(cells: Vec<(i64, i64)>, width: usize) -> Self {
        let w = width as i64;
        let flat = cells.iter().map(|&(x, y)| y * w + x).collect();
        let min = cells
            .iter()
            .fold((i64::MAX, i64::MAX), |m, &(x, y)| (m.0.min(x), m.1.min(y)));
        let max = cells
            .iter()
            .fold((i64::MIN, i64::MIN), |m, &(x, y)| (m.0.max(x), m.1.max(y)));
        Self {
            cells,
            flat,
            min,
            max,
        }
    }

    /// Whether every cell shifted by (dx, dy) lies in a `width × height` grid.
    fn is_inside(&self, width: usize, height: usize, dx: i64, dy: i64) -> bool {
        !self.cells.is_empty()
            && self.min.0 + dx >= 0
            && self.min.1 + dy >= 0
            && self.max.0 + dx < width as i64
            && self.max.1 + dy < height as i64
    }

    /// Mean of `values` (0 outside the grid) over the cells shifted by (dx, dy).
    fn mean(&self, values: &[f32], width: usize, height: usize, dx: i64, dy: i64) -> f64 {
        let sum: f64 = if self.is_inside(width, height, dx, dy) {
            let offset = dy * width as i64 + dx;
            // Every shifted index is in the grid (checked above), so in 0..len.
            self.flat
                .iter()
                .map(|&i| f64::from(values[(i + offset) as usize]))
                .sum()
        } else {
            self.cells
                .iter()
                .map(|&(x, y)| {
                    let (ix, iy) = (x + dx, y + dy);
                    if ix < 0 || iy < 0 || ix >= width as i64 || iy >= height as i64 {
                        0.0
                    } else {
                        f64::from(values[iy as usize * width + ix as usize])
                    }
                })
                .sum()
        };
        sum / self.cells.len() as f64
    }
}

impl CandidateCells {
    /// [`CandidateCells::mean`] for the shifts (dx, dys[j]) into `out[j]`.
    /// Four in-bounds shifts are summed in one pass over the cells, each in
    /// its own accumulator and in the cells' order: the same sums as one at a
    /// time, but four independent chains of additions instead of one.
    fn means(
        &self,
        values: &[f32],
        width: usize,
        height: usize,
        dx: i64,
        dys: &[i64],
        out: &mut [f64],
    ) {
        let mut j = 0;
        while j + 4 <= dys.len() {
            let d = [dys[j], dys[j + 1], dys[j + 2], dys[j + 3]];
            if d.iter().all(|&dy| self.is_inside(width, height, dx, dy)) {
                let w = width as i64;
                let off = d.map(|dy| dy * w + dx);
                let mut sum = [0.0f64; 4];
                for &i in &self.flat {
                    // Every shifted index is in the grid (checked above).
                    for (acc, o) in sum.iter_mut().zip(off) {
                        *acc += f64::from(values[(i + o) as usize]);
                    }
                }
                for (k, acc) in sum.iter().enumerate() {
                    out[j + k] = acc / self.cells.len() as f64;
                }
            } else {
                for k in 0..4 {
                    out[j + k] = self.mean(values, width, height, dx, d[k]);
                }
            }
            j += 4;
        }
        for k in j..dys.len() {
            out[k] = self.mean(values, width, height, dx, dys[k]);
        }
    }
}

fn rotated_cells(points: &[Vec2], grid_pose: Pose2, res: f64) -> Vec<(i64, i64)> {
    let (s, c) = grid_pose.yaw_rad.sin_cos();
    points
        .iter()
        .map(|p| {
            let gx = grid_pose.x_m + c * p.x - s * p.y;
            let gy = grid_pose.y_m + s * p.x + c * p.y;
            ((gx / res).floor() as i64, (gy / res).floor() as i64)
        })
        .collect()
}

fn fine_score(field: &LikelihoodField, cells: &CandidateCells, dx: i64, dy: i64) -> f64 {
    let values = field.likelihood_values();
    cells.mean(values, field.width(), field.height(), dx, dy)
}

#[cfg(test)]
fn coarse_score(field: &LikelihoodField, cells: &CandidateCells, dx: i64, dy: i64) -> f64 {
    let values = field.tracking_pool.values();
    cells.mean(values, field.width(), field.height(), dx, dy)
}

/// Matches `scan` (robot frame) against `field` around `predicted` (map frame).
/// Returns `None` when fewer than `min_points` finite points remain.
pub fn match_scan(
    field: &LikelihoodField,
    scan: &[Vec2],
    predicted: Pose2,
    params: &MatcherParams,
) -> Option<MatchResult> {
    let points = usable_points(scan, params.max_points);
    match_points(field, &points, predicted, params)
}

/// As [`match_scan`] on points already filtered by [`usable_points`].
pub fn match_points(
    field: &LikelihoodField,
    points: &[Vec2],
    predicted: Pose2,
    params: &MatcherParams,
) -> Option<MatchResult> {
    if points.len() < params.min_points.max(1) {
        return None;
    }
    let in_bounds = |v: f64| v.is_finite() && v.abs() <= MAX_POSE_ABS_M;
    if !(in_bounds(predicted.x_m) && in_bounds(predicted.y_m) && predicted.yaw_rad.is_finite()) {
        return None;
    }
    let res = field.resolution_m();
    let grid_pred = field.grid_from_map(predicted);
    let n_xy = (params.window_xy_m / res).round().max(0.0) as i64;
    let yaw_step = params.yaw_step_rad.max(1e-4);
    let n_yaw = (params.window_yaw_rad / yaw_step).round().max(0.0) as i64;
    let candidates: Vec<YawCandidate> = (-n_yaw..=n_yaw)
        .map(|j| {
            let yaw_rad = grid_pred.yaw_rad + j as f64 * yaw_step;
            let pose = Pose2::new(grid_pred.x_m, grid_pred.y_m, yaw_rad);
            YawCandidate {
                yaw_rad,
                cells: CandidateCells::new(rotated_cells(points, pose, res), field.width()),
            }
        })
        .collect();

    // Coarse pass: one upper bound per (yaw, block of k×k translations).
    let k = field.tracking_pool.window_cells.max(1) as i64;
    let mut blocks: Vec<(f64, usize, i64, i64)> = Vec::new();
    let (width, height) = (field.width(), field.height());
    let block_ys: Vec<i64> = (-n_xy..=n_xy).step_by(k as usize).collect();
    let mut scores = vec![0.0; block_ys.len().max(k as usize)];
    for (yi, cand) in candidates.iter().enumerate() {
        let mut bx = -n_xy;
        while bx <= n_xy {
            let pool = field.tracking_pool.values();
            cand.cells
                .means(pool, width, height, bx, &block_ys, &mut scores);
            for (&by, &s) in block_ys.iter().zip(&scores) {
                blocks.push((s, yi, bx, by));
            }
            bx += k;
        }
    }
    // Deterministic order: score, then indices break ties.
    blocks.sort_by(|a, b| {
        b.0.total_cmp(&a.0)
            .then(a.1.cmp(&b.1))
            .then(a.2.cmp(&b.2))
            .then(a.3.cmp(&b.3))
    });

    // Fine scores computed while refining, kept for the surface pass (which
    // would compute the same values again): index (yi, dx + n_xy, dy + n_xy).
    let side = (2 * n_xy + 1) as usize;
    let mut refined: Vec<Option<f64>> = vec![None; candidates.len() * side * side];
    let refined_index = |yi: usize, dx: i64, dy: i64| {
        (yi * side + (dx + n_xy) as usize) * side + (dy + n_xy) as usize
    };
    let mut best = (f64::NEG_INFINITY, 0usize, 0i64, 0i64);
    for &(upper, yi, bx, by) in &blocks {
        if upper <= best.0 {
            break; // no remaining block can beat the best fine pose
        }
        let cells = &candidates[yi].cells;
        let dys: Vec<i64> = (by..(by + k).min(n_xy + 1)).collect();
        for dx in bx..(bx + k).min(n_xy + 1) {
            let fine = field.likelihood_values();
            cells.means(fine, width, height, dx, &dys, &mut scores);
            for (&dy, &s) in dys.iter().zip(&scores) {
                refined[refined_index(yi, dx, dy)] = Some(s);
                if s > best.0 {
                    best = (s, yi, dx, dy);
                }
            }
        }
    }
    if !best.0.is_finite() {
        return None;
    }
    let (best_score, best_yi, best_dx, best_dy) = best;

    // Surface around the peak: weighted mean and covariance (grid frame).
    let hc = params.surface_half_cells as i64;
    let hy = params.surface_half_yaw_steps as i64;
    let gain = params.surface_gain * points.len() as f64;
    let (mut w_sum, mut mean) = (0.0, Vector3::zeros());
    let mut samples: Vec<(f64, Vector3<f64>)> = Vec::new();
    for j in -hy..=hy {
        let yi = best_yi as i64 + j;
        let cells_owned;
        let is_candidate = yi >= 0 && (yi as usize) < candidates.len();
        let (cells, yaw_rad) = if is_candidate {
            (
                &candidates[yi as usize].cells,
                candidates[yi as usize].yaw_rad,
            )
        } else {
            let yaw_rad = grid_pred.yaw_rad + (yi - n_yaw) as f64 * yaw_step;
            cells_owned = CandidateCells::new(
                rotated_cells(
                    points,
                    Pose2::new(grid_pred.x_m, grid_pred.y_m, yaw_rad),
                    res,
                ),
                field.width(),
            );
            (&cells_owned, yaw_rad)
        };
        for dx in (best_dx - hc)..=(best_dx + hc) {
            for dy in (best_dy - hc)..=(best_dy + hc) {
                let cached = (is_candidate && dx.abs() <= n_xy && dy.abs() <= n_xy)
                    .then(|| refined[refined_index(yi as usize, dx, dy)])
                    .flatten();
                let s = cached.unwrap_or_else(|| fine_score(field, cells, dx, dy));
                let w = (gain * (s - best_score)).exp();
                let x = Vector3::new(
                    dx as f64 * res,
                    dy as f64 * res,
                    yaw_rad - grid_pred.yaw_rad,
                );
                w_sum += w;
                mean += w * x;
                samples.push((w, x));
            }
        }
    }
    // w_sum ≥ 1: the peak itself is in the neighbourhood with weight exp(0).
    mean /= w_sum;
    let mut cov = Matrix3::zeros();
    for (w, x) in &samples {
        let d = x - mean;
        cov += *w * d * d.transpose();
    }
    cov /= w_sum;
    // Discretisation floor: a uniform error over one cell / one yaw step.
    cov[(0, 0)] += res * res / 12.0;
    cov[(1, 1)] += res * res / 12.0;
    cov[(2, 2)] += yaw_step * yaw_step / 12.0;

    let grid_pose = Pose2::new(
        grid_pred.x_m + mean.x,
        grid_pred.y_m + mean.y,
        wrap_angle(grid_pred.yaw_rad + mean.z),
    );
    let pose = field.map_from_grid(grid_pose);
    let (s, c) = field.origin_yaw_rad().sin_cos();
    let r = Matrix2::new(c, -s, s, c);
    let xy = r * cov.fixed_view::<2, 2>(0, 0) * r.transpose();
    let xyaw = r * cov.fixed_view::<2, 1>(0, 2);
    let mut covariance = cov;
    covariance.fixed_view_mut::<2, 2>(0, 0).copy_from(&xy);
    covariance.fixed_view_mut::<2, 1>(0, 2).copy_from(&xyaw);
    covariance
        .fixed_view_mut::<1, 2>(2, 0)
        .copy_from(&xyaw.transpose());
    Some(MatchResult {
        pose,
        covariance,
        score: best_score,
        n_points: points.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::localization::{FieldParams, GridView};
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_in_bounds_fast_path_scores_as_the_checked_lookup() {
        // Reference: the mean of `cell_likelihood` (bounds-checked) per point.
        // Exact equality, for shifts inside, across and outside the grid edge.
        let (w, h) = (40u32, 30u32);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let occupied: Vec<bool> = (0..w * h).map(|_| rng.random_bool(0.05)).collect();
        let grid = GridView {
            width: w,
            height: h,
            resolution_m: 0.05,
            origin: Pose2::default(),
            occupied: &occupied,
        };
        let field = LikelihoodField::new(&grid, &FieldParams::default()).expect("valid grid");
        for _ in 0..200 {
            let cells: Vec<(i64, i64)> = (0..rng.random_range(1..50))
                .map(|_| (rng.random_range(-5..45), rng.random_range(-5..35)))
                .collect();
            let fast = CandidateCells::new(cells.clone(), field.width());
            for _ in 0..20 {
                let (dx, dy) = (rng.random_range(-10..10), rng.random_range(-10..10));
                let reference: f64 = cells
                    .iter()
                    .map(|&(x, y)| f64::from(field.cell_likelihood(x + dx, y + dy)))
                    .sum::<f64>()
                    / cells.len() as f64;
                let got = fine_score(&field, &fast, dx, dy);
                assert_eq!(got.to_bits(), reference.to_bits(), "{cells:?} {dx} {dy}");
                let pooled: f64 = cells
                    .iter()
                    .map(|&(x, y)| f64::from(field.tracking_pool.at(40, 30, x + dx, y + dy)))
                    .sum::<f64>()
                    / cells.len() as f64;
                let got = coarse_score(&field, &fast, dx, dy);
                assert_eq!(got.to_bits(), pooled.to_bits());
                // Several shifts at once: each equal to the one-at-a-time mean.
                let dys: Vec<i64> = (dy..dy + rng.random_range(0..10)).collect();
                let mut many = vec![0.0; dys.len()];
                let values = field.likelihood_values();
                fast.means(values, 40, 30, dx, &dys, &mut many);
                for (&dy, m) in dys.iter().zip(&many) {
                    let one = fine_score(&field, &fast, dx, dy);
                    assert_eq!(m.to_bits(), one.to_bits(), "{dx} {dy}");
                }
            }
        }
    }
}
