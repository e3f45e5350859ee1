//! Typed views of OUR metadata inside Nav2 Route Server properties (docs/design.md §3;
//! the stored shapes and why: `docs/route-graph-format.md`).
//!
//! Nav2 keeps arbitrary `metadata` objects on nodes and edges; we store ours
//! there so Nav2 tools keep reading the file. Nav2's loader takes numbers,
//! booleans, strings, arrays of those and nested objects of the same, so every
//! field below is one of those. Shapes (all fields optional):
//!
//! ```json
//! node: "properties": { "id": 3, "metadata": { "name": "cardiology" } }
//! edge: "properties": { "id": 10, "startid": 3, "endid": 4, "metadata": {
//!   "environment": "indoor",                 // "indoor" | "outdoor"
//!   "speed_limit_mps": 0.8,                  // > 0, finite
//!   "cues": {                                // one column per field, one row per cue
//!     "kind": ["door", "stairs"],            // "door" | "stairs" | "crossing"
//!     "station_m": [3.2, 7.5],               // along this edge, 0 ..= edge length
//!     "text": ["automatic double door", ""]  // optional column; "" = no text
//!   },
//!   "recorded_at": "2026-03-01T10:22:31Z",   // RFC 3339, kept as text
//!   "map_sha256": "<64 hex digits>",         // SHA-256 of the map image recorded on
//!   "localization_quality": { "min": 0.71, "mean": 0.93 },  // both in [0, 1]
//!   "provenance": "drawn by generator"       // who made the edge
//! } }
//! ```
//!
//! Older files hold `cues` as an array of `{kind, station_m, text?}` objects,
//! which Nav2's loader refuses; they are still read, and an edge that comes in
//! with them is rewritten to the columns above, so a saved file never has them.
//!
//! A node without `name` is a junction. Nav2's own `speed_limit` (a fraction
//! in its AdjustSpeedLimit operation) is left alone; ours is `speed_limit_mps`.
//! These are validated when a graph is loaded or an edge added, so the
//! accessors return `None` only for an absent field.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::{RouteEdge, RouteNode};

/// Tolerance for a cue station beyond the edge's end (recording jitter).
const CUE_STATION_SLACK_M: f64 = 1e-6;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Environment {
    Indoor,
    Outdoor,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CueKind {
    Door,
    Stairs,
    Crossing,
}

impl CueKind {
    /// The name stored in files.
    pub fn as_str(self) -> &'static str {
        match self {
            CueKind::Door => "door",
            CueKind::Stairs => "stairs",
            CueKind::Crossing => "crossing",
        }
    }
}

/// A cue point on an edge, e.g. a door 3.2 m after the edge's start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CueAnnotation {
    pub kind: CueKind,
    /// Arc length along this edge's polyline.
    pub station_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
}

/// Localization quality while the edge was recorded, in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalizationQuality {
    pub min: f64,
    pub mean: f64,
}

fn metadata(properties: &Map<String, Value>) -> Option<&Map<String, Value>> {
    properties.get("metadata")?.as_object()
}

impl RouteNode {
    /// POI name (`metadata.name`), `None` for a junction.
    pub fn name(&self) -> Option<&str> {
        metadata(&self.properties)?.get("name")?.as_str()
    }

    /// The POI's heading (`metadata.yaw_deg`, the way the robot leaves it),
    /// radians; `None` when the POI has none or it is not a finite number.
    pub fn yaw_rad(&self) -> Option<f64> {
        let deg = metadata(&self.properties)?.get("yaw_deg")?.as_f64()?;
        deg.is_finite().then(|| deg.to_radians())
    }
}

impl RouteEdge {
    fn meta(&self, key: &str) -> Option<&Value> {
        metadata(&self.properties)?.get(key)
    }

    fn meta_as<T: for<'de> Deserialize<'de>>(&self, key: &str) -> Option<T> {
        serde_json::from_value(self.meta(key)?.clone()).ok()
    }

    pub fn environment(&self) -> Option<Environment> {
        self.meta_as("environment")
    }

    pub fn speed_limit_mps(&self) -> Option<f64> {
        self.meta("speed_limit_mps")?.as_f64()
    }

