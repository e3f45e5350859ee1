//! A facility set up only through `budde`'s commands (docs/site-setup.md): a
//! SLAM-style map written here (a corridor and a room behind a 1.0 m door,
//! negative origin, unknown outside), `site new`, `site poi add` (one refused
//! POI with its hint), a guided `record --from --to --via` through the door,
//! `validate` of the site alone, and a cut-off recording's journal that
//! blocks nothing.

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

const RES_M: f64 = 0.05;
const ORIGIN: (f64, f64) = (-2.0, -3.0);

/// A 24 × 14 m SLAM-style map: unknown outside, 0.1 m walls, a 3 m wide
/// corridor along y ∈ [0, 3] from x = 0 to 20, and a 5 × 5 m room above it
/// (y ∈ [3.1, 8.1], x ∈ [10, 15]) behind a 1.0 m door at x ∈ [12, 13].
fn write_slam_map(dir: &Path) {
    let (w, h) = (480usize, 280usize);
    let mut px = vec![205u8; w * h]; // unknown
    let cell = |x_m: f64, y_m: f64| {
        (
            ((x_m - ORIGIN.0) / RES_M).floor() as isize,
            ((y_m - ORIGIN.1) / RES_M).floor() as isize,
        )
    };
    let mut fill = |x0: f64, y0: f64, x1: f64, y1: f64, v: u8| {
        let (cx0, cy0) = cell(x0, y0);
        let (cx1, cy1) = cell(x1, y1);
        for cy in cy0..cy1 {
            for cx in cx0..cx1 {
                // PGM rows top first.
                let row = h as isize - 1 - cy;
                px[row as usize * w + cx as usize] = v;
            }
        }
    };
    // Walls (occupied) around corridor and room, then the free insides.
    fill(-0.1, -0.1, 20.1, 3.1, 0);
    fill(9.9, 3.0, 15.1, 8.2, 0);
    fill(0.0, 0.0, 20.0, 3.0, 254);
    fill(10.0, 3.1, 15.0, 8.1, 254);
    fill(12.0, 2.9, 13.0, 3.2, 254); // the door
    let mut bytes =
        format!("P5\n# CREATOR: map_saver {RES_M:.3} m/pix\n{w} {h}\n255\n").into_bytes();
    bytes.extend_from_slice(&px);
    std::fs::create_dir_all(dir).expect("mkdir");
    std::fs::write(dir.join("clinic.pgm"), bytes).expect("pgm");
    std::fs::write(
        dir.join("clinic.yaml"),
        format!(
            "image: clinic.pgm\nmode: trinary\nresolution: {RES_M}\norigin: [{}, {}, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n",
            ORIGIN.0, ORIGIN.1
        ),
    )
    .expect("yaml");
}

fn project() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().expect("tempdir");
    for sub in ["robots", "profiles"] {
        let to = tmp.path().join("missions").join(sub);
        std::fs::create_dir_all(&to).expect("mkdir");
        for e in std::fs::read_dir(root().join("missions").join(sub))
            .expect("read")
            .flatten()
        {
            std::fs::copy(e.path(), to.join(e.file_name())).expect("copy");
        }
    }
    std::fs::create_dir_all(tmp.path().join("maps")).expect("maps");
    std::fs::create_dir_all(tmp.path().join("schemas")).expect("schemas");
    write_slam_map(&tmp.path().join("slam"));
    tmp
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
