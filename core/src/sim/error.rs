//! Errors of the world file, its validation and world construction (docs/design.md §3:
//! every error names the file, line and column or the rejected field).

use std::path::PathBuf;

/// One rejected field of a world file, named by its path (`walls[2].polyline`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldIssue {
    /// Dotted path of the field, e.g. `objects[0].radius_m`.
    pub field: String,
    /// What was wrong and what was expected.
    pub reason: String,
    /// 1-based (line, column) of the field in the file, when parsed from text.
    pub location: Option<(usize, usize)>,
}

impl std::fmt::Display for FieldIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.location {
            Some((line, column)) => {
                write!(f, "{}:{line}:{column}: {}", self.field, self.reason)
            }
            None => write!(f, "{}: {}", self.field, self.reason),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    #[error("cannot read world file {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax or schema error (unknown key, wrong type, missing field).
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        path: PathBuf,
        /// 1-based line of the offending span (0 when toml gave no span).
        line: usize,
        /// 1-based column (in characters) of the offending span.
        column: usize,
        message: String,
    },
    /// The file parsed but some values are out of their domain.
    #[error("invalid world{}: {}", path_suffix(.path), join_issues(.issues))]
    Invalid {
        path: Option<PathBuf>,
        issues: Vec<FieldIssue>,
    },
    /// An occupancy grid handed to the extruder is inconsistent.
    #[error("invalid occupancy grid: {0}")]
    Grid(String),
}

fn path_suffix(path: &Option<PathBuf>) -> String {
    path.as_ref()
        .map(|p| format!(" {}", p.display()))
        .unwrap_or_default()
}

fn join_issues(issues: &[FieldIssue]) -> String {
    issues
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// 1-based (line, column) of a byte offset in `text`; column counts characters.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one() {
        let text = "a = 1\nbb = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        assert_eq!(line_column(text, 8), (2, 3));
    }
}
