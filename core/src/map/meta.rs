//! The map_server YAML (docs/design.md §3 "Maps"): `image`, `mode`, `resolution`, `origin`,
//! `negate`, `occupied_thresh`, `free_thresh`, read as Nav2's `loadMapYaml`
//! (nav2_map_server/src/map_io.cpp) reads them: every key but `mode` is required,
//! `mode` defaults to trinary, `negate` is an integer or a boolean.
//!
//! Unknown keys are ignored, as Nav2 ignores them, so that YAMLs written by other
//! tools (slam_toolbox, Cartographer) load unchanged.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::error::MapError;
use crate::geom::Pose2;

/// The finest map resolution we read, m a pixel.
pub const RESOLUTION_MIN_M: f64 = 0.001;
/// The coarsest, m a pixel.
pub const RESOLUTION_MAX_M: f64 = 10.0;

/// How gray values become occupancy values (Nav2's `MapMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapMode {
    /// 100 occupied, 0 free, -1 unknown.
    #[default]
    Trinary,
    /// Like trinary, with values between the thresholds scaled to 0..=100.
    Scale,
    /// The gray value itself, 0..=100, anything else unknown.
    Raw,
}

impl MapMode {
    /// The name written in the YAML.
    pub fn as_str(self) -> &'static str {
        match self {
            MapMode::Trinary => "trinary",
            MapMode::Scale => "scale",
            MapMode::Raw => "raw",
        }
    }

    /// Parses a mode name; like Nav2's `map_mode_from_string`, case-insensitive.
    pub fn from_name(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "trinary" => Some(MapMode::Trinary),
            "scale" => Some(MapMode::Scale),
            "raw" => Some(MapMode::Raw),
            _ => None,
        }
    }
}

/// The validated content of a map YAML.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMeta {
    /// The image path as written in the YAML (relative to the YAML's folder, or absolute).
    pub image: PathBuf,
    pub mode: MapMode,
    /// Edge length of one cell, metres per pixel.
    pub resolution_m: f64,
    /// Pose of the lower-left pixel's corner in the map frame.
    pub origin: Pose2,
    /// If set, white is occupied and black free.
    pub negate: bool,
    /// Occupancy probability above which a cell is occupied, in [0, 1].
    pub occupied_thresh: f64,
    /// Occupancy probability below which a cell is free, in [0, 1].
    pub free_thresh: f64,
}

/// Nav2 reads `negate` first as an int, then as a bool.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum NegateValue {
    Int(i64),
    Bool(bool),
}

#[derive(Debug, Deserialize)]
struct RawMeta {
    image: String,
    mode: Option<String>,
    resolution: f64,
    origin: Vec<f64>,
    negate: NegateValue,
    occupied_thresh: f64,
    free_thresh: f64,
}

