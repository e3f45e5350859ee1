//! Schema of `maps/<site>/world.toml`, the simulator's world (docs/design.md §3 "World",
//! §5): ground regions, walls, objects, automatic doors and crowd sources.
//! Parsed with serde (unknown keys rejected), checked by [`WorldConfig::validate`],
//! and exported as JSON Schema (`schemars`) for editors.

use std::path::Path;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::error::{FieldIssue, WorldError, line_column};

/// A point in the map frame, metres: `[x_m, y_m]`.
pub type Point2 = [f64; 2];

/// The whole simulated world of one site.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorldConfig {
    /// Site name. Example: `name = "niguarda"`.
    pub name: String,
    /// Ground: default floor level and regions of other kinds.
    /// Example: `[ground]` / `height_m = 0.0`.
    #[serde(default)]
    pub ground: GroundConfig,
    /// Walls as polylines extruded to a height. Example:
    /// `[[walls]]` / `polyline = [[0.0, 0.0], [40.0, 0.0]]` / `height_m = 2.5` / `thickness_m = 0.2`.
    #[serde(default)]
    pub walls: Vec<WallConfig>,
    /// Objects (bollards, benches, counters) as circles or polygons with a height.
    /// Example: `[[objects]]` / `shape = "circle"` / `center = [20.0, 5.0]` / `radius_m = 0.1` / `height_m = 0.9`.
    #[serde(default)]
    pub objects: Vec<ObjectConfig>,
    /// Automatic sliding doors. Example: `[[doors]]` / `name = "entrance-doors"` / `a = [30.0, 10.0]` / `b = [32.0, 10.0]` / ...
    #[serde(default)]
    pub doors: Vec<DoorConfig>,
    /// Crowd sources for the pedestrian simulation. Example: `[[crowd.flows]]` / `name = "cashiers-queue"` / ...
    #[serde(default)]
    pub crowd: CrowdConfig,
}

/// Ground: a default floor level and polygonal regions with their own kind and level.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GroundConfig {
    /// Default floor level, metres. Example: `height_m = 0.0`.
    #[serde(default)]
    pub height_m: f64,
    /// Regions of grass, step-down stairs or floor at another level; a later
    /// region overrides an earlier one where they overlap.
    /// Example: `[[ground.regions]]` / `kind = "grass"` / `polygon = [[10.0, 2.0], [60.0, 2.0], [60.0, 3.0]]`.
    #[serde(default)]
    pub regions: Vec<GroundRegionConfig>,
}

/// Kind of a ground region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum GroundKind {
    /// Walkable grass (the paper's grass-edged sidewalk). Example: `kind = "grass"`.
    Grass,
    /// A step of descending stairs, below the floor. Example: `kind = "step_down"`.
    StepDown,
    /// Plain floor at another level. Example: `kind = "floor"`.
    Floor,
}

/// One polygonal ground region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GroundRegionConfig {
    /// Kind of ground. Example: `kind = "step_down"`.
    pub kind: GroundKind,
    /// Outline, at least 3 points, metres. Example: `polygon = [[10.0, 2.0], [60.0, 2.0], [60.0, 3.0], [10.0, 3.0]]`.
    pub polygon: Vec<Point2>,
    /// Ground level inside, metres (step_down: e.g. -0.17, -0.34 for successive
    /// steps). Example: `height_m = -0.17`.
    #[serde(default)]
    pub height_m: f64,
}

/// A wall: a polyline extruded to `height_m` with `thickness_m`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WallConfig {
    /// Centre line, at least 2 points, metres. Example: `polyline = [[0.0, 0.0], [40.0, 0.0], [40.0, 30.0]]`.
    pub polyline: Vec<Point2>,
    /// Height above the ground, metres (> 0). Example: `height_m = 2.5`.
    pub height_m: f64,
    /// Thickness, metres (> 0). Example: `thickness_m = 0.2`.
    pub thickness_m: f64,
}

/// Shape of an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ObjectShape {
    /// A vertical cylinder: needs `center` and `radius_m`. Example: `shape = "circle"`.
    Circle,
    /// A vertical prism: needs `polygon`. Example: `shape = "polygon"`.
    Polygon,
}

/// A static object extruded to a height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObjectConfig {
    /// Circle or polygon. Example: `shape = "circle"`.
    pub shape: ObjectShape,
    /// Centre of a circle, metres. Example: `center = [20.0, 5.0]`.
    #[serde(default)]
    pub center: Option<Point2>,
    /// Radius of a circle, metres (> 0). Example: `radius_m = 0.1`.
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Outline of a polygon, at least 3 points (omit for circles).
    /// Example: `polygon = [[1.0, 1.0], [2.0, 1.0], [2.0, 1.5]]`.
    #[serde(default)]
    pub polygon: Vec<Point2>,
    /// Height above the ground, metres (> 0). Example: `height_m = 0.9`.
    pub height_m: f64,
    /// Free label for logs and the TUI. Example: `label = "bollard"`.
    #[serde(default)]
    pub label: String,
}

