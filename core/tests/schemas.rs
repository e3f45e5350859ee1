//! The committed JSON Schemas under `schemas/` must match the types.
//! Regenerate with `BUDDE_UPDATE_SCHEMAS=1 cargo test -p budde-core --test schemas`.

use budde_core::config::ConfigKind;
use budde_core::config::schema::schema_json;
use std::path::PathBuf;

fn schemas_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../schemas")
}

#[test]
fn committed_schemas_match_the_types() {
    let update = std::env::var_os("BUDDE_UPDATE_SCHEMAS").is_some();
    let mut drifted = Vec::new();
    for kind in ConfigKind::ALL {
        let path = schemas_dir().join(kind.schema_file());
        let fresh = schema_json(kind);
        if update {
            std::fs::write(&path, &fresh).expect("write schema");
            continue;
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        if committed != fresh {
            drifted.push(kind.schema_file());
        }
    }
    assert!(
        drifted.is_empty(),
        "schemas drifted from the code: {drifted:?}; run BUDDE_UPDATE_SCHEMAS=1 cargo test -p budde-core --test schemas"
    );
}

#[test]
fn schemas_describe_every_profile_field_with_an_example() {
    let schema: serde_json::Value =
        serde_json::from_str(&schema_json(ConfigKind::Profile)).expect("json");
    let props = schema["properties"].as_object().expect("properties");
    assert!(props.contains_key("d0_m") && props.contains_key("force_ref_n"));
    for (name, p) in props {
        let desc = p["description"].as_str().unwrap_or_default();
        assert!(
            desc.contains("Example"),
            "field {name} lacks an example: {desc:?}"
        );
    }
}

#[test]
fn every_bundled_toml_names_its_schema() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut stack = vec![root.join("missions"), root.join("maps")];
    let mut seen = 0;
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read dir").flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                let text = std::fs::read_to_string(&p).expect("read");
                let first = text.lines().next().unwrap_or_default();
                assert!(
                    first.starts_with("#:schema "),
                    "{} has no #:schema line",
                    p.display()
                );
                let rel = first.trim_start_matches("#:schema ").trim();
                let target = p.parent().expect("parent").join(rel);
                assert!(
                    target.exists(),
                    "{} names a missing schema {rel}",
                    p.display()
                );
                seen += 1;
            }
        }
    }
    assert!(
        seen >= 7,
        "expected the bundled missions, profiles, robot, site and world; saw {seen}"
    );
}
