//! Saving a grid like Nav2's map_saver (docs/design.md §3 "Maps"): a trinary image plus its
//! YAML, each written to a temporary file in the target folder and renamed into
//! place, so a reader never sees half a map.
//!
//! Pixel classes follow `tryWriteMapToFile` in nav2_map_server/src/map_io.cpp:
//! value < 0 or > 100 → 205 (unknown); ≤ rint(free_thresh·100) → 254 (free);
//! ≥ rint(occupied_thresh·100) → 0 (occupied); otherwise 205. We write
//! free_thresh 0.196 (ROS 1 map_saver's value), not Nav2's 0.25 default: with
//! 0.25, the unknown gray 205 (p = 0.196) reloads as free (as reported
//! against slam_toolbox); with 0.196 it reloads as unknown, so trinary grids round-trip exactly.

use std::path::{Path, PathBuf};

use super::error::MapError;
use super::grid::OccupancyGrid;
use super::meta::{MapMeta, MapMode};

/// Thresholds written to the YAML.
pub const SAVE_OCCUPIED_THRESH: f64 = 0.65;
pub const SAVE_FREE_THRESH: f64 = 0.196;

/// Pixel values map_saver writes.
pub const PIXEL_OCCUPIED: u8 = 0;
pub const PIXEL_FREE: u8 = 254;
pub const PIXEL_UNKNOWN: u8 = 205;

/// Image format of a saved map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// Binary PGM (P5), map_saver's default.
    Pgm,
    /// 8-bit grayscale PNG.
    Png,
}

impl ImageFormat {
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Pgm => "pgm",
            ImageFormat::Png => "png",
        }
    }
}

/// The trinary pixel of a cell value, map_saver's rule with our thresholds.
pub fn trinary_pixel(value: i8) -> u8 {
    // rint(0.196·100) = 20, rint(0.65·100) = 65.
    let free_max = (SAVE_FREE_THRESH * 100.0).round_ties_even() as i8;
    let occupied_min = (SAVE_OCCUPIED_THRESH * 100.0).round_ties_even() as i8;
    if !(0..=100).contains(&value) {
        PIXEL_UNKNOWN
    } else if value <= free_max {
        PIXEL_FREE
    } else if value >= occupied_min {
        PIXEL_OCCUPIED
    } else {
        PIXEL_UNKNOWN
    }
}

/// Saves `grid` as `yaml_path` plus an image beside it with the same stem
/// (`site.yaml` → `site.pgm`); the YAML names the image relative to itself.
pub fn save_map(
    grid: &OccupancyGrid,
    yaml_path: &Path,
    format: ImageFormat,
) -> Result<(), MapError> {
    validate(grid, yaml_path)?;
    let image_path = yaml_path.with_extension(format.extension());
    let image_name = image_path
        .file_name()
        .map(PathBuf::from)
        .ok_or_else(|| invalid(yaml_path, "path", "the YAML path has no file name".into()))?;

    // Image rows top first: image row r is grid row height − 1 − r.
    let (w, h) = (grid.width as usize, grid.height as usize);
    let mut pixels = Vec::with_capacity(w * h);
    for row in grid.cells.chunks(w).rev() {
        pixels.extend(row.iter().map(|&v| trinary_pixel(v)));
    }
    let image_bytes = match format {
        ImageFormat::Pgm => {
            let mut out = format!("P5\n{} {}\n255\n", grid.width, grid.height).into_bytes();
            out.extend_from_slice(&pixels);
            out
        }
        ImageFormat::Png => {
            encode_png(grid.width, grid.height, &pixels).map_err(|e| MapError::Io {
                path: image_path.clone(),
                source: std::io::Error::other(e),
            })?
        }
    };
    let meta = MapMeta {
        image: image_name,
        mode: MapMode::Trinary,
        resolution_m: grid.resolution_m,
        origin: grid.origin,
        negate: false,
        occupied_thresh: SAVE_OCCUPIED_THRESH,
        free_thresh: SAVE_FREE_THRESH,
    };
    // Image first: a YAML never points at an image that is not there yet.
    write_atomic(&image_path, &image_bytes)?;
    write_atomic(yaml_path, meta.to_yaml().as_bytes())
}

fn invalid(path: &Path, field: &str, message: String) -> MapError {
    MapError::InvalidField {
        path: path.to_path_buf(),
        field: field.to_string(),
        message,
        line: None,
        column: None,
    }
}

