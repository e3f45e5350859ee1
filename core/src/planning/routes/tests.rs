//! Unit tests of the route graph: builder, metadata, located errors, search.

#![allow(clippy::unwrap_used)] // Tests: a broken fixture should fail loudly.

use proptest::prelude::*;
use serde_json::{Map, Value, json};

use super::*;

fn meta(v: Value) -> Map<String, Value> {
    v.as_object().cloned().unwrap_or_default()
}

/// entrance (0,0) → junction (10,0) → cardiology (10,5), plus a way back.
fn small_graph() -> RouteGraph {
    let mut g = RouteGraph::new("test");
    g.add_node(1, Vec2::new(0.0, 0.0), Some("entrance"))
        .unwrap();
    g.add_node(2, Vec2::new(10.0, 0.0), None).unwrap();
    g.add_node(3, Vec2::new(10.0, 5.0), Some("cardiology"))
        .unwrap();
    let m = meta(json!({
        "environment": "indoor",
        "speed_limit_mps": 0.8,
        "cues": [ { "kind": "stairs", "station_m": 7.0 }, { "kind": "door", "station_m": 2.5, "text": "double door" } ],
        "recorded_at": "2026-03-01T10:22:31Z",
        "map_sha256": "ab".repeat(32),
        "localization_quality": { "min": 0.7, "mean": 0.9 },
        "provenance": "drawn by generator"
    }));
    g.add_edge(10, 1, 2, vec![Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)], m)
        .unwrap();
    g.add_edge(
        11,
        2,
        3,
        vec![Vec2::new(10.0, 0.0), Vec2::new(10.0, 5.0)],
        Map::new(),
    )
    .unwrap();
    g.add_edge(
        12,
        3,
        1,
        vec![Vec2::new(10.0, 5.0), Vec2::new(0.0, 0.0)],
        Map::new(),
    )
    .unwrap();
    g
}

#[test]
fn builder_lookups_and_typed_metadata() {
    let g = small_graph();
    assert_eq!((g.node_count(), g.edge_count()), (3, 3));
    assert_eq!(g.node_by_name("cardiology").map(|n| n.id), Some(3));
    assert_eq!(g.node_by_id(2).and_then(RouteNode::name), None);
    let e = g.edge_by_id(10).unwrap();
    assert_eq!(e.environment(), Some(Environment::Indoor));
    assert_eq!(e.speed_limit_mps(), Some(0.8));
    let cues = e.cues();
    // Sorted by station, whatever the file order.
    assert_eq!(cues[0].kind, CueKind::Door);
    assert_eq!(cues[0].text.as_deref(), Some("double door"));
    assert_eq!(cues[1].kind, CueKind::Stairs);
    assert_eq!(e.recorded_at(), Some("2026-03-01T10:22:31Z"));
    assert_eq!(e.map_sha256().map(str::len), Some(64));
    assert_eq!(
        e.localization_quality(),
        Some(LocalizationQuality {
            min: 0.7,
            mean: 0.9
        })
    );
    assert_eq!(e.generated_by(), Some("drawn by generator"));
    assert_eq!(g.edge_by_id(11).unwrap().environment(), None);
    assert!(g.edge_by_id(11).unwrap().cues().is_empty());
    assert_eq!(g.next_free_node_id(), 13);
    assert_eq!(
        g.poi_names().collect::<Vec<_>>(),
        vec![("cardiology", 3), ("entrance", 1)]
    );
    assert!(g.endpoint_mismatches(ENDPOINT_TOLERANCE_M).is_empty());
}

fn code<T>(r: Result<T, RouteError>) -> Option<&'static str> {
    r.err().map(|e| e.code())
}

