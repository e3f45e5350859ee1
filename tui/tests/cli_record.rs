//! `budde record --script` (issue 7): a scripted drive from `bar` becomes two
//! edges and a new POI in a copy of the demo site; the graph still validates;
//! `--undo` restores the graph (same edges, no new POI).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn budde(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_budde"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run budde");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_scripted_drive_becomes_a_two_way_edge_to_a_new_poi() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let site = tmp.path().join("site");
    std::fs::create_dir_all(&site).expect("mkdir");
    for f in ["routes.geojson", "navigability.png", "navigability.yaml"] {
        std::fs::copy(root().join("maps/niguarda").join(f), site.join(f)).expect("copy");
    }
    let routes = site.join("routes.geojson");
    let before = std::fs::read(&routes).expect("routes");
    let script = tmp.path().join("pharmacy.toml");
    std::fs::write(
        &script,
        "start = \"bar\"\nend = { new_poi = \"pharmacy\" }\ntwo_way = true\nenvironment = \"indoor\"\n\n\
         [[commands]]\nduration_s = 4.0\nv_mps = 0.5\nomega_rps = 0.0\ncue = { kind = \"door\", text = \"pharmacy door\" }\n",
    )
    .expect("script");
    let r = routes.to_string_lossy().into_owned();
    let (code, stdout, stderr) = budde(
        tmp.path(),
        &[
            "record",
            "--script",
            &script.to_string_lossy(),
            "--routes",
            &r,
        ],
    );
    assert_eq!(code, 0, "{stdout}{stderr}");
    let text = std::fs::read_to_string(&routes).expect("routes");
    let graph =
        budde_core::planning::routes::RouteGraph::from_str(&text, "routes.geojson").expect("loads");
    let pharmacy = graph.node_by_name("pharmacy").expect("new POI");
    // 4 s at 0.5 m/s east of the bar at (12, 84).
    assert!(
        (pharmacy.position - budde_core::geom::Vec2::new(14.0, 84.0)).norm() < 0.05,
        "{:?}",
        pharmacy.position
    );
    let recorded: Vec<_> = graph
        .edges()
        .filter(|e| e.generated_by() == Some("recorded by teleop"))
        .collect();
    assert_eq!(recorded.len(), 2, "two-way: two edges");
    assert!(recorded.iter().all(|e| (e.length_m() - 2.0).abs() < 0.05));
    assert!(recorded.iter().any(|e| !e.cues().is_empty()));
    let (code, _, stderr) = budde(tmp.path(), &["record", "--undo", "--routes", &r]);
    assert_eq!(code, 0, "{stderr}");
    let after = budde_core::planning::routes::RouteGraph::from_str(
        &std::fs::read_to_string(&routes).expect("routes"),
        "r",
    )
    .expect("loads");
    let original =
        budde_core::planning::routes::RouteGraph::from_str(&String::from_utf8_lossy(&before), "r")
            .expect("loads");
    assert_eq!(after.edge_count(), original.edge_count());
    assert!(after.node_by_name("pharmacy").is_none());
}

#[test]
fn a_bad_script_is_a_clear_error() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let script = tmp.path().join("bad.toml");
    std::fs::write(
        &script,
        "start = \"bar\"\nend = \"snap\"\n[[commands]]\nduration = 4.0\n",
    )
    .expect("write");
    let routes = root().join("maps/niguarda/routes.geojson");
    let (code, _, stderr) = budde(
        tmp.path(),
        &[
            "record",
            "--script",
            &script.to_string_lossy(),
            "--routes",
            &routes.to_string_lossy(),
        ],
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("bad.toml") && stderr.contains(":4:"),
        "{stderr}"
    );
}