    /// Cue annotations sorted by station (empty if none); stations that tie
    /// keep their order in the file.
    pub fn cues(&self) -> Vec<CueAnnotation> {
        let mut cues = self
            .meta("cues")
            .and_then(|v| parse_cues(v).ok())
            .unwrap_or_default();
        cues.sort_by(|a, b| a.station_m.total_cmp(&b.station_m));
        cues
    }

    pub fn recorded_at(&self) -> Option<&str> {
        self.meta("recorded_at")?.as_str()
    }

    pub fn map_sha256(&self) -> Option<&str> {
        self.meta("map_sha256")?.as_str()
    }

    pub fn localization_quality(&self) -> Option<LocalizationQuality> {
        self.meta_as("localization_quality")
    }

    /// Who made the edge (`metadata.provenance`), e.g. `"drawn by generator"`.
    pub fn generated_by(&self) -> Option<&str> {
        self.meta("provenance")?.as_str()
    }
}

/// A metadata field that failed validation: `(field, message)`.
pub(crate) type FieldProblem = (String, String);

fn problem(field: &str, message: impl Into<String>) -> FieldProblem {
    (field.to_owned(), message.into())
}

/// Checks node metadata: `name`, if present, is a non-empty string.
pub(crate) fn validate_node_metadata(properties: &Map<String, Value>) -> Result<(), FieldProblem> {
    match properties.get("metadata") {
        None => return Ok(()),
        Some(Value::Object(_)) => {}
        Some(_) => return Err(problem("", "expected an object")),
    }
    match metadata(properties).and_then(|m| m.get("name")) {
        None => Ok(()),
        Some(Value::String(s)) if !s.is_empty() => Ok(()),
        Some(_) => Err(problem("name", "expected a non-empty string (a POI name)")),
    }
}

