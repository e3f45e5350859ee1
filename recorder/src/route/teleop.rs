//! Teleop scripts for `budde record --script FILE`: where a
//! recording starts and ends and the velocity commands that drive it, in TOML
//! with a committed JSON Schema (`schemas/teleop.schema.json`). Also a
//! kinematic unicycle integrator that turns a script into poses, kept as the
//! tests' reference (the CLI and the TUI drive the simulator, `sim_drive`).

use std::path::Path;

use budde_core::geom::{Pose2, wrap_angle};
use budde_core::planning::routes::{CueKind, Environment};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{EndPoint, RecorderError, StartPoint};

/// Largest |v| a script may command, m/s (the guiding speed cap, docs/design.md §4.14).
pub const MAX_SCRIPT_SPEED_MPS: f64 = 1.5;
/// Largest |omega| a script may command, rad/s (the yaw rate cap, docs/design.md §4.14).
pub const MAX_SCRIPT_YAW_RATE_RPS: f64 = 1.0;

/// The longest drive a script may describe, s: an hour, far beyond any route
/// between two POIs (the recorder simulates every 0.1 s of it).
pub const MAX_SCRIPT_DURATION_S: f64 = 3600.0;

/// A teleop recording script.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TeleopScript {
    /// Where the edge starts: an existing POI's name (`"bar"`), a node id
    /// (`12`), `"auto"` (the nearest node within the snap radius, else a new
    /// junction) or `{ new_poi = "lobby" }`.
    pub start: ScriptStart,
    /// Heading of the robot standing on the start node, rad (0: facing +x),
    /// e.g. `start_yaw_rad = 1.5708`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub start_yaw_rad: f64,
    /// Where the edge ends: `"snap"` (nearest node within the snap radius),
    /// `"junction"` (snap, else a new junction) or `{ new_poi = "pharmacy" }`.
    pub end: ScriptEnd,
    /// Also record the reverse edge, e.g. `two_way = true`.
    #[serde(default)]
    pub two_way: bool,
    /// `"indoor"` (default) or `"outdoor"`.
    #[serde(default)]
    pub environment: ScriptEnvironment,
    /// Velocity commands, executed in order.
    pub commands: Vec<TeleopCommand>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Start of the recording (see [`TeleopScript::start`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum ScriptStart {
    /// A node (POI or junction) by id, e.g. `12`.
    NodeId(u64),
    /// An existing POI by name, e.g. `"bar"`; `"auto"` snaps to the nearest node.
    Name(String),
    /// A new POI at the start pose, e.g. `{ new_poi = "lobby" }`.
    New(NewPoi),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NewPoi {
    /// Name of the POI to create, e.g. `"lobby"`.
    pub new_poi: String,
}

/// End of the recording (see [`TeleopScript::end`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ScriptEnd {
    Snap,
    Junction,
    /// e.g. `{ new_poi = "pharmacy" }`.
    NewPoi(String),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ScriptEnvironment {
    #[default]
    Indoor,
    Outdoor,
}

/// One constant-velocity command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TeleopCommand {
    /// How long to hold the command, s, > 0, e.g. `4.0`.
    pub duration_s: f64,
    /// Forward speed, m/s, |v| ≤ 1.5, e.g. `0.8`.
    pub v_mps: f64,
    /// Yaw rate, rad/s (counter-clockwise positive), |omega| ≤ 1.0, e.g. `0.4`.
    pub omega_rps: f64,
    /// A cue annotated at the start of this command, e.g. `{ kind = "door", text = "automatic door" }`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cue: Option<ScriptCue>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScriptCue {
    /// `"door"`, `"stairs"` or `"crossing"`.
    pub kind: ScriptCueKind,
    /// What to say, e.g. `"automatic door"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
}

/// Mirrors the route graph's `CueKind` (which has no JSON Schema).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ScriptCueKind {
    Door,
    Stairs,
    Crossing,
}

impl From<ScriptCueKind> for CueKind {
    fn from(k: ScriptCueKind) -> Self {
        match k {
            ScriptCueKind::Door => CueKind::Door,
            ScriptCueKind::Stairs => CueKind::Stairs,
            ScriptCueKind::Crossing => CueKind::Crossing,
        }
    }
}

/// A cue to annotate at a time of the scripted drive.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledCue {
    pub t_s: f64,
    pub kind: CueKind,
    pub text: Option<String>,
}