/// An automatic sliding door: two panels meeting at the centre of `a`–`b`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DoorConfig {
    /// Name, for logs and cues. Example: `name = "entrance-doors"`.
    pub name: String,
    /// One end of the door line, metres. Example: `a = [30.0, 10.0]`.
    pub a: Point2,
    /// Other end of the door line, metres. Example: `b = [32.0, 10.0]`.
    pub b: Point2,
    /// Panel height, metres (> 0). Example: `height_m = 2.2`.
    pub height_m: f64,
    /// Opens when any body is within this distance of the door's centre, metres (> 0).
    /// Example: `trigger_radius_m = 2.0`.
    pub trigger_radius_m: f64,
    /// Time to fully open or close, seconds (> 0). Example: `open_time_s = 1.0`.
    pub open_time_s: f64,
    /// Time the door stays open after the last body left the trigger radius,
    /// seconds (≥ 0). Example: `hold_open_s = 2.0`.
    pub hold_open_s: f64,
}

/// Crowd sources, consumed by the pedestrian simulation.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CrowdConfig {
    /// People flowing from a spawn box to a sink box. Example: `[[crowd.flows]]` / `rate_per_min = 6.0`.
    #[serde(default)]
    pub flows: Vec<CrowdFlowConfig>,
    /// People wandering inside a box. Example: `[[crowd.wanderers]]` / `count = 10`.
    #[serde(default)]
    pub wanderers: Vec<WandererConfig>,
}

/// A flow of pedestrians between two axis-aligned boxes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CrowdFlowConfig {
    /// Name. Example: `name = "cashiers-queue"`.
    pub name: String,
    /// Spawn area: two corners of an axis-aligned box, metres. Example: `from = [[50.0, 40.0], [52.0, 42.0]]`.
    pub from: [Point2; 2],
    /// Sink area: two corners of an axis-aligned box, metres. Example: `to = [[70.0, 40.0], [72.0, 42.0]]`.
    pub to: [Point2; 2],
    /// Spawn rate, people per minute (≥ 0). Example: `rate_per_min = 6.0`.
    pub rate_per_min: f64,
    /// Walking speed range `[min, max]`, m/s (0 ≤ min ≤ max). Example: `speed_mps = [0.8, 1.4]`.
    pub speed_mps: [f64; 2],
}

/// People wandering at random inside a box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WandererConfig {
    /// Two corners of the axis-aligned box, metres. Example: `area = [[45.0, 35.0], [60.0, 45.0]]`.
    pub area: [Point2; 2],
    /// Number of people. Example: `count = 10`.
    pub count: u32,
    /// Walking speed range `[min, max]`, m/s (0 ≤ min ≤ max). Example: `speed_mps = [0.3, 1.0]`.
    pub speed_mps: [f64; 2],
}

