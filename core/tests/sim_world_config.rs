//! World file parsing and validation (docs/design.md §3 "World"): the valid fixture loads
//! and builds; each invalid fixture is rejected with the offending field's
//! line and column.
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use std::path::PathBuf;

use budde_core::sim::{GroundKind, ObjectShape, World, WorldConfig, WorldError};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/sim_fixtures")
        .join(name)
}

#[test]
fn valid_world_loads_and_builds() {
    let cfg = WorldConfig::load(&fixture("valid-niguarda.toml")).unwrap();
    assert_eq!(cfg.name, "niguarda");
    assert_eq!(cfg.ground.regions.len(), 2);
    assert_eq!(cfg.ground.regions[1].kind, GroundKind::StepDown);
    assert_eq!(cfg.ground.regions[1].height_m, -0.17);
    assert_eq!(cfg.objects[0].shape, ObjectShape::Circle);
    assert_eq!(cfg.objects[0].radius_m, Some(0.1));
    assert_eq!(cfg.doors[0].hold_open_s, 2.0);
    assert_eq!(cfg.crowd.flows[0].speed_mps, [0.8, 1.4]);
    assert_eq!(cfg.crowd.wanderers[0].count, 10);
    let world = World::from_config(&cfg).unwrap();
    // 2 wall segments + 2 objects.
    assert_eq!(world.solid_count(), 4);
    assert_eq!(world.doors().len(), 1);
}

#[test]
fn unknown_key_reports_line_and_column() {
    match WorldConfig::load(&fixture("invalid-unknown-key.toml")) {
        Err(WorldError::Parse {
            line,
            column,
            message,
            path,
        }) => {
            assert_eq!((line, column), (5, 1), "{message}");
            assert!(message.contains("thicknes_m"), "{message}");
            assert!(message.contains("did you mean `thickness_m`?"), "{message}");
            assert!(path.ends_with("invalid-unknown-key.toml"));
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn wrong_type_reports_line_and_column() {
    match WorldConfig::load(&fixture("invalid-wrong-type.toml")) {
        Err(WorldError::Parse {
            line,
            column,
            message,
            ..
        }) => {
            assert_eq!((line, column), (5, 12), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn two_point_polygon_names_field_line_and_column() {
    match WorldConfig::load(&fixture("invalid-polygon-two-points.toml")) {
        Err(WorldError::Invalid { issues, .. }) => {
            assert_eq!(issues.len(), 1, "{issues:?}");
            assert_eq!(issues[0].field, "ground.regions[0].polygon");
            assert!(issues[0].reason.contains("at least 3"));
            assert_eq!(issues[0].location, Some((5, 11)));
        }
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn negative_wall_height_names_second_wall() {
    let err = WorldConfig::load(&fixture("invalid-wall-height.toml")).unwrap_err();
    let WorldError::Invalid { issues, .. } = &err else {
        panic!("expected a validation error, got {err:?}");
    };
    assert_eq!(issues[0].field, "walls[1].height_m");
    assert_eq!(issues[0].location, Some((8, 12)));
    let text = err.to_string();
    assert!(text.contains("walls[1].height_m:8:12"), "{text}");
}

#[test]
fn non_finite_and_inconsistent_values_are_rejected() {
    let text = r#"
name = "x"
[[objects]]
shape = "circle"
center = [nan, 0.0]
height_m = 1.0
[[doors]]
name = "d"
a = [1.0, 1.0]
b = [1.0, 1.0]
height_m = 2.0
trigger_radius_m = 2.0
open_time_s = 0.0
hold_open_s = 1.0
"#;
    let Err(WorldError::Invalid { issues, .. }) = WorldConfig::from_toml_str(text) else {
        panic!("expected validation issues");
    };
    let fields: Vec<&str> = issues.iter().map(|i| i.field.as_str()).collect();
    assert!(fields.contains(&"objects[0].center"), "{fields:?}");
    assert!(fields.contains(&"objects[0].radius_m"), "{fields:?}");
    assert!(fields.contains(&"doors[0].b"), "{fields:?}");
    assert!(fields.contains(&"doors[0].open_time_s"), "{fields:?}");
}

#[test]
fn json_schema_lists_every_top_level_field() {
    let schema = schemars::schema_for!(WorldConfig);
    let json = serde_json::to_value(&schema).unwrap();
    let props = json["properties"].as_object().unwrap();
    for key in ["name", "ground", "walls", "objects", "doors", "crowd"] {
        assert!(props.contains_key(key), "{key} missing from schema");
    }
    assert_eq!(json["additionalProperties"], serde_json::Value::Bool(false));
}

#[test]
fn truncated_or_garbage_text_never_panics() {
    let valid = std::fs::read_to_string(fixture("valid-niguarda.toml")).unwrap();
    // Every prefix of the valid file either parses or gives a typed error.
    for cut in (0..valid.len()).step_by(7) {
        if let Some(prefix) = valid.get(..cut) {
            let _ = WorldConfig::from_toml_str(prefix);
        }
    }
}
