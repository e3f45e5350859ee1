//! Reading Nav2 Route Server GeoJSON (docs/design.md §3 "Route graph").
//!
//! Follows Nav2's `nav2_route` loader: Point features are nodes; LineString and
//! MultiLineString features are edges. Unlike Nav2 (which draws an edge as the
//! straight line between its nodes) we keep the edge's coordinates as its
//! recorded polyline; an edge with no coordinates (Nav2's saver writes none)
//! gets the straight line. MultiLineString parts are joined into one polyline
//! (a simplification: a multi-part edge is written back as one part).
//! Errors carry the file, line and column of the offending feature.

use std::collections::BTreeMap;
use std::path::Path;

use petgraph::graph::EdgeIndex;
use serde_json::Value;

use super::error::{ElementKind, Location, RouteError};
use super::locate::{FeatureMarks, locate_features};
use super::{ENDPOINT_TOLERANCE_M, EdgeGeometryKind, RouteEdge, RouteGraph, RouteNode};
use crate::geom::Vec2;

impl RouteGraph {
    /// Reads a route graph file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, RouteError> {
        let path = path.as_ref();
        let text = crate::limits::read_to_string_bounded(path, crate::limits::MAX_ROUTES_BYTES)
            .map_err(|e| RouteError::Io {
                path: path.display().to_string(),
                action: "read",
                message: e.to_string(),
            })?;
        Self::from_str(&text, &path.display().to_string())
    }

    /// Parses a route graph; `file` names the source in error locations.
    #[allow(clippy::should_implement_trait)] // FromStr cannot take the file name for messages.
    pub fn from_str(text: &str, file: &str) -> Result<Self, RouteError> {
        // Counted on the text, before a JSON tree of every feature is built.
        let marks = locate_features(text);
        if let Some(beyond) = marks.get(crate::limits::MAX_ROUTE_FEATURES) {
            return Err(RouteError::Schema {
                location: Some(Location::at_offset(file, text, beyond.start)),
                message: format!(
                    "the graph has {} features, more than the {} nodes and edges a route graph may have (docs/limits.md)",
                    marks.len(),
                    crate::limits::MAX_ROUTE_FEATURES
                ),
            });
        }
        let root: Value = serde_json::from_str(text).map_err(|e| RouteError::Json {
            location: Some(Location::at_line_column(file, text, e.line(), e.column())),
            message: e.to_string(),
        })?;
        let whole = || Location::at_offset(file, text, 0);
        let schema = |loc: Location, message: String| RouteError::Schema {
            location: Some(loc),
            message,
        };
        let Value::Object(mut members) = root else {
            return Err(schema(
                whole(),
                "expected a GeoJSON object at the top level".into(),
            ));
        };
        if let Some(t) = members.get("type")
            && t != "FeatureCollection"
        {
            return Err(schema(
                whole(),
                format!("expected \"type\": \"FeatureCollection\", found {t}"),
            ));
        }
        let Some(Value::Array(features)) = members.remove("features") else {
            return Err(schema(whole(), "expected a \"features\" array".into()));
        };
        let mut graph = RouteGraph {
            collection_members: members,
            ..RouteGraph::default()
        };
        let mut edges = Vec::new();
        // Nodes first, as Nav2 does, so an edge may precede its nodes in the file.
        for (i, feature) in features.into_iter().enumerate() {
            let mark = marks.get(i).cloned().unwrap_or_default();
            let at = |offset: usize| Location::at_offset(file, text, offset);
            match classify(feature, &mark, &at)? {
                Parsed::Node(node) => {
                    graph.insert_node(node).map_err(|e| locate(e, &mark, &at))?;
                }
                Parsed::Edge(edge) => edges.push((edge, mark)),
                Parsed::Other(value) => graph.other_features.push(value),
            }
        }
        // Where each edge's geometry is (by index, as ids may repeat), for warnings.
        let mut edge_offsets: BTreeMap<EdgeIndex, usize> = BTreeMap::new();
        let mut first_offset_of_id: BTreeMap<u64, usize> = BTreeMap::new();
        let mut warnings = Vec::new();
        for (mut edge, mark) in edges {
            let at = |offset: usize| Location::at_offset(file, text, offset);
            if edge.polyline.is_empty() {
                edge.polyline = implicit_polyline(&graph, &edge);
            }
            let id = edge.id;
            let index = graph
                .insert_edge(edge, true)
                .map_err(|e| locate(e, &mark, &at))?;
            if let Some(&first) = first_offset_of_id.get(&id) {
                warnings.push(RouteError::DuplicateEdgeId {
                    id,
                    first_line: Location::at_offset(file, text, first).line,
                    location: Some(at(mark.id_or_start())),
                });
            }
            first_offset_of_id.entry(id).or_insert(mark.id_or_start());
            edge_offsets.insert(index, mark.geometry.unwrap_or(mark.start));
        }
        warnings.extend(
            graph
                .endpoint_mismatches_by_index(ENDPOINT_TOLERANCE_M)
                .into_iter()
                .map(|(index, w)| {
                    let offset = edge_offsets.get(&index).copied().unwrap_or(0);
                    w.with_location(Location::at_offset(file, text, offset))
                }),
        );
        graph.warnings = warnings;
        Ok(graph)
    }
}