impl WorldConfig {
    /// Reads, parses and validates a world file.
    pub fn load(path: &Path) -> Result<WorldConfig, WorldError> {
        let text = crate::limits::read_to_string_bounded(path, crate::limits::MAX_CONFIG_BYTES)
            .map_err(|source| WorldError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        Self::from_toml_str(&text).map_err(|e| match e {
            WorldError::Parse {
                line,
                column,
                message,
                ..
            } => WorldError::Parse {
                path: path.to_path_buf(),
                line,
                column,
                message,
            },
            WorldError::Invalid { issues, .. } => WorldError::Invalid {
                path: Some(path.to_path_buf()),
                issues,
            },
            other => other,
        })
    }

    /// Parses and validates world TOML text; validation issues carry the
    /// line and column of the rejected field.
    pub fn from_toml_str(text: &str) -> Result<WorldConfig, WorldError> {
        let config = Self::parse(text)?;
        config.validate().map_err(|mut issues| {
            for issue in &mut issues {
                issue.location = field_offset(text, &issue.field).map(|o| line_column(text, o));
            }
            WorldError::Invalid { path: None, issues }
        })?;
        Ok(config)
    }

    /// Parses world TOML text (no validation); errors carry line and column.
    pub fn parse(text: &str) -> Result<WorldConfig, WorldError> {
        toml::from_str(text).map_err(|e: toml::de::Error| {
            let (line, column) = e
                .span()
                .map_or((0, 0), |span| line_column(text, span.start));
            WorldError::Parse {
                path: std::path::PathBuf::from("<world.toml>"),
                line,
                column,
                message: with_suggestion(e.message().trim()),
            }
        })
    }

    /// Checks every value's domain; returns all issues, each naming its field.
    /// The single-field bounds come from `config::rules::WORLD` (the table the
    /// JSON Schema is written from, docs/config-value-rules.md); what ties
    /// fields together, and the finiteness of coordinates, is checked here.
    pub fn validate(&self) -> Result<(), Vec<FieldIssue>> {
        use crate::config::rules;
        let mut v = Validator::default();
        match rules::as_toml(self) {
            Some(file) => {
                for broken in rules::violations(rules::WORLD, &file) {
                    v.issue(&broken.bracketed(), &rule_reason(&broken));
                }
            }
            None => v.issue("", "the world's values could not be checked"),
        }
        for (i, r) in self.ground.regions.iter().enumerate() {
            v.polygon_shape(&format!("ground.regions[{i}].polygon"), &r.polygon);
        }
        for (i, w) in self.walls.iter().enumerate() {
            v.finite_points(&format!("walls[{i}].polyline"), &w.polyline);
        }
        for (i, o) in self.objects.iter().enumerate() {
            let f = format!("objects[{i}]");
            match o.shape {
                ObjectShape::Circle => {
                    match o.center {
                        Some(c) => v.finite_points(&format!("{f}.center"), &[c]),
                        None => v.issue(&format!("{f}.center"), "a circle needs `center = [x, y]`"),
                    }
                    if o.radius_m.is_none() {
                        v.issue(&format!("{f}.radius_m"), "a circle needs `radius_m`");
                    }
                    if !o.polygon.is_empty() {
                        v.issue(
                            &format!("{f}.polygon"),
                            "a circle takes no polygon: omit it",
                        );
                    }
                }
                ObjectShape::Polygon => {
                    // Only a polygon object needs a polygon: a rule on the shape, not one field.
                    v.points(&format!("{f}.polygon"), &o.polygon, 3);
                    v.polygon_shape(&format!("{f}.polygon"), &o.polygon);
                    if o.center.is_some() || o.radius_m.is_some() {
                        v.issue(
                            &format!("{f}.center"),
                            "a polygon takes no center/radius_m: omit them",
                        );
                    }
                }
            }
        }
        for (i, d) in self.doors.iter().enumerate() {
            let f = format!("doors[{i}]");
            v.finite_points(&format!("{f}.a"), &[d.a]);
            v.finite_points(&format!("{f}.b"), &[d.b]);
            let len = (d.b[0] - d.a[0]).hypot(d.b[1] - d.a[1]);
            if len.is_finite() && len < 1e-3 {
                v.issue(&format!("{f}.b"), "door ends a and b must differ");
            }
        }
        for (i, fl) in self.crowd.flows.iter().enumerate() {
            let f = format!("crowd.flows[{i}]");
            v.finite_points(&format!("{f}.from"), &fl.from);
            v.finite_points(&format!("{f}.to"), &fl.to);
            v.speed_range(&format!("{f}.speed_mps"), fl.speed_mps);
        }
        let wanderers: u64 = self
            .crowd
            .wanderers
            .iter()
            .map(|w| u64::from(w.count))
            .sum();
        if wanderers > CROWD_TOTAL_MAX {
            v.issue(
                "crowd.wanderers",
                &format!("expected at most {CROWD_TOTAL_MAX} wanderers in all, got {wanderers} (docs/limits.md)"),
            );
        }
        for (i, w) in self.crowd.wanderers.iter().enumerate() {
            let f = format!("crowd.wanderers[{i}]");
            v.finite_points(&format!("{f}.area"), &w.area);
            v.speed_range(&format!("{f}.speed_mps"), w.speed_mps);
        }
        if v.issues.is_empty() {
            Ok(())
        } else {
            Err(v.issues)
        }
    }
}

/// The most wanderers of a world in all: each social-force step weighs every
/// pair of people, so the cost grows with the square of the crowd.
pub const CROWD_TOTAL_MAX: u64 = 1000;

/// How the simulator words a broken single-field rule.
fn rule_reason(v: &crate::config::rules::Violation) -> String {
    use crate::config::rules::{Bound, Broken};
    let x = crate::config::rules::shown_number(v.value);
    match (v.rule.bound, v.broken) {
        (Bound::Finite, _) => "expected a finite number".to_string(),
        (Bound::Positive, _) => format!("expected a finite number > 0, got {x}"),
        (Bound::NonNegative, _) => format!("expected a finite number ≥ 0, got {x}"),
        (Bound::MinItems(n), Broken::TooFew { len }) => {
            format!("expected at least {n} points, got {len}")
        }
        (Bound::MaxItems(n), Broken::TooMany { len }) => {
            format!("expected at most {n} entries, got {len} (docs/limits.md)")
        }
        (Bound::AtMost(max), _) => format!("expected at most {max}, got {x} (docs/limits.md)"),
        (Bound::Within(min, max), _) => {
            format!("expected a value within {min}–{max}, got {x} (docs/limits.md)")
        }
        (bound, _) => format!("expected a value within {bound:?}, got {x}"),
    }
}

#[derive(Default)]
struct Validator {
    issues: Vec<FieldIssue>,
}

impl Validator {
    fn issue(&mut self, field: &str, reason: &str) {
        self.issues.push(FieldIssue {
            field: field.to_string(),
            reason: reason.to_string(),
            location: None,
        });
    }

