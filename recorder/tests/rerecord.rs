//! The demo routes are recorded, not drawn: every edge of
//! `maps/niguarda/routes.geojson` was recorded by `budde record --script`
//! from its teleop script in `maps/niguarda/teleop/`. Re-recording one edge
//! from its script (same seed: the simulator is deterministic) lands within
//! 0.1 m of the committed edge.

use std::path::{Path, PathBuf};

use budde_core::planning::routes::RouteGraph;
use budde_recorder::route::diff::edge_diff;
use budde_recorder::route::{PROVENANCE, SimSite, TeleopScript, record_script};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read_dir").flatten() {
        let target = to.join(e.file_name());
        if e.path().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).expect("copy");
        }
    }
}

#[test]
fn the_committed_graph_is_recorded_and_keeps_the_demo_nodes() {
    let g = RouteGraph::load(root().join("maps/niguarda/routes.geojson")).expect("routes");
    let nodes = RouteGraph::load(root().join("maps/niguarda/teleop/nodes.geojson")).expect("nodes");
    assert_eq!((g.node_count(), g.edge_count()), (12, 19));
    assert_eq!(nodes.edge_count(), 0);
    for n in nodes.nodes() {
        let r = g.node_by_id(n.id).expect("node kept");
        assert_eq!((r.position, r.name()), (n.position, n.name()));
    }
    assert!(g.edges().all(|e| e.generated_by() == Some(PROVENANCE)));
    let scripts = std::fs::read_dir(root().join("maps/niguarda/teleop"))
        .expect("teleop")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("edge-"))
        .count();
    assert_eq!(scripts, 19, "one script per edge");
    // The cues drawn on the demo survive re-recording (door, crossing, stairs).
    let cues: usize = g.edges().map(|e| e.cues().len()).sum();
    assert_eq!(cues, 9);
}

#[test]
fn re_recording_an_edge_from_its_script_matches_the_committed_edge() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let site_dir = tmp.path().join("maps/niguarda");
    copy_dir(&root().join("maps/niguarda"), &site_dir);
    let routes = site_dir.join("routes.geojson");
    std::fs::copy(site_dir.join("teleop/nodes.geojson"), &routes).expect("nodes only");
    let site = SimSite::load(
        &site_dir.join("site.toml"),
        &root().join("missions/robots/yape.toml"),
        &root().join("missions/profiles/blind.toml"),
    )
    .expect("site");
    // Entrance → the first junction: 4 m south, 7.6 s of driving.
    let script =
        TeleopScript::load(&root().join("maps/niguarda/teleop/edge-02-0-2.toml")).expect("script");
    let (route, ticks) = record_script(
        &site,
        &routes,
        &script,
        1,
        "2026-12-13T10:00:00Z".into(),
        "0".repeat(64),
    )
    .expect("recorded");
    assert_eq!(ticks.len(), 77, "76 ticks of 0.1 s after the start");
    let committed = RouteGraph::load(root().join("maps/niguarda/routes.geojson")).expect("routes");
    let old = committed
        .edges()
        .find(|e| e.start_id == 0 && e.end_id == 2)
        .expect("edge 0 → 2");
    let new = &route.edges[0];
    assert_eq!((new.start_id, new.end_id), (0, 2));
    let diff = edge_diff(old.id, &old.polyline, new.id, &new.polyline);
    // Tolerance of the issue: 0.1 m (symmetric Hausdorff, sampled every 2 cm).
    assert!(diff.max_deviation_m < 0.1, "{diff:?}");
    assert!((diff.new_length_m - 4.0).abs() < 0.1, "{diff:?}");
    // The recorded poses are the localizer's, not the truth: they differ
    // (by the localization error, centimetres) somewhere along the drive.
    let max_error_m = ticks
        .iter()
        .map(|d| (d.pose.position() - d.truth.position()).norm())
        .fold(0.0, f64::max);
    assert!(max_error_m > 1e-4 && max_error_m < 0.2, "{max_error_m}");
}
