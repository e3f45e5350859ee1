//! Missions `missions/sites/<site>/<name>.toml` and the site file they name (docs/design.md §3).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A mission: where it happens, where it starts and where it stops.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Mission {
    /// Mission name. Example: `name = "entrance-to-cardiology"`
    pub name: String,
    /// The site file, relative to this file. Example: `site = "../../../maps/niguarda/site.toml"`
    pub site: String,
    /// The robot file, relative to this file. Example: `robot = "../../robots/yape.toml"`
    pub robot: String,
    /// The default user profile, relative to this file (`--profile` overrides it). Example: `profile = "../../profiles/blind.toml"`
    pub profile: String,
    /// The POI where the robot and the user start. Example: `start = "entrance"`
    pub start: String,
    /// The stops, in order. Example: `[[stops]]` with `poi = "cardiology"`
    pub stops: Vec<Stop>,
}

/// One stop of a mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    /// A POI name of the site's route graph. Example: `poi = "cardiology"`
    pub poi: String,
    /// Whether the user may skip this stop. Example: `optional = true`
    #[serde(default)]
    pub optional: bool,
    /// Spoken cues tied to this stop. Example: `cues = [{ when = "on_arrival", text = "Cardiology, the desk is on your right." }]`
    #[serde(default)]
    pub cues: Vec<Cue>,
}

/// When a stop's cue is spoken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CueWhen {
    /// When the leg towards this stop starts. Example: `when = "on_start"`
    OnStart,
    /// When the remaining distance to this stop falls below `distance_m`. Example: `when = "on_approach"`
    OnApproach,
    /// On arrival at this stop. Example: `when = "on_arrival"`
    OnArrival,
}

/// A spoken cue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Cue {
    /// When it is spoken. Example: `when = "on_approach"`
    pub when: CueWhen,
    /// Distance before the stop, metres (only for `on_approach`). Example: `distance_m = 10.0`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_m: Option<f64>,
    /// What is said. Example: `text = "Cardiology is ahead."`
    pub text: String,
}

/// A site: `maps/<site>/site.toml`, naming its map, route graph and world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Site {
    /// Site name. Example: `name = "niguarda"`
    pub name: String,
    /// The navigability map (map_server YAML), relative to this file. Example: `map = "navigability.yaml"`
    pub map: String,
    /// The route graph (Nav2 Route Server GeoJSON), relative to this file. Example: `routes = "routes.geojson"`
    pub routes: String,
    /// The simulator's world, relative to this file; without it the map is extruded. Example: `world = "world.toml"`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<String>,
    /// What the LiDAR sees, for scan matching (map_server YAML; a SLAM map of walls and fixed objects), relative to this file; without it the navigability map is used. Example: `localization_map = "localization.yaml"`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub localization_map: Option<String>,
    /// Where the map frame sits on the Earth, for GNSS fixes. Example: `gnss_datum = { lat0_deg = 45.5106, lon0_deg = 9.1880, height0_m = 140.0, map_from_enu_x_m = 0.0, map_from_enu_y_m = 0.0, map_from_enu_yaw_rad = 0.0 }`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gnss_datum: Option<crate::localization::Datum>,
    /// Clearance kept around the footprint when checking routes against the map, metres. Example: `route_margin_m = 0.05`
    #[serde(default = "default_route_margin_m")]
    pub route_margin_m: f64,
}

fn default_route_margin_m() -> f64 {
    0.05
}

/// Which of a stop's cues to look up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CueWhenLookup {
    OnStart,
    OnApproach,
    OnArrival,
}

impl Stop {
    /// The first cue of this kind: its distance (approach only) and text.
    pub fn cue_text(&self, when: CueWhenLookup) -> Option<(Option<f64>, String)> {
        let want = match when {
            CueWhenLookup::OnStart => CueWhen::OnStart,
            CueWhenLookup::OnApproach => CueWhen::OnApproach,
            CueWhenLookup::OnArrival => CueWhen::OnArrival,
        };
        self.cues
            .iter()
            .find(|c| c.when == want)
            .map(|c| (c.distance_m, c.text.clone()))
    }
}