#[test]
fn builder_rejects_bad_input() {
    let mut g = small_graph();
    let line = vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0)];
    assert_eq!(
        code(g.add_node(1, Vec2::zeros(), None)),
        Some("routes::duplicate-id")
    );
    assert_eq!(
        code(g.add_node(4, Vec2::zeros(), Some("entrance"))),
        Some("routes::duplicate-name")
    );
    assert_eq!(
        code(g.add_node(5, Vec2::new(f64::NAN, 0.0), None)),
        Some("routes::bad-geometry")
    );
    assert_eq!(
        code(g.add_edge(10, 1, 2, line.clone(), Map::new())),
        Some("routes::duplicate-id")
    );
    assert_eq!(
        code(g.add_edge(20, 1, 99, line.clone(), Map::new())),
        Some("routes::missing-node")
    );
    assert_eq!(
        code(g.add_edge(21, 1, 2, vec![Vec2::zeros()], Map::new())),
        Some("routes::bad-geometry")
    );
    let bad = [
        json!({ "environment": "inside" }),
        json!({ "speed_limit_mps": -1.0 }),
        json!({ "cues": [ { "kind": "door", "station_m": 1.5 } ] }), // edge is 1 m long
        json!({ "cues": [ { "kind": "lift", "station_m": 0.5 } ] }),
        json!({ "map_sha256": "abc" }),
        json!({ "localization_quality": { "min": 0.2, "mean": 1.5 } }),
        json!({ "recorded_at": 5 }),
    ];
    for m in bad {
        let r = g.add_edge(22, 1, 2, line.clone(), meta(m.clone()));
        assert_eq!(code(r), Some("routes::bad-metadata"), "{m}");
    }
    // Failed inserts leave the graph unchanged.
    assert_eq!((g.node_count(), g.edge_count()), (3, 3));
}

#[test]
fn remove_edge_keeps_id_maps_consistent() {
    let mut g = small_graph();
    let removed = g.remove_edge(10).unwrap();
    assert_eq!(removed.id, 10);
    assert!(g.edge_by_id(10).is_none());
    // petgraph moved edge 12 into index 0: the map must follow it.
    for id in [11, 12] {
        assert_eq!(g.edge_by_id(id).map(|e| e.id), Some(id));
    }
    assert!(g.remove_edge(10).is_none());
    assert_eq!(g.shortest_path(1, 3), None);
    assert_eq!(
        g.shortest_path(2, 1).map(|r| r.edge_ids),
        Some(vec![11, 12])
    );
}

#[test]
fn one_way_edges_are_respected() {
    let mut g = RouteGraph::new("one-way");
    g.add_node(0, Vec2::new(0.0, 0.0), Some("a")).unwrap();
    g.add_node(1, Vec2::new(3.0, 4.0), Some("b")).unwrap();
    g.add_edge(
        2,
        0,
        1,
        vec![Vec2::new(0.0, 0.0), Vec2::new(3.0, 4.0)],
        Map::new(),
    )
    .unwrap();
    let r = g.shortest_path(0, 1).unwrap();
    // 3-4-5 triangle: the straight edge is 5 m.
    assert!((r.length_m - 5.0).abs() < 1e-12);
    assert_eq!((r.node_ids, r.edge_ids), (vec![0, 1], vec![2]));
    assert_eq!(g.shortest_path(1, 0), None);
    assert_eq!(g.reachable_from(0), vec![0, 1]);
    assert_eq!(g.reachable_from(1), vec![1]);
    assert_eq!(g.reachable_from(77), Vec::<u64>::new());
    assert_eq!(g.shortest_path(1, 1).map(|r| r.length_m), Some(0.0));
}

#[test]
fn save_and_reload_keep_everything() {
    let g = small_graph();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("routes.geojson");
    g.save(&path).unwrap();
    let back = RouteGraph::load(&path).unwrap();
    assert!(back.warnings().is_empty());
    assert_eq!(
        back.nodes().collect::<Vec<_>>(),
        g.nodes().collect::<Vec<_>>()
    );
    assert_eq!(
        back.edges().collect::<Vec<_>>(),
        g.edges().collect::<Vec<_>>()
    );
    assert_eq!(back.collection_members, g.collection_members);
    // Atomic save leaves no temporary file behind.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("routes.geojson")]);
}

// ---- located errors -------------------------------------------------------

/// A collection with feature k on line 4 + k.
fn collection(features: &[&str]) -> String {
    format!(
        "{{\n\"type\": \"FeatureCollection\",\n\"features\": [\n{}\n]\n}}\n",
        features.join(",\n")
    )
}

const N0: &str = r#"{"type": "Feature", "properties": {"id": 0, "metadata": {"name": "a"}}, "geometry": {"type": "Point", "coordinates": [0, 0]}}"#;
const N1: &str = r#"{"type": "Feature", "properties": {"id": 1}, "geometry": {"type": "Point", "coordinates": [1, 0]}}"#;
const E2: &str = r#"{"type": "Feature", "properties": {"id": 2, "startid": 0, "endid": 1}, "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 0]]}}"#;

