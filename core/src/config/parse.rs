//! Parsing TOML into typed structs, turning every serde/TOML error into a
//! [`Diagnostic`] with its line, column, what was expected and the nearest valid key.

use super::diagnostic::{Diagnostic, nearest};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Parses `text` (the contents of `file`) into `T`.
pub fn parse_toml<T: DeserializeOwned>(file: &Path, text: &str) -> Result<T, Diagnostic> {
    toml::from_str::<T>(text).map_err(|e| toml_error_to_diagnostic(file, text, &e))
}

fn toml_error_to_diagnostic(file: &Path, text: &str, e: &toml::de::Error) -> Diagnostic {
    let message = e.message().trim().to_string();
    let (code, help) = classify(&message);
    let mut d = Diagnostic::error(file, code, message.clone());
    if let Some(span) = e.span() {
        d = d.at_span(text, span.clone());
        // serde's "unknown field" does not carry the key's span for nested tables
        // in every case; refine it to the key itself when we can find it.
        if code == "config::unknown-key"
            && let Some(key) = backticked(&message).first()
            && let Some(off) = text[span.clone()].find(key.as_str())
        {
            d = d.at_span(text, span.start + off..span.start + off + key.len());
        }
    }
    if let Some(h) = help {
        d = d.with_help(h);
    }
    d
}

/// Maps serde's message to a stable code and a hint.
fn classify(message: &str) -> (&'static str, Option<String>) {
    let words = backticked(message);
    if message.starts_with("unknown field") {
        let key = words.first().map(String::as_str).unwrap_or_default();
        let expected: Vec<&str> = words.iter().skip(1).map(String::as_str).collect();
        let help = match nearest(key, expected.iter().copied()) {
            Some(n) => format!("did you mean `{n}`?"),
            None => format!("valid keys here: {}", expected.join(", ")),
        };
        ("config::unknown-key", Some(help))
    } else if message.starts_with("missing field") {
        let key = words.first().cloned().unwrap_or_default();
        (
            "config::missing-key",
            Some(format!("add `{key} = …` to this table")),
        )
    } else if message.starts_with("unknown variant") {
        let got = words.first().map(String::as_str).unwrap_or_default();
        let expected: Vec<&str> = words.iter().skip(1).map(String::as_str).collect();
        let help = match nearest(got, expected.iter().copied()) {
            Some(n) => format!("did you mean \"{n}\"?"),
            None => format!("expected one of: {}", expected.join(", ")),
        };
        ("config::unknown-variant", Some(help))
    } else if message.starts_with("invalid type") {
        ("config::wrong-type", None)
    } else if message.starts_with("invalid value") || message.starts_with("invalid length") {
        ("config::invalid-value", None)
    } else if message.starts_with("duplicate key") {
        (
            "config::duplicate-key",
            Some("remove one of the two".into()),
        )
    } else if message.contains("invalid")
        || message.contains("expected")
        || message.contains("unclosed")
    {
        ("config::syntax", None)
    } else {
        ("config::invalid-value", None)
    }
}

/// The words serde puts between backticks, in order.
fn backticked(message: &str) -> Vec<String> {
    message
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        speed_cap_mps: f64,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        d0_m: f64,
        inner: Inner,
    }

    #[test]
    fn unknown_key_names_line_and_nearest() {
        let text = "d0_m = 1.5\n[inner]\nspeed_cap = 1.0\n";
        let d = parse_toml::<Outer>(Path::new("p.toml"), text).unwrap_err();
        assert_eq!(d.code, "config::unknown-key");
        assert_eq!(d.line, 3, "{d:?}");
        assert_eq!(d.column, 1);
        assert_eq!(d.help.as_deref(), Some("did you mean `speed_cap_mps`?"));
    }

    #[test]
    fn wrong_type_is_located() {
        let text = "d0_m = \"far\"\n[inner]\nspeed_cap_mps = 1.0\n";
        let d = parse_toml::<Outer>(Path::new("p.toml"), text).unwrap_err();
        assert_eq!(d.code, "config::wrong-type");
        assert_eq!((d.line, d.column), (1, 8));
    }

    #[test]
    fn syntax_error_is_located() {
        let text = "d0_m = 1.5\n[inner\n";
        let d = parse_toml::<Outer>(Path::new("p.toml"), text).unwrap_err();
        assert_eq!(d.code, "config::syntax", "{d:?}");
        assert_eq!(d.line, 2);
    }
}
