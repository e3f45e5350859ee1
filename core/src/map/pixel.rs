//! Pixel → occupancy value, as Nav2's map_server does it (docs/design.md §3 "Maps").
//!
//! Follows `loadMapFromFile` in nav2_map_server/src/map_io.cpp (ros-navigation/
//! navigation2, identical in map_2d/map_io_2d.cpp) step by step, on
//! GraphicsMagick's 16-bit quanta:
//! - shade = mean(R, G, B[, alpha]) / 65535; the alpha term is averaged in only in
//!   trinary mode and only for images with an alpha channel ("to preserve existing
//!   behavior"), so a transparent pixel is *not* always unknown in trinary mode;
//! - p = 1 − shade, or shade if `negate`;
//! - trinary: `occupied_thresh < p` → 100, else `p < free_thresh` → 0, else −1;
//! - scale: alpha < opaque → −1, then as trinary but the middle band becomes
//!   `rint((p − free) / (occ − free) · 100)` (round half to even, scale 100 not 99);
//! - raw: `round(shade · 255)` (half away from zero) if in 0..=100, else −1;
//!   negate and alpha are ignored.
//!
//! Nav2's comparisons are **strict** (`<`), not inclusive: a p exactly at a
//! threshold is unknown (trinary). docs/design.md §3 once said "inclusive as in Nav2"; the
//! code follows Nav2, which is what the reason it gives (interop) asks for.

use super::image::QUANTUM_MAX;
use super::meta::{MapMeta, MapMode};

/// nav_msgs/OccupancyGrid values (nav2_util/occ_grid_values.hpp).
pub const OCC_GRID_OCCUPIED: i8 = 100;
pub const OCC_GRID_FREE: i8 = 0;
pub const OCC_GRID_UNKNOWN: i8 = -1;

/// The parameters of the value mapping, taken from the map YAML.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelRule {
    pub mode: MapMode,
    pub negate: bool,
    pub occupied_thresh: f64,
    pub free_thresh: f64,
}

impl From<&MapMeta> for PixelRule {
    fn from(m: &MapMeta) -> Self {
        PixelRule {
            mode: m.mode,
            negate: m.negate,
            occupied_thresh: m.occupied_thresh,
            free_thresh: m.free_thresh,
        }
    }
}

