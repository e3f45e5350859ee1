//! The route graph (docs/design.md §3 "Route graph", §4.8): POIs and junctions joined by
//! recorded, directional edges, stored as a Nav2 Route Server GeoJSON file.
//!
//! - Nodes are Point features with `properties.id`; edges are LineString (or
//!   MultiLineString, as Nav2 writes) features with `id`, `startid`, `endid`.
//!   Everything else in `properties` (Nav2's `frame`, `cost`, `overridable`,
//!   `operations`, any `metadata`) is kept verbatim for round trip, except
//!   our cues in the older array shape, rewritten to the shape Nav2's loader
//!   accepts; our own metadata is described and typed in [`metadata`], the
//!   file format in `docs/route-graph-format.md`.
//! - Coordinates are map-frame metres (Nav2 files say EPSG:3857 but mean the
//!   map frame); a third coordinate (z) is dropped.
//! - Edges are directional: a two-way corridor is two edges.
//! - Nav2 plans on `cost` when present; our shortest paths use the edge
//!   length (polyline arc length), because the mission plan is a walked
//!   distance. `cost` is kept but not used.

mod error;
mod geojson;
mod geojson_write;
mod locate;
pub mod metadata;
mod search;

use std::collections::BTreeMap;

use petgraph::graph::{DiGraph, EdgeIndex, NodeIndex};
use serde_json::{Map, Value};

use crate::geom::Vec2;

pub use error::{EdgeEnd, ElementKind, Location, RouteError};
pub use metadata::{CueAnnotation, CueKind, Environment, LocalizationQuality, cues_value};
pub use search::Route;

/// Polyline ends farther than this from their nodes are reported (warning).
pub const ENDPOINT_TOLERANCE_M: f64 = 0.05;

/// A POI or junction.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteNode {
    pub id: u64,
    pub position: Vec2,
    /// All feature properties except `id`, verbatim.
    pub properties: Map<String, Value>,
    /// Feature members other than `type`, `properties`, `geometry` (e.g. a feature-level `id`).
    pub extra_members: Map<String, Value>,
}

/// How an edge's geometry was written, so a round trip keeps Nav2's choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EdgeGeometryKind {
    #[default]
    LineString,
    MultiLineString,
}

/// A recorded, directional edge.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteEdge {
    pub id: u64,
    pub start_id: u64,
    pub end_id: u64,
    /// At least two points, from the start node towards the end node.
    pub polyline: Vec<Vec2>,
    /// All feature properties except `id`, `startid`, `endid` (incl. `cost`, `metadata`), verbatim.
    pub properties: Map<String, Value>,
    pub geometry_kind: EdgeGeometryKind,
    pub extra_members: Map<String, Value>,
}

impl RouteEdge {
    /// Arc length of the polyline.
    pub fn length_m(&self) -> f64 {
        polyline_length_m(&self.polyline)
    }
}

