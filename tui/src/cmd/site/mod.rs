//! `budde site new` and `budde site poi`: a facility set up from its SLAM map
//! with the tool's own commands (docs/site-setup.md).
//!
//! - `site new maps/<name> --map <slam.yaml> [--datum LAT,LON,H]` writes the
//!   site folder: the map as it came (PGM or PNG, its YAML values kept), a
//!   localization map derived from it, an empty route graph, a `world.toml`
//!   extruded from the map, and `site.toml` naming them. The folder is built
//!   beside its final place and renamed into it, so a failure leaves nothing.
//! - `site poi maps/<name> add|move|remove|list`: POIs are named nodes of the
//!   route graph, checked where they are made (footprint free, room for the
//!   user d0 behind the robot), written atomically.
mod new;
mod poi;

pub(crate) use new::image_of;
pub use new::{NewArgs, new_site};
pub use poi::{PoiAction, PoiArgs, poi};

use std::path::Path;
use std::process::ExitCode;

fn fail_with_help(message: impl std::fmt::Display, help: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    eprintln!("  help: {help}");
    ExitCode::from(1)
}

/// A failure of a site command: what went wrong and how to fix it.
#[derive(Debug)]
struct SiteError {
    message: String,
    help: String,
}

fn err(message: impl Into<String>, help: impl Into<String>) -> SiteError {
    SiteError {
        message: message.into(),
        help: help.into(),
    }
}

fn io_err(what: &str, path: &Path, e: &std::io::Error) -> SiteError {
    err(
        format!("cannot {what} {}: {e}", path.display()),
        "check the path and its permissions",
    )
}