fn error_of(text: &str) -> RouteError {
    match RouteGraph::from_str(text, "bad.geojson") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

fn assert_error(text: &str, code: &str, line: usize) {
    let e = error_of(text);
    assert_eq!(e.code(), code, "{e}");
    let loc = e.location().unwrap_or_else(|| panic!("no location: {e}"));
    assert_eq!((loc.file.as_str(), loc.line), ("bad.geojson", line), "{e}");
    assert!(
        e.to_string().starts_with(&format!("bad.geojson:{line}:")),
        "{e}"
    );
}

#[test]
fn valid_fixture_loads() {
    let g = RouteGraph::from_str(&collection(&[N0, N1, E2]), "ok.geojson").unwrap();
    assert_eq!((g.node_count(), g.edge_count()), (2, 1));
}

#[test]
fn json_syntax_error_has_serde_line_and_column() {
    let text = "{\n\"type\": \"FeatureCollection\",\n\"features\": [ {\"type\": } ]\n}";
    assert_error(text, "routes::json", 3);
    let e = error_of(text);
    // serde_json points at the `}` after `"type": `, column 24.
    assert_eq!(e.location().map(|l| l.column), Some(24));
    assert_error("{\"features\": [", "routes::json", 1);
}

#[test]
fn schema_errors_are_located() {
    assert_error("[1, 2]", "routes::schema", 1);
    assert_error("{\n\"type\": \"Feature\"\n}", "routes::schema", 1);
    assert_error("{\n\"type\": \"FeatureCollection\"\n}", "routes::schema", 1);
    let no_id = r#"{"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [0, 0]}}"#;
    assert_error(&collection(&[N0, no_id]), "routes::schema", 5);
    let negative = r#"{"type": "Feature", "properties": {"id": -3}, "geometry": {"type": "Point", "coordinates": [0, 0]}}"#;
    assert_error(&collection(&[N0, N1, negative]), "routes::schema", 6);
    let no_endid = r#"{"type": "Feature", "properties": {"id": 2, "startid": 0}, "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 0]]}}"#;
    assert_error(&collection(&[N0, N1, no_endid]), "routes::schema", 6);
}

#[test]
fn duplicate_ids_and_names_are_located() {
    assert_error(&collection(&[N0, N1, E2, N1]), "routes::duplicate-id", 7);
    let also_a = r#"{"type": "Feature", "properties": {"id": 5, "metadata": {"name": "a"}}, "geometry": {"type": "Point", "coordinates": [0, 0]}}"#;
    assert_error(&collection(&[N0, N1, also_a]), "routes::duplicate-name", 6);
}

#[test]
fn repeated_edge_id_is_a_located_warning_as_nav2_tolerates_it() {
    let back = r#"{"type": "Feature", "properties": {"id": 2, "startid": 1, "endid": 0}, "geometry": {"type": "LineString", "coordinates": [[1, 0], [0, 0]]}}"#;
    let mut g = RouteGraph::from_str(&collection(&[N0, N1, E2, back]), "dup.geojson").unwrap();
    assert_eq!(g.edge_count(), 2);
    let w = g.warnings();
    assert_eq!(w.len(), 1);
    assert_eq!(w[0].code(), "routes::duplicate-edge-id");
    assert!(w[0].is_warning());
    assert_eq!(w[0].location().map(|l| l.line), Some(7));
    assert!(matches!(
        w[0],
        RouteError::DuplicateEdgeId {
            id: 2,
            first_line: 6,
            ..
        }
    ));
    // The first edge answers to the id; the search still uses both.
    assert_eq!(g.edge_by_id(2).map(|e| e.start_id), Some(0));
    assert_eq!(g.shortest_path(1, 0).map(|r| r.edge_ids), Some(vec![2]));
    // Removing the first hands the id to the second.
    assert_eq!(g.remove_edge(2).map(|e| e.start_id), Some(0));
    assert_eq!(g.edge_by_id(2).map(|e| e.start_id), Some(1));
    // The builder keeps refusing repeated ids.
    let line = vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0)];
    assert_eq!(
        code(g.add_edge(2, 0, 1, line, Map::new())),
        Some("routes::duplicate-id")
    );
}

