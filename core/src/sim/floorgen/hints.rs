//! Route hints (docs/floor-generator.md, "Route hints"): a graph of corridor
//! centrelines (nodes where centrelines cross, at sliding doors and where a
//! POI's access meets a corridor), each POI joined to it through its doorway;
//! the shortest path between two POIs, with collinear points dropped except
//! doorway and door centres, is the hint a guided recording drives.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use super::layout::{Axis, CellLayout};
use super::pois::CellPoi;

/// A path in cell units from one POI to another.
#[derive(Debug, Clone)]
pub(crate) struct CellHint {
    pub from: usize,
    pub to: usize,
    pub points: Vec<[f64; 2]>,
}

#[derive(Default)]
struct Graph {
    nodes: Vec<[f64; 2]>,
    keep: Vec<bool>,
    index: HashMap<(i64, i64), usize>,
    edges: Vec<Vec<(usize, u64)>>,
}

impl Graph {
    fn node(&mut self, p: [f64; 2], keep: bool) -> usize {
        let key = ((p[0] * 2.0).round() as i64, (p[1] * 2.0).round() as i64);
        let i = *self.index.entry(key).or_insert_with(|| {
            self.nodes.push(p);
            self.keep.push(false);
            self.edges.push(Vec::new());
            self.nodes.len() - 1
        });
        self.keep[i] |= keep;
        i
    }

    fn link(&mut self, a: usize, b: usize) {
        if a == b {
            return;
        }
        let (p, q) = (self.nodes[a], self.nodes[b]);
        // Half-cell units: every point of the plan is on the half-cell lattice.
        let cost = (((p[0] - q[0]).abs() + (p[1] - q[1]).abs()) * 2.0).round() as u64;
        self.edges[a].push((b, cost));
        self.edges[b].push((a, cost));
    }

    /// Shortest paths from `src`: predecessor of each node (`usize::MAX` when unreached).
    fn dijkstra(&self, src: usize) -> Vec<usize> {
        let n = self.nodes.len();
        let mut dist = vec![u64::MAX; n];
        let mut prev = vec![usize::MAX; n];
        let mut heap = BinaryHeap::new();
        dist[src] = 0;
        heap.push(Reverse((0u64, src)));
        while let Some(Reverse((d, u))) = heap.pop() {
            if d > dist[u] {
                continue;
            }
            for &(v, c) in &self.edges[u] {
                let nd = d + c;
                if nd < dist[v] {
                    heap.push(Reverse((nd, v)));
                    dist[v] = nd;
                    prev[v] = u;
                }
            }
        }
        prev
    }
}

/// Hints for every ordered pair of POIs. `doors` are sliding doors as
/// (corridor, position along it), kept as waypoints.
pub(crate) fn route_hints(
    plan: &CellLayout,
    pois: &[CellPoi],
    doors: &[(usize, f64)],
) -> Vec<CellHint> {
    let mut g = Graph::default();
    let mut on: Vec<Vec<(f64, usize)>> = vec![Vec::new(); plan.corridors.len()];
    for (i, a) in plan.corridors.iter().enumerate() {
        for (j, b) in plan.corridors.iter().enumerate() {
            if a.axis != Axis::X || b.axis != Axis::Y {
                continue;
            }
            let (x, y) = (b.centre_across(), a.centre_across());
            if a.rect.contains_point([x, y]) && b.rect.contains_point([x, y]) {
                let n = g.node([x, y], false);
                on[i].push((x, n));
                on[j].push((y, n));
            }
        }
    }
    for &(ci, along) in doors {
        let n = g.node(plan.corridors[ci].point_at(along), true);
        on[ci].push((along, n));
    }
    let mut poi_nodes = Vec::with_capacity(pois.len());
    for p in pois {
        let first = g.node(p.p, true);
        poi_nodes.push(first);
        let mut prev = first;
        for (k, q) in p.access.iter().enumerate() {
            // Doorway centres (all but the mouth on the centreline) are kept.
            let keep = k + 1 < p.access.len();
            let n = g.node(*q, keep);
            g.link(prev, n);
            prev = n;
        }
        let c = &plan.corridors[p.corridor];
        let last = g.nodes[prev];
        let along = if c.axis == Axis::X { last[0] } else { last[1] };
        on[p.corridor].push((along, prev));
    }
    for list in &mut on {
        list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        list.dedup_by_key(|e| e.1);
        for w in list.windows(2) {
            g.link(w[0].1, w[1].1);
        }
    }
    let mut out = Vec::new();
    for (i, &src) in poi_nodes.iter().enumerate() {
        let prev = g.dijkstra(src);
        for (j, &dst) in poi_nodes.iter().enumerate() {
            if i == j {
                continue;
            }
            let mut path = vec![dst];
            let mut cur = dst;
            while cur != src {
                cur = prev[cur];
                if cur == usize::MAX {
                    break;
                }
                path.push(cur);
            }
            if cur != src {
                continue; // unreachable: the caller rejects the floor
            }
            path.reverse();
            out.push(CellHint {
                from: i,
                to: j,
                points: simplify(&g, &path),
            });
        }
    }
    out
}

/// Drops points in the middle of straight runs, except kept ones.
fn simplify(g: &Graph, path: &[usize]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(path.len());
    for (k, &n) in path.iter().enumerate() {
        let p = g.nodes[n];
        let last = k + 1 == path.len();
        if k > 0 && !last && !g.keep[n] {
            let a = out[out.len() - 1];
            let b = g.nodes[path[k + 1]];
            let straight = (a[0] == p[0] && p[0] == b[0]) || (a[1] == p[1] && p[1] == b[1]);
            if straight {
                continue;
            }
        }
        out.push(p);
    }
    out
}
