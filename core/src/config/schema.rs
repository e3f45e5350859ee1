//! JSON Schemas of our TOML files, generated from the types with `schemars`
//! and committed under `schemas/` (a test fails when they drift).

use super::ConfigKind;

/// The pretty-printed JSON Schema of one kind of file.
pub fn schema_json(kind: ConfigKind) -> String {
    let schema = match kind {
        ConfigKind::Mission => schemars::schema_for!(super::Mission),
        ConfigKind::Profile => schemars::schema_for!(super::Profile),
        ConfigKind::Robot => schemars::schema_for!(super::Robot),
        ConfigKind::Site => schemars::schema_for!(super::Site),
        ConfigKind::World => schemars::schema_for!(crate::sim::WorldConfig),
    };
    let mut text = serde_json::to_string_pretty(&schema).unwrap_or_default();
    text.push('\n');
    text
}
