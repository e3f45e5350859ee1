//! The committed JSON Schemas (`schemas/`) carry the value rules `budde
//! validate` applies (declared once in `budde_core::config::rules`,
//! docs/config-value-rules.md). Here an independent JSON Schema validator
//! holds our TOML files to them: the bundled files pass, values `validate`
//! refuses are refused by the schema too, and every `#:schema` line of every
//! TOML file in the repository names a schema that exists.

use std::path::{Path, PathBuf};

use budde_tests::project_root;
use serde_json::Value;

/// Every `*.toml` under `dir`, skipping build output and VCS folders.
fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display()));
        for e in entries.flatten() {
            let p = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if p.is_dir() {
                if !matches!(name.as_str(), "target" | ".git" | "node_modules") {
                    stack.push(p);
                }
            } else if name.ends_with(".toml") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The file a `#:schema` line names (relative to the TOML file), if it has one.
fn schema_of(path: &Path, text: &str) -> Option<PathBuf> {
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("#:schema"))?;
    let rel = line.trim_start().trim_start_matches("#:schema").trim();
    Some(path.parent().unwrap_or(Path::new(".")).join(rel))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// TOML text as the JSON an editor's schema check sees.
fn as_json(text: &str) -> Value {
    let v: toml::Value = toml::from_str(text).unwrap_or_else(|e| panic!("TOML: {e}"));
    serde_json::to_value(v).unwrap_or_else(|e| panic!("JSON: {e}"))
}

/// The schema's complaints about a TOML text (empty: it passes).
fn schema_errors(schema_path: &Path, text: &str) -> Vec<String> {
    let schema: Value = serde_json::from_str(&read(schema_path))
        .unwrap_or_else(|e| panic!("{}: {e}", schema_path.display()));
    let validator = jsonschema::validator_for(&schema)
        .unwrap_or_else(|e| panic!("{}: not a schema: {e}", schema_path.display()));
    let instance = as_json(text);
    validator
        .iter_errors(&instance)
        .map(|e| format!("{}: {e}", e.instance_path()))
        .collect()
}

fn schemas_dir() -> PathBuf {
    project_root().join("schemas")
}

#[test]
fn every_schema_line_in_the_repository_names_an_existing_file() {
    let root = project_root();
    let mut named = 0;
    let mut missing = Vec::new();
    for path in toml_files(&root) {
        let text = read(&path);
        if let Some(target) = schema_of(&path, &text) {
            named += 1;
            if !target.is_file() {
                missing.push(format!("{} → {}", path.display(), target.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "#:schema lines naming no file: {missing:#?}"
    );
    // The bundled files, the fixtures and the teleop scripts all have one.
    assert!(named >= 80, "only {named} files name a schema");
}

#[test]
fn the_bundled_files_meet_their_schemas() {
    let root = project_root();
    let mut checked = 0;
    let mut failures = Vec::new();
    let dirs = [
        root.join("missions"),
        root.join("maps"),
        root.join("tests/valid"),
    ];
    for dir in &dirs {
        for path in toml_files(dir) {
            let text = read(&path);
            if path.file_name().is_some_and(|n| n == "expect.toml") {
                continue;
            }
            let schema = schema_of(&path, &text)
                .unwrap_or_else(|| panic!("{} has no #:schema line", path.display()));
            let errors = schema_errors(&schema, &text);
            if !errors.is_empty() {
                failures.push(format!("{}: {errors:?}", path.display()));
            }
            checked += 1;
        }
    }
    let fixture = root.join("core/tests/sim_fixtures/valid-niguarda.toml");
    let text = read(&fixture);
    let schema = schema_of(&fixture, &text).unwrap_or_default();
    assert_eq!(schema_errors(&schema, &text), Vec::<String>::new());
    assert!(failures.is_empty(), "{failures:#?}");
    // 3 missions, 2 profiles, the robot, the site, its world, 19 teleop
    // scripts and the valid fixtures.
    assert!(checked >= 29, "checked only {checked} files");
}

/// `text` with the first line starting `key =` replaced by `key = value`.
fn with_value(text: &str, key: &str, value: &str) -> String {
    let mut done = false;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            if !done && l.trim_start().starts_with(&format!("{key} =")) {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no `{key}` line");
    lines.join("\n") + "\n"
}

#[test]
fn values_validate_refuses_are_refused_by_the_schemas() {
    let root = project_root();
    let profile = read(&root.join("missions/profiles/blind.toml"));
    let profile_schema = schemas_dir().join("profile.schema.json");
    assert_eq!(
        schema_errors(&profile_schema, &profile),
        Vec::<String>::new()
    );
    for (key, value, why) in [
        ("force_ref_n", "15.0", "above 9.81 N"),
        ("force_ref_n", "15", "an integer above 9.81 N"),
        ("force_ref_n", "0.5", "below 1 N"),
        ("d0_m", "-1.5", "a negative distance"),
        ("d0_m", "0.0", "a zero distance"),
        ("speed_cap_mps", "2.0", "above the guiding cap"),
        ("low_speed_start_s", "-1.0", "a negative time"),
        ("d0_m", "nan", "not a number"),
    ] {
        let errors = schema_errors(&profile_schema, &with_value(&profile, key, value));
        assert!(
            errors.iter().any(|e| e.starts_with(&format!("/{key}"))),
            "{key} = {value} ({why}) passed: {errors:?}"
        );
    }
    // The edges of the allowed range pass.
    for (key, value) in [
        ("force_ref_n", "9.81"),
        ("force_ref_n", "1"),
        ("speed_cap_mps", "1.5"),
    ] {
        let errors = schema_errors(&profile_schema, &with_value(&profile, key, value));
        assert_eq!(errors, Vec::<String>::new(), "{key} = {value}");
    }

    let mission = read(&root.join("missions/sites/niguarda/entrance-to-cardiology.toml"));
    let mission_schema = schemas_dir().join("mission.schema.json");
    assert_eq!(
        schema_errors(&mission_schema, &mission),
        Vec::<String>::new()
    );
    let mut no_stops = as_json(&mission);
    no_stops["stops"] = Value::Array(Vec::new());
    let schema: Value = serde_json::from_str(&read(&mission_schema)).unwrap_or_default();
    let validator = jsonschema::validator_for(&schema).unwrap_or_else(|e| panic!("{e}"));
    assert!(!validator.is_valid(&no_stops), "an empty `stops` passed");

    let robot = read(&root.join("missions/robots/yape.toml"));
    let robot_schema = schemas_dir().join("robot.schema.json");
    assert_eq!(schema_errors(&robot_schema, &robot), Vec::<String>::new());
    for (key, value) in [("kind", "3"), ("k5", "0.1"), ("mass_kg", "0.0")] {
        let errors = schema_errors(&robot_schema, &with_value(&robot, key, value));
        assert!(!errors.is_empty(), "robot {key} = {value} passed");
    }
}

#[test]
fn invalid_fixtures_of_value_rules_are_refused_by_their_schemas() {
    // Each breaks one single-field rule; `budde validate` reports its code
    // (tui/tests/cli_fixtures.rs), and the schema must refuse the file too.
    let root = project_root().join("tests/invalid");
    for (fixture, file) in [
        ("force-out-of-range", "profile.toml"),
        ("negative-distance", "profile.toml"),
        ("nan-distance", "profile.toml"),
        ("speed-above-cap", "profile.toml"),
        ("empty-stops", "mission.toml"),
        ("k5-positive", "robot.toml"),
        ("controller-kind", "robot.toml"),
        ("world-two-point-polygon", "world.toml"),
        ("hardware-port-zero", "hardware.toml"),
        ("hardware-port-too-big", "hardware.toml"),
        ("hardware-baud", "hardware.toml"),
        ("hardware-bitrate", "hardware.toml"),
        ("hardware-timeout-nan", "hardware.toml"),
        ("hardware-timeout-range", "hardware.toml"),
        ("hardware-lidar-timeout-short", "hardware.toml"),
        ("hardware-key-code", "hardware.toml"),
    ] {
        let path = root.join(fixture).join(file);
        let text = read(&path);
        let schema = schema_of(&path, &text).unwrap_or_else(|| panic!("{fixture}: no #:schema"));
        assert!(
            !schema_errors(&schema, &text).is_empty(),
            "{fixture}/{file} passed its schema"
        );
    }
}
