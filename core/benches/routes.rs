//! Route graph and mission plan speed (docs/design.md §4.8): parsing a Nav2 graph,
//! shortest paths on a 900-node grid, plan building, and the per-tick
//! projection of the robot onto the plan (hinted and unhinted).

#![allow(clippy::unwrap_used)] // Benchmark setup: fail loudly.

use std::hint::black_box;
use std::path::PathBuf;

use budde_core::geom::Vec2;
use budde_core::planning::plan::MissionPlan;
use budde_core::planning::routes::RouteGraph;
use criterion::{Criterion, criterion_group, criterion_main};
use serde_json::Map;

const SIDE: u64 = 30;
const SPACING_M: f64 = 5.0;
const POINTS_PER_EDGE: usize = 10;

/// A SIDE × SIDE grid of junctions, two-way edges with recorded-like polylines,
/// POIs "a" and "b" at opposite corners.
fn grid() -> RouteGraph {
    let mut g = RouteGraph::new("grid");
    let at = |i: u64, j: u64| Vec2::new(i as f64 * SPACING_M, j as f64 * SPACING_M);
    for j in 0..SIDE {
        for i in 0..SIDE {
            let name = match (i, j) {
                (0, 0) => Some("a"),
                (i, j) if i == SIDE - 1 && j == SIDE - 1 => Some("b"),
                _ => None,
            };
            g.add_node(j * SIDE + i, at(i, j), name).unwrap();
        }
    }
    let mut id = SIDE * SIDE;
    let mut edge = |g: &mut RouteGraph, a: (u64, u64), b: (u64, u64)| {
        let (pa, pb) = (at(a.0, a.1), at(b.0, b.1));
        // A slight sideways wobble, as a driven path has.
        let line = (0..POINTS_PER_EDGE)
            .map(|k| {
                let t = k as f64 / (POINTS_PER_EDGE - 1) as f64;
                let wobble = 0.05 * (t * std::f64::consts::PI).sin();
                let d = pb - pa;
                pa + d * t + Vec2::new(-d.y, d.x).normalize() * wobble
            })
            .collect();
        g.add_edge(id, a.1 * SIDE + a.0, b.1 * SIDE + b.0, line, Map::new())
            .unwrap();
        id += 1;
    };
    for j in 0..SIDE {
        for i in 0..SIDE {
            if i + 1 < SIDE {
                edge(&mut g, (i, j), (i + 1, j));
                edge(&mut g, (i + 1, j), (i, j));
            }
            if j + 1 < SIDE {
                edge(&mut g, (i, j), (i, j + 1));
                edge(&mut g, (i, j + 1), (i, j));
            }
        }
    }
    g
}

fn benches(c: &mut Criterion) {
    let nav2 = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/interop/nav2");
    let warehouse = std::fs::read_to_string(nav2.join("warehouse_graph.geojson")).unwrap();
    c.bench_function("routes/parse_nav2_warehouse_96n_172e", |b| {
        b.iter(|| RouteGraph::from_str(black_box(&warehouse), "warehouse").unwrap())
    });

    let g = grid();
    let last = SIDE * SIDE - 1;
    c.bench_function("routes/shortest_path_grid_900n_corner_to_corner", |b| {
        b.iter(|| g.shortest_path(black_box(0), black_box(last)).unwrap())
    });
    c.bench_function("plan/build_grid_corner_to_corner", |b| {
        b.iter(|| MissionPlan::build(&g, black_box("a"), &["b"]).unwrap())
    });

    let plan = MissionPlan::build(&g, "a", &["b"]).unwrap();
    let s = plan.length_m() * 0.5;
    let p = plan.point_at(s) + Vec2::new(0.3, -0.2);
    c.bench_function("plan/project_hinted", |b| {
        b.iter(|| plan.project(black_box(p), Some(black_box(s))).unwrap())
    });
    c.bench_function("plan/project_unhinted", |b| {
        b.iter(|| plan.project(black_box(p), None).unwrap())
    });
}

criterion_group!(routes, benches);
criterion_main!(routes);
