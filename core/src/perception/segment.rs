//! Range-image segmentation after Bogoslavskyi & Stachniss (docs/design.md §4.5): BFS over
//! the non-ground returns, joining 4-neighbours (azimuth wraps) when the angle
//! β = atan2(d2 sin ψ, d1 − d2 cos ψ) exceeds θ, with d1 ≥ d2 the two ranges
//! and ψ the angular step between the beams. A small β means the two points
//! lie along a ray, i.e. on different objects.

use super::range_image::RangeImage;

/// The β angle between two beams `psi_rad` apart with ranges `a` and `b`.
#[inline]
pub fn beta_rad(a: f32, b: f32, sin_psi: f32, cos_psi: f32) -> f32 {
    let (d1, d2) = if a >= b { (a, b) } else { (b, a) };
    (d2 * sin_psi).atan2(d1 - d2 * cos_psi)
}

/// The test `beta_rad(a, b, sin ψ, cos ψ) > θ` without the `atan2f` where its
/// answer is plain. For y = d2 sin ψ ≥ 0 and θ in (0, π/2), atan2(y, x) > θ
/// exactly when the cross product g = y cos θ − x sin θ = |(x, y)| sin(φ − θ)
/// is positive. Where |g| exceeds 1e-5 |(x, y)|₁ the angle is more than ~1e-5 rad
/// from θ, far beyond the f32 `atan2f`'s error (a few 1e-7 rad), so the sign of g
/// gives the same answer; nearer θ (and for any other input) the `atan2f` is
/// taken. The decision is the same as the plain test's, bit for bit.
#[derive(Debug, Clone, Copy)]
pub struct BetaThreshold {
    theta_rad: f32,
    sin_theta: f64,
    cos_theta: f64,
    has_fast_path: bool,
}

/// Relative margin of the cross-product test (see [`BetaThreshold`]).
const BETA_MARGIN: f64 = 1e-5;

impl BetaThreshold {
    pub fn new(theta_rad: f32) -> Self {
        let t = f64::from(theta_rad);
        let (sin_theta, cos_theta) = t.sin_cos();
        Self {
            theta_rad,
            sin_theta,
            cos_theta,
            has_fast_path: t > 0.0 && t < std::f64::consts::FRAC_PI_2,
        }
    }

    /// `beta_rad(a, b, sin_psi, cos_psi) > θ`.
    #[inline]
    pub fn is_exceeded(&self, a: f32, b: f32, sin_psi: f32, cos_psi: f32) -> bool {
        // The same f32 operands as `beta_rad`.
        let (d1, d2) = if a >= b { (a, b) } else { (b, a) };
        let (y, x) = (d2 * sin_psi, d1 - d2 * cos_psi);
        if self.has_fast_path && y >= 0.0 && x.is_finite() && y.is_finite() {
            let (x, y) = (f64::from(x), f64::from(y));
            let g = y * self.cos_theta - x * self.sin_theta;
            if g.abs() > BETA_MARGIN * (x.abs() + y) {
                return g > 0.0;
            }
        }
        y.atan2(x) > self.theta_rad
    }
}

/// Reusable buffers of the segmentation.
#[derive(Debug, Default, Clone)]
pub struct Segmenter {
    /// (sin ψ, cos ψ) between row r and r + 1.
    row_step: Vec<(f32, f32)>,
    /// (sin ψ, cos ψ) between column c and c + 1 (the last wraps to column 0).
    col_step: Vec<(f32, f32)>,
    /// Bits of the azimuths `col_step` was computed from.
    col_step_key: Vec<u64>,
    queue: Vec<(usize, usize)>,
}

