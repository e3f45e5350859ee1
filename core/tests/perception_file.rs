//! The `perceive` file format (docs/design.md §4.5): loading, its errors, and the timed run.

use std::path::Path;

use budde_core::perception::file_io::MAX_META_BYTES;
use budde_core::perception::testscene::{Cylinder, Scene};
use budde_core::perception::{
    PerceiveFileError, PerceiveReport, Perception, PerceptionParams, load_range_image,
    load_range_image_noting, perceive_with_timings,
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

/// Fields the pipeline does not read (a `description`, another tool's own)
/// are kept aside and named, and the image loads as without them.
#[test]
fn unknown_metadata_fields_are_noted_not_refused() {
    let image = Scene {
        cylinders: vec![Cylinder::person(3.0, 0.5)],
        ..Scene::default()
    }
    .render(2)
    .image;
    let dir = tempfile::tempdir().expect("tempdir");
    let plain = meta_for(&image, 0.0);
    let mut extra: serde_json::Value = serde_json::from_str(&plain).expect("json");
    extra["description"] = "a corridor, 12 people".into();
    extra["frame_id"] = serde_json::json!({"name": "rslidar"});
    let (bin, json) = write_pair(dir.path(), &image.ranges_m, &extra.to_string());
    let (with_extra, ignored) = load_range_image_noting(&bin, &json).expect("loads");
    assert_eq!(
        ignored,
        vec!["description".to_owned(), "frame_id".to_owned()]
    );
    let (bin, json) = write_pair(dir.path(), &image.ranges_m, &plain);
    let (without, none) = load_range_image_noting(&bin, &json).expect("loads");
    assert!(none.is_empty());
    assert_eq!(with_extra, without);
}

/// A header asking for more pixels than the budget is refused before the
/// range file is read; a metadata file past its limit is not read to its end.
#[test]
fn oversized_inputs_are_refused_before_allocating() {
    let dir = tempfile::tempdir().expect("tempdir");
    let meta = serde_json::json!({
        "rows": 100_000, "cols": 100_000,
        "row_angles_deg": [], "col_angles_deg": [],
        "pitch_deg": 0.0, "sensor_height_m": 0.5,
    });
    let (bin, json) = write_pair(dir.path(), &[1.0; 4], &meta.to_string());
    // The angle lists are checked first; with them the right length the
    // budget would be the error. Both are refused without reading `bin`.
    assert!(load_range_image(&bin, &json).is_err());
    let meta = serde_json::json!({
        "rows": 5_000, "cols": 5_000,
        "row_angles_deg": vec![0.0; 5_000], "col_angles_deg": vec![0.0; 5_000],
        "pitch_deg": 0.0, "sensor_height_m": 0.5,
    });
    let (bin, json) = write_pair(dir.path(), &[1.0; 4], &meta.to_string());
    assert!(
        matches!(
            load_range_image(&bin, &json),
            Err(PerceiveFileError::TooManyPixels {
                pixels: 25_000_000,
                ..
            })
        ),
        "25 M pixels is above the 16 Mi budget"
    );
    let big = dir.path().join("big.json");
    std::fs::write(&big, vec![b' '; (MAX_META_BYTES + 10) as usize]).expect("write");
    assert!(matches!(
        load_range_image(&bin, &big),
        Err(PerceiveFileError::TooLarge { .. })
    ));
}

/// The per-pixel labels against the scene's own truth: two people 2 m
/// apart, each all but entirely one label of its own (≥ 95 % of its
/// pixels), the floor labelled ground (≥ 95 %), no return labelled 0.
#[test]
fn pixel_labels_follow_the_scene_truth() {
    use budde_core::perception::testscene::SurfaceHit;
    let scan = Scene {
        cylinders: vec![Cylinder::person(3.0, 1.0), Cylinder::person(3.0, -1.0)],
        ..Scene::default()
    }
    .render(3);
    let mut p = Perception::new(PerceptionParams::default());
    let out = p.process(&scan.image);
    let labels = p.pixel_labels(&out);
    assert_eq!(labels.len(), scan.truth.len());
    assert!(
        labels
            .iter()
            .all(|&l| (l as usize) < out.clusters.len() + 2)
    );
    let mut floor = (0, 0);
    for (i, (&truth, &label)) in scan.truth.iter().zip(&labels).enumerate() {
        match truth {
            SurfaceHit::NoReturn => assert_eq!(label, 0, "pixel {i}"),
            SurfaceHit::Floor { .. } => {
                floor.0 += 1;
                floor.1 += usize::from(label == 1);
            }
            SurfaceHit::Cylinder { .. } => {}
        }
    }
    assert!(floor.1 * 100 >= floor.0 * 95, "floor as ground: {floor:?}");
    let mut seen = Vec::new();
    for person in 0..2 {
        let of_person: Vec<u32> = scan
            .truth
            .iter()
            .zip(&labels)
            .filter(|(t, _)| **t == SurfaceHit::Cylinder { index: person })
            .map(|(_, &l)| l)
            .collect();
        let mut counts = std::collections::BTreeMap::new();
        for &l in &of_person {
            *counts.entry(l).or_insert(0usize) += 1;
        }
        let (&label, &n) = counts.iter().max_by_key(|(_, n)| **n).expect("pixels");
        assert!(label >= 2, "person {person} is a cluster: {counts:?}");
        assert!(
            n * 100 >= of_person.len() * 95,
            "person {person}: {counts:?}"
        );
        // The label's pixel count is the cluster's own.
        let cluster = &out.clusters[(label - 2) as usize];
        assert_eq!(
            labels.iter().filter(|&&l| l == label).count(),
            cluster.point_count
        );
        assert!(cluster.is_human);
        seen.push(label);
    }
    assert_ne!(seen[0], seen[1], "two people, two labels");
}
