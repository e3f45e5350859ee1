//! The `perceive` file format (for `budde perceive --range-image FILE --meta
//! FILE.json [--json]`, docs/design.md §4.5): a little-endian float32 range image plus a
//! JSON metadata file; a timed run of the pipeline and a serialisable report.
//! Timing lives here, outside the deterministic tick.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::pipeline::{Perception, PerceptionOutput, Stage};
use super::range_image::RangeImage;

/// Metadata JSON beside the binary image. Fields it does not name (a
/// `description`, another tool's own) are kept aside in `ignored` and
/// reported, not refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RangeImageMeta {
    pub rows: usize,
    pub cols: usize,
    /// Elevation of each row, top row first, degrees.
    pub row_angles_deg: Vec<f64>,
    /// Azimuth of each column, atan2(y, x) degrees.
    pub col_angles_deg: Vec<f64>,
    /// Sensor pitch for the whole scan, positive nose down, degrees.
    pub pitch_deg: f64,
    pub sensor_height_m: f64,
    /// Every other field, unread.
    #[serde(flatten)]
    pub ignored: std::collections::BTreeMap<String, serde_json::Value>,
}

/// Largest metadata file read, bytes: 1800 column angles take about 40 kB.
pub const MAX_META_BYTES: u64 = 16 << 20;

/// Largest range image, pixels (64 MB of float32): 64 lasers × 100 000 columns.
pub const MAX_PIXELS: usize = 16 << 20;

/// Why a `perceive` input could not be loaded.
#[derive(Debug, Error)]
pub enum PerceiveFileError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}:{column}: bad metadata JSON: {message}")]
    Json {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: {field} has {actual} entries, expected {expected}")]
    MetaLength {
        path: PathBuf,
        field: &'static str,
        expected: usize,
        actual: usize,
    },
    #[error("{path}: more than {limit} bytes; a metadata file is a few kilobytes")]
    TooLarge { path: PathBuf, limit: u64 },
    #[error("{path}: {rows} × {cols} = {pixels} pixels, above the limit of {limit}")]
    TooManyPixels {
        path: PathBuf,
        rows: usize,
        cols: usize,
        pixels: u128,
        limit: usize,
    },
    #[error("{path}: {field} is not finite")]
    MetaNotFinite { path: PathBuf, field: String },
    #[error("{path}: {actual_bytes} bytes, expected rows × cols × 4 = {expected_bytes}")]
    SizeMismatch {
        path: PathBuf,
        expected_bytes: usize,
        actual_bytes: usize,
    },
    #[error("{path}: range at row {row}, column {col} is {value} (NaN, infinite or negative)")]
    BadRange {
        path: PathBuf,
        row: usize,
        col: usize,
        value: f32,
    },
}

/// Reads at most `limit + 1` bytes (so that a longer file, or a device that
/// never ends, is told apart without reading it all).
fn read(path: &Path, limit: u64) -> Result<Vec<u8>, PerceiveFileError> {
    use std::io::Read;
    let io = |source| PerceiveFileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(io)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    Ok(bytes)
}

/// Loads a range image and its metadata.
pub fn load_range_image(
    bin_path: &Path,
    meta_path: &Path,
) -> Result<RangeImage, PerceiveFileError> {
    load_range_image_noting(bin_path, meta_path).map(|(image, _)| image)
}

