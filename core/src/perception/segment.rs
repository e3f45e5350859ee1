//! Range-image segmentation after Bogoslavskyi & Stachniss (SPEC §4.5): BFS over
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

/// Reusable buffers of the segmentation.
#[derive(Debug, Default, Clone)]
pub struct Segmenter {
    /// (sin ψ, cos ψ) between row r and r + 1.
    row_step: Vec<(f32, f32)>,
    /// (sin ψ, cos ψ) between column c and c + 1 (the last wraps to column 0).
    col_step: Vec<(f32, f32)>,
    queue: Vec<usize>,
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
        self.col_step.clear();
        self.col_step.extend((0..cols).map(|c| {
            let d = crate::geom::wrap_angle(
                image.col_azimuth_rad[(c + 1) % cols] - image.col_azimuth_rad[c],
            );
            let (s, co) = d.abs().sin_cos();
            (s as f32, co as f32)
        }));
        labels.clear();
        labels.resize(rows * cols, 0);
        let candidate = |i: usize| ranges_m[i] > 0.0 && !ground[i];
        let mut next = 0u32;
        for start in 0..rows * cols {
            if labels[start] != 0 || !candidate(start) {
                continue;
            }
            next += 1;
            labels[start] = next;
            self.queue.clear();
            self.queue.push(start);
            while let Some(p) = self.queue.pop() {
                let (pr, pc) = (p / cols, p % cols);
                let dp = ranges_m[p];
                let left = (pc + cols - 1) % cols;
                let neighbours = [
                    (pr > 0).then(|| (p - cols, self.row_step[pr - 1])),
                    (pr + 1 < rows).then(|| (p + cols, self.row_step[pr])),
                    Some((pr * cols + left, self.col_step[left])),
                    Some((pr * cols + (pc + 1) % cols, self.col_step[pc])),
                ];
                for (n, (s, c)) in neighbours.into_iter().flatten() {
                    if labels[n] != 0 || !candidate(n) {
                        continue;
                    }
                    if beta_rad(dp, ranges_m[n], s, c) > theta_rad {
                        labels[n] = next;
                        self.queue.push(n);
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