impl TeleopScript {
    /// Reads and checks a script; errors carry the file, line and column.
    pub fn load(path: &Path) -> Result<Self, RecorderError> {
        let text =
            budde_core::limits::read_to_string_bounded(path, budde_core::limits::MAX_CONFIG_BYTES)
                .map_err(|e| RecorderError::io(path, "read", &e))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses a script; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, RecorderError> {
        let error_at = |offset: usize, message: String| {
            let (line, column) = line_column(text, offset);
            RecorderError::Script {
                file: file.to_owned(),
                line,
                column,
                message,
            }
        };
        let script: Self = toml::from_str(text)
            .map_err(|e| error_at(e.span().map_or(0, |s| s.start), e.message().to_owned()))?;
        if !script.start_yaw_rad.is_finite() {
            return Err(error_at(0, "start_yaw_rad must be a finite angle".into()));
        }
        if script.commands.is_empty() {
            return Err(error_at(
                0,
                "expected at least one [[commands]] entry".into(),
            ));
        }
        for (i, c) in script.commands.iter().enumerate() {
            let problem = if !(c.duration_s.is_finite() && c.duration_s > 0.0) {
                Some(format!(
                    "duration_s must be a positive number of seconds, found {}",
                    c.duration_s
                ))
            } else if !(c.v_mps.is_finite() && c.v_mps.abs() <= MAX_SCRIPT_SPEED_MPS) {
                Some(format!(
                    "v_mps must be within ±{MAX_SCRIPT_SPEED_MPS} m/s, found {}",
                    c.v_mps
                ))
            } else if !(c.omega_rps.is_finite() && c.omega_rps.abs() <= MAX_SCRIPT_YAW_RATE_RPS) {
                Some(format!(
                    "omega_rps must be within ±{MAX_SCRIPT_YAW_RATE_RPS} rad/s, found {}",
                    c.omega_rps
                ))
            } else {
                None
            };
            if let Some(message) = problem {
                return Err(error_at(
                    nth_command_offset(text, i),
                    format!("commands[{i}]: {message}"),
                ));
            }
        }
        let total = script.duration_s();
        if total > MAX_SCRIPT_DURATION_S {
            // Located at the command that crosses the limit.
            let mut t_s = 0.0;
            let crossing = script
                .commands
                .iter()
                .position(|c| {
                    t_s += c.duration_s;
                    t_s > MAX_SCRIPT_DURATION_S
                })
                .unwrap_or(0);
            return Err(error_at(
                nth_command_offset(text, crossing),
                format!(
                    "the commands last {total} s in all, more than the {MAX_SCRIPT_DURATION_S} s a script may drive (docs/limits.md); record a long route as several edges"
                ),
            ));
        }
        Ok(script)
    }

    /// The pretty JSON Schema of the format, as committed in `schemas/teleop.schema.json`.
    pub fn json_schema() -> String {
        let schema = schemars::schema_for!(TeleopScript);
        let mut text = serde_json::to_string_pretty(&schema).unwrap_or_default();
        text.push('\n');
        text
    }

    /// The recorder's start point. `"auto"` is the keyword, so a POI named
    /// "auto" must be given by id.
    pub fn start_point(&self) -> StartPoint {
        match &self.start {
            ScriptStart::NodeId(id) => StartPoint::ExistingNode(*id),
            ScriptStart::Name(name) if name == "auto" => StartPoint::Auto,
            ScriptStart::Name(name) => StartPoint::ExistingPoi(name.clone()),
            ScriptStart::New(p) => StartPoint::NewPoi(p.new_poi.clone()),
        }
    }

    pub fn end_point(&self) -> EndPoint {
        match &self.end {
            ScriptEnd::Snap => EndPoint::Snap,
            ScriptEnd::Junction => EndPoint::Junction,
            ScriptEnd::NewPoi(name) => EndPoint::NewPoi(name.clone()),
        }
    }

    pub fn environment(&self) -> Environment {
        match self.environment {
            ScriptEnvironment::Indoor => Environment::Indoor,
            ScriptEnvironment::Outdoor => Environment::Outdoor,
        }
    }

    /// Total scripted time, s.
    pub fn duration_s(&self) -> f64 {
        self.commands.iter().map(|c| c.duration_s).sum()
    }

    /// The cues with the times their commands start.
    pub fn cue_schedule(&self) -> Vec<ScheduledCue> {
        let mut t_s = 0.0;
        let mut cues = Vec::new();
        for c in &self.commands {
            if let Some(cue) = &c.cue {
                cues.push(ScheduledCue {
                    t_s,
                    kind: cue.kind.into(),
                    text: cue.text.clone(),
                });
            }
            t_s += c.duration_s;
        }
        cues
    }
}

/// Integrates the unicycle ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω exactly (constant
/// v, ω per step: an arc), from `start` at t = 0, one pose every `dt_s` plus
/// one at each command's end. A non-positive or non-finite `dt_s` gives just the start.
pub fn drive_unicycle(start: Pose2, script: &TeleopScript, dt_s: f64) -> Vec<(f64, Pose2)> {
    let mut out = vec![(0.0, start)];
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return out;
    }
    let (mut t_s, mut pose) = (0.0, start);
    for c in &script.commands {
        let mut left_s = c.duration_s;
        // Float residue below a nanosecond is not a step.
        while left_s > 1e-9 {
            let h = dt_s.min(left_s);
            pose = arc_step(pose, c.v_mps, c.omega_rps, h);
            t_s += h;
            left_s -= h;
            out.push((t_s, pose));
        }
    }
    out
}

fn arc_step(p: Pose2, v_mps: f64, omega_rps: f64, h_s: f64) -> Pose2 {
    let yaw1 = p.yaw_rad + omega_rps * h_s;
    let (dx, dy) = if (omega_rps * h_s).abs() < 1e-9 {
        // Straight (or nearly): the arc formula would divide by ~0.
        let mid = p.yaw_rad + 0.5 * omega_rps * h_s;
        (v_mps * h_s * mid.cos(), v_mps * h_s * mid.sin())
    } else {
        let r = v_mps / omega_rps;
        (
            r * (yaw1.sin() - p.yaw_rad.sin()),
            -r * (yaw1.cos() - p.yaw_rad.cos()),
        )
    };
    Pose2::new(p.x_m + dx, p.y_m + dy, wrap_angle(yaw1))
}

/// 1-based line and column (in characters) of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Byte offset of the i-th `[[commands]]` header (0 if not found, e.g. an inline array).
fn nth_command_offset(text: &str, i: usize) -> usize {
    text.match_indices("[[commands]]")
        .nth(i)
        .map_or(0, |(o, _)| o)
}