#[test]
fn missing_node_points_at_the_missing_end() {
    // Multi-line feature: the error must name the `endid` line, not the feature's first line.
    let edge = "{\"type\": \"Feature\",\n\"properties\": {\"id\": 2,\n\"startid\": 0,\n\"endid\": 9},\n\"geometry\": {\"type\": \"LineString\", \"coordinates\": [[0, 0], [1, 0]]}}";
    let text = collection(&[N0, N1, edge]);
    assert_error(&text, "routes::missing-node", 9);
    let e = error_of(&text);
    assert!(matches!(
        e,
        RouteError::MissingNode {
            node_id: 9,
            end: EdgeEnd::End,
            ..
        }
    ));
}

#[test]
fn bad_geometry_is_located() {
    let point = r#"{"type": "Feature", "properties": {"id": 4}, "geometry": {"type": "Point", "coordinates": [1]}}"#;
    assert_error(&collection(&[N0, point]), "routes::bad-geometry", 5);
    let one_point = r#"{"type": "Feature", "properties": {"id": 2, "startid": 0, "endid": 1}, "geometry": {"type": "LineString", "coordinates": [[0, 0]]}}"#;
    assert_error(&collection(&[N0, N1, one_point]), "routes::bad-geometry", 6);
    let strings = r#"{"type": "Feature", "properties": {"id": 2, "startid": 0, "endid": 1}, "geometry": {"type": "MultiLineString", "coordinates": [["a"]]}}"#;
    assert_error(&collection(&[N0, N1, strings]), "routes::bad-geometry", 6);
}

#[test]
fn bad_metadata_points_at_the_field() {
    let edge = "{\"type\": \"Feature\", \"properties\": {\"id\": 2, \"startid\": 0, \"endid\": 1, \"metadata\": {\n\"speed_limit_mps\": 0.5,\n\"environment\": \"inside\"}},\n\"geometry\": {\"type\": \"LineString\", \"coordinates\": [[0, 0], [1, 0]]}}";
    assert_error(&collection(&[N0, N1, edge]), "routes::bad-metadata", 8);
    let e = error_of(&collection(&[N0, N1, edge]));
    assert!(matches!(&e, RouteError::BadMetadata { field, .. } if field == "environment"));
    let name = r#"{"type": "Feature", "properties": {"id": 7, "metadata": {"name": 3}}, "geometry": {"type": "Point", "coordinates": [0, 0]}}"#;
    assert_error(&collection(&[N0, name]), "routes::bad-metadata", 5);
}

#[test]
fn endpoint_mismatch_is_a_located_warning() {
    let off = r#"{"type": "Feature", "properties": {"id": 2, "startid": 0, "endid": 1}, "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 0.5]]}}"#;
    let g = RouteGraph::from_str(&collection(&[N0, N1, off]), "warn.geojson").unwrap();
    let w = g.warnings();
    assert_eq!(w.len(), 1);
    assert_eq!(w[0].code(), "routes::edge-endpoint-mismatch");
    assert!(w[0].is_warning());
    assert_eq!(w[0].location().map(|l| l.line), Some(6));
    assert!(
        matches!(w[0], RouteError::EdgeEndpointMismatch { gap_m, end: EdgeEnd::End, .. } if (gap_m - 0.5).abs() < 1e-12)
    );
}

#[test]
fn io_error_names_the_path() {
    let e = RouteGraph::load(std::path::Path::new("does/not/exist.geojson")).unwrap_err();
    assert_eq!(e.code(), "routes::io");
    assert!(e.to_string().contains("does/not/exist.geojson"));
}

#[test]
fn save_into_a_missing_directory_is_an_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let e = small_graph()
        .save(dir.path().join("no/such/dir/routes.geojson"))
        .unwrap_err();
    assert_eq!(e.code(), "routes::io");
    assert!(e.location().is_none());
}

