//! Conformance of the route graph with Nav2 Route Server files (docs/design.md §3):
//! the three sample graphs from navigation2 load, keep every property through
//! save/reload, and give shortest paths equal to an independent Floyd–Warshall
//! computed straight from the raw JSON.

// Tests fail loudly on a broken fixture; unwrap is the clearest way to say so.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::PathBuf;

use budde_core::planning::routes::RouteGraph;
use serde_json::Value;

const GRAPHS: [&str; 3] = [
    "depot_graph.geojson",
    "warehouse_graph.geojson",
    "sample_graph.geojson",
];

/// A Nav2 sample file kept in the repository (`tests/interop/nav2/`).
fn nav2(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/interop/nav2")
        .join(name)
}

fn raw(name: &str) -> Value {
    let text = std::fs::read_to_string(nav2(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn features(v: &Value) -> &Vec<Value> {
    v["features"].as_array().unwrap()
}

fn geometry_type(f: &Value) -> &str {
    f["geometry"]["type"].as_str().unwrap()
}

/// A feature's points, MultiLineString parts flattened (single-part in these files).
fn points(f: &Value) -> Vec<[f64; 2]> {
    let c = &f["geometry"]["coordinates"];
    let xy = |p: &Value| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()];
    match geometry_type(f) {
        "Point" => vec![xy(c)],
        "LineString" => c.as_array().unwrap().iter().map(xy).collect(),
        _ => c
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|part| part.as_array().unwrap().iter().map(xy))
            .collect(),
    }
}

/// Features keyed by (is_edge, id, occurrence), since depot repeats six edge ids.
fn keyed(v: &Value) -> BTreeMap<(bool, u64, usize), &Value> {
    let mut seen: BTreeMap<(bool, u64), usize> = BTreeMap::new();
    let mut out = BTreeMap::new();
    for f in features(v) {
        let key = (
            geometry_type(f) != "Point",
            f["properties"]["id"].as_u64().unwrap(),
        );
        let n = seen.entry(key).or_insert(0);
        out.insert((key.0, key.1, *n), f);
        *n += 1;
    }
    out
}

#[test]
fn nav2_graphs_load_with_the_counts_in_the_file() {
    // Counts read independently from the raw JSON (python agrees: depot 34/78,
    // warehouse 96/172, sample 9/24).
    for name in GRAPHS {
        let v = raw(name);
        let nodes = features(&v)
            .iter()
            .filter(|f| geometry_type(f) == "Point")
            .count();
        let edges = features(&v)
            .iter()
            .filter(|f| matches!(geometry_type(f), "LineString" | "MultiLineString"))
            .count();
        let g = RouteGraph::load(nav2(name)).unwrap();
        assert_eq!((g.node_count(), g.edge_count()), (nodes, edges), "{name}");
        assert!(g.other_features.is_empty());
    }
    let expected = [(34, 78), (96, 172), (9, 24)];
    for (name, counts) in GRAPHS.iter().zip(expected) {
        let g = RouteGraph::load(nav2(name)).unwrap();
        assert_eq!((g.node_count(), g.edge_count()), counts, "{name}");
    }
}

#[test]
fn nav2_quirks_become_located_warnings() {
    // depot repeats edge ids 10006, 10007, 10012, 10013, 10020, 10021 (node 33 duplicates node 6).
    let depot = RouteGraph::load(nav2("depot_graph.geojson")).unwrap();
    let dup: Vec<usize> = depot
        .warnings()
        .iter()
        .filter(|w| w.code() == "routes::duplicate-edge-id")
        .map(|w| w.location().unwrap().line)
        .collect();
    assert_eq!(dup, vec![47, 49, 55, 57, 65, 67]);
    assert_eq!(depot.warnings().len(), 6);
    // warehouse: 18 edges whose coordinates do not end at their nodes (Nav2 ignores
    // edge coordinates); count the ends farther than 5 cm from the raw JSON.
    let v = raw("warehouse_graph.geojson");
    let node_xy: BTreeMap<u64, [f64; 2]> = features(&v)
        .iter()
        .filter(|f| geometry_type(f) == "Point")
        .map(|f| (f["properties"]["id"].as_u64().unwrap(), points(f)[0]))
        .collect();
    let far =
        |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt() > 0.05;
    let mut expected = 0;
    for f in features(&v).iter().filter(|f| geometry_type(f) != "Point") {
        let p = points(f);
        let s = node_xy[&f["properties"]["startid"].as_u64().unwrap()];
        let e = node_xy[&f["properties"]["endid"].as_u64().unwrap()];
        expected += usize::from(far(p[0], s)) + usize::from(far(p[p.len() - 1], e));
    }
    let warehouse = RouteGraph::load(nav2("warehouse_graph.geojson")).unwrap();
    assert!(expected > 0);
    assert_eq!(warehouse.warnings().len(), expected);
    assert!(
        warehouse
            .warnings()
            .iter()
            .all(|w| w.code() == "routes::edge-endpoint-mismatch"
                && w.location().is_some_and(|l| l.line > 1))
    );
    assert!(
        RouteGraph::load(nav2("sample_graph.geojson"))
            .unwrap()
            .warnings()
            .is_empty()
    );
}

#[test]
fn save_and_reload_keep_ids_coordinates_and_properties() {
    let dir = tempfile::tempdir().unwrap();
    for name in GRAPHS {
        let original = raw(name);
        let g = RouteGraph::load(nav2(name)).unwrap();
        let out = dir.path().join(name);
        g.save(&out).unwrap();
        let saved: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        // Top-level members other than features are kept (name, crs, date_generated).
        let top = |v: &Value| {
            let mut m = v.as_object().unwrap().clone();
            m.remove("features");
            m
        };
        assert_eq!(top(&saved), top(&original), "{name}");
        let (a, b) = (keyed(&original), keyed(&saved));
        assert_eq!(
            a.keys().collect::<Vec<_>>(),
            b.keys().collect::<Vec<_>>(),
            "{name}"
        );
        for (key, fa) in &a {
            let fb = b[key];
            // Every property, id/startid/endid/cost/metadata/operations, as parsed Values.
            assert_eq!(fa["properties"], fb["properties"], "{name} {key:?}");
            assert_eq!(geometry_type(fa), geometry_type(fb), "{name} {key:?}");
            // f64 written by serde_json's shortest round-trip repr: exact.
            assert_eq!(points(fa), points(fb), "{name} {key:?}");
        }
        // And the saved file loads to the same graph.
        let again = RouteGraph::load(&out).unwrap();
        assert_eq!(
            again.nodes().collect::<Vec<_>>(),
            g.nodes().collect::<Vec<_>>()
        );
        assert_eq!(
            again.edges().collect::<Vec<_>>(),
            g.edges().collect::<Vec<_>>()
        );
        assert_eq!(again.warnings().len(), g.warnings().len());
    }
}

#[test]
fn sample_graph_metadata_and_operations_are_kept_verbatim() {
    let g = RouteGraph::load(nav2("sample_graph.geojson")).unwrap();
    let n0 = g.node_by_id(0).unwrap();
    assert_eq!(n0.properties["frame"], "map");
    assert_eq!(
        n0.properties["operations"]["stop"]["metadata"]["wait_for"],
        5.0
    );
    assert_eq!(n0.name(), None);
    let e9 = g.edge_by_id(9).unwrap();
    assert_eq!(e9.properties["cost"], 10.0);
    assert_eq!(e9.properties["overridable"], false);
    assert_eq!(e9.properties["metadata"]["speed_limit"], 0.85);
    // Nav2's fractional speed_limit is not ours (speed_limit_mps).
    assert_eq!(e9.speed_limit_mps(), None);
}

/// All-pairs shortest edge lengths from the raw JSON, by Floyd–Warshall.
fn floyd_warshall(v: &Value) -> (Vec<u64>, Vec<Vec<f64>>) {
    let ids: Vec<u64> = features(v)
        .iter()
        .filter(|f| geometry_type(f) == "Point")
        .map(|f| f["properties"]["id"].as_u64().unwrap())
        .collect();
    let at = |id: u64| ids.iter().position(|&i| i == id).unwrap();
    let n = ids.len();
    let mut d = vec![vec![f64::INFINITY; n]; n];
    for (i, row) in d.iter_mut().enumerate() {
        row[i] = 0.0;
    }
    for f in features(v).iter().filter(|f| geometry_type(f) != "Point") {
        let p = points(f);
        let len: f64 = p
            .windows(2)
            .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
            .sum();
        let (s, e) = (
            at(f["properties"]["startid"].as_u64().unwrap()),
            at(f["properties"]["endid"].as_u64().unwrap()),
        );
        d[s][e] = d[s][e].min(len);
    }
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                if d[i][k] + d[k][j] < d[i][j] {
                    d[i][j] = d[i][k] + d[k][j];
                }
            }
        }
    }
    (ids, d)
}

