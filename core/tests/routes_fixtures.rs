//! Route-graph fixtures (dora-style `valid-*` / `invalid-*` files): each invalid
//! file is rejected with its code at the line of the offending text, and the
//! valid hospital graph plans the three missions docs/design.md §3 ships.

// Tests fail loudly on a broken fixture; unwrap is the clearest way to say so.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use budde_core::planning::plan::MissionPlan;
use budde_core::planning::routes::{CueKind, Environment, RouteGraph};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/routes")
        .join(name)
}

#[test]
fn every_invalid_fixture_names_its_code_file_and_line() {
    let cases = [
        ("invalid-json.geojson", "routes::json", 5),
        ("invalid-schema.geojson", "routes::schema", 6),
        ("invalid-duplicate-id.geojson", "routes::duplicate-id", 7),
        (
            "invalid-duplicate-name.geojson",
            "routes::duplicate-name",
            7,
        ),
        ("invalid-missing-node.geojson", "routes::missing-node", 9),
        ("invalid-bad-geometry.geojson", "routes::bad-geometry", 8),
        ("invalid-bad-metadata.geojson", "routes::bad-metadata", 10),
    ];
    let listed: Vec<String> = std::fs::read_dir(fixture(""))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("invalid-"))
        .collect();
    // No fixture goes untested.
    assert_eq!(listed.len(), cases.len());
    for (name, code, line) in cases {
        let path = fixture(name);
        let e = RouteGraph::load(&path).unwrap_err();
        assert_eq!(e.code(), code, "{name}: {e}");
        let loc = e.location().unwrap();
        assert_eq!(loc.line, line, "{name}: {e}");
        assert!(loc.file.ends_with(name));
        // The message a technician sees starts with file:line:column.
        assert!(
            e.to_string()
                .starts_with(&format!("{}:{line}:", path.display())),
            "{e}"
        );
    }
}

#[test]
fn warning_fixture_loads_with_a_located_warning() {
    let g = RouteGraph::load(fixture("warning-edge-endpoint-mismatch.geojson")).unwrap();
    let codes: Vec<(&str, usize)> = g
        .warnings()
        .iter()
        .map(|w| (w.code(), w.location().unwrap().line))
        .collect();
    assert_eq!(codes, vec![("routes::edge-endpoint-mismatch", 8)]);
}

#[test]
fn hospital_fixture_plans_the_shipped_missions() {
    let g = RouteGraph::load(fixture("valid-hospital.geojson")).unwrap();
    assert!(g.warnings().is_empty());
    let e = g.edge_by_id(102).unwrap();
    assert_eq!(e.environment(), Some(Environment::Indoor));
    assert_eq!(e.speed_limit_mps(), Some(1.0));
    assert_eq!(
        g.edge_by_id(100).unwrap().environment(),
        Some(Environment::Outdoor)
    );

    // entrance (0,0) → lobby (12,0) → cardiology (12,20): 12 + 20 m.
    let to_cardiology = MissionPlan::build(&g, "entrance", &["cardiology"]).unwrap();
    assert!((to_cardiology.length_m() - 32.0).abs() < 1e-12);
    let cues: Vec<(CueKind, f64)> = to_cardiology
        .cues
        .iter()
        .map(|c| (c.kind, c.station_m))
        .collect();
    assert_eq!(cues, vec![(CueKind::Door, 10.0), (CueKind::Crossing, 20.0)]);

    let back = MissionPlan::build(&g, "cardiology", &["entrance"]).unwrap();
    assert!((back.length_m() - 32.0).abs() < 1e-12);
    // The way-out door is 2 m into edge 101, which starts at station 20.
    assert_eq!(
        back.cues.iter().map(|c| c.station_m).collect::<Vec<_>>(),
        vec![22.0]
    );

    // entrance → bar (12 + 8) → cardiology (8 back to the lobby + 20).
    let detour = MissionPlan::build(&g, "entrance", &["bar", "cardiology"]).unwrap();
    assert!((detour.length_m() - 48.0).abs() < 1e-12);
    assert_eq!(
        detour.pois,
        vec![
            ("entrance".into(), 0.0),
            ("bar".into(), 20.0),
            ("cardiology".into(), 48.0)
        ]
    );
    assert_eq!(detour.legs[1].node_ids, vec![4, 2, 3]);
}