    fn points(&mut self, field: &str, pts: &[Point2], min_len: usize) {
        if pts.len() < min_len {
            self.issue(
                field,
                &format!("expected at least {min_len} points, got {}", pts.len()),
            );
        }
    }

    fn finite_points(&mut self, field: &str, pts: &[Point2]) {
        use crate::config::rules::COORDINATE_MAX_M;
        if pts.iter().flatten().any(|c| !c.is_finite()) {
            self.issue(field, "expected finite coordinates");
        } else if pts.iter().flatten().any(|c| c.abs() > COORDINATE_MAX_M) {
            self.issue(
                field,
                &format!("expected coordinates within ±{COORDINATE_MAX_M} m of the map origin (docs/limits.md)"),
            );
        }
    }

    /// Finite corners, and an area when there are enough of them to have one.
    fn polygon_shape(&mut self, field: &str, pts: &[Point2]) {
        self.finite_points(field, pts);
        if pts.len() >= 3 && polygon_area(pts).abs() < 1e-9 {
            self.issue(
                field,
                "polygon has zero area (collinear or repeated points)",
            );
        }
    }

    fn speed_range(&mut self, field: &str, range: [f64; 2]) {
        let [lo, hi] = range;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi) {
            self.issue(field, "expected [min, max] with 0 ≤ min ≤ max (m/s)");
        }
    }
}

/// Appends "did you mean `x`?" to serde's unknown-field message (cargo's
/// style), picking the expected key nearest in edit distance.
fn with_suggestion(message: &str) -> String {
    let Some(rest) = message.strip_prefix("unknown field `") else {
        return message.to_string();
    };
    let Some((unknown, expected)) = rest.split_once('`') else {
        return message.to_string();
    };
    let nearest = expected
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|k| (edit_distance(unknown, k), k))
        .min();
    match nearest {
        Some((d, key)) if d <= 3 => format!("{message}; did you mean `{key}`?"),
        _ => message.to_string(),
    }
}

/// Levenshtein distance (keys are short: the quadratic table is fine).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev.last().copied().unwrap_or(0)
}

/// Byte offset of a field path such as `ground.regions[0].polygon` in the
/// TOML text (the deepest part of the path that exists there).
fn field_offset(text: &str, field: &str) -> Option<usize> {
    let doc = toml_edit::Document::parse(text).ok()?;
    let mut item = doc.as_item();
    let mut found = None;
    for segment in field.split('.') {
        let (key, index) = match segment.split_once('[') {
            Some((k, rest)) => (k, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (segment, None),
        };
        let Some(next) = item.get(key) else { break };
        item = next;
        found = item.span().or(found);
        if let Some(i) = index {
            let Some(next) = item.get(i) else { break };
            item = next;
            found = item.span().or(found);
        }
    }
    found.map(|r| r.start)
}

/// Signed area by the shoelace formula (positive counter-clockwise).
pub(crate) fn polygon_area(pts: &[Point2]) -> f64 {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let [x0, y0] = pts[i];
            let [x1, y1] = pts[(i + 1) % n];
            x0 * y1 - x1 * y0
        })
        .sum::<f64>()
        * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_published_examples() {
        // Classic examples: kitten → sitting = 3, flaw → lawn = 2.
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("flaw", "lawn"), 2);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    #[test]
    fn unknown_key_message_suggests_nearest() {
        let msg = "unknown field `radius`, expected one of `shape`, `center`, `radius_m`";
        assert!(with_suggestion(msg).ends_with("did you mean `radius_m`?"));
        let far = "unknown field `zzzzzzzz`, expected one of `shape`, `center`";
        assert_eq!(with_suggestion(far), far);
    }
}
