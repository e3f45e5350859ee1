//! Choosing the recorded edge's end nodes: snapping to existing POIs and
//! junctions within the snap radius, or new named nodes (docs/design.md §3 "Route graph").

use budde_core::geom::Vec2;
use budde_core::planning::routes::RouteGraph;

use super::{EndPoint, RecorderError, StartPoint};

/// A node the edge attaches to.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeChoice {
    Existing {
        id: u64,
        position: Vec2,
    },
    New {
        position: Vec2,
        name: Option<String>,
    },
}

impl NodeChoice {
    pub fn position(&self) -> Vec2 {
        match self {
            Self::Existing { position, .. } | Self::New { position, .. } => *position,
        }
    }
}

/// The node nearest to `p` (lowest id on a tie, for determinism) and its distance.
pub fn nearest_node(graph: &RouteGraph, p: Vec2) -> Option<(u64, Vec2, f64)> {
    graph
        .nodes()
        .map(|n| (n.id, n.position, (n.position - p).norm()))
        .min_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)))
}

fn within(graph: &RouteGraph, p: Vec2, radius_m: f64) -> Option<NodeChoice> {
    nearest_node(graph, p)
        .filter(|&(_, _, d)| d <= radius_m)
        .map(|(id, position, _)| NodeChoice::Existing { id, position })
}

fn existing(graph: &RouteGraph, id: u64) -> Result<NodeChoice, RecorderError> {
    graph
        .node_by_id(id)
        .map(|n| NodeChoice::Existing {
            id,
            position: n.position,
        })
        .ok_or(RecorderError::UnknownNode { id })
}

/// A POI called `name`: the existing one if within the radius, an error if it
/// is elsewhere (names are unique), else a new POI at `p`.
fn named_poi(
    graph: &RouteGraph,
    name: &str,
    p: Vec2,
    radius_m: f64,
) -> Result<NodeChoice, RecorderError> {
    match graph.node_by_name(name) {
        Some(node) => {
            let distance_m = (node.position - p).norm();
            if distance_m <= radius_m {
                Ok(NodeChoice::Existing {
                    id: node.id,
                    position: node.position,
                })
            } else {
                Err(RecorderError::DuplicatePoi {
                    name: name.to_owned(),
                    id: node.id,
                    distance_m,
                })
            }
        }
        None => Ok(NodeChoice::New {
            position: p,
            name: Some(name.to_owned()),
        }),
    }
}

/// Checks a start point that names a node, before any pose arrives.
pub fn check_start(graph: &RouteGraph, start: &StartPoint) -> Result<(), RecorderError> {
    match start {
        StartPoint::ExistingNode(id) => existing(graph, *id).map(|_| ()),
        StartPoint::ExistingPoi(name) => graph
            .node_by_name(name)
            .map(|_| ())
            .ok_or_else(|| RecorderError::UnknownPoi { name: name.clone() }),
        StartPoint::NewPoi(_) | StartPoint::Auto => Ok(()),
    }
}

/// The start node for a recording whose first pose is at `first`.
pub fn resolve_start(
    graph: &RouteGraph,
    start: &StartPoint,
    first: Vec2,
    radius_m: f64,
) -> Result<NodeChoice, RecorderError> {
    match start {
        StartPoint::ExistingNode(id) => existing(graph, *id),
        StartPoint::ExistingPoi(name) => {
            let node = graph
                .node_by_name(name)
                .ok_or_else(|| RecorderError::UnknownPoi { name: name.clone() })?;
            existing(graph, node.id)
        }
        StartPoint::NewPoi(name) => named_poi(graph, name, first, radius_m),
        StartPoint::Auto => Ok(within(graph, first, radius_m).unwrap_or(NodeChoice::New {
            position: first,
            name: None,
        })),
    }
}

/// The end node for a recording whose last pose is at `last`.
pub fn resolve_end(
    graph: &RouteGraph,
    end: &EndPoint,
    last: Vec2,
    radius_m: f64,
) -> Result<NodeChoice, RecorderError> {
    match end {
        EndPoint::Snap => {
            within(graph, last, radius_m).ok_or_else(|| RecorderError::NothingToSnap {
                radius_m,
                nearest: nearest_node(graph, last).map_or_else(
                    || "the graph has no nodes".to_owned(),
                    |(id, _, d)| format!("node {id} at {d:.2} m"),
                ),
            })
        }
        EndPoint::NewPoi(name) => named_poi(graph, name, last, radius_m),
        EndPoint::Junction => Ok(within(graph, last, radius_m).unwrap_or(NodeChoice::New {
            position: last,
            name: None,
        })),
    }
}