pub(crate) fn polyline_length_m(points: &[Vec2]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The route graph with id → index maps and the file's other top-level members.
#[derive(Debug, Clone, Default)]
pub struct RouteGraph {
    graph: DiGraph<RouteNode, RouteEdge>,
    node_index: BTreeMap<u64, NodeIndex>,
    edge_index: BTreeMap<u64, EdgeIndex>,
    name_index: BTreeMap<String, u64>,
    /// Top-level members other than `features` (`type`, `name`, `crs`, `date_generated`, …).
    pub collection_members: Map<String, Value>,
    /// Features that are neither nodes nor edges (e.g. a Polygon), kept verbatim.
    pub other_features: Vec<Value>,
    warnings: Vec<RouteError>,
}

impl RouteGraph {
    /// An empty graph named `name` (written as the collection's `name`, as Nav2 does).
    pub fn new(name: &str) -> Self {
        let mut members = Map::new();
        members.insert("type".into(), "FeatureCollection".into());
        members.insert("name".into(), name.into());
        members.insert(
            "crs".into(),
            serde_json::json!({ "type": "name", "properties": { "name": "urn:ogc:def:crs:EPSG::3857" } }),
        );
        Self {
            collection_members: members,
            ..Self::default()
        }
    }

    /// The underlying petgraph digraph (read only: edits go through the builder to keep the maps).
    pub fn graph(&self) -> &DiGraph<RouteNode, RouteEdge> {
        &self.graph
    }

    /// Warnings found on load (e.g. `routes::edge-endpoint-mismatch`), with locations.
    pub fn warnings(&self) -> &[RouteError] {
        &self.warnings
    }

    pub fn node_count(&self) -> usize {
        self.graph.node_count()
    }

    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// Adds a node; `name` makes it a POI. Errors: duplicate id or name, non-finite position.
    pub fn add_node(
        &mut self,
        id: u64,
        position: Vec2,
        name: Option<&str>,
    ) -> Result<NodeIndex, RouteError> {
        let mut properties = Map::new();
        if let Some(name) = name {
            properties.insert("metadata".into(), serde_json::json!({ "name": name }));
        }
        self.insert_node(RouteNode {
            id,
            position,
            properties,
            extra_members: Map::new(),
        })
    }

    /// Adds a directional edge with `metadata` (see [`metadata`] for our fields).
    pub fn add_edge(
        &mut self,
        id: u64,
        start_id: u64,
        end_id: u64,
        polyline: Vec<Vec2>,
        metadata: Map<String, Value>,
    ) -> Result<EdgeIndex, RouteError> {
        let mut properties = Map::new();
        if !metadata.is_empty() {
            properties.insert("metadata".into(), Value::Object(metadata));
        }
        self.insert_edge(
            RouteEdge {
                id,
                start_id,
                end_id,
                polyline,
                properties,
                geometry_kind: EdgeGeometryKind::LineString,
                extra_members: Map::new(),
            },
            false,
        )
    }

    pub(crate) fn insert_node(&mut self, node: RouteNode) -> Result<NodeIndex, RouteError> {
        let id = node.id;
        if self.node_index.contains_key(&id) {
            return Err(RouteError::DuplicateId {
                kind: ElementKind::Node,
                id,
                location: None,
            });
        }
        if !(node.position.x.is_finite() && node.position.y.is_finite()) {
            return Err(RouteError::BadGeometry {
                kind: ElementKind::Node,
                id,
                message: "position is not finite".into(),
                location: None,
            });
        }
        metadata::validate_node_metadata(&node.properties).map_err(|(field, message)| {
            RouteError::BadMetadata {
                kind: ElementKind::Node,
                id,
                field,
                message,
                location: None,
            }
        })?;
        if let Some(name) = node.name() {
            if let Some(&first_id) = self.name_index.get(name) {
                return Err(RouteError::DuplicateName {
                    name: name.to_owned(),
                    first_id,
                    id,
                    location: None,
                });
            }
            self.name_index.insert(name.to_owned(), id);
        }
        let index = self.graph.add_node(node);
        self.node_index.insert(id, index);
        Ok(index)
    }

    /// Inserts a validated edge. With `allow_duplicate_id` (Nav2 files) a
    /// repeated id is accepted: the id map keeps pointing at the first edge.
    pub(crate) fn insert_edge(
        &mut self,
        mut edge: RouteEdge,
        allow_duplicate_id: bool,
    ) -> Result<EdgeIndex, RouteError> {
        let id = edge.id;
        if !allow_duplicate_id && self.edge_index.contains_key(&id) {
            return Err(RouteError::DuplicateId {
                kind: ElementKind::Edge,
                id,
                location: None,
            });
        }
        let missing = |end, node_id| RouteError::MissingNode {
            edge_id: id,
            end,
            node_id,
            location: None,
        };
        let start = *self
            .node_index
            .get(&edge.start_id)
            .ok_or_else(|| missing(EdgeEnd::Start, edge.start_id))?;
        let end = *self
            .node_index
            .get(&edge.end_id)
            .ok_or_else(|| missing(EdgeEnd::End, edge.end_id))?;
        let bad_geometry = |message: &str| RouteError::BadGeometry {
            kind: ElementKind::Edge,
            id,
            message: message.into(),
            location: None,
        };
        if edge.polyline.len() < 2 {
            return Err(bad_geometry("a polyline needs at least two points"));
        }
        if !edge
            .polyline
            .iter()
            .all(|p| p.x.is_finite() && p.y.is_finite())
        {
            return Err(bad_geometry("polyline has a non-finite coordinate"));
        }
        metadata::validate_edge_metadata(&edge.properties, edge.length_m()).map_err(
            |(field, message)| RouteError::BadMetadata {
                kind: ElementKind::Edge,
                id,
                field,
                message,
                location: None,
            },
        )?;
        metadata::normalize_edge_metadata(&mut edge.properties);
        let index = self.graph.add_edge(start, end, edge);
        self.edge_index.entry(id).or_insert(index);
        Ok(index)
    }

    /// Removes an edge by id and returns it (`None` if there is no such edge).
    pub fn remove_edge(&mut self, id: u64) -> Option<RouteEdge> {
        let index = self.edge_index.remove(&id)?;
        let last = EdgeIndex::new(self.graph.edge_count().checked_sub(1)?);
        let removed = self.graph.remove_edge(index)?;
        // petgraph moves the last edge into the freed index: re-point its id.
        if let Some(moved) = self.graph.edge_weight(index)
            && self.edge_index.get(&moved.id) == Some(&last)
        {
            self.edge_index.insert(moved.id, index);
        }
        // A loaded file may repeat the id: the next edge with it takes over.
        if let Some(other) = self.graph.edge_indices().find(|&e| self.graph[e].id == id) {
            self.edge_index.insert(id, other);
        }
        Some(removed)
    }

    pub fn node_by_id(&self, id: u64) -> Option<&RouteNode> {
        self.graph.node_weight(*self.node_index.get(&id)?)
    }

    pub fn node_index(&self, id: u64) -> Option<NodeIndex> {
        self.node_index.get(&id).copied()
    }

    pub fn node_by_name(&self, name: &str) -> Option<&RouteNode> {
        self.node_by_id(*self.name_index.get(name)?)
    }

    pub fn edge_by_id(&self, id: u64) -> Option<&RouteEdge> {
        self.graph.edge_weight(*self.edge_index.get(&id)?)
    }

    /// Nodes in insertion (file) order.
    pub fn nodes(&self) -> impl Iterator<Item = &RouteNode> {
        self.graph.node_weights()
    }

    /// Edges in index order (file order unless edges were removed).
    pub fn edges(&self) -> impl Iterator<Item = &RouteEdge> {
        self.graph.edge_weights()
    }

    /// POI names with their node ids, sorted by name.
    pub fn poi_names(&self) -> impl Iterator<Item = (&str, u64)> {
        self.name_index.iter().map(|(n, id)| (n.as_str(), *id))
    }

    /// Edges leaving node `id`, in index order.
    pub fn outgoing_edges(&self, id: u64) -> Vec<&RouteEdge> {
        let Some(index) = self.node_index(id) else {
            return Vec::new();
        };
        let mut edges: Vec<&RouteEdge> = self
            .graph
            .edges_directed(index, petgraph::Direction::Outgoing)
            .map(|e| e.weight())
            .collect();
        edges.sort_by_key(|e| e.id);
        edges
    }

    /// Smallest id above every node and edge id, so new ids never collide
    /// with either (Nav2's samples keep the two ranges disjoint).
    pub fn next_free_node_id(&self) -> u64 {
        self.next_free_id()
    }

    pub fn next_free_edge_id(&self) -> u64 {
        self.next_free_id()
    }

    fn next_free_id(&self) -> u64 {
        let max_node = self.node_index.keys().next_back().copied();
        let max_edge = self.edge_index.keys().next_back().copied();
        max_node.max(max_edge).map_or(0, |m| m.saturating_add(1))
    }

    /// Edges whose polyline ends are more than `tolerance_m` from their nodes
    /// (warnings; without locations, since the graph may not come from a file).
    pub fn endpoint_mismatches(&self, tolerance_m: f64) -> Vec<RouteError> {
        self.endpoint_mismatches_by_index(tolerance_m)
            .into_iter()
            .map(|(_, w)| w)
            .collect()
    }

    pub(crate) fn endpoint_mismatches_by_index(
        &self,
        tolerance_m: f64,
    ) -> Vec<(EdgeIndex, RouteError)> {
        let mut found = Vec::new();
        for index in self.graph.edge_indices() {
            let edge = &self.graph[index];
            let ends = [
                (EdgeEnd::Start, edge.start_id, edge.polyline.first()),
                (EdgeEnd::End, edge.end_id, edge.polyline.last()),
            ];
            for (end, node_id, point) in ends {
                let (Some(node), Some(point)) = (self.node_by_id(node_id), point) else {
                    continue;
                };
                let gap_m = (node.position - point).norm();
                if gap_m > tolerance_m {
                    found.push((
                        index,
                        RouteError::EdgeEndpointMismatch {
                            edge_id: edge.id,
                            end,
                            node_id,
                            gap_m,
                            location: None,
                        },
                    ));
                }
            }
        }
        found
    }
}

#[cfg(test)]
mod tests;