fn validate(grid: &OccupancyGrid, yaml_path: &Path) -> Result<(), MapError> {
    if grid.width == 0 || grid.height == 0 {
        return Err(invalid(yaml_path, "cells", "the grid has no cells".into()));
    }
    if grid.cells.len() != grid.width as usize * grid.height as usize {
        return Err(invalid(
            yaml_path,
            "cells",
            format!(
                "{} cells for a {}×{} grid",
                grid.cells.len(),
                grid.width,
                grid.height
            ),
        ));
    }
    if !(grid.resolution_m.is_finite() && grid.resolution_m > 0.0) {
        return Err(invalid(
            yaml_path,
            "resolution",
            format!("{} is not > 0", grid.resolution_m),
        ));
    }
    let o = grid.origin;
    if !(o.x_m.is_finite() && o.y_m.is_finite() && o.yaw_rad.is_finite()) {
        return Err(invalid(
            yaml_path,
            "origin",
            "x, y and yaw must be finite".into(),
        ));
    }
    Ok(())
}

fn encode_png(width: u32, height: u32, pixels: &[u8]) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(pixels)?;
    writer.finish()?;
    Ok(out)
}

/// The shared atomic write (crate::atomic_write), with the map's error.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), MapError> {
    crate::atomic_write::write_atomic(path, bytes).map_err(|e| MapError::Io {
        path: e.path().unwrap_or(path).to_path_buf(),
        source: e.into(),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;
    use crate::geom::Pose2;
    use crate::map::load_map;

    #[test]
    fn pixel_classes_match_map_saver() {
        for (v, px) in [
            (-1, 205),
            (-128, 205),
            (0, 254),
            (20, 254),
            (21, 205),
            (64, 205),
            (65, 0),
            (100, 0),
            (101, 205),
            (127, 205),
        ] {
            assert_eq!(trinary_pixel(v), px, "value {v}");
        }
    }

    fn sample_grid() -> OccupancyGrid {
        let mut g = OccupancyGrid::filled(5, 3, 0.05, Pose2::new(-15.1, 0.3, 1.0), 0);
        g.set(0, 0, 100);
        g.set(4, 2, -1);
        g.set(2, 1, 100);
        g.set(1, 2, -1);
        g
    }

    #[test]
    fn round_trip_pgm_and_png() {
        let dir = tempfile::tempdir().unwrap();
        for format in [ImageFormat::Pgm, ImageFormat::Png] {
            let yaml = dir.path().join(format!("site_{}.yaml", format.extension()));
            let g = sample_grid();
            save_map(&g, &yaml, format).unwrap();
            let back = load_map(&yaml).unwrap();
            assert_eq!(back, g, "{format:?}");
            // Nothing left behind but the two files.
            let names: Vec<_> = std::fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name())
                .collect();
            assert!(
                names.iter().all(|n| !n.to_string_lossy().contains(".tmp")),
                "{names:?}"
            );
        }
    }

    #[test]
    fn saved_pgm_rows_are_top_first() {
        let dir = tempfile::tempdir().unwrap();
        let yaml = dir.path().join("m.yaml");
        save_map(&sample_grid(), &yaml, ImageFormat::Pgm).unwrap();
        let bytes = std::fs::read(dir.path().join("m.pgm")).unwrap();
        let header = b"P5\n5 3\n255\n";
        assert_eq!(&bytes[..header.len()], header);
        let px = &bytes[header.len()..];
        // Grid (4, 2) is unknown → image row 0, column 4; grid (0, 0) occupied → image row 2.
        assert_eq!(px[4], 205);
        assert_eq!(px[2 * 5], 0);
        assert_eq!(px[5 + 2], 0);
        assert_eq!(px[5 + 1], 254);
        let text = std::fs::read_to_string(&yaml).unwrap();
        assert!(text.contains("image: \"m.pgm\""), "{text}");
        assert!(
            text.contains("free_thresh: 0.196") && text.contains("occupied_thresh: 0.65"),
            "{text}"
        );
        assert!(
            text.contains("negate: 0") && text.contains("mode: trinary"),
            "{text}"
        );
    }

    #[test]
    fn bad_grids_are_rejected() {
        let dir = tempfile::tempdir().unwrap();
        let yaml = dir.path().join("m.yaml");
        let mut g = sample_grid();
        g.cells.pop();
        assert_eq!(
            save_map(&g, &yaml, ImageFormat::Pgm).unwrap_err().code(),
            "map::invalid-field"
        );
        let mut g = sample_grid();
        g.resolution_m = f64::NAN;
        assert_eq!(
            save_map(&g, &yaml, ImageFormat::Png).unwrap_err().code(),
            "map::invalid-field"
        );
        assert!(!yaml.exists());
        let missing_dir = dir.path().join("nope").join("m.yaml");
        assert_eq!(
            save_map(&sample_grid(), &missing_dir, ImageFormat::Pgm)
                .unwrap_err()
                .code(),
            "map::io"
        );
    }
}
