//! The route graphs we write must load in Nav2's Route Server. This holds them
//! to the rules of Nav2's GeoJSON graph file loader, written out here from the
//! loader's behaviour (docs/route-graph-format.md lists them) and applied to
//! the raw JSON: our own reader plays no part in the verdict.
//!
//! The checker is itself checked: it accepts Nav2's own sample graphs
//! (`tests/interop/nav2/`) and refuses each way of breaking a small graph that
//! Nav2's loader refuses, among them our older cue shape (an array of objects).

// Tests fail loudly on a broken fixture; unwrap is the clearest way to say so.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use budde_core::geom::Vec2;
use budde_core::planning::routes::{CueAnnotation, CueKind, RouteGraph, cues_value};
use serde_json::{Map, Value, json};

// ---- the checker -----------------------------------------------------------

/// Everything in `text` that Nav2's GeoJSON loader would throw on, refuse, or
/// silently read as something else. Empty means Nav2 loads it as written.
fn nav2_problems(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let root: Value = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => return vec![format!("not JSON: {e}")],
    };
    // The loader iterates `features`; a missing one is an empty graph.
    let features: Vec<&Value> = match root.get("features") {
        Some(Value::Array(a)) => a.iter().collect(),
        Some(Value::Object(m)) => m.values().collect(),
        _ => {
            out.push("no `features` array: Nav2 finds no nodes and no edges".into());
            Vec::new()
        }
    };
    let mut nodes = Vec::new();
    let mut edges = Vec::new();
    for (i, f) in features.iter().enumerate() {
        // Every feature's `geometry.type` is read, whatever the feature.
        let Some(kind) = f
            .as_object()
            .and_then(|f| f.get("geometry"))
            .and_then(Value::as_object)
            .and_then(|g| g.get("type"))
        else {
            out.push(format!(
                "features[{i}]: needs an object `geometry` with a `type`"
            ));
            continue;
        };
        match kind.as_str() {
            Some("Point") => nodes.push((i, *f)),
            Some("LineString" | "MultiLineString") => edges.push((i, *f)),
            // Any other geometry is skipped by the loader.
            _ => {}
        }
    }
    if nodes.is_empty() || edges.is_empty() {
        out.push(format!(
            "Nav2 refuses a graph without nodes or edges ({} nodes, {} edges)",
            nodes.len(),
            edges.len()
        ));
    }
    let mut node_ids = BTreeSet::new();
    for (i, f) in &nodes {
        let at = format!("features[{i}] (node)");
        let Some(props) = f.get("properties").and_then(Value::as_object) else {
            out.push(format!("{at}: needs a `properties` object"));
            continue;
        };
        if let Some(id) = id_field(props, "id", &at, &mut out)
            && !node_ids.insert(id)
        {
            out.push(format!(
                "{at}: node id {id} repeats; Nav2 keeps only the last node with it"
            ));
        }
        if let Some(frame) = props.get("frame")
            && !frame.is_string()
        {
            out.push(format!("{at}: `frame` must be a string, found {frame}"));
        }
        let xy = f["geometry"].get("coordinates").and_then(Value::as_array);
        if !xy.is_some_and(|c| c.len() >= 2 && c[0].is_number() && c[1].is_number()) {
            out.push(format!(
                "{at}: a Point needs `coordinates` [x, y] of numbers"
            ));
        }
        common_properties(props, &at, &mut out);
    }
    for (i, f) in &edges {
        let at = format!("features[{i}] (edge)");
        let Some(props) = f.get("properties").and_then(Value::as_object) else {
            out.push(format!("{at}: needs a `properties` object"));
            continue;
        };
        id_field(props, "id", &at, &mut out);
        for end in ["startid", "endid"] {
            if let Some(id) = id_field(props, end, &at, &mut out)
                && !node_ids.contains(&id)
            {
                out.push(format!("{at}: `{end}` {id} is not a node id"));
            }
        }
        if let Some(cost) = props.get("cost")
            && !cost.is_number()
        {
            out.push(format!("{at}: `cost` must be a number, found {cost}"));
        }
        if let Some(o) = props.get("overridable")
            && !o.is_boolean()
        {
            out.push(format!("{at}: `overridable` must be a boolean, found {o}"));
        }
        common_properties(props, &at, &mut out);
    }
    out
}

/// An id Nav2 reads into an `unsigned int`: present, a whole number, 0 ..= u32::MAX.
fn id_field(props: &Map<String, Value>, key: &str, at: &str, out: &mut Vec<String>) -> Option<u64> {
    match props.get(key) {
        None => out.push(format!("{at}: `{key}` is required")),
        Some(v) => match v.as_u64() {
            Some(id) if id <= u64::from(u32::MAX) => return Some(id),
            _ => out.push(format!(
                "{at}: `{key}` must be a whole number in 0 ..= {}, found {v}",
                u32::MAX
            )),
        },
    }
    None
}