impl MapMeta {
    /// Parses and validates the YAML text of the file at `path` (used in errors).
    pub fn parse(text: &str, path: &Path) -> Result<Self, MapError> {
        let raw: RawMeta = serde_norway::from_str(text).map_err(|e| {
            let (line, column) = e.location().map_or((1, 1), |l| (l.line(), l.column()));
            MapError::Yaml {
                path: path.to_path_buf(),
                line,
                column,
                message: e.to_string(),
            }
        })?;
        let invalid = |field: &str, message: String| {
            let (line, column) = match find_key(text, field) {
                Some((l, c)) => (Some(l), Some(c)),
                None => (None, None),
            };
            MapError::InvalidField {
                path: path.to_path_buf(),
                field: field.to_string(),
                message,
                line,
                column,
            }
        };

        if raw.image.is_empty() {
            return Err(invalid("image", "the image tag is empty".into()));
        }
        let mode = match &raw.mode {
            None => MapMode::Trinary,
            Some(name) => MapMode::from_name(name).ok_or_else(|| {
                invalid(
                    "mode",
                    format!("`{name}` is not a map mode; expected trinary, scale or raw"),
                )
            })?,
        };
        if !(raw.resolution.is_finite() && raw.resolution > 0.0) {
            return Err(invalid(
                "resolution",
                format!(
                    "expected a finite number of metres per pixel > 0, got {}",
                    raw.resolution
                ),
            ));
        }
        // A physical range (docs/limits.md): map work is counted in cells.
        if !(RESOLUTION_MIN_M..=RESOLUTION_MAX_M).contains(&raw.resolution) {
            return Err(invalid(
                "resolution",
                format!(
                    "expected {RESOLUTION_MIN_M}–{RESOLUTION_MAX_M} metres per pixel (SLAM maps are usually 0.05), got {}",
                    raw.resolution
                ),
            ));
        }
        let [x_m, y_m, yaw_rad] = raw.origin[..] else {
            return Err(invalid(
                "origin",
                format!(
                    "expected [x, y, yaw] (3 numbers), got {} numbers",
                    raw.origin.len()
                ),
            ));
        };
        if !(x_m.is_finite() && y_m.is_finite() && yaw_rad.is_finite()) {
            return Err(invalid("origin", "x, y and yaw must be finite".into()));
        }
        for (field, value) in [
            ("occupied_thresh", raw.occupied_thresh),
            ("free_thresh", raw.free_thresh),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(invalid(
                    field,
                    format!("expected a probability in [0, 1], got {value}"),
                ));
            }
        }
        if raw.free_thresh >= raw.occupied_thresh {
            return Err(invalid(
                "free_thresh",
                format!(
                    "free_thresh ({}) must be smaller than occupied_thresh ({})",
                    raw.free_thresh, raw.occupied_thresh
                ),
            ));
        }
        let negate = match raw.negate {
            NegateValue::Int(n) => n != 0,
            NegateValue::Bool(b) => b,
        };
        Ok(MapMeta {
            image: PathBuf::from(raw.image),
            mode,
            resolution_m: raw.resolution,
            origin: Pose2::new(x_m, y_m, yaw_rad),
            negate,
            occupied_thresh: raw.occupied_thresh,
            free_thresh: raw.free_thresh,
        })
    }

    /// The image file: relative paths are resolved against the YAML's folder (as Nav2 does).
    pub fn image_path(&self, yaml_path: &Path) -> PathBuf {
        if self.image.is_absolute() {
            return self.image.clone();
        }
        match yaml_path.parent() {
            Some(dir) => dir.join(&self.image),
            None => self.image.clone(),
        }
    }

    /// The YAML text, keys in map_saver's order. Floats are written in Rust's
    /// shortest round-trip form (Nav2 rounds to 3 digits; we keep every bit so a
    /// saved map reloads with the same origin).
    pub fn to_yaml(&self) -> String {
        // The image name is quoted so names with spaces or YAML punctuation survive.
        let image = serde_json::to_string(&self.image.to_string_lossy()).unwrap_or_default();
        format!(
            "image: {image}\nmode: {}\nresolution: {:?}\norigin: [{:?}, {:?}, {:?}]\nnegate: {}\noccupied_thresh: {:?}\nfree_thresh: {:?}\n",
            self.mode.as_str(),
            self.resolution_m,
            self.origin.x_m,
            self.origin.y_m,
            self.origin.yaw_rad,
            u8::from(self.negate),
            self.occupied_thresh,
            self.free_thresh,
        )
    }
}

