//! Errors and warnings of the route graph (docs/design.md §3 "Route graph"): each has a
//! stable code (`routes::…`) and, when it comes from a file, the file, 1-based
//! line and column (and byte offset, for a miette span) of the offending text.

use std::fmt;

/// Where in a source file a problem is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, counted in characters.
    pub column: usize,
    /// Byte offset into the source text (for labelled spans).
    pub offset: usize,
}

impl Location {
    /// Location of a byte offset in `text`; offsets past the end clamp to the end.
    pub fn at_offset(file: &str, text: &str, offset: usize) -> Self {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = text[line_start..offset].chars().count() + 1;
        Self {
            file: file.to_owned(),
            line,
            column,
            offset,
        }
    }

    /// Location from a 1-based line and column (serde_json's convention).
    pub fn at_line_column(file: &str, text: &str, line: usize, column: usize) -> Self {
        let line_start: usize = text
            .split_inclusive('\n')
            .take(line.saturating_sub(1))
            .map(str::len)
            .sum();
        let offset = text[line_start.min(text.len())..]
            .char_indices()
            .nth(column.saturating_sub(1))
            .map_or(text.len(), |(i, _)| line_start + i);
        Self {
            file: file.to_owned(),
            line: line.max(1),
            column: column.max(1),
            offset,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// Which kind of graph element an id belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementKind {
    Node,
    Edge,
}

impl fmt::Display for ElementKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Node => "node",
            Self::Edge => "edge",
        })
    }
}

/// Which end of an edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeEnd {
    Start,
    End,
}

impl fmt::Display for EdgeEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Start => "start",
            Self::End => "end",
        })
    }
}

fn at(location: &Option<Location>) -> String {
    location
        .as_ref()
        .map_or_else(String::new, |l| format!("{l}: "))
}

/// Everything that can be wrong with a route graph file or a builder call.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum RouteError {
    #[error("{path}: cannot {action}: {message}")]
    #[diagnostic(code("routes::io"))]
    Io {
        path: String,
        action: &'static str,
        message: String,
    },
    #[error("{}invalid JSON: {message}", at(.location))]
    #[diagnostic(code("routes::json"))]
    Json {
        location: Option<Location>,
        message: String,
    },
    #[error("{}{message}", at(.location))]
    #[diagnostic(
        code("routes::schema"),
        help(
            "a route graph is a GeoJSON FeatureCollection of Point nodes (properties.id) and LineString edges (properties.id, startid, endid)"
        )
    )]
    Schema {
        location: Option<Location>,
        message: String,
    },
    #[error("{}duplicate {kind} id {id}", at(.location))]
    #[diagnostic(
        code("routes::duplicate-id"),
        help("every node id and every edge id must be unique")
    )]
    DuplicateId {
        kind: ElementKind,
        id: u64,
        location: Option<Location>,
    },
    /// Warning level: Nav2 tolerates repeated edge ids (its depot sample has
    /// six); the edge is kept, and `edge_by_id` finds the first one.
    #[error("{}edge id {id} is used again (first at line {first_line})", at(.location))]
    #[diagnostic(
        code("routes::duplicate-edge-id"),
        severity(Warning),
        help("give each edge its own id; Nav2 operations look edges up by id")
    )]
    DuplicateEdgeId {
        id: u64,
        first_line: usize,
        location: Option<Location>,
    },
    #[error("{}POI name {name:?} is used by nodes {first_id} and {id}", at(.location))]
    #[diagnostic(
        code("routes::duplicate-name"),
        help("missions name their stops by POI name, so names must be unique")
    )]
    DuplicateName {
        name: String,
        first_id: u64,
        id: u64,
        location: Option<Location>,
    },
    #[error("{}edge {edge_id}: {end} node {node_id} does not exist", at(.location))]
    #[diagnostic(code("routes::missing-node"))]
    MissingNode {
        edge_id: u64,
        end: EdgeEnd,
        node_id: u64,
        location: Option<Location>,
    },
    #[error("{}{kind} {id}: bad geometry: {message}", at(.location))]
    #[diagnostic(code("routes::bad-geometry"))]
    BadGeometry {
        kind: ElementKind,
        id: u64,
        message: String,
        location: Option<Location>,
    },
    #[error("{}{kind} {id}: metadata.{field}: {message}", at(.location))]
    #[diagnostic(code("routes::bad-metadata"))]
    BadMetadata {
        kind: ElementKind,
        id: u64,
        field: String,
        message: String,
        location: Option<Location>,
    },
    /// Warning level: the edge's polyline does not start/end at its node.
    #[error(
        "{}edge {edge_id}: polyline {end} is {gap_m:.3} m from node {node_id}",
        at(.location)
    )]
    #[diagnostic(code("routes::edge-endpoint-mismatch"), severity(Warning))]
    EdgeEndpointMismatch {
        edge_id: u64,
        end: EdgeEnd,
        node_id: u64,
        gap_m: f64,
        location: Option<Location>,
    },
}

