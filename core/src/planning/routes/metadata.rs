//! Typed views of OUR metadata inside Nav2 Route Server properties (SPEC §3).
//!
//! Nav2 keeps arbitrary `metadata` objects on nodes and edges; we store ours
//! there so Nav2 tools keep reading the file. Shapes (all fields optional):
//!
//! ```json
//! node: "properties": { "id": 3, "metadata": { "name": "cardiology" } }
//! edge: "properties": { "id": 10, "startid": 3, "endid": 4, "metadata": {
//!   "environment": "indoor",                 // "indoor" | "outdoor"
//!   "speed_limit_mps": 0.8,                  // > 0, finite
//!   "cues": [ { "kind": "door",              // "door" | "stairs" | "crossing"
//!               "station_m": 3.2,            // along this edge, 0 ..= edge length
//!               "text": "automatic double door" } ],   // text optional
//!   "recorded_at": "2026-03-01T10:22:31Z",   // RFC 3339, kept as text
//!   "map_sha256": "<64 hex digits>",         // SHA-256 of the map image recorded on
//!   "localization_quality": { "min": 0.71, "mean": 0.93 },  // both in [0, 1]
//!   "provenance": "drawn by generator"       // who made the edge
//! } }
//! ```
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

    /// Cue annotations sorted by station (empty if none).
    pub fn cues(&self) -> Vec<CueAnnotation> {
        let mut cues: Vec<CueAnnotation> = self.meta_as("cues").unwrap_or_default();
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
                let cues: Vec<CueAnnotation> = serde_json::from_value(value.clone()).map_err(|e| {
                    problem(
                        key,
                        format!("expected [{{\"kind\": \"door\"|\"stairs\"|\"crossing\", \"station_m\": number, \"text\"?: string}}]: {e}"),
                    )
                })?;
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