#[test]
fn miette_codes_match_the_stable_codes() {
    use miette::Diagnostic;
    let texts = [
        "{",
        "[]",
        &collection(&[N0, N1, N1]),
        &collection(&[N0, N0.replace("\"id\": 0", "\"id\": 9").as_str()]),
        &collection(&[N0, E2]),
        &collection(&[N0, N1, &E2.replace("[[0, 0], [1, 0]]", "[[0, 0]]")]),
        &collection(&[
            N0,
            N1,
            &E2.replace(
                "\"endid\": 1",
                "\"endid\": 1, \"metadata\": {\"environment\": 1}",
            ),
        ]),
    ];
    let mut codes = Vec::new();
    for t in texts {
        let e = error_of(t);
        assert_eq!(
            Diagnostic::code(&e).map(|c| c.to_string()),
            Some(e.code().to_string())
        );
        codes.push(e.code());
    }
    assert_eq!(
        codes,
        vec![
            "routes::json",
            "routes::schema",
            "routes::duplicate-id",
            "routes::duplicate-name",
            "routes::missing-node",
            "routes::bad-geometry",
            "routes::bad-metadata",
        ]
    );
    let w = RouteGraph::from_str(&collection(&[N0, N1, E2, E2]), "w").unwrap();
    assert_eq!(
        Diagnostic::severity(&w.warnings()[0]),
        Some(miette::Severity::Warning)
    );
}

#[test]
fn nav2_saver_output_without_coordinates_gets_straight_edges() {
    let bare = r#"{"type": "Feature", "properties": {"id": 2, "startid": 0, "endid": 1}, "geometry": {"type": "MultiLineString"}}"#;
    let g = RouteGraph::from_str(&collection(&[N0, N1, bare]), "nav2.geojson").unwrap();
    let e = g.edge_by_id(2).unwrap();
    assert_eq!(e.polyline, vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0)]);
    assert_eq!(e.geometry_kind, EdgeGeometryKind::MultiLineString);
}

// ---- shortest paths against brute force -----------------------------------

/// Minimum over all simple paths of the summed edge lengths (exhaustive DFS).
fn brute_force_min(g: &RouteGraph, from: u64, to: u64) -> Option<f64> {
    fn dfs(
        g: &RouteGraph,
        at: u64,
        to: u64,
        seen: &mut Vec<u64>,
        so_far: f64,
        best: &mut Option<f64>,
    ) {
        if at == to {
            *best = Some(best.map_or(so_far, |b| b.min(so_far)));
            return;
        }
        for e in g.outgoing_edges(at) {
            if !seen.contains(&e.end_id) {
                seen.push(e.end_id);
                dfs(g, e.end_id, to, seen, so_far + e.length_m(), best);
                seen.pop();
            }
        }
    }
    let mut best = None;
    dfs(g, from, to, &mut vec![from], 0.0, &mut best);
    best
}

fn random_graph(points: &[(f64, f64)], edges: &[(usize, usize, (f64, f64))]) -> RouteGraph {
    let mut g = RouteGraph::new("random");
    for (i, &(x, y)) in points.iter().enumerate() {
        g.add_node(i as u64, Vec2::new(x, y), None).unwrap();
    }
    let n = points.len();
    for (k, &(a, b, (mx, my))) in edges.iter().enumerate() {
        let (a, b) = (a % n, b % n);
        let pa = Vec2::new(points[a].0, points[a].1);
        let pb = Vec2::new(points[b].0, points[b].1);
        // A detour through a random middle point makes lengths differ from straight lines.
        let line = vec![pa, Vec2::new(mx, my), pb];
        g.add_edge(1000 + k as u64, a as u64, b as u64, line, Map::new())
            .unwrap();
    }
    g
}

