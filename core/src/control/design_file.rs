//! Stores a designed gain set in the robot TOML file (docs/design.md §4.2: the gains live in
//! the robot file with the Q, R and model they came from). Uses `toml_edit` so a
//! technician's comments and layout survive; only `[controller]` keys are touched.

use sha2::{Digest, Sha256};
use toml_edit::{Array, DocumentMut, Item, Table, Value};

use super::h2::{H2Design, Weights};
use crate::model::{LongitudinalModel, TransferFunction};

/// Why the robot file could not be updated.
#[derive(Debug, thiserror::Error)]
pub enum DesignFileError {
    #[error("robot file is not valid TOML: {0}")]
    Parse(#[from] toml_edit::TomlError),
    #[error("`controller` exists but is not a table")]
    ControllerNotATable,
    #[error("non-finite value for `{0}` cannot be written to TOML")]
    NonFinite(&'static str),
}

/// SHA-256 (hex) of a canonical text of the model coefficients, weights and Ts.
/// Floats are written with Rust's shortest round-trip formatting, so equal values
/// always give the same text and any change of a coefficient changes the hash.
pub fn model_sha256(model: &LongitudinalModel, weights: &Weights, ts_s: f64) -> String {
    fn tf(name: &str, t: &TransferFunction) -> String {
        format!(
            "{name} zero_s={:?} alpha_s={:?} beta_s2={:?}\n",
            t.zero_s, t.alpha_s, t.beta_s2
        )
    }
    let q = weights.q_diag;
    let text = format!(
        "budde-longitudinal-v1\n{}{}q_diag={:?},{:?},{:?},{:?}\nr={:?}\nts_s={:?}\n",
        tf("acc", &model.acc),
        tf("dec", &model.dec),
        q[0],
        q[1],
        q[2],
        q[3],
        weights.r,
        ts_s
    );
    let digest = Sha256::digest(text.as_bytes());
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

fn float_array(name: &'static str, values: &[f64]) -> Result<Value, DesignFileError> {
    if values.iter().any(|v| !v.is_finite()) {
        return Err(DesignFileError::NonFinite(name));
    }
    Ok(Value::Array(values.iter().copied().collect::<Array>()))
}

/// Replaces a key's value in place, so the key's leading comment and the value's
/// trailing comment survive; a new key is appended.
fn set(table: &mut Table, key: &str, mut value: Value) {
    match table.get_mut(key) {
        Some(item) => {
            if let Some(old) = item.as_value() {
                *value.decor_mut() = old.decor().clone();
            }
            *item = Item::Value(value);
        }
        None => {
            table.insert(key, Item::Value(value));
        }
    }
}

/// Writes `k`, `q_diag`, `r` and `model_sha256` into `[controller]`, creating the
/// table or keys when missing and replacing values otherwise.
pub fn write_gains(
    robot_toml_text: &str,
    design: &H2Design,
    model_sha256: &str,
) -> Result<String, DesignFileError> {
    let mut doc: DocumentMut = robot_toml_text.parse()?;
    if !doc.contains_key("controller") {
        doc.insert("controller", Item::Table(Table::new()));
    }
    let table = doc
        .get_mut("controller")
        .and_then(Item::as_table_mut)
        .ok_or(DesignFileError::ControllerNotATable)?;
    if !design.r.is_finite() {
        return Err(DesignFileError::NonFinite("r"));
    }
    set(table, "k", float_array("k", &design.k)?);
    set(table, "q_diag", float_array("q_diag", &design.q_diag)?);
    set(table, "r", Value::from(design.r));
    set(table, "model_sha256", Value::from(model_sha256));
    Ok(doc.to_string())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;

    fn design() -> H2Design {
        H2Design {
            k: [-6.6, -2.5, -3.7, -1.8],
            trace: 2000.0,
            spectral_radius_acc: 0.97,
            spectral_radius_dec: 0.96,
            certified: true,
            q_diag: [1.0, 10.0, 1.0, 0.1],
            r: 1.0,
        }
    }

    const ROBOT: &str = r#"# BUDD-e robot file
name = "budde-1" # unit name

[controller]
# gains from the last design
k = [0.0, 0.0, 0.0, 0.0] # replaced by budde design
k5 = -0.25
r = 2.0

[tether]
# force reference
f_ref_n = 5.0
"#;

    #[test]
    fn comments_survive_and_values_round_trip() {
        let out = write_gains(ROBOT, &design(), "abc123").unwrap();
        for comment in [
            "# BUDD-e robot file",
            "# unit name",
            "# gains from the last design",
            "# replaced by budde design",
            "# force reference",
        ] {
            assert!(out.contains(comment), "lost {comment:?} in\n{out}");
        }
        let parsed: toml::Table = toml::from_str(&out).unwrap();
        let c = parsed["controller"].as_table().unwrap();
        let k: Vec<f64> = c["k"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().unwrap())
            .collect();
        assert_eq!(k, design().k.to_vec());
        assert_eq!(c["r"].as_float(), Some(1.0));
        assert_eq!(c["k5"].as_float(), Some(-0.25));
        assert_eq!(c["model_sha256"].as_str(), Some("abc123"));
        let q: Vec<f64> = c["q_diag"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().unwrap())
            .collect();
        assert_eq!(q, vec![1.0, 10.0, 1.0, 0.1]);
        assert_eq!(parsed["tether"]["f_ref_n"].as_float(), Some(5.0));
        // Idempotent: writing twice gives the same text.
        assert_eq!(write_gains(&out, &design(), "abc123").unwrap(), out);
    }

    #[test]
    fn creates_table_and_rejects_bad_input() {
        let out = write_gains("name = \"x\"\n", &design(), "h").unwrap();
        let parsed: toml::Table = toml::from_str(&out).unwrap();
        assert!(parsed["controller"].get("k").is_some());
        assert!(matches!(
            write_gains("controller = 3\n", &design(), "h"),
            Err(DesignFileError::ControllerNotATable)
        ));
        assert!(matches!(
            write_gains("[controller\n", &design(), "h"),
            Err(DesignFileError::Parse(_))
        ));
        let mut bad = design();
        bad.k[0] = f64::NAN;
        assert!(matches!(
            write_gains(ROBOT, &bad, "h"),
            Err(DesignFileError::NonFinite("k"))
        ));
    }

    #[test]
    fn hash_is_stable_and_sensitive() {
        let m = LongitudinalModel::paper();
        let w = Weights::default();
        let h = model_sha256(&m, &w, 0.1);
        assert_eq!(h.len(), 64);
        assert_eq!(h, model_sha256(&m, &w, 0.1));
        let mut m2 = m;
        m2.acc.zero_s = -0.3424;
        assert_ne!(h, model_sha256(&m2, &w, 0.1));
        assert_ne!(h, model_sha256(&m, &Weights { r: 2.0, ..w }, 0.1));
        assert_ne!(h, model_sha256(&m, &w, 0.05));
    }
}