/// 1-based (line, column) of a top-level `key:` in YAML text, for error locations.
pub fn find_key(text: &str, key: &str) -> Option<(usize, usize)> {
    text.lines().enumerate().find_map(|(i, line)| {
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        let rest = trimmed
            .strip_prefix(key)
            .or_else(|| trimmed.strip_prefix(&format!("\"{key}\"")))
            .or_else(|| trimmed.strip_prefix(&format!("'{key}'")))?;
        rest.trim_start()
            .starts_with(':')
            .then_some((i + 1, indent + 1))
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;

    const TESTMAP: &str = "image: \"testmap.png\"\nresolution: 0.1\norigin: [2.0, 3.0, 1.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\nmode: \"trinary\"\n";

    fn parse(text: &str) -> Result<MapMeta, MapError> {
        MapMeta::parse(text, Path::new("m.yaml"))
    }

    #[test]
    fn parses_nav2_testmap() {
        let m = parse(TESTMAP).unwrap();
        assert_eq!(m.image, PathBuf::from("testmap.png"));
        assert_eq!(m.mode, MapMode::Trinary);
        assert_eq!(m.resolution_m, 0.1);
        assert_eq!(m.origin, Pose2::new(2.0, 3.0, 1.0));
        assert!(!m.negate);
        assert_eq!((m.occupied_thresh, m.free_thresh), (0.65, 0.196));
    }

    #[test]
    fn mode_defaults_to_trinary_and_negate_accepts_bool_and_int() {
        let base = "image: a.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";
        for (negate, expected) in [
            ("negate: 1", true),
            ("negate: 0", false),
            ("negate: true", true),
            ("negate: false", false),
        ] {
            let m = parse(&format!("{base}{negate}\n")).unwrap();
            assert_eq!(m.mode, MapMode::Trinary);
            assert_eq!(m.negate, expected, "{negate}");
        }
        let m = parse(&format!("{base}negate: 0\nmode: Scale\n")).unwrap();
        assert_eq!(m.mode, MapMode::Scale);
    }

    #[test]
    fn yaml_type_error_has_line_and_column() {
        let text = "image: a.pgm\nresolution: fast\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";
        let err = parse(text).unwrap_err();
        assert_eq!(err.code(), "map::yaml");
        let (_, line, column) = err.location().unwrap();
        assert_eq!((line, column), (2, 13), "{err}");
    }

    #[test]
    fn syntax_error_has_line() {
        let err = parse("image: a.pgm\norigin: [0, 0\n").unwrap_err();
        assert_eq!(err.code(), "map::yaml");
        assert!(err.location().unwrap().1 >= 2, "{err}");
    }

    #[test]
    fn invalid_fields_name_field_and_line() {
        let cases = [
            ("resolution: 0.1", "resolution: 0", "resolution", 2),
            ("resolution: 0.1", "resolution: .nan", "resolution", 2),
            ("resolution: 0.1", "resolution: -0.1", "resolution", 2),
            ("free_thresh: 0.196", "free_thresh: 1.5", "free_thresh", 5),
            ("free_thresh: 0.196", "free_thresh: 0.7", "free_thresh", 5),
            (
                "occupied_thresh: 0.65",
                "occupied_thresh: -0.1",
                "occupied_thresh",
                4,
            ),
            ("[2.0, 3.0, 1.0]", "[2.0, 3.0]", "origin", 3),
            ("[2.0, 3.0, 1.0]", "[2.0, .inf, 1.0]", "origin", 3),
            ("\"trinary\"", "ternary", "mode", 7),
            ("\"testmap.png\"", "\"\"", "image", 1),
        ];
        for (from, to, field, line) in cases {
            let err = parse(&TESTMAP.replace(from, to)).unwrap_err();
            match &err {
                MapError::InvalidField { field: f, .. } => assert_eq!(f, field, "{to}"),
                other => panic!("{to}: expected InvalidField, got {other}"),
            }
            assert_eq!(err.code(), "map::invalid-field");
            assert_eq!(err.location().unwrap().1, line, "{to}: {err}");
        }
    }

    #[test]
    fn missing_required_key_is_a_yaml_error() {
        let err = parse(&TESTMAP.replace("negate: 0\n", "")).unwrap_err();
        assert_eq!(err.code(), "map::yaml");
        assert!(err.to_string().contains("negate"), "{err}");
    }

    #[test]
    fn to_yaml_round_trips() {
        let m = MapMeta {
            image: PathBuf::from("my map.pgm"),
            mode: MapMode::Trinary,
            resolution_m: 0.05,
            origin: Pose2::new(-15.1, 0.1 + 0.2, -3.0),
            negate: false,
            occupied_thresh: 0.65,
            free_thresh: 0.196,
        };
        assert_eq!(parse(&m.to_yaml()).unwrap(), m);
    }

    #[test]
    fn image_path_resolves_relative_to_yaml_folder() {
        let m = parse(TESTMAP).unwrap();
        assert_eq!(
            m.image_path(Path::new("maps/site/map.yaml")),
            PathBuf::from("maps/site/testmap.png")
        );
        let abs = parse(&TESTMAP.replace("\"testmap.png\"", "/data/x.pgm")).unwrap();
        assert_eq!(
            abs.image_path(Path::new("maps/site/map.yaml")),
            PathBuf::from("/data/x.pgm")
        );
    }
}
