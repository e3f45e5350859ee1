//! The LiDAR range image (docs/design.md §4.5): one row per laser (row 0 = top laser), one
//! column per firing sequence, with the sensor attitude of every column, and the
//! small-hole repair that runs before ground removal.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// RS16 lasers.
pub const RS16_ROWS: usize = 16;
/// RS16 columns per rotation at 10 Hz (0.2° azimuth steps).
pub const RS16_COLS: usize = 1800;
/// RS16 rotation period at 10 Hz.
pub const RS16_SCAN_PERIOD_S: f64 = 0.1;

/// A scan as a range image; see the field docs for the frame conventions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RangeImage {
    pub rows: usize,
    pub cols: usize,
    /// Row-major Euclidean ranges; row 0 is the TOP laser; 0.0 means no return.
    pub ranges_m: Vec<f32>,
    /// Elevation of each row in the sensor frame (positive up), top row first.
    pub row_elevation_rad: Vec<f64>,
    /// Azimuth of each column, atan2(y, x) with x forward and y left.
    pub col_azimuth_rad: Vec<f64>,
    /// Sensor pitch when that column fired; positive = nose DOWN.
    pub col_pitch_rad: Vec<f64>,
    /// Sensor roll when that column fired; positive = right-hand about x (left side up).
    pub col_roll_rad: Vec<f64>,
    /// Height of the sensor origin above the floor under the robot.
    pub sensor_height_m: f64,
}

/// Why a range image cannot be processed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RangeImageError {
    #[error("range image is empty ({rows} x {cols})")]
    Empty { rows: usize, cols: usize },
    #[error("{field} has {actual} entries, expected {expected}")]
    LengthMismatch {
        field: &'static str,
        expected: usize,
        actual: usize,
    },
    #[error("{field}[{index}] is not finite")]
    NonFiniteAngle { field: &'static str, index: usize },
    #[error("sensor height {0} m is not finite")]
    NonFiniteHeight(f64),
}

/// RS16 default vertical angles, top row first: +15° … −15° in 2° steps.
pub fn rs16_row_elevations_rad() -> Vec<f64> {
    (0..RS16_ROWS)
        .map(|r| (15.0 - 2.0 * r as f64).to_radians())
        .collect()
}

/// Canonical column azimuths for a clockwise-spinning sensor whose packet
/// azimuth of column `c` is `c · 360°/cols`: our atan2 azimuth is its negative.
pub fn clockwise_col_azimuths_rad(cols: usize) -> Vec<f64> {
    (0..cols)
        .map(|c| crate::geom::wrap_angle(-(c as f64) * std::f64::consts::TAU / cols as f64))
        .collect()
}

impl RangeImage {
    /// An RS16-shaped image with no returns, level sensor at `sensor_height_m`.
    pub fn empty_rs16(sensor_height_m: f64) -> Self {
        Self {
            rows: RS16_ROWS,
            cols: RS16_COLS,
            ranges_m: vec![0.0; RS16_ROWS * RS16_COLS],
            row_elevation_rad: rs16_row_elevations_rad(),
            col_azimuth_rad: clockwise_col_azimuths_rad(RS16_COLS),
            col_pitch_rad: vec![0.0; RS16_COLS],
            col_roll_rad: vec![0.0; RS16_COLS],
            sensor_height_m,
        }
    }

    pub fn range_at(&self, row: usize, col: usize) -> f32 {
        self.ranges_m[row * self.cols + col]
    }

