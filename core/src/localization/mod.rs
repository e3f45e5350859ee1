//! Localization (docs/design.md §4.7): the map-based layer (likelihood field + correlative
//! scan matching), the GNSS layer (NMEA parsing, datum → map frame), the fusion
//! filter with innovation gating, the quality figure and LOST, and
//! relocalization. Entry point: [`Localizer::step`], once per control tick.

pub mod distance;
pub mod ekf;
pub mod gnss;
pub mod likelihood;
pub mod localizer;
pub mod matcher;
pub mod nmea;
pub mod quality;
pub mod relocalize;

pub use ekf::{EkfParams, PoseEkf, UpdateOutcome};
pub use gnss::{Datum, Fix};
pub use likelihood::{FieldParams, GridView, LikelihoodField};
pub use localizer::{LocalizationInput, LocalizationOutput, Localizer};
pub use matcher::{MatchResult, MatcherParams, match_scan};
pub use nmea::{FixQuality, NmeaError, NmeaSentence};
pub use quality::QualityParams;
pub use relocalize::RelocalizeParams;

/// Errors of this stage (bad sensor data is a degraded state, not an error).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LocalizationError {
    #[error("invalid occupancy grid: {0}")]
    InvalidGrid(String),
}

/// All parameters of the stage.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields, default)]
pub struct LocalizationParams {
    pub matcher: MatcherParams,
    pub ekf: EkfParams,
    pub quality: QualityParams,
    pub relocalize: RelocalizeParams,
    /// σ of the start pose in x and y, m. Example: 0.1
    pub initial_sigma_xy_m: f64,
    /// σ of the start heading, rad. Example: 0.05
    pub initial_sigma_yaw_rad: f64,
}

impl Default for LocalizationParams {
    fn default() -> Self {
        Self {
            matcher: MatcherParams::default(),
            ekf: EkfParams::default(),
            quality: QualityParams::default(),
            relocalize: RelocalizeParams::default(),
            initial_sigma_xy_m: 0.1,
            initial_sigma_yaw_rad: 0.05,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_round_trip_through_toml_and_reject_unknown_keys() {
        let p = LocalizationParams::default();
        let text = toml::to_string(&p).expect("serialisable");
        let back: LocalizationParams = toml::from_str(&text).expect("parses back");
        assert_eq!(back, p);
        let bad = text.replace("window_xy_m", "window_xy");
        let err = toml::from_str::<LocalizationParams>(&bad).expect_err("unknown key");
        assert!(err.to_string().contains("window_xy"), "{err}");
        // A partial table keeps the defaults of the rest.
        let partial: LocalizationParams =
            toml::from_str("initial_sigma_xy_m = 0.5").expect("partial");
        assert_eq!(partial.initial_sigma_xy_m, 0.5);
        assert_eq!(partial.matcher, MatcherParams::default());
        let schema =
            serde_json::to_string(&schemars::schema_for!(LocalizationParams)).expect("schema");
        assert!(schema.contains("gate_pose_chi2"));
    }
}