/// `metadata` and `operations`, read the same way on nodes and edges.
fn common_properties(props: &Map<String, Value>, at: &str, out: &mut Vec<String>) {
    if let Some(m) = props.get("metadata") {
        metadata_rules(m, &format!("{at}.metadata"), out);
    }
    let Some(ops) = props.get("operations") else {
        return;
    };
    let ops: Vec<(String, &Value)> = match ops {
        Value::Object(m) => m.iter().map(|(k, v)| (k.clone(), v)).collect(),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
        other => {
            out.push(format!(
                "{at}.operations: must be an object or an array of operations, found {other}"
            ));
            return;
        }
    };
    for (name, op) in ops {
        let here = format!("{at}.operations.{name}");
        let Some(op) = op.as_object() else {
            out.push(format!("{here}: an operation must be an object"));
            continue;
        };
        if !op.get("type").is_some_and(Value::is_string) {
            out.push(format!("{here}: needs a string `type`"));
        }
        match op.get("trigger").and_then(Value::as_str) {
            Some("NODE" | "ON_ENTER" | "ON_EXIT") => {}
            None if !op.contains_key("trigger") => {
                out.push(format!("{here}: needs a `trigger`"));
            }
            _ => out.push(format!(
                "{here}: `trigger` other than NODE, ON_ENTER, ON_EXIT is read as NODE"
            )),
        }
        if let Some(m) = op.get("metadata") {
            metadata_rules(m, &format!("{here}.metadata"), out);
        }
    }
}

/// Nav2's metadata conversion: an object whose values are numbers, booleans,
/// strings, arrays of those, or objects of the same kind (to any depth).
fn metadata_rules(m: &Value, at: &str, out: &mut Vec<String>) {
    let Some(m) = m.as_object() else {
        out.push(format!("{at}: must be an object, found {m}"));
        return;
    };
    let primitive = |v: &Value| v.is_number() || v.is_boolean() || v.is_string();
    for (key, value) in m {
        let here = format!("{at}.{key}");
        match value {
            Value::Object(_) => metadata_rules(value, &here, out),
            Value::Array(items) => {
                if let Some(bad) = items.iter().find(|v| !primitive(v)) {
                    out.push(format!(
                        "{here}: Failed to convert: an array may hold only numbers, booleans and strings, found {bad}"
                    ));
                }
            }
            v if primitive(v) => {}
            other => out.push(format!("{here}: Failed to convert: {other}")),
        }
    }
}

// ---- the checker against Nav2's own files and refusals ---------------------

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Two nodes and an edge between them, as Nav2's own loader tests start from.
fn small() -> Value {
    json!({
        "type": "FeatureCollection",
        "features": [
            { "type": "Feature", "properties": { "id": 0, "frame": "map" },
              "geometry": { "type": "Point", "coordinates": [0.0, 0.0] } },
            { "type": "Feature", "properties": { "id": 1, "frame": "map" },
              "geometry": { "type": "Point", "coordinates": [1.0, 0.0] } },
            { "type": "Feature", "properties": { "id": 2, "startid": 0, "endid": 1 },
              "geometry": { "type": "MultiLineString", "coordinates": [[[0.0, 0.0], [1.0, 0.0]]] } }
        ]
    })
}

fn problems_of(v: &Value) -> Vec<String> {
    nav2_problems(&v.to_string())
}

#[test]
fn the_checker_accepts_nav2s_own_sample_graphs() {
    let dir = root().join("tests/interop/nav2");
    for name in [
        "sample_graph.geojson",
        "depot_graph.geojson",
        "warehouse_graph.geojson",
    ] {
        let p = nav2_problems(&read(&dir.join(name)));
        assert!(p.is_empty(), "{name}: {p:#?}");
    }
    // Nested metadata and an object of operations, as in Nav2's loader tests.
    let mut g = small();
    g["features"][0]["properties"]["metadata"] = json!({
        "person": { "name": "josh", "can_drive": true, "top_speed": 0.85, "age": 29 },
        "array": [0.0, 1.0, 2.0]
    });
    g["features"][0]["properties"]["operations"] = json!({
        "open_door": { "type": "open_door", "trigger": "ON_EXIT", "metadata": { "color": "green" } }
    });
    g["features"][2]["properties"]["metadata"] = json!({ "color": "green" });
    assert_eq!(problems_of(&g), Vec::<String>::new());
}

