//! A facility set up only through `budde`'s commands (docs/site-setup.md): a
//! SLAM-style map written here (a corridor and a room behind a 1.0 m door,
//! negative origin, unknown outside), `site new`, `site poi add` (one refused
//! POI with its hint), a guided `record --from --to --via` through the door,
//! `validate` of the site alone, and a cut-off recording's journal that
//! blocks nothing.

mod common;

use common::slam::slam_project as project;
use std::path::Path;
use std::process::Command;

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
fn a_new_facility_from_a_slam_map_with_the_commands_alone() {
    let tmp = project();
    let p = tmp.path();
    let (code, out, err) = budde(
        p,
        &[
            "site",
            "new",
            "maps/clinic",
            "--map",
            "slam/clinic.yaml",
            "--datum",
            "45.0,9.0,120",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    for f in [
        "clinic.yaml",
        "clinic.pgm",
        "localization.yaml",
        "localization.pgm",
        "routes.geojson",
        "world.toml",
        "site.toml",
    ] {
        assert!(
            p.join("maps/clinic").join(f).is_file(),
            "{f} missing: {out}"
        );
    }
    // The map as it came: the image byte for byte, the YAML's values kept.
    assert_eq!(
        std::fs::read(p.join("maps/clinic/clinic.pgm")).expect("copy"),
        std::fs::read(p.join("slam/clinic.pgm")).expect("orig")
    );
    let yaml = std::fs::read_to_string(p.join("maps/clinic/clinic.yaml")).expect("yaml");
    assert!(
        yaml.contains("origin: [-2, -3, 0]") && yaml.contains("free_thresh: 0.25"),
        "{yaml}"
    );
    // A second `site new` into the same folder is refused, and changes nothing.
    let (code, _, err) = budde(
        p,
        &["site", "new", "maps/clinic", "--map", "slam/clinic.yaml"],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("exists already"), "{err}");

    // POIs: the entrance at the corridor's west end facing east; a POI on the
    // wall is refused with the nearest place that fits.
    let (code, out, err) = budde(
        p,
        &[
            "site",
            "poi",
            "maps/clinic",
            "add",
            "entrance",
            "--at",
            "2.5,1.5,0",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    let (code, _, err) = budde(
        p,
        &[
            "site",
            "poi",
            "maps/clinic",
            "add",
            "lab",
            "--at",
            "18,0.1,180",
        ],
    );
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("footprint") && err.contains("nearest place that fits"),
        "{err}"
    );
    let (code, out, err) = budde(
        p,
        &[
            "site",
            "poi",
            "maps/clinic",
            "add",
            "radiology",
            "--at",
            "12.5,6.0,-90",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, _) = budde(p, &["site", "poi", "maps/clinic", "list", "--json"]);
    assert_eq!(code, 0);
    let list: serde_json::Value = serde_json::from_str(&out).expect("json");
    let names: Vec<&str> = list
        .as_array()
        .expect("list")
        .iter()
        .filter_map(|x| x["name"].as_str())
        .collect();
    assert_eq!(names, ["entrance", "radiology"]);

    // A guided recording through the door, both ways.
    let (code, out, err) = budde(
        p,
        &[
            "record",
            "--site",
            "maps/clinic",
            "--from",
            "entrance",
            "--to",
            "radiology",
            "--via",
            "12.5,1.5",
            "--two-way",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    let graph =
        budde_core::planning::routes::RouteGraph::load(p.join("maps/clinic/routes.geojson"))
            .expect("graph");
    assert_eq!(graph.edge_count(), 2, "{out}");
    assert!(!p.join("maps/clinic/routes.geojson.journal").exists());
    // The recorded edge ends on its node.
    let radiology = graph.node_by_name("radiology").expect("poi").id;
    assert!(graph.edges().any(|e| e.end_id == radiology));

    // The site validates on its own, clearance of its edges included.
    let (code, out, err) = budde(p, &["validate", "maps/clinic"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("0 errors"), "{out}{err}");

    // A POI that an edge uses cannot be removed; the edges are named.
    let (code, _, err) = budde(p, &["site", "poi", "maps/clinic", "remove", "radiology"]);
    assert_eq!(code, 1);
    assert!(err.contains("used by edges"), "{err}");

    // A cut-off recording's journal blocks nothing: the next record names the
    // choice, `--journal discard` drops it and records.
    std::fs::write(p.join("maps/clinic/routes.geojson.journal"), "{}\n").expect("journal");
    let (code, _, err) = budde(
        p,
        &[
            "record",
            "--site",
            "maps/clinic",
            "--from",
            "radiology",
            "--to",
            "entrance",
            "--via",
            "12.5,1.5",
            "--replace",
        ],
    );
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("--journal recover") && err.contains("--journal discard"),
        "{err}"
    );
    let (code, out, err) = budde(
        p,
        &[
            "record",
            "--site",
            "maps/clinic",
            "--from",
            "radiology",
            "--to",
            "entrance",
            "--via",
            "12.5,1.5",
            "--replace",
            "--journal",
            "discard",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    assert!(!p.join("maps/clinic/routes.geojson.journal").exists());
}

#[test]
fn record_without_a_site_is_refused() {
    let tmp = project();
    let (code, _, err) = budde(tmp.path(), &["record", "--from", "a", "--to", "b"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--site"), "{err}");
}
