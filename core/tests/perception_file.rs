//! The `perceive` file format (SPEC §4.5): loading, its errors, and the timed run.

use std::path::Path;

use budde_core::perception::testscene::{Cylinder, Scene};
use budde_core::perception::{
    PerceiveFileError, PerceiveReport, Perception, PerceptionParams, load_range_image,
    perceive_with_timings,
};

fn write_pair(dir: &Path, ranges: &[f32], meta: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let bin = dir.join("scan.bin");
    let json = dir.join("scan.json");
    let bytes: Vec<u8> = ranges.iter().flat_map(|r| r.to_le_bytes()).collect();
    std::fs::write(&bin, bytes).expect("write bin");
    std::fs::write(&json, meta).expect("write json");
    (bin, json)
}

fn meta_for(image: &budde_core::perception::RangeImage, pitch_deg: f64) -> String {
    serde_json::json!({
        "rows": image.rows,
        "cols": image.cols,
        "row_angles_deg": image.row_elevation_rad.iter().map(|r| r.to_degrees()).collect::<Vec<_>>(),
        "col_angles_deg": image.col_azimuth_rad.iter().map(|r| r.to_degrees()).collect::<Vec<_>>(),
        "pitch_deg": pitch_deg,
        "sensor_height_m": image.sensor_height_m,
    })
    .to_string()
}

#[test]
fn load_and_perceive_matches_process() {
    let scene = Scene {
        cylinders: vec![Cylinder::person(3.0, 0.5)],
        pitch: budde_core::perception::testscene::PitchMotion {
            offset_rad: 2f64.to_radians(),
            ..Default::default()
        },
        ..Scene::default()
    };
    let image = scene.render(4).image;
    let dir = tempfile::tempdir().expect("tempdir");
    let (bin, json) = write_pair(dir.path(), &image.ranges_m, &meta_for(&image, 2.0));
    let loaded = load_range_image(&bin, &json).expect("loads");
    assert_eq!(loaded.ranges_m, image.ranges_m);
    for (a, b) in loaded.col_pitch_rad.iter().zip(&image.col_pitch_rad) {
        assert!((a - b).abs() < 1e-12);
    }
    let mut p = Perception::new(PerceptionParams::default());
    let (timed, timings) = perceive_with_timings(&mut p, &loaded);
    assert_eq!(
        timed,
        p.process(&loaded),
        "timing wrapper must not change results"
    );
    let report = PerceiveReport::new(&loaded, &timed, timings);
    assert_eq!(report.humans, 1);
    let text = serde_json::to_string(&report).expect("serialises");
    assert!(text.contains("\"is_human\":true") && text.contains("\"repair_us\""));
}

#[test]
fn bad_inputs_are_typed_errors() {
    let dir = tempfile::tempdir().expect("tempdir");
    let meta = r#"{"rows": 2, "cols": 3, "row_angles_deg": [1, -1], "col_angles_deg": [0, -120, 120], "pitch_deg": 0, "sensor_height_m": 1.0}"#;
    // Size mismatch: 5 floats for 2 × 3.
    let (bin, json) = write_pair(dir.path(), &[1.0; 5], meta);
    let err = load_range_image(&bin, &json).expect_err("short");
    assert!(
        matches!(
            err,
            PerceiveFileError::SizeMismatch {
                expected_bytes: 24,
                actual_bytes: 20,
                ..
            }
        ),
        "{err}"
    );
    // NaN range: reported with its pixel.
    let (bin, json) = write_pair(dir.path(), &[1.0, 1.0, 1.0, 1.0, f32::NAN, 1.0], meta);
    let err = load_range_image(&bin, &json).expect_err("nan");
    assert!(
        matches!(err, PerceiveFileError::BadRange { row: 1, col: 1, .. }),
        "{err}"
    );
    // Bad JSON: line and column of the fault.
    let (bin, json) = write_pair(dir.path(), &[1.0; 6], "{\n  \"rows\": 2,\n  \"cols\": x\n}");
    let err = load_range_image(&bin, &json).expect_err("json");
    assert!(
        matches!(
            err,
            PerceiveFileError::Json {
                line: 3,
                column: 11,
                ..
            }
        ),
        "{err}"
    );
    // Unknown key, wrong angle count.
    let (bin, json) = write_pair(
        dir.path(),
        &[1.0; 6],
        &meta.replace("\"pitch_deg\"", "\"pitch\""),
    );
    assert!(matches!(
        load_range_image(&bin, &json),
        Err(PerceiveFileError::Json { .. })
    ));
    let (bin, json) = write_pair(dir.path(), &[1.0; 6], &meta.replace("[1, -1]", "[1]"));
    assert!(matches!(
        load_range_image(&bin, &json),
        Err(PerceiveFileError::MetaLength {
            field: "row_angles_deg",
            expected: 2,
            actual: 1,
            ..
        })
    ));
    let missing = dir.path().join("missing.bin");
    let (bin, json) = write_pair(dir.path(), &[1.0; 6], meta);
    assert!(matches!(
        load_range_image(&missing, &json),
        Err(PerceiveFileError::Io { .. })
    ));
    let ok = load_range_image(&bin, &json).expect("valid");
    // A tiny image still runs through the pipeline without panicking.
    let out = Perception::new(PerceptionParams::default()).process(&ok);
    assert_eq!(out.ground_mask.len(), 6);
}

#[test]
fn hostile_images_degrade_instead_of_panicking() {
    let mut p = Perception::new(PerceptionParams::default());
    let mut image = Scene::default().render(1).image;
    image.ranges_m.truncate(100);
    let out = p.process(&image);
    assert!(out.input_error.is_some() && out.clusters.is_empty() && out.ground_mask.is_empty());
    let mut image = Scene::default().render(1).image;
    image
        .ranges_m
        .iter_mut()
        .step_by(7)
        .for_each(|r| *r = f32::NAN);
    image
        .ranges_m
        .iter_mut()
        .step_by(11)
        .for_each(|r| *r = -3.0);
    let out = p.process(&image);
    assert!(out.input_error.is_none());
    assert!(
        out.obstacle_points
            .iter()
            .all(|q| q.iter().all(|v| v.is_finite()))
    );
    let empty = budde_core::perception::RangeImage {
        rows: 0,
        cols: 0,
        ranges_m: vec![],
        row_elevation_rad: vec![],
        col_azimuth_rad: vec![],
        col_pitch_rad: vec![],
        col_roll_rad: vec![],
        sensor_height_m: 1.0,
    };
    assert!(p.process(&empty).input_error.is_some());
}
