//! Shortest paths and reachability on the route graph (docs/design.md §4.8). Edges are
//! directional and weighted by their polyline length (not Nav2's `cost`).

use petgraph::algo::astar;
use petgraph::graph::EdgeIndex;
use petgraph::visit::Bfs;
use petgraph::visit::EdgeRef;

use super::RouteGraph;

/// A path through the graph: node ids (from … to), the edge ids between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pub node_ids: Vec<u64>,
    pub edge_ids: Vec<u64>,
    /// The same edges as graph indices (exact even where a Nav2 file repeats an
    /// edge id); valid until the graph is edited.
    pub edge_indices: Vec<EdgeIndex>,
    pub length_m: f64,
}

impl RouteGraph {
    /// Shortest directed path by edge length; `None` if either id is unknown or
    /// `to` cannot be reached. `from == to` is the empty route of length 0.
    pub fn shortest_path(&self, from_id: u64, to_id: u64) -> Option<Route> {
        let from = self.node_index(from_id)?;
        let to = self.node_index(to_id)?;
        // A zero heuristic makes this Dijkstra: a straight-line heuristic is
        // only admissible if polylines end exactly at their nodes, which a
        // recorded edge need not.
        let (_, nodes) = astar(
            &self.graph,
            from,
            |n| n == to,
            |e| e.weight().length_m(),
            |_| 0.0,
        )?;
        let mut edge_ids = Vec::with_capacity(nodes.len().saturating_sub(1));
        let mut edge_indices = Vec::with_capacity(edge_ids.capacity());
        let mut length_m = 0.0;
        for pair in nodes.windows(2) {
            // Among parallel edges the search used the shortest; ties go to the
            // smaller id, then the earlier edge.
            let edge = self
                .graph
                .edges_connecting(pair[0], pair[1])
                .min_by(|a, b| {
                    let (wa, wb) = (a.weight(), b.weight());
                    wa.length_m()
                        .total_cmp(&wb.length_m())
                        .then(wa.id.cmp(&wb.id))
                        .then(a.id().cmp(&b.id()))
                })?;
            length_m += edge.weight().length_m();
            edge_ids.push(edge.weight().id);
            edge_indices.push(edge.id());
        }
        Some(Route {
            node_ids: nodes.iter().map(|&n| self.graph[n].id).collect(),
            edge_ids,
            edge_indices,
            length_m,
        })
    }

    /// Ids of the nodes reachable from `id` along directed edges (itself
    /// included), ascending; empty if `id` is unknown.
    pub fn reachable_from(&self, id: u64) -> Vec<u64> {
        let Some(start) = self.node_index(id) else {
            return Vec::new();
        };
        let mut bfs = Bfs::new(&self.graph, start);
        let mut ids = Vec::new();
        while let Some(n) = bfs.next(&self.graph) {
            ids.push(self.graph[n].id);
        }
        ids.sort_unstable();
        ids
    }
}