/// Checks our edge metadata fields (others are Nav2's or a user's and are kept as is).
pub(crate) fn validate_edge_metadata(
    properties: &Map<String, Value>,
    length_m: f64,
) -> Result<(), FieldProblem> {
    let meta = match properties.get("metadata") {
        None => return Ok(()),
        Some(Value::Object(m)) => m,
        Some(_) => return Err(problem("", "expected an object")),
    };
    for (key, value) in meta {
        match key.as_str() {
            "environment" => {
                serde_json::from_value::<Environment>(value.clone())
                    .map_err(|_| problem(key, "expected \"indoor\" or \"outdoor\""))?;
            }
            "speed_limit_mps" => match value.as_f64() {
                Some(v) if v.is_finite() && v > 0.0 => {}
                _ => return Err(problem(key, "expected a positive number of m/s")),
            },
            "cues" => {
                let cues = parse_cues(value).map_err(|e| problem(key, e))?;
                for cue in &cues {
                    if !(cue.station_m >= 0.0 && cue.station_m <= length_m + CUE_STATION_SLACK_M) {
                        return Err(problem(
                            key,
                            format!(
                                "cue station {} m is outside the edge (0 ..= {length_m:.3} m)",
                                cue.station_m
                            ),
                        ));
                    }
                }
            }
            "recorded_at" | "provenance" if !value.is_string() => {
                return Err(problem(key, "expected a string"));
            }
            "map_sha256" => match value.as_str() {
                Some(s) if s.len() == 64 && s.bytes().all(|b| b.is_ascii_hexdigit()) => {}
                _ => return Err(problem(key, "expected 64 hexadecimal digits")),
            },
            "localization_quality" => {
                let q: LocalizationQuality =
                    serde_json::from_value(value.clone()).map_err(|e| {
                        problem(
                            key,
                            format!("expected {{\"min\": number, \"mean\": number}}: {e}"),
                        )
                    })?;
                if !((0.0..=1.0).contains(&q.min) && (0.0..=1.0).contains(&q.mean)) {
                    return Err(problem(key, "min and mean must be in [0, 1]"));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// The stored shape of a list of cues: an object of equal-length columns
/// (`kind`, `station_m`, and `text` when any cue has one, `""` for none),
/// in the given order. See `docs/route-graph-format.md`.
pub fn cues_value(cues: &[CueAnnotation]) -> Value {
    let mut columns = Map::new();
    columns.insert(
        "kind".into(),
        cues.iter().map(|c| Value::from(c.kind.as_str())).collect(),
    );
    columns.insert(
        "station_m".into(),
        cues.iter().map(|c| Value::from(c.station_m)).collect(),
    );
    if cues.iter().any(|c| c.text.is_some()) {
        columns.insert(
            "text".into(),
            cues.iter()
                .map(|c| Value::from(c.text.as_deref().unwrap_or_default()))
                .collect(),
        );
    }
    Value::Object(columns)
}

/// Reads `metadata.cues` in either shape (columns, or the older array of
/// objects), in stored order. An empty text is no text in both shapes.
pub fn parse_cues(value: &Value) -> Result<Vec<CueAnnotation>, String> {
    let mut cues = match value {
        Value::Object(columns) => parse_cue_columns(columns)?,
        Value::Array(_) => serde_json::from_value::<Vec<CueAnnotation>>(value.clone())
            .map_err(|e| format!("expected {COLUMNS_SHAPE} (or the older [{{\"kind\", \"station_m\", \"text\"?}}, …]): {e}"))?,
        _ => return Err(format!("expected {COLUMNS_SHAPE}")),
    };
    for cue in &mut cues {
        if cue.text.as_deref() == Some("") {
            cue.text = None;
        }
    }
    Ok(cues)
}

const COLUMNS_SHAPE: &str = "{\"kind\": [\"door\"|\"stairs\"|\"crossing\", …], \"station_m\": [number, …], \"text\"?: [string, …]}";

fn parse_cue_columns(columns: &Map<String, Value>) -> Result<Vec<CueAnnotation>, String> {
    if let Some(other) = columns
        .keys()
        .find(|k| !matches!(k.as_str(), "kind" | "station_m" | "text"))
    {
        return Err(format!(
            "unknown cue column `{other}`: expected {COLUMNS_SHAPE}"
        ));
    }
    let column = |name: &str| -> Result<Option<&Vec<Value>>, String> {
        match columns.get(name) {
            None => Ok(None),
            Some(Value::Array(a)) => Ok(Some(a)),
            Some(_) => Err(format!("cue column `{name}` must be an array")),
        }
    };
    let (Some(kinds), Some(stations)) = (column("kind")?, column("station_m")?) else {
        return Err(format!(
            "cues need the columns `kind` and `station_m`: expected {COLUMNS_SHAPE}"
        ));
    };
    let texts = column("text")?;
    let rows = kinds.len();
    if stations.len() != rows || texts.is_some_and(|t| t.len() != rows) {
        return Err(format!(
            "cue columns differ in length (kind {rows}, station_m {}{}): one entry per cue in each",
            stations.len(),
            texts.map_or_else(String::new, |t| format!(", text {}", t.len()))
        ));
    }
    (0..rows)
        .map(|i| {
            let kind: CueKind = serde_json::from_value(kinds[i].clone()).map_err(|_| {
                format!(
                    "cue {i}: kind must be \"door\", \"stairs\" or \"crossing\", found {}",
                    kinds[i]
                )
            })?;
            let station_m = stations[i].as_f64().ok_or_else(|| {
                format!("cue {i}: station_m must be a number, found {}", stations[i])
            })?;
            let text = match texts.map(|t| &t[i]) {
                None => None,
                Some(Value::String(s)) => Some(s.clone()),
                Some(other) => {
                    return Err(format!("cue {i}: text must be a string, found {other}"));
                }
            };
            Ok(CueAnnotation {
                kind,
                station_m,
                text,
            })
        })
        .collect()
}

/// Rewrites `metadata.cues` held in the older array shape to the columns
/// (after validation, so it parses).
pub(crate) fn normalize_edge_metadata(properties: &mut Map<String, Value>) {
    let Some(Value::Object(meta)) = properties.get_mut("metadata") else {
        return;
    };
    if let Some(cues) = meta.get_mut("cues")
        && cues.is_array()
        && let Ok(parsed) = parse_cues(cues)
    {
        *cues = cues_value(&parsed);
    }
}