impl Segmenter {
    /// Labels connected non-ground returns: `labels[i]` is 0 for ground or no
    /// return, else a segment id counted from 1 in row-major order of each
    /// segment's first pixel (deterministic). Returns the number of segments.
    pub fn label(
        &mut self,
        image: &RangeImage,
        ranges_m: &[f32],
        ground: &[bool],
        theta_rad: f32,
        labels: &mut Vec<u32>,
    ) -> u32 {
        let (rows, cols) = (image.rows, image.cols);
        self.row_step.clear();
        self.row_step
            .extend(image.row_elevation_rad.windows(2).map(|w| {
                let (s, c) = (w[0] - w[1]).abs().sin_cos();
                (s as f32, c as f32)
            }));
        // The column steps depend on the azimuths only, which are the same
        // every rotation: recomputed when their bits change.
        let az = &image.col_azimuth_rad;
        let same = self.col_step_key.len() == az.len()
            && self
                .col_step_key
                .iter()
                .zip(az)
                .all(|(&b, a)| b == a.to_bits());
        if !same {
            self.col_step_key.clear();
            self.col_step_key.extend(az.iter().map(|a| a.to_bits()));
            self.col_step.clear();
            self.col_step.extend((0..cols).map(|c| {
                let d = crate::geom::wrap_angle(az[(c + 1) % cols] - az[c]);
                let (s, co) = d.abs().sin_cos();
                (s as f32, co as f32)
            }));
        }
        labels.clear();
        labels.resize(rows * cols, 0);
        let threshold = BetaThreshold::new(theta_rad);
        let candidate = |i: usize| ranges_m[i] > 0.0 && !ground[i];
        let mut next = 0u32;
        for start in 0..rows * cols {
            if labels[start] != 0 || !candidate(start) {
                continue;
            }
            next += 1;
            labels[start] = next;
            self.queue.clear();
            self.queue.push((start / cols, start % cols));
            // (row, column) on the queue: no division per visited pixel.
            while let Some((pr, pc)) = self.queue.pop() {
                let p = pr * cols + pc;
                let dp = ranges_m[p];
                let left = if pc == 0 { cols - 1 } else { pc - 1 };
                let right = if pc + 1 == cols { 0 } else { pc + 1 };
                let neighbours = [
                    (pr > 0).then(|| (pr - 1, pc, self.row_step[pr - 1])),
                    (pr + 1 < rows).then(|| (pr + 1, pc, self.row_step[pr])),
                    Some((pr, left, self.col_step[left])),
                    Some((pr, right, self.col_step[pc])),
                ];
                for (nr, nc, (s, c)) in neighbours.into_iter().flatten() {
                    let n = nr * cols + nc;
                    if labels[n] != 0 || !candidate(n) {
                        continue;
                    }
                    if threshold.is_exceeded(dp, ranges_m[n], s, c) {
                        labels[n] = next;
                        self.queue.push((nr, nc));
                    }
                }
            }
        }
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beta_matches_the_triangle_geometry() {
        // Independent reference: place the two points in the plane and measure the
        // angle at the far point between the far ray and the segment to the near
        // point. Tolerance 1e-5 rad (f32).
        let psi = 2f32.to_radians();
        for (a, b) in [(2.0_f32, 2.0_f32), (5.0, 2.0), (2.0, 2.1), (10.0, 9.0)] {
            let (d1, d2) = if a >= b { (a, b) } else { (b, a) };
            let far = [d1, 0.0];
            let near = [d2 * psi.cos(), d2 * psi.sin()];
            let to_origin = [-far[0], -far[1]];
            let to_near = [near[0] - far[0], near[1] - far[1]];
            let cross = to_origin[0] * to_near[1] - to_origin[1] * to_near[0];
            let dot = to_origin[0] * to_near[0] + to_origin[1] * to_near[1];
            let reference = cross.abs().atan2(dot);
            let got = beta_rad(a, b, psi.sin(), psi.cos());
            assert!(
                (got - reference).abs() < 1e-5,
                "{a},{b}: {got} vs {reference}"
            );
        }
        // Same range, small step: β ≈ 90° − ψ/2.
        let got = beta_rad(3.0, 3.0, psi.sin(), psi.cos());
        assert!((got - (90f32.to_radians() - psi / 2.0)).abs() < 1e-5);
    }

    #[test]
    fn the_threshold_decides_as_the_atan2_does() {
        // Reference: the plain test `beta_rad(..) > θ`, exact equality, on random
        // ranges and on pairs built to put β within 1e-6 rad of θ.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let steps: Vec<(f32, f32)> = [0.2f64, 2.0, 30.0, 179.0, 200.0, -3.0]
            .iter()
            .map(|d: &f64| {
                let (s, c) = d.to_radians().abs().sin_cos();
                (s as f32, c as f32)
            })
            .collect();
        let mut fast = 0usize;
        for theta_deg in [10.0f32, 5.0, 45.0, 0.0, 90.0, -1.0] {
            let theta = theta_deg.to_radians();
            let t = BetaThreshold::new(theta);
            for k in 0..200_000 {
                let (s, c) = steps[k % steps.len()];
                let a: f32 = rng.random_range(0.05..150.0);
                let b: f32 = if k % 2 == 0 {
                    rng.random_range(0.05..150.0)
                } else {
                    // d1 − d2 cos ψ = d2 sin ψ / tan θ puts β at θ; jitter it.
                    let d2 = a.min(rng.random_range(0.05..150.0));
                    let x = d2 * s / theta.tan() * (1.0 + rng.random_range(-1e-6..1e-6));
                    x + d2 * c
                };
                let plain = beta_rad(a, b, s, c) > theta;
                assert_eq!(t.is_exceeded(a, b, s, c), plain, "{a} {b} {s} {c} {theta}");
                fast += usize::from(plain);
            }
        }
        assert!(fast > 0);
    }

    #[test]
    fn splits_on_depth_jumps_and_wraps_azimuth() {
        let mut img = RangeImage::empty_rs16(1.0);
        let cols = img.cols;
        // Object A spans columns 1798..=1801 (wrapping), object B at 5 m right
        // beside A at 2 m (columns 2..=5): β ≈ 0.1°, so they stay apart.
        for r in 4..8 {
            for c in [1798, 1799, 0, 1] {
                img.ranges_m[r * cols + c] = 2.0;
            }
            for c in 2..=5 {
                img.ranges_m[r * cols + c] = 5.0;
            }
        }
        let ground = vec![false; img.ranges_m.len()];
        let mut labels = Vec::new();
        let n = Segmenter::default().label(
            &img,
            &img.ranges_m.clone(),
            &ground,
            10f32.to_radians(),
            &mut labels,
        );
        assert_eq!(n, 2);
        assert_eq!(labels[4 * cols + 1798], labels[7 * cols + 1]);
        assert_ne!(labels[4 * cols + 1], labels[4 * cols + 2]);
    }
}
