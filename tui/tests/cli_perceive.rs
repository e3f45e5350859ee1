//! `budde perceive`: metadata fields it does not read are named on standard
//! error and ignored; `--labels-out` writes one u32 per pixel, the same as
//! the library's labels; `--repeat` reports the warm runs' median and p99.

use budde_core::perception::testscene::{Cylinder, Scene};
use budde_core::perception::{Perception, PerceptionParams};
use std::process::Command;

fn budde(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_budde"))
        .args(args)
        .output()
        .expect("run budde");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn labels_repeat_and_ignored_fields() {
    let image = Scene {
        cylinders: vec![Cylinder::person(4.0, 0.0)],
        ..Scene::default()
    }
    .render(5)
    .image;
    let dir = tempfile::tempdir().expect("tempdir");
    let bin = dir.path().join("scan.bin");
    let meta = dir.path().join("scan.json");
    let labels_path = dir.path().join("labels.u32");
    let bytes: Vec<u8> = image
        .ranges_m
        .iter()
        .flat_map(|r| r.to_le_bytes())
        .collect();
    std::fs::write(&bin, bytes).expect("write");
    let json = serde_json::json!({
        "rows": image.rows,
        "cols": image.cols,
        "row_angles_deg": image.row_elevation_rad.iter().map(|r| r.to_degrees()).collect::<Vec<_>>(),
        "col_angles_deg": image.col_azimuth_rad.iter().map(|r| r.to_degrees()).collect::<Vec<_>>(),
        "pitch_deg": 0.0,
        "sensor_height_m": image.sensor_height_m,
        "description": "one person 4 m ahead",
    });
    std::fs::write(&meta, json.to_string()).expect("write");
    let path = |p: &std::path::Path| p.to_str().expect("utf-8").to_owned();
    let (code, out, err) = budde(&[
        "perceive",
        "--range-image",
        &path(&bin),
        "--meta",
        &path(&meta),
        "--json",
        "--labels-out",
        &path(&labels_path),
        "--repeat",
        "5",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("ignored: description"), "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(
        report["ignored_meta_fields"],
        serde_json::json!(["description"])
    );
    assert_eq!(report["humans"], 1, "{report}");
    let repeat = &report["repeat"];
    assert_eq!(repeat["runs"], 4, "the cold run is left out: {repeat}");
    for stage in ["repair", "ground", "segment", "boxes", "total"] {
        let (m, p) = (
            repeat["median_us"][stage].as_u64(),
            repeat["p99_us"][stage].as_u64(),
        );
        assert!(m.is_some() && m <= p, "{stage}: {repeat}");
    }
    let written = std::fs::read(&labels_path).expect("labels written");
    assert_eq!(written.len(), image.rows * image.cols * 4);
    let labels: Vec<u32> = written
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let mut p = Perception::new(PerceptionParams::default());
    let direct = p.process(&image);
    assert_eq!(labels, p.pixel_labels(&direct));
    let ground = labels.iter().filter(|&&l| l == 1).count();
    assert_eq!(report["ground_points"].as_u64(), Some(ground as u64));

    let (code, _, err) = budde(&[
        "perceive",
        "--range-image",
        &path(&bin),
        "--meta",
        &path(&meta),
        "--repeat",
        "0",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--repeat takes 1 to"), "{err}");
}
