//! A user's guidance profile (docs/design.md §3 "Profiles", §4.14 defaults).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How the guided person sees; it changes how they walk with the robot (docs/design.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Vision {
    /// Follows the tether's pull and direction. Example: `vision = "blind"`
    Blind,
    /// Watches the robot, keeps up with it, leans less on the force. Example: `vision = "low-vision"`
    LowVision,
}

/// How much the robot talks.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum CueVerbosity {
    /// Start, arrival and stop reasons only. Example: `cue_verbosity = "minimal"`
    Minimal,
    /// Also doors, stairs, crossings and remaining distance every 50 m. Example: `cue_verbosity = "normal"`
    Normal,
    /// Also remaining distance every 20 m and surfaces. Example: `cue_verbosity = "verbose"`
    Verbose,
}

/// One person's guidance profile, `missions/profiles/<name>.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Short name shown in the TUI. Example: `name = "blind"`
    pub name: String,
    /// Blind or low-vision. Example: `vision = "blind"`
    pub vision: Vision,
    /// Reference robot–user distance d0 along the path, metres (docs/design.md §4.3). Example: `d0_m = 1.5`
    pub d0_m: f64,
    /// Reference handle force, newtons; allowed 1–9.81 N (docs/design.md §4.14). Example: `force_ref_n = 5.0`
    pub force_ref_n: f64,
    /// Speed cap while guiding this person, m/s; at most the robot's limit and 1.5 m/s. Example: `speed_cap_mps = 1.2`
    pub speed_cap_mps: f64,
    /// Change of the handle force reference in curves, newtons (negative: lighter). Example: `curve_force_change_n = -1.0`
    pub curve_force_change_n: f64,
    /// How long the robot stays in LOW SPEED after a start, seconds. Example: `low_speed_start_s = 3.0`
    pub low_speed_start_s: f64,
    /// How much the robot talks. Example: `cue_verbosity = "normal"`
    pub cue_verbosity: CueVerbosity,
    /// Language of the spoken cues (BCP 47 tag). Example: `language = "en"`
    pub language: String,
}