#[test]
fn shortest_paths_match_floyd_warshall_on_all_pairs() {
    for name in GRAPHS {
        let v = raw(name);
        let (ids, d) = floyd_warshall(&v);
        let g = RouteGraph::load(nav2(name)).unwrap();
        let mut reachable_pairs = 0;
        for (i, &a) in ids.iter().enumerate() {
            let reach = g.reachable_from(a);
            for (j, &b) in ids.iter().enumerate() {
                let route = g.shortest_path(a, b);
                assert_eq!(route.is_some(), d[i][j].is_finite(), "{name} {a}->{b}");
                assert_eq!(reach.contains(&b), d[i][j].is_finite(), "{name} {a}->{b}");
                if let Some(r) = route {
                    // Different summation order only: 1e-9 m.
                    assert!(
                        (r.length_m - d[i][j]).abs() < 1e-9,
                        "{name} {a}->{b}: {} vs {}",
                        r.length_m,
                        d[i][j]
                    );
                    reachable_pairs += 1;
                }
            }
        }
        assert!(
            reachable_pairs > ids.len(),
            "{name}: graph should be connected beyond self-pairs"
        );
    }
    // Closed form on Nav2's 3 × 3 unit grid: corner to corner is 4 m (Manhattan),
    // although edge 9 has cost 10 (Nav2's cost is not our weight).
    let g = RouteGraph::load(nav2("sample_graph.geojson")).unwrap();
    let r = g.shortest_path(0, 8).unwrap();
    assert!((r.length_m - 4.0).abs() < 1e-12);
    assert_eq!(r.edge_ids.len(), 4);
}