impl PixelRule {
    /// The occupancy value of one RGBA pixel (16-bit quanta); `has_alpha` is
    /// whether the image has an alpha channel at all.
    pub fn cell_value(&self, rgba: [u16; 4], has_alpha: bool) -> i8 {
        let [r, g, b, a] = rgba.map(f64::from);
        let max = f64::from(QUANTUM_MAX);
        let (sum, count) = if self.mode == MapMode::Trinary && has_alpha {
            (r + g + b + a, 4.0)
        } else {
            (r + g + b, 3.0)
        };
        let shade = sum / count / max;
        let occ = if self.negate { shade } else { 1.0 - shade };
        match self.mode {
            MapMode::Trinary => {
                if self.occupied_thresh < occ {
                    OCC_GRID_OCCUPIED
                } else if occ < self.free_thresh {
                    OCC_GRID_FREE
                } else {
                    OCC_GRID_UNKNOWN
                }
            }
            MapMode::Scale => {
                if rgba[3] != QUANTUM_MAX {
                    OCC_GRID_UNKNOWN
                } else if self.occupied_thresh < occ {
                    OCC_GRID_OCCUPIED
                } else if occ < self.free_thresh {
                    OCC_GRID_FREE
                } else {
                    let ratio =
                        (occ - self.free_thresh) / (self.occupied_thresh - self.free_thresh);
                    // In [0, 100] because free ≤ occ ≤ occupied here.
                    (ratio * 100.0).round_ties_even() as i8
                }
            }
            MapMode::Raw => {
                let value = (shade * 255.0).round();
                if (0.0..=100.0).contains(&value) {
                    value as i8
                } else {
                    OCC_GRID_UNKNOWN
                }
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;

    fn gray(v: u8) -> [u16; 4] {
        let q = u16::from(v) * 257;
        [q, q, q, QUANTUM_MAX]
    }

    fn rule(mode: MapMode, negate: bool, occ: f64, free: f64) -> PixelRule {
        PixelRule {
            mode,
            negate,
            occupied_thresh: occ,
            free_thresh: free,
        }
    }

    #[test]
    fn trinary_hand_computed() {
        let r = rule(MapMode::Trinary, false, 0.65, 0.196);
        // p = (255 − g)/255: 0 → 1.0, 254 → 0.0039, 205 → 0.19608 (> 0.196: unknown),
        // 206 → 0.19216 (free), 89 → 0.65098 (occupied), 90 → 0.64706 (unknown).
        let expected = [
            (0, 100),
            (254, 0),
            (255, 0),
            (205, -1),
            (206, 0),
            (89, 100),
            (90, -1),
            (128, -1),
        ];
        for (g, v) in expected {
            assert_eq!(r.cell_value(gray(g), false), v, "gray {g}");
        }
    }

    #[test]
    fn trinary_205_is_free_under_nav2_default_free_thresh_025() {
        // Why map_saver's 0.25 default loses unknown space (reported against slam_toolbox).
        let r = rule(MapMode::Trinary, false, 0.65, 0.25);
        assert_eq!(r.cell_value(gray(205), false), 0);
    }

    #[test]
    fn thresholds_are_strict_like_nav2() {
        // p exactly 0.0 (gray 255) with free_thresh 0.0, and exactly 1.0 (gray 0) with
        // occupied_thresh 1.0: neither free nor occupied in Nav2 (`<`, not `<=`).
        let r = rule(MapMode::Trinary, false, 1.0, 0.0);
        assert_eq!(r.cell_value(gray(255), false), -1);
        assert_eq!(r.cell_value(gray(0), false), -1);
        // Just inside either threshold.
        assert_eq!(r.cell_value(gray(254), false), -1);
        let r = rule(MapMode::Trinary, false, 0.999, 0.001);
        assert_eq!(
            (r.cell_value(gray(255), false), r.cell_value(gray(0), false)),
            (0, 100)
        );
    }

    #[test]
    fn negate_swaps_black_and_white() {
        let r = rule(MapMode::Trinary, true, 0.65, 0.196);
        assert_eq!(r.cell_value(gray(0), false), 0);
        assert_eq!(r.cell_value(gray(254), false), 100);
        // p = 205/255 = 0.804 > 0.65.
        assert_eq!(r.cell_value(gray(205), false), 100);
    }

    #[test]
    fn rgb_is_averaged() {
        let r = rule(MapMode::Trinary, false, 0.65, 0.196);
        // mean(255, 255, 0) = 170 → p = 1/3: unknown; mean(255, 0, 0) = 85 → p = 2/3: occupied.
        assert_eq!(r.cell_value([65535, 65535, 0, 65535], false), -1);
        assert_eq!(r.cell_value([65535, 0, 0, 65535], false), 100);
        assert_eq!(r.cell_value([65535, 65535, 60000, 65535], false), 0);
    }

    #[test]
    fn alpha_per_mode() {
        let white_clear = [65535, 65535, 65535, 0];
        let black_clear = [0, 0, 0, 0];
        let white_half = [65535, 65535, 65535, 128 * 257];
        // Trinary averages alpha in: white+transparent → shade 0.75, p = 0.25: unknown;
        // black+transparent stays occupied; white at alpha 128: p = 127/1020 = 0.1245: free.
        let t = rule(MapMode::Trinary, false, 0.65, 0.196);
        assert_eq!(t.cell_value(white_clear, true), -1);
        assert_eq!(t.cell_value(black_clear, true), 100);
        assert_eq!(t.cell_value(white_half, true), 0);
        // Scale: anything not fully opaque is unknown.
        let s = rule(MapMode::Scale, false, 0.65, 0.196);
        assert_eq!(s.cell_value(white_half, true), -1);
        assert_eq!(s.cell_value(black_clear, true), -1);
        assert_eq!(s.cell_value([65535, 65535, 65535, 65535], true), 0);
        // Raw ignores alpha.
        let raw = rule(MapMode::Raw, false, 0.65, 0.196);
        assert_eq!(raw.cell_value([50 * 257, 50 * 257, 50 * 257, 0], true), 50);
    }

    #[test]
    fn scale_middle_band_hand_computed() {
        let s = rule(MapMode::Scale, false, 0.65, 0.25);
        // gray 128: p = 127/255 = 0.498039; (p − 0.25)/0.4 · 100 = 62.0098 → 62.
        assert_eq!(s.cell_value(gray(128), false), 62);
        // gray 180: p = 75/255 = 0.294118 → 11.0294 → 11.
        assert_eq!(s.cell_value(gray(180), false), 11);
        // gray 100: p = 155/255 = 0.607843 → 89.4608 → 89.
        assert_eq!(s.cell_value(gray(100), false), 89);
        assert_eq!(s.cell_value(gray(0), false), 100);
        assert_eq!(s.cell_value(gray(250), false), 0);
        // RGB mean 32767.33 → p = 0.5000051; with free 0.25, occ 0.75: 50.001 → 50.
        let half = [32767, 32768, 32767, 65535];
        let s2 = rule(MapMode::Scale, false, 0.75, 0.25);
        assert_eq!(s2.cell_value(half, false), 50);
    }

    #[test]
    fn raw_is_the_gray_value() {
        let raw = rule(MapMode::Raw, false, 0.65, 0.196);
        for g in [0u8, 1, 37, 99, 100] {
            assert_eq!(raw.cell_value(gray(g), false), g as i8);
        }
        for g in [101u8, 205, 254, 255] {
            assert_eq!(raw.cell_value(gray(g), false), -1, "gray {g}");
        }
        // Negate does not apply to raw.
        let raw_neg = rule(MapMode::Raw, true, 0.65, 0.196);
        assert_eq!(raw_neg.cell_value(gray(37), false), 37);
    }
}
