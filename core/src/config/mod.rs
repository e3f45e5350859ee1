//! The declarative configuration framework (docs/design.md §3): typed, validated structs
//! for sites, missions, profiles, robots and their hardware; diagnostics that
//! name file, line and column; the JSON Schemas editors use to complete our
//! TOML files.

pub mod diagnostic;
pub mod hardware;
pub mod locate;
pub mod mission;
pub mod parse;
pub mod paths;
pub mod profile;
pub mod robot;
pub mod rules;
pub mod schema;

pub use diagnostic::{Diagnostic, Severity};
pub use hardware::{
    CanLink, CanTransport, GnssLink, HardwareFile, Joystick, LidarLink, Speech, TetherLink,
    VcuLink, load_hardware,
};
pub use mission::{Cue, CueWhen, Mission, Site, Stop};
pub use profile::{CueVerbosity, Profile, Vision};
pub use robot::Robot;

use std::path::{Path, PathBuf};

/// The kinds of TOML file the framework knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ConfigKind {
    Hardware,
    Mission,
    Profile,
    Robot,
    Site,
    World,
}

impl ConfigKind {
    pub const ALL: [ConfigKind; 6] = [
        ConfigKind::Hardware,
        ConfigKind::Mission,
        ConfigKind::Profile,
        ConfigKind::Robot,
        ConfigKind::Site,
        ConfigKind::World,
    ];

    /// The schema file name, e.g. `mission.schema.json`.
    pub fn schema_file(self) -> &'static str {
        match self {
            ConfigKind::Hardware => "hardware.schema.json",
            ConfigKind::Mission => "mission.schema.json",
            ConfigKind::Profile => "profile.schema.json",
            ConfigKind::Robot => "robot.schema.json",
            ConfigKind::Site => "site.schema.json",
            ConfigKind::World => "world.schema.json",
        }
    }

    /// Which kind a file is: its `#:schema` directive first (taplo's), then the
    /// folder it sits in, then the keys it has. A hardware file sits beside
    /// the robot files: in `robots/`, the keys tell them apart.
    pub fn detect(path: &Path, text: &str) -> Option<ConfigKind> {
        if let Some(first) = text
            .lines()
            .find(|l| l.trim_start().starts_with("#:schema"))
        {
            for k in Self::ALL {
                if first.contains(k.schema_file()) {
                    return Some(k);
                }
            }
        }
        let file = path
            .file_name()
            .and_then(|f| f.to_str())
            .unwrap_or_default();
        if file == "site.toml" {
            return Some(ConfigKind::Site);
        }
        if file == "world.toml" {
            return Some(ConfigKind::World);
        }
        for dir in path
            .ancestors()
            .skip(1)
            .filter_map(|a| a.file_name()?.to_str())
        {
            match dir {
                "profiles" => return Some(ConfigKind::Profile),
                "robots" if looks_like_hardware(text) => return Some(ConfigKind::Hardware),
                "robots" => return Some(ConfigKind::Robot),
                "sites" => return Some(ConfigKind::Mission),
                _ => {}
            }
        }
        let has = |key: &str| {
            text.lines()
                .any(|l| l.trim_start().starts_with(key) && l.contains('='))
        };
        if has("vision") {
            Some(ConfigKind::Profile)
        } else if text.contains("[[stops]]") || has("stops") {
            Some(ConfigKind::Mission)
        } else if looks_like_hardware(text) {
            Some(ConfigKind::Hardware)
        } else if text.contains("[model]") {
            Some(ConfigKind::Robot)
        } else if has("routes") {
            Some(ConfigKind::Site)
        } else {
            None
        }
    }
}

/// A hardware file has a `[vcu]` table and names its robot (`robot = …`);
/// a robot file has neither.
fn looks_like_hardware(text: &str) -> bool {
    text.lines().any(|l| {
        let l = l.trim_start();
        l.starts_with("[vcu]")
            || l.strip_prefix("robot")
                .is_some_and(|rest| rest.trim_start().starts_with('='))
    })
}

/// A file's path and text, kept together so diagnostics can point into it.
#[derive(Debug, Clone)]
pub struct Source {
    pub path: PathBuf,
    pub text: String,
}

impl Source {
    pub fn read(path: &Path) -> Result<Source, Diagnostic> {
        // A link in the project to a file outside it is refused unread, so
        // that no diagnostic shows an outside file's lines.
        if let Some(root) = paths::project_of(path)
            && !paths::stays_inside(path, &root)
        {
            return Err(Diagnostic::error(
                path,
                "ref::outside-project",
                format!("{} is a link to a file outside the project", path.display()),
            )
            .with_help("copy the file into the project instead of linking to it"));
        }
        crate::limits::read_to_string_bounded(path, crate::limits::MAX_CONFIG_BYTES)
            .map(|text| Source {
                path: path.to_path_buf(),
                text,
            })
            .map_err(|e| {
                let help = if e.kind() == std::io::ErrorKind::InvalidData {
                    "a configuration file is UTF-8 text of a few kilobytes: check that this is the file you meant (docs/limits.md)"
                } else {
                    "check that the file exists and is readable"
                };
                Diagnostic::error(
                    path,
                    "io::read",
                    format!("cannot read {}: {e}", path.display()),
                )
                .with_help(help)
            })
    }

    /// Parses the text as TOML into `T`.
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T, Diagnostic> {
        parse::parse_toml(&self.path, &self.text)
    }

    /// A diagnostic placed at the value of a dotted key path (e.g. `stops.1.poi`).
    pub fn error_at(&self, dotted: &str, code: &str, message: impl Into<String>) -> Diagnostic {
        self.place(Diagnostic::error(&self.path, code, message), dotted)
    }

    /// A warning placed at the value of a dotted key path.
    pub fn warning_at(&self, dotted: &str, code: &str, message: impl Into<String>) -> Diagnostic {
        self.place(Diagnostic::warning(&self.path, code, message), dotted)
    }

    fn place(&self, d: Diagnostic, dotted: &str) -> Diagnostic {
        match locate::span_of(&self.text, &locate::parse_path(dotted)) {
            Some(span) => d.at_span(&self.text, span),
            None => d,
        }
    }
}
pub mod validate;