#[test]
fn the_checker_refuses_what_nav2s_loader_refuses() {
    type Edit = fn(&mut Value);
    let cases: [(&str, Edit, &str); 14] = [
        (
            "no nodes",
            |g| {
                g["features"].as_array_mut().unwrap().drain(..2);
            },
            "without nodes or edges",
        ),
        (
            "no edges",
            |g| {
                g["features"].as_array_mut().unwrap().pop();
            },
            "without nodes or edges",
        ),
        (
            "node without id",
            |g| {
                g["features"][0]["properties"]
                    .as_object_mut()
                    .unwrap()
                    .remove("id");
            },
            "`id` is required",
        ),
        (
            "id as a string",
            |g| g["features"][1]["properties"]["id"] = json!("1"),
            "whole number",
        ),
        (
            "negative id",
            |g| g["features"][1]["properties"]["id"] = json!(-1),
            "whole number",
        ),
        (
            "start id unknown",
            |g| g["features"][2]["properties"]["startid"] = json!(100),
            "`startid` 100",
        ),
        (
            "end id unknown",
            |g| g["features"][2]["properties"]["endid"] = json!(1000),
            "`endid` 1000",
        ),
        (
            "feature without geometry",
            |g| {
                g["features"][2].as_object_mut().unwrap().remove("geometry");
            },
            "geometry",
        ),
        (
            "null in metadata",
            |g| g["features"][0]["properties"]["metadata"] = json!({ "a": null }),
            "Failed to convert",
        ),
        (
            "array of objects in metadata",
            |g| {
                g["features"][2]["properties"]["metadata"] =
                    json!({ "cues": [ { "kind": "door", "station_m": 1.0 } ] });
            },
            "Failed to convert",
        ),
        (
            "array of arrays in operation metadata",
            |g| {
                g["features"][2]["properties"]["operations"] = json!({ "o": { "type": "o", "trigger": "NODE", "metadata": { "xy": [[1.0, 2.0]] } } });
            },
            "Failed to convert",
        ),
        (
            "operation without trigger",
            |g| {
                g["features"][0]["properties"]["operations"] =
                    json!({ "stop": { "type": "stop" } });
            },
            "needs a `trigger`",
        ),
        (
            "cost as text",
            |g| g["features"][2]["properties"]["cost"] = json!("10"),
            "`cost`",
        ),
        (
            "repeated node id",
            |g| g["features"][1]["properties"]["id"] = json!(0),
            "repeats",
        ),
    ];
    for (what, edit, expected) in cases {
        let mut g = small();
        edit(&mut g);
        let p = problems_of(&g);
        assert!(
            p.iter().any(|m| m.contains(expected)),
            "{what}: expected a problem with {expected:?}, got {p:#?}"
        );
    }
}

// ---- what we write ---------------------------------------------------------

const OLD_SHAPE: &str = r#"{
  "type": "FeatureCollection",
  "features": [
    { "type": "Feature", "properties": { "id": 1, "metadata": { "name": "a" } }, "geometry": { "type": "Point", "coordinates": [0.0, 0.0] } },
    { "type": "Feature", "properties": { "id": 2, "metadata": { "name": "b" } }, "geometry": { "type": "Point", "coordinates": [10.0, 0.0] } },
    { "type": "Feature",
      "properties": { "id": 10, "startid": 1, "endid": 2,
        "metadata": { "environment": "indoor",
          "cues": [ { "kind": "stairs", "station_m": 7.0 },
                    { "kind": "door", "station_m": 2.5, "text": "double door" },
                    { "kind": "crossing", "station_m": 2.5, "text": "" } ] } },
      "geometry": { "type": "LineString", "coordinates": [[0.0, 0.0], [10.0, 0.0]] } }
  ]
}
"#;

fn expected_cues() -> Vec<CueAnnotation> {
    vec![
        CueAnnotation {
            kind: CueKind::Door,
            station_m: 2.5,
            text: Some("double door".into()),
        },
        CueAnnotation {
            kind: CueKind::Crossing,
            station_m: 2.5,
            text: None,
        },
        CueAnnotation {
            kind: CueKind::Stairs,
            station_m: 7.0,
            text: None,
        },
    ]
}

#[test]
fn the_older_cue_shape_breaks_nav2s_rules_and_is_still_read() {
    let p = nav2_problems(OLD_SHAPE);
    assert_eq!(p.len(), 1, "{p:#?}");
    assert!(
        p[0].contains("metadata.cues") && p[0].contains("Failed to convert"),
        "{p:#?}"
    );
    let g = RouteGraph::from_str(OLD_SHAPE, "old.geojson").unwrap();
    assert_eq!(g.edge_by_id(10).unwrap().cues(), expected_cues());
}

