//! Setting up a facility (docs/site-setup.md): the site folder from a SLAM
//! map ([`new_site`]) and its POIs ([`poi`]). `budde site new|poi` and the
//! TUI's new-site form and POI editor both call these, so a site is checked
//! and written the same way whichever the technician uses.

pub mod new_site;
pub mod poi;

use std::path::Path;

/// A failure of a set-up step: what went wrong and how to fix it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SetupError {
    pub message: String,
    pub help: String,
}

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} (help: {})", self.message, self.help)
    }
}

impl std::error::Error for SetupError {}

fn err(message: impl Into<String>, help: impl Into<String>) -> SetupError {
    SetupError {
        message: message.into(),
        help: help.into(),
    }
}

fn io_err(what: &str, path: &Path, e: &std::io::Error) -> SetupError {
    err(
        format!("cannot {what} {}: {e}", path.display()),
        "check the path and its permissions",
    )
}