impl RouteError {
    /// Stable machine-readable code, e.g. `routes::duplicate-id`.
    pub fn code(&self) -> &'static str {
        match self {
            Self::Io { .. } => "routes::io",
            Self::Json { .. } => "routes::json",
            Self::Schema { .. } => "routes::schema",
            Self::DuplicateId { .. } => "routes::duplicate-id",
            Self::DuplicateEdgeId { .. } => "routes::duplicate-edge-id",
            Self::DuplicateName { .. } => "routes::duplicate-name",
            Self::MissingNode { .. } => "routes::missing-node",
            Self::BadGeometry { .. } => "routes::bad-geometry",
            Self::BadMetadata { .. } => "routes::bad-metadata",
            Self::EdgeEndpointMismatch { .. } => "routes::edge-endpoint-mismatch",
        }
    }

    /// Whether this is only a warning (the graph is still usable).
    pub fn is_warning(&self) -> bool {
        matches!(
            self,
            Self::EdgeEndpointMismatch { .. } | Self::DuplicateEdgeId { .. }
        )
    }

    /// Source location; `None` for I/O errors and builder calls (no source text).
    pub fn location(&self) -> Option<&Location> {
        match self {
            Self::Io { .. } => None,
            Self::Json { location, .. }
            | Self::Schema { location, .. }
            | Self::DuplicateId { location, .. }
            | Self::DuplicateEdgeId { location, .. }
            | Self::DuplicateName { location, .. }
            | Self::MissingNode { location, .. }
            | Self::BadGeometry { location, .. }
            | Self::BadMetadata { location, .. }
            | Self::EdgeEndpointMismatch { location, .. } => location.as_ref(),
        }
    }

    /// Attaches a location to an error raised without one (by the shared validators).
    pub(crate) fn with_location(mut self, loc: Location) -> Self {
        match &mut self {
            Self::Io { .. } => {}
            Self::Json { location, .. }
            | Self::Schema { location, .. }
            | Self::DuplicateId { location, .. }
            | Self::DuplicateEdgeId { location, .. }
            | Self::DuplicateName { location, .. }
            | Self::MissingNode { location, .. }
            | Self::BadGeometry { location, .. }
            | Self::BadMetadata { location, .. }
            | Self::EdgeEndpointMismatch { location, .. } => *location = Some(loc),
        }
        self
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // Tests: a broken fixture should fail loudly.
mod tests {
    use super::*;

    #[test]
    fn offset_and_line_column_agree() {
        let text = "ab\ncdé\nfg";
        // 'g' is on line 3, column 2; its byte offset counts é as 2 bytes.
        let by_offset = Location::at_offset("f", text, text.len() - 1);
        assert_eq!((by_offset.line, by_offset.column), (3, 2));
        let by_lc = Location::at_line_column("f", text, 3, 2);
        assert_eq!(by_lc.offset, text.len() - 1);
        // Character after é: line 2, column 4 (é counts as one column).
        let l = Location::at_offset("f", text, 7);
        assert_eq!((l.line, l.column), (2, 4));
    }

    #[test]
    fn display_prefixes_location() {
        let e = RouteError::DuplicateId {
            kind: ElementKind::Node,
            id: 7,
            location: Some(Location::at_offset("g.geojson", "x\ny", 2)),
        };
        assert_eq!(e.to_string(), "g.geojson:2:1: duplicate node id 7");
        assert_eq!(e.code(), "routes::duplicate-id");
    }
}