    /// Checks shapes and angles; ranges that are NaN or negative are not an
    /// error here (the pipeline reads them as "no return").
    pub fn validate(&self) -> Result<(), RangeImageError> {
        if self.rows == 0 || self.cols == 0 {
            return Err(RangeImageError::Empty {
                rows: self.rows,
                cols: self.cols,
            });
        }
        let expected_pixels = self.rows.saturating_mul(self.cols);
        let checks: [(&'static str, usize, usize); 5] = [
            ("ranges_m", expected_pixels, self.ranges_m.len()),
            ("row_elevation_rad", self.rows, self.row_elevation_rad.len()),
            ("col_azimuth_rad", self.cols, self.col_azimuth_rad.len()),
            ("col_pitch_rad", self.cols, self.col_pitch_rad.len()),
            ("col_roll_rad", self.cols, self.col_roll_rad.len()),
        ];
        for (field, expected, actual) in checks {
            if expected != actual {
                return Err(RangeImageError::LengthMismatch {
                    field,
                    expected,
                    actual,
                });
            }
        }
        let angle_fields: [(&'static str, &[f64]); 4] = [
            ("row_elevation_rad", &self.row_elevation_rad),
            ("col_azimuth_rad", &self.col_azimuth_rad),
            ("col_pitch_rad", &self.col_pitch_rad),
            ("col_roll_rad", &self.col_roll_rad),
        ];
        for (field, values) in angle_fields {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                return Err(RangeImageError::NonFiniteAngle { field, index });
            }
        }
        if !self.sensor_height_m.is_finite() {
            return Err(RangeImageError::NonFiniteHeight(self.sensor_height_m));
        }
        Ok(())
    }
}

/// A usable range: finite and positive (NaN, negatives and 0 are "no return").
#[inline]
pub fn is_return(range_m: f32) -> bool {
    range_m.is_finite() && range_m > 0.0
}

/// Fills single-pixel gaps along rows (azimuth wraps) whose two neighbours are
/// returns within `max_gap_diff_m` of each other, with their mean. Writes into
/// `out` (resized) and returns how many pixels were filled. Non-returns (NaN,
/// negative) become 0.0 so later stages see one "no return" value.
pub fn repair_small_holes(
    ranges_m: &[f32],
    rows: usize,
    cols: usize,
    max_gap_diff_m: f32,
    out: &mut Vec<f32>,
) -> usize {
    out.clear();
    out.extend(ranges_m.iter().map(|&d| if is_return(d) { d } else { 0.0 }));
    if cols < 3 {
        return 0;
    }
    let mut filled = 0;
    for (src, dst) in ranges_m
        .chunks_exact(cols)
        .zip(out.chunks_exact_mut(cols))
        .take(rows)
    {
        for c in 0..cols {
            if is_return(src[c]) {
                continue;
            }
            // Neighbours along the row; azimuth wraps (no division per pixel).
            let left = src[if c == 0 { cols - 1 } else { c - 1 }];
            let right = src[if c + 1 == cols { 0 } else { c + 1 }];
            if is_return(left) && is_return(right) && (left - right).abs() <= max_gap_diff_m {
                dst[c] = 0.5 * (left + right);
                filled += 1;
            }
        }
    }
    filled
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rs16_angles_are_two_degree_steps_top_first() {
        let e = rs16_row_elevations_rad();
        assert_eq!(e.len(), 16);
        assert!((e[0].to_degrees() - 15.0).abs() < 1e-12);
        assert!((e[15].to_degrees() + 15.0).abs() < 1e-12);
        // Column 450 fires a quarter turn clockwise: pointing right, atan2 = −90°.
        let a = clockwise_col_azimuths_rad(1800);
        assert!((a[450].to_degrees() + 90.0).abs() < 1e-9);
    }

    #[test]
    fn repair_fills_only_single_close_gaps() {
        // Row 0: a single gap between close neighbours (filled), a double gap (kept),
        // a single gap across a depth jump (kept); row 1 gap wraps across azimuth 0.
        let cols = 10;
        let mut r = vec![0.0_f32; 2 * cols];
        r[..cols].copy_from_slice(&[2.0, 0.0, 2.1, 3.0, 0.0, 0.0, 3.0, 5.0, f32::NAN, 9.0]);
        r[cols..].copy_from_slice(&[0.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.02]);
        let mut out = Vec::new();
        let filled = repair_small_holes(&r, 2, cols, 0.3, &mut out);
        assert_eq!(filled, 2);
        assert!((out[1] - 2.05).abs() < 1e-6);
        assert_eq!(out[4], 0.0);
        assert_eq!(out[5], 0.0);
        assert_eq!(out[8], 0.0, "NaN across a 4 m jump stays a hole");
        assert!((out[cols] - 4.01).abs() < 1e-6, "wrap-around gap filled");
    }

    #[test]
    fn validate_reports_the_bad_field() {
        let mut img = RangeImage::empty_rs16(1.0);
        assert!(img.validate().is_ok());
        img.col_pitch_rad.pop();
        assert!(matches!(
            img.validate(),
            Err(RangeImageError::LengthMismatch {
                field: "col_pitch_rad",
                ..
            })
        ));
        let mut img = RangeImage::empty_rs16(1.0);
        img.row_elevation_rad[3] = f64::NAN;
        assert!(matches!(
            img.validate(),
            Err(RangeImageError::NonFiniteAngle { index: 3, .. })
        ));
    }
}