enum Parsed {
    Node(RouteNode),
    Edge(RouteEdge),
    Other(Value),
}

fn implicit_polyline(graph: &RouteGraph, edge: &RouteEdge) -> Vec<Vec2> {
    match (
        graph.node_by_id(edge.start_id),
        graph.node_by_id(edge.end_id),
    ) {
        (Some(a), Some(b)) => vec![a.position, b.position],
        // Leave it empty: insert_edge reports the missing node.
        _ => Vec::new(),
    }
}

/// Puts the location of the part of the feature the error is about on it.
fn locate(e: RouteError, mark: &FeatureMarks, at: &dyn Fn(usize) -> Location) -> RouteError {
    let offset = match &e {
        RouteError::MissingNode { end, .. } => match end {
            super::EdgeEnd::Start => mark.startid,
            super::EdgeEnd::End => mark.endid,
        }
        .unwrap_or_else(|| mark.id_or_start()),
        RouteError::BadGeometry { .. } => mark.geometry.unwrap_or(mark.start),
        RouteError::BadMetadata { field, .. } => mark.metadata_key_or_id(field),
        RouteError::DuplicateName { .. } => mark.metadata_key_or_id("name"),
        _ => mark.id_or_start(),
    };
    e.with_location(at(offset))
}

fn classify(
    feature: Value,
    mark: &FeatureMarks,
    at: &dyn Fn(usize) -> Location,
) -> Result<Parsed, RouteError> {
    let schema = |offset: usize, message: String| RouteError::Schema {
        location: Some(at(offset)),
        message,
    };
    let Value::Object(mut members) = feature else {
        return Err(schema(mark.start, "expected a Feature object".into()));
    };
    let geometry_type = members
        .get("geometry")
        .and_then(|g| g.get("type"))
        .and_then(Value::as_str)
        .map(str::to_owned);
    let kind = match geometry_type.as_deref() {
        Some("Point") => ElementKind::Node,
        Some("LineString" | "MultiLineString") => ElementKind::Edge,
        // A feature that names its ends is meant as an edge: any other
        // geometry is a mistake, not a feature to keep.
        other if names_ends(&members) => {
            let found = other.map_or_else(|| "none".to_string(), |t| format!("a {t}"));
            return Err(schema(
                mark.geometry.unwrap_or(mark.start),
                format!(
                    "a feature with properties.startid and endid is an edge: its geometry must be a LineString or MultiLineString, found {found}"
                ),
            ));
        }
        // Not part of the graph (Nav2 skips these too): keep verbatim.
        _ => return Ok(Parsed::Other(Value::Object(members))),
    };
    let Some(Value::Object(mut properties)) = members.remove("properties") else {
        return Err(schema(
            mark.start,
            "feature has no \"properties\" object".into(),
        ));
    };
    let geometry = members.remove("geometry").unwrap_or(Value::Null);
    members.remove("type");
    let mut take_id = |key: &str, offset: Option<usize>| -> Result<u64, RouteError> {
        let value = properties.remove(key);
        value.as_ref().and_then(Value::as_u64).ok_or_else(|| {
            schema(
                offset.unwrap_or(mark.start),
                match value {
                    None => format!("{kind} feature has no properties.{key}"),
                    Some(v) => {
                        format!("properties.{key} must be a non-negative integer, found {v}")
                    }
                },
            )
        })
    };
    let id = take_id("id", mark.id)?;
    let bad = |message: String| RouteError::BadGeometry {
        kind,
        id,
        message,
        location: Some(at(mark.geometry.unwrap_or(mark.start))),
    };
    let coordinates = geometry.get("coordinates");
    match kind {
        ElementKind::Node => {
            let position = coordinates
                .and_then(position)
                .ok_or_else(|| bad("a Point needs coordinates [x, y]".into()))?;
            if !near_origin(&[position]) {
                return Err(bad(beyond_message()));
            }
            Ok(Parsed::Node(RouteNode {
                id,
                position,
                properties,
                extra_members: members,
            }))
        }
        ElementKind::Edge => {
            let start_id = take_id("startid", mark.startid)?;
            let end_id = take_id("endid", mark.endid)?;
            let multi = geometry_type.as_deref() == Some("MultiLineString");
            let polyline = match coordinates {
                None | Some(Value::Null) => Some(Vec::new()),
                Some(c) if multi => multi_line(c),
                Some(c) => line(c),
            }
            .ok_or_else(|| bad("expected an array of [x, y] positions".into()))?;
            if polyline.len() == 1 {
                return Err(bad("a line needs at least two points".into()));
            }
            if !near_origin(&polyline) {
                return Err(bad(beyond_message()));
            }
            Ok(Parsed::Edge(RouteEdge {
                id,
                start_id,
                end_id,
                polyline,
                properties,
                geometry_kind: if multi {
                    EdgeGeometryKind::MultiLineString
                } else {
                    EdgeGeometryKind::LineString
                },
                extra_members: members,
            }))
        }
    }
}

