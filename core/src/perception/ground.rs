//! Ground removal after Bogoslavskyi & Stachniss (docs/design.md §4.5), in a
//! gravity-aligned frame: every pixel is turned into a point in the sensor frame,
//! rotated by its column's pitch and roll into a level frame with z up from the
//! floor under the sensor; the angle image α (slope between vertically adjacent
//! pixels) is smoothed down each column with a Savitzky–Golay filter (window 5)
//! and ground is grown by BFS from the lowest return of every column whose α is
//! below a start angle, while neighbouring α differ by less than a threshold.

use super::range_image::RangeImage;

/// Savitzky–Golay window-5, quadratic, smoothing weights (÷ 35).
pub(crate) const SG5: [f32; 5] = [-3.0, 12.0, 17.0, 12.0, -3.0];

/// Per-column sensor→level rotation (row-major 3×3): R_y(pitch) · R_x(roll),
/// so a positive (nose-down) pitch sends the forward axis below the horizon.
pub fn level_from_sensor(pitch_rad: f64, roll_rad: f64) -> [[f64; 3]; 3] {
    let (sp, cp) = pitch_rad.sin_cos();
    let (sr, cr) = roll_rad.sin_cos();
    [
        [cp, sp * sr, sp * cr],
        [0.0, cr, -sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// `sin_cos` of every column azimuth, kept between scans: the azimuths are
/// the same every rotation, so they are recomputed only when their bits change.
#[derive(Debug, Clone, Default)]
pub struct AzimuthTrig {
    azimuth_bits: Vec<u64>,
    sin_cos: Vec<(f64, f64)>,
}

impl AzimuthTrig {
    /// `(sin, cos)` of each of `azimuths_rad`, as `f64::sin_cos` gives them.
    pub fn of(&mut self, azimuths_rad: &[f64]) -> &[(f64, f64)] {
        let same = self.azimuth_bits.len() == azimuths_rad.len()
            && self
                .azimuth_bits
                .iter()
                .zip(azimuths_rad)
                .all(|(&b, a)| b == a.to_bits());
        if !same {
            self.azimuth_bits.clear();
            self.azimuth_bits
                .extend(azimuths_rad.iter().map(|a| a.to_bits()));
            self.sin_cos.clear();
            self.sin_cos
                .extend(azimuths_rad.iter().map(|a| a.sin_cos()));
        }
        &self.sin_cos
    }
}

/// Writes one level-frame point per pixel (z up from the floor under the
/// sensor); pixels without a return get `[0, 0, 0]` and are never read as points.
pub fn level_points(image: &RangeImage, ranges_m: &[f32], points: &mut Vec<[f32; 3]>) {
    level_points_with(image, ranges_m, points, &mut AzimuthTrig::default());
}

/// As [`level_points`], with the azimuths' trigonometry kept in `trig`.
pub fn level_points_with(
    image: &RangeImage,
    ranges_m: &[f32],
    points: &mut Vec<[f32; 3]>,
    trig: &mut AzimuthTrig,
) {
    let (rows, cols) = (image.rows, image.cols);
    let azimuth_trig = trig.of(&image.col_azimuth_rad);
    points.clear();
    points.resize(rows * cols, [0.0; 3]);
    let row_trig: Vec<(f64, f64)> = image
        .row_elevation_rad
        .iter()
        .map(|e| e.sin_cos())
        .collect();
    for (c, &(sa, ca)) in azimuth_trig.iter().enumerate().take(cols) {
        let m = level_from_sensor(image.col_pitch_rad[c], image.col_roll_rad[c]);
        for (r, &(se, ce)) in row_trig.iter().enumerate() {
            let i = r * cols + c;
            let d = f64::from(ranges_m[i]);
            if d <= 0.0 {
                continue;
            }
            let v = [d * ce * ca, d * ce * sa, d * se];
            let p = |k: usize| m[k][0] * v[0] + m[k][1] * v[1] + m[k][2] * v[2];
            points[i] = [
                p(0) as f32,
                p(1) as f32,
                (p(2) + image.sensor_height_m) as f32,
            ];
        }
    }
}

/// α of pixel (r, c): the slope between it and the pixel below, atan2(|Δz|, |Δρ|)
/// with ρ the horizontal distance; NaN when either has no return. The bottom row
/// takes the α of the pair above it.
pub fn angle_image(
    points: &[[f32; 3]],
    ranges_m: &[f32],
    rows: usize,
    cols: usize,
    alpha: &mut Vec<f32>,
) {
    alpha.clear();
    alpha.resize(rows * cols, f32::NAN);
    if rows < 2 {
        return;
    }
    // ρ of each return once (it is read by the pairs above and below).
    let rho = |r: usize, out: &mut Vec<f32>| {
        out.clear();
        out.extend((0..cols).map(|c| {
            let i = r * cols + c;
            if ranges_m[i] > 0.0 {
                points[i][0].hypot(points[i][1])
            } else {
                0.0
            }
        }));
    };
    let (mut rho_here, mut rho_below) = (Vec::with_capacity(cols), Vec::with_capacity(cols));
    rho(0, &mut rho_here);
    for r in 0..rows - 1 {
        rho(r + 1, &mut rho_below);
        for c in 0..cols {
            let (i, j) = (r * cols + c, (r + 1) * cols + c);
            if ranges_m[i] <= 0.0 || ranges_m[j] <= 0.0 {
                continue;
            }
            let dz = (points[i][2] - points[j][2]).abs();
            let drho = (rho_here[c] - rho_below[c]).abs();
            alpha[i] = dz.atan2(drho);
        }
        std::mem::swap(&mut rho_here, &mut rho_below);
    }
    let (last, above) = ((rows - 1) * cols, (rows - 2) * cols);
    alpha.copy_within(above..above + cols, last);
}

/// Savitzky–Golay smoothing (window 5, quadratic) down each column. Near the
/// ends of a column or next to a missing α the raw value is kept, so the filter
/// never bridges a hole. Our addition: the result is clamped to the window's
/// range, because the filter's negative side lobes ring at a floor→wall step
/// (e.g. 0°,0°,0°,3°,90° smooths to −7°) and would cut the floor pixel next to
/// every obstacle out of the ground; on smooth data the clamp is inactive.
pub fn smooth_columns(alpha: &[f32], rows: usize, cols: usize, out: &mut Vec<f32>) {
    out.clear();
    out.extend_from_slice(alpha);
    if rows < 5 {
        return;
    }
    for r in 2..rows - 2 {
        // The five rows of the window as slices: the same sums, term by term
        // in the same order, without the index arithmetic per tap.
        let window: [&[f32]; 5] =
            std::array::from_fn(|k| &alpha[(r + k - 2) * cols..(r + k - 1) * cols]);
        let out_row = &mut out[r * cols..(r + 1) * cols];
        for (c, o) in out_row.iter_mut().enumerate() {
            let mut acc = 0.0;
            let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
            let mut complete = true;
            for (w, row) in SG5.iter().zip(&window) {
                let v = row[c];
                complete &= v.is_finite();
                acc += w * v;
                lo = lo.min(v);
                hi = hi.max(v);
            }
            if complete {
                *o = (acc / 35.0).clamp(lo, hi);
            }
        }
    }
}

/// Grows the ground label by BFS (4-neighbourhood, azimuth wraps). Each column
/// seeds at its lowest return (the brief's "lowest pixel"; a column whose lowest
/// laser is blocked seeds at the next return up) when its α is below
/// `start_max_alpha_rad`; a neighbour joins while |Δα| < `max_delta_alpha_rad`.
pub fn label_ground(
    smoothed_alpha: &[f32],
    ranges_m: &[f32],
    rows: usize,
    cols: usize,
    start_max_alpha_rad: f32,
    max_delta_alpha_rad: f32,
    ground: &mut Vec<bool>,
    queue: &mut Vec<(usize, usize)>,
) {
    ground.clear();
    ground.resize(rows * cols, false);
    queue.clear();
    for c in 0..cols {
        let Some(r) = (0..rows).rev().find(|&r| ranges_m[r * cols + c] > 0.0) else {
            continue;
        };
        let i = r * cols + c;
        // A NaN α (no pair above) never seeds.
        let seeds = smoothed_alpha[i] < start_max_alpha_rad;
        if ground[i] || !seeds {
            continue;
        }
        ground[i] = true;
        queue.push((r, c));
        // Depth-first order labels the same set as breadth-first: the set is the
        // connected component under the |Δα| relation, whatever the visiting order.
        // (row, column) on the queue: no division per visited pixel.
        while let Some((pr, pc)) = queue.pop() {
            let ap = smoothed_alpha[pr * cols + pc];
            let neighbours = [
                (pr > 0).then(|| (pr - 1, pc)),
                (pr + 1 < rows).then(|| (pr + 1, pc)),
                Some((pr, if pc == 0 { cols - 1 } else { pc - 1 })),
                Some((pr, if pc + 1 == cols { 0 } else { pc + 1 })),
            ];
            for (nr, nc) in neighbours.into_iter().flatten() {
                let n = nr * cols + nc;
                if ground[n] || ranges_m[n] <= 0.0 {
                    continue;
                }
                let an = smoothed_alpha[n];
                if (an - ap).abs() < max_delta_alpha_rad {
                    ground[n] = true;
                    queue.push((nr, nc));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn savitzky_golay_preserves_cubics() {
        // Reference: a window-5 quadratic SG filter reproduces any polynomial up
        // to degree 3 exactly (odd terms cancel by symmetry). Tolerance 1e-4 (f32).
        let rows = 12;
        let f = |r: f32| 0.3 + 0.1 * r - 0.02 * r * r + 0.001 * r * r * r;
        let alpha: Vec<f32> = (0..rows).map(|r| f(r as f32)).collect();
        let mut out = Vec::new();
        smooth_columns(&alpha, rows, 1, &mut out);
        for (o, a) in out.iter().zip(&alpha) {
            assert!((o - a).abs() < 1e-4, "{o} vs {a}");
        }
        // And it damps an alternating ±1 sequence to (17 − 2·12 − 2·3)/35 = −13/35.
        let zigzag: Vec<f32> = (0..rows)
            .map(|r| if r % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        smooth_columns(&zigzag, rows, 1, &mut out);
        assert!((out[4] - (-13.0 / 35.0)).abs() < 1e-6);
    }

    #[test]
    fn level_rotation_pitches_the_nose_down() {
        // A forward ray at 0° elevation with 10° nose-down pitch descends at 10°.
        let m = level_from_sensor(10f64.to_radians(), 0.0);
        let z = m[2][0];
        assert!((z + 10f64.to_radians().sin()).abs() < 1e-12);
        // Roll +10°: the left axis rises by sin 10°.
        let m = level_from_sensor(0.0, 10f64.to_radians());
        assert!((m[2][1] - 10f64.to_radians().sin()).abs() < 1e-12);
    }

    #[test]
    fn ground_grows_over_floor_but_not_a_wall() {
        // One column looking at a wall 6 m ahead: the three lowest lasers hit the
        // floor, the rest the wall. The wall's foot (z < 0.1 m) may join the ground
        // (the slope to it is gentle); anything higher than 0.2 m must not.
        let mut img = RangeImage::empty_rs16(1.0);
        img.cols = 1;
        img.col_azimuth_rad = vec![0.0];
        img.col_pitch_rad = vec![0.0];
        img.col_roll_rad = vec![0.0];
        img.ranges_m = img
            .row_elevation_rad
            .iter()
            .map(|&e| {
                let floor = -1.0 / e.sin();
                let wall = 6.0 / e.cos();
                (if e < 0.0 && floor * e.cos() < 6.0 {
                    floor
                } else {
                    wall
                }) as f32
            })
            .collect();
        let mut points = Vec::new();
        level_points(&img, &img.ranges_m, &mut points);
        let mut alpha = Vec::new();
        angle_image(&points, &img.ranges_m, 16, 1, &mut alpha);
        let mut smooth = Vec::new();
        smooth_columns(&alpha, 16, 1, &mut smooth);
        let (mut ground, mut queue) = (Vec::new(), Vec::new());
        label_ground(
            &smooth,
            &img.ranges_m,
            16,
            1,
            0.52,
            0.087,
            &mut ground,
            &mut queue,
        );
        for (r, p) in points.iter().enumerate() {
            if p[2].abs() < 1e-3 {
                assert!(ground[r], "row {r} at z {} should be ground", p[2]);
            } else if p[2] > 0.2 {
                assert!(!ground[r], "row {r} at z {} should be obstacle", p[2]);
            }
        }
        let n_ground = ground.iter().filter(|&&g| g).count();
        assert!((3..=4).contains(&n_ground), "{n_ground}");
    }
}