proptest! {
    #[test]
    fn dijkstra_matches_brute_force(
        points in prop::collection::vec((-10.0..10.0f64, -10.0..10.0f64), 1..7),
        edges in prop::collection::vec((0usize..7, 0usize..7, (-10.0..10.0f64, -10.0..10.0f64)), 0..16),
        from in 0usize..7,
        to in 0usize..7,
    ) {
        let g = random_graph(&points, &edges);
        let (from, to) = ((from % points.len()) as u64, (to % points.len()) as u64);
        let found = g.shortest_path(from, to);
        let expected = brute_force_min(&g, from, to);
        prop_assert_eq!(found.is_some(), expected.is_some());
        prop_assert_eq!(found.is_some(), g.reachable_from(from).contains(&to));
        if let (Some(route), Some(best)) = (found, expected) {
            // Same sums of the same floats in possibly different order: 1e-9 m.
            prop_assert!((route.length_m - best).abs() < 1e-9, "{} vs {}", route.length_m, best);
            // The route is a real chain of edges whose lengths add up.
            let mut at = from;
            let mut sum = 0.0;
            for (i, id) in route.edge_ids.iter().enumerate() {
                let e = g.edge_by_id(*id).unwrap();
                prop_assert_eq!(e.start_id, at);
                prop_assert_eq!(route.node_ids[i + 1], e.end_id);
                at = e.end_id;
                sum += e.length_m();
            }
            prop_assert_eq!(at, to);
            prop_assert!((sum - route.length_m).abs() < 1e-12);
        }
    }

    #[test]
    fn parser_never_panics(text in "\\PC{0,200}") {
        let _ = RouteGraph::from_str(&text, "fuzz.geojson");
    }

    #[test]
    fn parser_never_panics_on_mangled_valid_file(cut in 0usize..400, junk in "[\\[\\]{}\":,0-9a-z ]{0,8}") {
        let text = collection(&[N0, N1, E2]);
        let cut = cut.min(text.len());
        let mangled = format!("{}{}{}", &text[..cut], junk, &text[cut..]);
        if let Err(e) = RouteGraph::from_str(&mangled, "fuzz.geojson") {
            prop_assert!(e.location().is_some());
        }
    }
}

/// A graph of more features than the limit is refused from a count on the
/// text, before any feature is parsed, at the first feature beyond it; one
/// at the limit loads (before the limit, a million nodes took 30 s and 2.5 GB).
#[test]
fn a_graph_beyond_the_feature_limit_is_refused_where_it_crosses_it() {
    let limit = crate::limits::MAX_ROUTE_FEATURES;
    let feature = |i: usize| {
        format!(
            "{{\"type\":\"Feature\",\"properties\":{{\"id\":{i}}},\"geometry\":{{\"type\":\"Point\",\"coordinates\":[{}.0,{}.0]}}}}",
            i % 1000,
            i / 1000
        )
    };
    let text = |n: usize| {
        let body: Vec<String> = (0..n).map(feature).collect();
        format!(
            "{{\"type\":\"FeatureCollection\",\"features\":[\n{}\n]}}",
            body.join(",\n")
        )
    };
    let at_limit = RouteGraph::from_str(&text(limit), "big.geojson").expect("at the limit");
    assert_eq!(at_limit.node_count(), limit);
    match RouteGraph::from_str(&text(limit + 1), "big.geojson") {
        Err(RouteError::Schema { location, message }) => {
            assert!(message.contains(&format!("{}", limit + 1)), "{message}");
            // Line 1 is the collection's head; feature k is on line k + 2.
            assert_eq!(location.map(|l| l.line), Some(limit + 2));
        }
        other => panic!("expected the feature limit, got {other:?}"),
    }
}

/// An edge (a feature naming `startid` and `endid`) with a geometry other
/// than a line is an error, not a feature kept aside; coordinates beyond
/// ±10 km of the origin are refused.
#[test]
fn an_edge_of_the_wrong_geometry_or_far_away_is_refused() {
    let edge = |geometry: &str| {
        format!(
            "{{\"type\":\"FeatureCollection\",\"features\":[{N0},{N1},{{\"type\":\"Feature\",\"properties\":{{\"id\":2,\"startid\":0,\"endid\":1}},\"geometry\":{geometry}}}]}}"
        )
    };
    let polygon = edge("{\"type\":\"Polygon\",\"coordinates\":[[[0,0],[1,0],[1,1],[0,0]]]}");
    assert!(matches!(
        RouteGraph::from_str(&polygon, "p.geojson"),
        Err(RouteError::Schema { message, .. }) if message.contains("found a Polygon")
    ));
    let far = edge("{\"type\":\"LineString\",\"coordinates\":[[0,0],[1e9,0],[1,0]]}");
    assert!(matches!(
        RouteGraph::from_str(&far, "f.geojson"),
        Err(RouteError::BadGeometry { message, .. }) if message.contains("beyond")
    ));
    // A feature without ends keeps Nav2's rule: any geometry, kept verbatim.
    let other = format!(
        "{{\"type\":\"FeatureCollection\",\"features\":[{N0},{N1},{{\"type\":\"Feature\",\"properties\":{{\"id\":9}},\"geometry\":{{\"type\":\"Polygon\",\"coordinates\":[]}}}}]}}"
    );
    assert!(RouteGraph::from_str(&other, "o.geojson").is_ok());
}