/// Whether a feature's properties name an edge's two ends.
fn names_ends(members: &serde_json::Map<String, Value>) -> bool {
    members
        .get("properties")
        .and_then(Value::as_object)
        .is_some_and(|p| p.contains_key("startid") && p.contains_key("endid"))
}

/// Every point within [`crate::config::rules::COORDINATE_MAX_M`] of the map
/// origin on both axes: a site is a campus, and the clearance check walks an
/// edge cell by cell.
fn near_origin(points: &[Vec2]) -> bool {
    let max = crate::config::rules::COORDINATE_MAX_M;
    points.iter().all(|p| p.x.abs() <= max && p.y.abs() <= max)
}

fn beyond_message() -> String {
    format!(
        "coordinates beyond ±{} m of the map origin (docs/limits.md)",
        crate::config::rules::COORDINATE_MAX_M
    )
}

fn position(value: &Value) -> Option<Vec2> {
    let a = value.as_array()?;
    if a.len() < 2 {
        return None;
    }
    let (x, y) = (a[0].as_f64()?, a[1].as_f64()?);
    (x.is_finite() && y.is_finite()).then(|| Vec2::new(x, y))
}

fn line(value: &Value) -> Option<Vec<Vec2>> {
    value.as_array()?.iter().map(position).collect()
}

/// Joins the parts, dropping a part's first point when it repeats the previous end.
fn multi_line(value: &Value) -> Option<Vec<Vec2>> {
    let mut out: Vec<Vec2> = Vec::new();
    for part in value.as_array()? {
        for p in line(part)? {
            if out.last() != Some(&p) {
                out.push(p);
            }
        }
    }
    Some(out)
}
