//! The stack's parameters, derived from the robot file and the user's profile
//! (docs/design.md §4.14 defaults where the files say nothing).

use crate::config::{Profile, Robot};
use crate::control::{ControllerKind, DistanceGains};
use crate::localization::LocalizationParams;
use crate::perception::PerceptionParams;
use crate::planning::costmap::CostmapParams;
use crate::planning::dwa::DwaParams;
use crate::supervisor::{CueParams, SupervisorParams};
use crate::tracking::{TrackerParams, UserSelectorParams};

/// Everything the tick needs to know, in one place.
#[derive(Debug, Clone)]
pub struct StackParams {
    pub ts_s: f64,
    pub d0_m: f64,
    pub force_ref_n: f64,
    pub curve_force_change_n: f64,
    /// Yaw rate above which the robot counts as turning (curve force), rad/s.
    pub curve_yaw_rate_rps: f64,
    /// The DWA's speed cap in LOW SPEED, m/s.
    pub low_speed_mps: f64,
    /// The guiding speed cap (the profile's, at most the robot's), m/s.
    pub cruise_speed_mps: f64,
    pub controller: ControllerKind,
    pub gains: DistanceGains,
    /// Non-ground points between these heights feed the costmap, m.
    pub obstacle_min_z_m: f64,
    pub obstacle_max_z_m: f64,
    /// Non-ground points between these heights are the slice for scan matching, m.
    pub slice_min_z_m: f64,
    pub slice_max_z_m: f64,
    /// At most this many slice points are matched (one per azimuth bin).
    pub slice_bins: usize,
    /// Margin around a human box whose points are not matched nor mapped, m.
    pub human_margin_m: f64,
    pub perception: PerceptionParams,
    pub tracker: TrackerParams,
    pub user: UserSelectorParams,
    pub localization: LocalizationParams,
    pub costmap: CostmapParams,
    pub dwa: DwaParams,
    pub supervisor: SupervisorParams,
    pub cues: CueParams,
}

impl StackParams {
    /// The parameters for `robot` guiding the person of `profile`.
    pub fn new(robot: &Robot, profile: &Profile) -> Self {
        let cruise = profile.speed_cap_mps.min(robot.limits.speed_max_mps);
        let dwa = DwaParams {
            v_max_mps: cruise,
            omega_max_rps: robot.limits.yaw_rate_max_rps,
            accel_max_mps2: robot.limits.accel_max_mps2,
            decel_max_mps2: robot.limits.decel_max_mps2,
            yaw_accel_max_rps2: robot.limits.yaw_accel_max_rps2,
            footprint_length_m: robot.footprint.length_m,
            footprint_width_m: robot.footprint.width_m,
            control_period_s: robot.model.ts_s,
            // Distance rolled per m/s of speed after a stop command: α − T of
            // the deceleration model (see DwaParams::stop_time_s).
            stop_time_s: (robot.model.dec.alpha_s - robot.model.dec.zero_s).max(0.0),
            ..DwaParams::default()
        };
        let supervisor = SupervisorParams {
            d0_m: profile.d0_m,
            low_speed_min_s: profile.low_speed_start_s,
            // The localizer declares itself good above 0.5 (its own hysteresis).
            quality_good: 0.5,
            ..SupervisorParams::default()
        };
        Self {
            ts_s: robot.model.ts_s,
            d0_m: profile.d0_m,
            force_ref_n: profile.force_ref_n,
            curve_force_change_n: profile.curve_force_change_n,
            curve_yaw_rate_rps: 0.25,
            low_speed_mps: 0.5_f64.min(cruise),
            cruise_speed_mps: cruise,
            controller: if robot.controller.kind == 1 {
                ControllerKind::One
            } else {
                ControllerKind::Two
            },
            gains: DistanceGains {
                k: robot.controller.k,
                k5: robot.controller.k5,
            },
            obstacle_min_z_m: 0.05,
            obstacle_max_z_m: 2.0,
            slice_min_z_m: 0.3,
            slice_max_z_m: 2.0,
            slice_bins: 360,
            human_margin_m: 0.15,
            perception: PerceptionParams::default(),
            tracker: TrackerParams::default(),
            user: UserSelectorParams {
                d0_m: profile.d0_m,
                ..UserSelectorParams::default()
            },
            localization: LocalizationParams::default(),
            costmap: CostmapParams::for_footprint_width(robot.footprint.width_m),
            dwa,
            supervisor,
            cues: CueParams::for_profile(profile.cue_verbosity, &profile.language),
        }
    }
}
