//! Typed errors of the map loader and saver (docs/design.md §3 "Maps"), each with a stable
//! code and, where known, the file position a person should look at.

use std::path::PathBuf;

/// Everything that can go wrong reading or writing a map_server map.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The YAML is not valid YAML, or a key has the wrong type or is missing.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Yaml {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// The `image` named by the YAML does not exist.
    #[error(
        "{}: the map image {} does not exist (the `image` key is resolved relative to the YAML's folder)",
        yaml_path.display(),
        image_path.display()
    )]
    MissingImage {
        yaml_path: PathBuf,
        image_path: PathBuf,
    },
    /// The `image` named by a YAML inside a project leads out of it
    /// (`..` or a link).
    #[error(
        "{}: the map image {} is outside the project (the map's image must sit inside it)",
        yaml_path.display(),
        image_path.display()
    )]
    ImageOutsideProject {
        yaml_path: PathBuf,
        image_path: PathBuf,
    },
    /// The image is in a format we do not read (we read PNG and PGM/PPM).
    #[error("{}: unsupported image: {message}", path.display())]
    UnsupportedImage { path: PathBuf, message: String },
    /// The image is truncated or malformed.
    #[error("{}: corrupt image: {message}", path.display())]
    CorruptImage { path: PathBuf, message: String },
    /// A field parsed but its value is not acceptable (e.g. resolution ≤ 0).
    #[error("{}{}: invalid `{field}`: {message}", path.display(), fmt_location(*line, *column))]
    InvalidField {
        path: PathBuf,
        field: String,
        message: String,
        /// 1-based line of the key in the file, when it could be found.
        line: Option<usize>,
        /// 1-based column of the key in the file, when it could be found.
        column: Option<usize>,
    },
}

fn fmt_location(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(":{l}:{c}"),
        _ => String::new(),
    }
}

impl MapError {
    /// A stable machine-readable code, e.g. for the CLI and tests.
    pub fn code(&self) -> &'static str {
        match self {
            MapError::Io { .. } => "map::io",
            MapError::Yaml { .. } => "map::yaml",
            MapError::MissingImage { .. } => "map::missing-image",
            MapError::ImageOutsideProject { .. } => "ref::outside-project",
            MapError::UnsupportedImage { .. } => "map::unsupported-image",
            MapError::CorruptImage { .. } => "map::corrupt-image",
            MapError::InvalidField { .. } => "map::invalid-field",
        }
    }

    /// The file and the 1-based (line, column) where the error is, when known.
    pub fn location(&self) -> Option<(PathBuf, usize, usize)> {
        match self {
            MapError::Yaml {
                path, line, column, ..
            } => Some((path.clone(), *line, *column)),
            MapError::InvalidField {
                path,
                line: Some(line),
                column: Some(column),
                ..
            } => Some((path.clone(), *line, *column)),
            _ => None,
        }
    }
}
