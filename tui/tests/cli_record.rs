//! `budde record --script`: a scripted drive from `bar` becomes two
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

/// Distance the robot file's longitudinal plant covers from rest under a
/// constant speed reference held for `ticks` ticks of 0.1 s.
fn plant_travel_m(v_ref_mps: f64, ticks: usize) -> f64 {
    let mut v = budde_core::config::validate::Validator::default();
    let robot = v
        .robot(&root().join("missions/robots/yape.toml"))
        .expect("robot");
    let mut plant =
        budde_core::model::SwitchingPlant::new(&robot.longitudinal_model()).expect("plant");
    for _ in 0..ticks {
        plant.step_v_ref(v_ref_mps, 0.1);
    }
    plant.position_m()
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
fn a_scripted_drive_becomes_a_two_way_edge_to_a_new_poi() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // The whole site (world, maps) and the robot and profile the simulator drives.
    copy_dir(
        &root().join("maps/niguarda"),
        &tmp.path().join("maps/niguarda"),
    );
    copy_dir(&root().join("missions"), &tmp.path().join("missions"));
    let site = tmp.path().join("maps/niguarda");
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
    // 4 s at 0.5 m/s east of the bar at (12, 84). Reference: the robot
    // file's longitudinal plant alone, stepped with the same references (it
    // lags far behind a unicycle's 2 m). The recorded end adds the
    // localizer's error and the 5 cm simplification: tolerance 0.1 m.
    let travel_m = plant_travel_m(0.5, 40);
    assert!(travel_m < 1.5, "the plant lags: {travel_m}");
    let expected = budde_core::geom::Vec2::new(12.0 + travel_m, 84.0);
    assert!(
        (pharmacy.position - expected).norm() < 0.1,
        "{:?} vs {expected:?}",
        pharmacy.position
    );
    let recorded: Vec<_> = graph
        .edges()
        .filter(|e| e.start_id == pharmacy.id || e.end_id == pharmacy.id)
        .collect();
    assert!(
        recorded
            .iter()
            .all(|e| e.generated_by() == Some("recorded by teleop"))
    );
    assert_eq!(recorded.len(), 2, "two-way: two edges");
    assert!(
        recorded
            .iter()
            .all(|e| (e.length_m() - travel_m).abs() < 0.1)
    );
    // Provenance: the localizer's quality along the edge.
    assert!(recorded.iter().all(|e| {
        e.localization_quality()
            .is_some_and(|q| q.min > 0.5 && q.mean <= 1.0)
    }));
    assert!(stdout.contains("localization error"), "{stdout}");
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
