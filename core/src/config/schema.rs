//! JSON Schemas of our TOML files, generated from the types with `schemars`
//! and committed under `schemas/` (a test fails when they drift). The value
//! rules of `rules` (bounds, minimum counts) are written into them, so an
//! editor refuses what `budde validate` refuses (docs/config-value-rules.md).

use serde_json::Value;

use super::ConfigKind;

/// The schema of one kind of file as `schemars` derives it from the types,
/// before the value rules.
pub fn raw_schema(kind: ConfigKind) -> Value {
    let schema = match kind {
        ConfigKind::Hardware => schemars::schema_for!(super::HardwareFile),
        ConfigKind::Mission => schemars::schema_for!(super::Mission),
        ConfigKind::Profile => schemars::schema_for!(super::Profile),
        ConfigKind::Robot => schemars::schema_for!(super::Robot),
        ConfigKind::Site => schemars::schema_for!(super::Site),
        ConfigKind::World => schemars::schema_for!(crate::sim::WorldConfig),
    };
    schema.to_value()
}

/// The pretty-printed JSON Schema of one kind of file, with its value rules.
/// (A rule that cannot be written is caught by the rules' own tests.)
pub fn schema_json(kind: ConfigKind) -> String {
    let mut value = raw_schema(kind);
    let _ = super::rules::apply_to_schema(kind, &mut value);
    // Back through schemars' own type, which writes its keywords in a fixed,
    // readable order (`$schema`, `title`, `type`, …) rather than sorted.
    let mut text = match schemars::Schema::try_from(value) {
        Ok(schema) => serde_json::to_string_pretty(&schema),
        Err(_) => Ok(String::new()),
    }
    .unwrap_or_default();
    text.push('\n');
    text
}
