//! Finds where a key lives in a TOML text, so semantic checks (done on typed
//! structs, after parsing) can still point at a file, line and column.

use std::ops::Range;

/// One step of a path into a TOML document: a key or an array index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seg<'a> {
    Key(&'a str),
    Index(usize),
}

/// Byte span of the value at `path`; when the path goes deeper than the text
/// (a missing key), the span of the deepest item that exists.
pub fn span_of(text: &str, path: &[Seg<'_>]) -> Option<Range<usize>> {
    let doc = toml_edit::Document::parse(text).ok()?;
    table_span(doc.as_table(), path)
}

fn table_span(t: &toml_edit::Table, path: &[Seg<'_>]) -> Option<Range<usize>> {
    let Some((first, tail)) = path.split_first() else {
        return t.span();
    };
    let Seg::Key(k) = first else { return t.span() };
    let key_span = t.key(k).and_then(toml_edit::Key::span);
    match t.get(k) {
        Some(toml_edit::Item::Value(v)) => value_span(v, tail).or(key_span),
        Some(toml_edit::Item::Table(inner)) => table_span(inner, tail).or(key_span),
        Some(toml_edit::Item::ArrayOfTables(a)) => match tail.split_first() {
            Some((Seg::Index(i), rest)) => a.get(*i).and_then(|t| table_span(t, rest)),
            _ => key_span,
        },
        _ => key_span.or_else(|| t.span()),
    }
}

fn value_span(v: &toml_edit::Value, path: &[Seg<'_>]) -> Option<Range<usize>> {
    let Some((first, tail)) = path.split_first() else {
        return v.span();
    };
    match (first, v) {
        (Seg::Index(i), toml_edit::Value::Array(a)) => {
            a.get(*i).and_then(|x| value_span(x, tail)).or(v.span())
        }
        (Seg::Key(k), toml_edit::Value::InlineTable(t)) => t
            .get(k)
            .and_then(|x| value_span(x, tail))
            .or_else(|| t.key(k).and_then(toml_edit::Key::span))
            .or(v.span()),
        _ => v.span(),
    }
}

/// Parses a dotted path such as `stops.1.poi` or `controller.k.0`.
pub fn parse_path(dotted: &str) -> Vec<Seg<'_>> {
    dotted
        .split('.')
        .map(|s| s.parse::<usize>().map_or(Seg::Key(s), Seg::Index))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::diagnostic::line_col;

    const TEXT: &str = "name = \"m\"\n[limits]\nspeed_max_mps = 1.5\n\n[[stops]]\npoi = \"a\"\n\n[[stops]]\npoi = \"b\"\ncues = [{ when = \"on_arrival\", text = \"hi\" }]\n";

    fn at(path: &str) -> (usize, usize) {
        let span = span_of(TEXT, &parse_path(path)).expect("span");
        line_col(TEXT, span.start)
    }

    #[test]
    fn finds_nested_values() {
        assert_eq!(at("name"), (1, 8));
        assert_eq!(at("limits.speed_max_mps"), (3, 17));
        assert_eq!(at("stops.1.poi"), (9, 7));
        assert_eq!(at("stops.1.cues.0.text"), (10, 39));
    }

    #[test]
    fn missing_key_falls_back_to_its_table() {
        assert_eq!(at("stops.0.cues").0, 5);
    }
}