/// As [`load_range_image`], with the metadata fields it did not read, sorted.
pub fn load_range_image_noting(
    bin_path: &Path,
    meta_path: &Path,
) -> Result<(RangeImage, Vec<String>), PerceiveFileError> {
    let meta_bytes = read(meta_path, MAX_META_BYTES)?;
    if meta_bytes.len() as u64 > MAX_META_BYTES {
        return Err(PerceiveFileError::TooLarge {
            path: meta_path.to_path_buf(),
            limit: MAX_META_BYTES,
        });
    }
    let meta: RangeImageMeta =
        serde_json::from_slice(&meta_bytes).map_err(|e| PerceiveFileError::Json {
            path: meta_path.to_path_buf(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
    let m = meta_path.to_path_buf();
    for (field, expected, actual) in [
        ("row_angles_deg", meta.rows, meta.row_angles_deg.len()),
        ("col_angles_deg", meta.cols, meta.col_angles_deg.len()),
    ] {
        if expected != actual {
            return Err(PerceiveFileError::MetaLength {
                path: m,
                field,
                expected,
                actual,
            });
        }
    }
    let scalars = [
        ("pitch_deg", meta.pitch_deg),
        ("sensor_height_m", meta.sensor_height_m),
    ];
    let angles = meta
        .row_angles_deg
        .iter()
        .enumerate()
        .map(|(i, v)| (format!("row_angles_deg[{i}]"), *v));
    let angles = angles.chain(
        meta.col_angles_deg
            .iter()
            .enumerate()
            .map(|(i, v)| (format!("col_angles_deg[{i}]"), *v)),
    );
    for (field, v) in scalars
        .iter()
        .map(|(f, v)| (f.to_string(), *v))
        .chain(angles)
    {
        if !v.is_finite() {
            return Err(PerceiveFileError::MetaNotFinite { path: m, field });
        }
    }
    let pixels = meta.rows as u128 * meta.cols as u128;
    if pixels > MAX_PIXELS as u128 {
        return Err(PerceiveFileError::TooManyPixels {
            path: meta_path.to_path_buf(),
            rows: meta.rows,
            cols: meta.cols,
            pixels,
            limit: MAX_PIXELS,
        });
    }
    // Within the pixel budget, rows × cols × 4 fits in a usize.
    let expected_bytes = meta.rows * meta.cols * 4;
    let bytes = read(bin_path, expected_bytes as u64)?;
    if expected_bytes != bytes.len() || meta.rows == 0 || meta.cols == 0 {
        // Only one byte past the expected size was read: the file's own
        // length for the message (a device has none: what was read).
        let actual_bytes = std::fs::metadata(bin_path)
            .ok()
            .filter(std::fs::Metadata::is_file)
            .map_or(bytes.len(), |m| {
                usize::try_from(m.len()).unwrap_or(usize::MAX)
            });
        return Err(PerceiveFileError::SizeMismatch {
            path: bin_path.to_path_buf(),
            expected_bytes,
            actual_bytes,
        });
    }
    let mut ranges_m = Vec::with_capacity(bytes.len() / 4);
    for (i, chunk) in bytes.chunks_exact(4).enumerate() {
        let value = f32::from_le_bytes([chunk[0], chunk[1], chunk[2], chunk[3]]);
        if !value.is_finite() || value < 0.0 {
            return Err(PerceiveFileError::BadRange {
                path: bin_path.to_path_buf(),
                row: i / meta.cols,
                col: i % meta.cols,
                value,
            });
        }
        ranges_m.push(value);
    }
    let ignored = meta.ignored.keys().cloned().collect();
    let image = RangeImage {
        rows: meta.rows,
        cols: meta.cols,
        ranges_m,
        row_elevation_rad: meta.row_angles_deg.iter().map(|d| d.to_radians()).collect(),
        col_azimuth_rad: meta.col_angles_deg.iter().map(|d| d.to_radians()).collect(),
        col_pitch_rad: vec![meta.pitch_deg.to_radians(); meta.cols],
        col_roll_rad: vec![0.0; meta.cols],
        sensor_height_m: meta.sensor_height_m,
    };
    Ok((image, ignored))
}

/// Wall-clock time of each stage, microseconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StageTimings {
    pub repair_us: u64,
    pub ground_us: u64,
    pub segment_us: u64,
    pub boxes_us: u64,
}

/// Runs the pipeline stage by stage and times each (same result as `process`).
pub fn perceive_with_timings(
    perception: &mut Perception,
    image: &RangeImage,
) -> (PerceptionOutput, StageTimings) {
    let mut out = PerceptionOutput::default();
    let mut timings = StageTimings::default();
    if !perception.begin(image, &mut out) {
        return (out, timings);
    }
    for (stage, slot) in [
        (Stage::Repair, &mut timings.repair_us),
        (Stage::Ground, &mut timings.ground_us),
        (Stage::Segment, &mut timings.segment_us),
        (Stage::Boxes, &mut timings.boxes_us),
    ] {
        let t0 = Instant::now();
        perception.run_stage(stage, image, &mut out);
        *slot = u64::try_from(t0.elapsed().as_micros()).unwrap_or(u64::MAX);
    }
    (out, timings)
}

/// One cluster in the `--json` report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClusterReport {
    pub centroid_m: [f64; 2],
    pub box_center_m: [f64; 2],
    pub box_size_m: [f64; 2],
    pub box_yaw_rad: f64,
    pub height_m: f64,
    pub point_count: usize,
    pub is_human: bool,
}

/// The `budde perceive --json` report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PerceiveReport {
    pub rows: usize,
    pub cols: usize,
    pub ground_points: usize,
    pub obstacle_points: usize,
    pub humans: usize,
    pub clusters: Vec<ClusterReport>,
    pub timings: StageTimings,
    /// Why the image was unusable, if it was.
    pub input_error: Option<String>,
}

impl PerceiveReport {
    pub fn new(image: &RangeImage, output: &PerceptionOutput, timings: StageTimings) -> Self {
        let clusters: Vec<ClusterReport> = output
            .clusters
            .iter()
            .map(|c| ClusterReport {
                centroid_m: [c.centroid.x, c.centroid.y],
                box_center_m: [c.obb.center.x, c.obb.center.y],
                box_size_m: [2.0 * c.obb.half_extents_m.x, 2.0 * c.obb.half_extents_m.y],
                box_yaw_rad: c.obb.yaw_rad,
                height_m: c.height_m,
                point_count: c.point_count,
                is_human: c.is_human,
            })
            .collect();
        Self {
            rows: image.rows,
            cols: image.cols,
            ground_points: output.ground_mask.iter().filter(|&&g| g).count(),
            obstacle_points: output.obstacle_points.len(),
            humans: clusters.iter().filter(|c| c.is_human).count(),
            clusters,
            timings,
            input_error: output.input_error.as_ref().map(ToString::to_string),
        }
    }
}
