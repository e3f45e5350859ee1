//! A simulation scenario (docs/design.md §5; the dry runs' scenarios): the seed, the crowd
//! level, scripted actors (side-by-side walkers, crossers, blockers, touchers),
//! the guided user's scripted stops and letting go, and scheduled faults.
//! Serde with `deny_unknown_fields` and a JSON Schema, like every config file.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How many pedestrians the world's `crowd` section spawns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum CrowdLevel {
    /// Nobody but the scripted actors.
    None,
    /// The world's flows and wanderers as given.
    #[default]
    Nominal,
    /// Twice the flow rates and wanderer counts.
    Dense,
}

impl CrowdLevel {
    /// Multiplier of the flow rates and wanderer counts.
    pub fn factor(self) -> f64 {
        match self {
            CrowdLevel::None => 0.0,
            CrowdLevel::Nominal => 1.0,
            CrowdLevel::Dense => 2.0,
        }
    }
}

/// Someone walking beside the guided user for the whole run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SideBySide {
    /// Lateral offset from the user, m (positive: to the user's left). Example: 0.8
    pub offset_m: f64,
}

/// Someone standing in the way from `from_s` to `until_s`, then walking away.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Blocker {
    /// Where they stand, map frame, m. Example: [12.0, 40.5]
    pub at: [f64; 2],
    pub from_s: f64,
    pub until_s: f64,
}

/// Someone crossing the robot's path `ahead_m` in front of it at `at_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Crosser {
    /// When they cross the robot's heading line, s. Example: 20.0
    pub at_s: f64,
    /// How far ahead of the robot (at spawn time), m. Example: 4.0
    #[serde(default = "default_ahead_m")]
    pub ahead_m: f64,
    /// Walking speed, m/s. Example: 1.2
    #[serde(default = "default_cross_speed_mps")]
    pub speed_mps: f64,
    /// Coming from the robot's left (true) or right (false).
    #[serde(default)]
    pub from_left: bool,
}

fn default_ahead_m() -> f64 {
    4.0
}
fn default_cross_speed_mps() -> f64 {
    1.2
}

/// Someone who walks up to the robot at `at_s` and stands touching it for `duration_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Toucher {
    pub at_s: f64,
    pub duration_s: f64,
}

/// The guided user stops walking at `at_s` for `duration_s` (still holding).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UserStop {
    pub at_s: f64,
    pub duration_s: f64,
}

/// The guided user lets go of the handle at `at_s` and takes it again after `duration_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LetGo {
    pub at_s: f64,
    pub duration_s: f64,
}

/// What goes wrong.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum FaultKind {
    /// No LiDAR scans.
    LidarDropout,
    /// No GNSS sentences.
    GnssLoss,
    /// The robot (and the user with it) is moved instantly, map frame, at `at_s`.
    Kidnap { dx_m: f64, dy_m: f64, dyaw_rad: f64 },
    /// The load cell's reading freezes.
    LoadCellStuck,
    /// The load cell reads NaN.
    LoadCellNan,
    /// The wheel odometry over-reads by `scale` (e.g. 1.3).
    WheelSlip { scale: f64 },
}

/// A fault active from `at_s` for `duration_s` (a kidnap happens once at `at_s`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Fault {
    pub at_s: f64,
    #[serde(default)]
    pub duration_s: f64,
    pub kind: FaultKind,
}

impl Fault {
    /// Whether the fault is active at `t_s` (half-open window [at, at + duration)).
    pub fn active_at(&self, t_s: f64) -> bool {
        t_s >= self.at_s && t_s < self.at_s + self.duration_s
    }
}

/// The whole scenario; `Default` = seed 0, nominal crowd, no actors, no faults.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimScenario {
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub crowd: CrowdLevel,
    #[serde(default)]
    pub side_by_side: Vec<SideBySide>,
    #[serde(default)]
    pub blockers: Vec<Blocker>,
    #[serde(default)]
    pub crossers: Vec<Crosser>,
    #[serde(default)]
    pub touchers: Vec<Toucher>,
    #[serde(default)]
    pub user_stops: Vec<UserStop>,
    #[serde(default)]
    pub user_lets_go: Option<LetGo>,
    #[serde(default)]
    pub faults: Vec<Fault>,
}

impl SimScenario {
    /// Whether any fault of the given kind (compared by variant) is active at `t_s`.
    pub fn fault_active(&self, t_s: f64, pred: impl Fn(&FaultKind) -> bool) -> bool {
        self.faults
            .iter()
            .any(|f| pred(&f.kind) && f.active_at(t_s))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn toml_round_trip_and_unknown_keys() {
        let text = r#"
seed = 7
crowd = "dense"
side_by_side = [{ offset_m = 0.8 }]
blockers = [{ at = [1.0, 2.0], from_s = 3.0, until_s = 9.0 }]
crossers = [{ at_s = 5.0 }]
user_lets_go = { at_s = 10.0, duration_s = 2.0 }
faults = [{ at_s = 4.0, duration_s = 1.0, kind = "lidar-dropout" },
          { at_s = 6.0, kind = { kidnap = { dx_m = 1.0, dy_m = 0.0, dyaw_rad = 0.1 } } }]
"#;
        let s: SimScenario = toml::from_str(text).unwrap();
        assert_eq!(s.seed, 7);
        assert_eq!(s.crowd, CrowdLevel::Dense);
        assert_eq!(s.crossers[0].ahead_m, 4.0);
        assert!(matches!(s.faults[1].kind, FaultKind::Kidnap { dx_m, .. } if dx_m == 1.0));
        let back: SimScenario = toml::from_str(&toml::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
        assert!(toml::from_str::<SimScenario>("sed = 1").is_err());
        assert_eq!(SimScenario::default().crowd, CrowdLevel::Nominal);
    }

    #[test]
    fn schema_names_every_section() {
        let schema = serde_json::to_string(&schemars::schema_for!(SimScenario)).unwrap();
        for key in [
            "side_by_side",
            "blockers",
            "crossers",
            "touchers",
            "user_stops",
            "user_lets_go",
            "faults",
            "wheel-slip",
        ] {
            assert!(schema.contains(key), "{key} missing from the schema");
        }
    }
}