#[test]
fn saving_an_older_file_writes_cues_nav2_loads_with_the_same_data() {
    let g = RouteGraph::from_str(OLD_SHAPE, "old.geojson").unwrap();
    let written = g.to_string();
    assert_eq!(nav2_problems(&written), Vec::<String>::new());
    let v: Value = serde_json::from_str(&written).unwrap();
    // Columns in file order, ties included; "" stands for no text.
    assert_eq!(
        v["features"][2]["properties"]["metadata"]["cues"],
        json!({
            "kind": ["stairs", "door", "crossing"],
            "station_m": [7.0, 2.5, 2.5],
            "text": ["", "double door", ""]
        })
    );
    let back = RouteGraph::from_str(&written, "new.geojson").unwrap();
    assert_eq!(back.edge_by_id(10).unwrap().cues(), expected_cues());
    // Loading our own output changes nothing more.
    assert_eq!(back.to_string(), written);
}

#[test]
fn a_graph_built_and_saved_by_us_meets_nav2s_rules() {
    let mut g = RouteGraph::new("built");
    g.add_node(0, Vec2::new(0.0, 0.0), Some("entrance"))
        .unwrap();
    g.add_node(1, Vec2::new(12.0, 0.0), None).unwrap();
    g.add_node(2, Vec2::new(12.0, 9.0), Some("cardiology"))
        .unwrap();
    let cues = [
        CueAnnotation {
            kind: CueKind::Door,
            station_m: 4.0,
            text: Some("automatic door".into()),
        },
        CueAnnotation {
            kind: CueKind::Stairs,
            station_m: 11.0,
            text: None,
        },
    ];
    let mut meta = Map::new();
    meta.insert("environment".into(), json!("indoor"));
    meta.insert("speed_limit_mps".into(), json!(0.8));
    meta.insert("cues".into(), cues_value(&cues));
    meta.insert("recorded_at".into(), json!("2026-03-01T10:22:31Z"));
    meta.insert("map_sha256".into(), json!("ab".repeat(32)));
    meta.insert(
        "localization_quality".into(),
        json!({ "min": 0.7, "mean": 0.9 }),
    );
    meta.insert("provenance".into(), json!("recorded by teleop"));
    let line = |a: [f64; 2], b: [f64; 2]| vec![Vec2::new(a[0], a[1]), Vec2::new(b[0], b[1])];
    g.add_edge(3, 0, 1, line([0.0, 0.0], [12.0, 0.0]), meta)
        .unwrap();
    // An edge given cues in the older shape is stored in the new one.
    let mut old = Map::new();
    old.insert(
        "cues".into(),
        json!([ { "kind": "crossing", "station_m": 3.0, "text": "cashiers" } ]),
    );
    g.add_edge(4, 1, 2, line([12.0, 0.0], [12.0, 9.0]), old)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("routes.geojson");
    g.save(&path).unwrap();
    let text = read(&path);
    assert_eq!(nav2_problems(&text), Vec::<String>::new());
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        v["features"][3]["properties"]["metadata"]["cues"],
        json!({ "kind": ["door", "stairs"], "station_m": [4.0, 11.0], "text": ["automatic door", ""] })
    );
    assert_eq!(
        v["features"][4]["properties"]["metadata"]["cues"],
        json!({ "kind": ["crossing"], "station_m": [3.0], "text": ["cashiers"] })
    );
    let back = RouteGraph::load(&path).unwrap();
    assert_eq!(back.edge_by_id(3).unwrap().cues(), cues.to_vec());
}

/// Every route graph the repository ships for use (not the invalid fixtures).
fn bundled_graphs() -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![
        root().join("maps"),
        root().join("tests/valid"),
        root().join("core/tests/fixtures/routes"),
    ];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if p.is_dir() {
                stack.push(p);
            } else if name == "routes.geojson"
                || (name.starts_with("valid-") && name.ends_with(".geojson"))
            {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn the_bundled_route_graphs_meet_nav2s_rules() {
    let graphs = bundled_graphs();
    let niguarda = root().join("maps/niguarda/routes.geojson");
    assert!(graphs.contains(&niguarda), "{graphs:?}");
    assert!(graphs.len() >= 2, "{graphs:?}");
    for path in &graphs {
        let text = read(path);
        let p = nav2_problems(&text);
        assert!(p.is_empty(), "{}: {p:#?}", path.display());
    }
    // The demo's graph has cues to check (the 9 annotated doors, crossings, stairs),
    // and it is exactly what our writer writes.
    let text = read(&niguarda);
    let g = RouteGraph::from_str(&text, "routes.geojson").unwrap();
    assert_eq!(g.edges().map(|e| e.cues().len()).sum::<usize>(), 9);
    assert_eq!(g.to_string(), text);
}
