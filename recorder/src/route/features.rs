//! Edits of the route graph at the GeoJSON feature level, so a commit and its
//! undo control the feature order and undo restores the file exactly
//! (`RouteGraph::remove_edge` swaps the last edge into the gap, and the graph
//! has no node removal).

use budde_core::planning::routes::RouteGraph;
use serde_json::{Map, Value, json};

use super::RecorderError;
use super::build::{NewNode, RecordedEdge, RecordedRoute};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FeatureKind {
    Node,
    Edge,
}

/// Whether a feature is a node or an edge, and its id.
pub(crate) fn feature_id(feature: &Value) -> Option<(FeatureKind, u64)> {
    let kind = match feature.pointer("/geometry/type")?.as_str()? {
        "Point" => FeatureKind::Node,
        "LineString" | "MultiLineString" => FeatureKind::Edge,
        _ => return None,
    };
    Some((kind, feature.pointer("/properties/id")?.as_u64()?))
}

/// The graph's collection members and its features, in file order.
pub(crate) fn split(graph: &RouteGraph) -> Result<(Map<String, Value>, Vec<Value>), RecorderError> {
    let bad = |message: String| RecorderError::BadFile {
        path: "<route graph>".into(),
        line: 0,
        message,
    };
    let root: Value = serde_json::from_str(&graph.to_string()).map_err(|e| bad(e.to_string()))?;
    let Value::Object(mut members) = root else {
        return Err(bad("the graph did not serialize to an object".into()));
    };
    let features = match members.remove("features") {
        Some(Value::Array(f)) => f,
        _ => Vec::new(),
    };
    Ok((members, features))
}

/// Parses members + features back into a graph (full validation).
pub(crate) fn join(
    mut members: Map<String, Value>,
    features: Vec<Value>,
) -> Result<RouteGraph, RecorderError> {
    members.insert("features".into(), Value::Array(features));
    let text = Value::Object(members).to_string();
    Ok(RouteGraph::from_str(&text, "<edited route graph>")?)
}

pub(crate) fn node_feature(node: &NewNode) -> Value {
    let mut properties = Map::new();
    properties.insert("id".into(), node.id.into());
    if let Some(name) = &node.name {
        properties.insert("metadata".into(), json!({ "name": name }));
    }
    json!({
        "type": "Feature",
        "geometry": { "type": "Point", "coordinates": [node.position.x, node.position.y] },
        "properties": properties,
    })
}

pub(crate) fn edge_feature(edge: &RecordedEdge) -> Value {
    let coordinates: Vec<[f64; 2]> = edge.polyline.iter().map(|p| [p.x, p.y]).collect();
    json!({
        "type": "Feature",
        "geometry": { "type": "LineString", "coordinates": coordinates },
        "properties": {
            "id": edge.id,
            "startid": edge.start_id,
            "endid": edge.end_id,
            "metadata": edge.metadata,
        },
    })
}

/// A feature a commit removed, with its index in the pre-commit feature list.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RemovedFeature {
    pub index: usize,
    pub feature: Value,
}

/// Applies `route` to `graph`, removing the edges `replaced_ids` first.
/// Returns the new graph and the removed features (ascending index).
pub(crate) fn apply(
    graph: &RouteGraph,
    route: &RecordedRoute,
    replaced_ids: &[u64],
) -> Result<(RouteGraph, Vec<RemovedFeature>), RecorderError> {
    let (members, features) = split(graph)?;
    let mut kept = Vec::with_capacity(features.len() + route.new_nodes.len() + route.edges.len());
    let mut removed = Vec::new();
    for (index, feature) in features.into_iter().enumerate() {
        match feature_id(&feature) {
            Some((FeatureKind::Edge, id)) if replaced_ids.contains(&id) => {
                removed.push(RemovedFeature { index, feature });
            }
            _ => kept.push(feature),
        }
    }
    kept.extend(route.new_nodes.iter().map(node_feature));
    kept.extend(route.edges.iter().map(edge_feature));
    Ok((join(members, kept)?, removed))
}

/// Reverses [`apply`]: drops the added nodes and edges, puts the removed
/// features back where they were.
pub(crate) fn revert(
    graph: &RouteGraph,
    added_node_ids: &[u64],
    added_edge_ids: &[u64],
    removed: &[RemovedFeature],
) -> Result<RouteGraph, RecorderError> {
    let (members, features) = split(graph)?;
    let mut kept: Vec<Value> = features
        .into_iter()
        .filter(|f| match feature_id(f) {
            Some((FeatureKind::Node, id)) => !added_node_ids.contains(&id),
            Some((FeatureKind::Edge, id)) => !added_edge_ids.contains(&id),
            None => true,
        })
        .collect();
    let mut removed = removed.to_vec();
    removed.sort_by_key(|r| r.index);
    for r in removed {
        let at = r.index.min(kept.len());
        kept.insert(at, r.feature);
    }
    join(members, kept)
}
