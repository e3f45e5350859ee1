//! Building a [`Stack`] for one mission: the plan per leg, the maps, and every
//! stage with its parameters.

use super::Stack;
use super::front::LocalizationFront;
use super::params::StackParams;
use super::pivot;
use crate::config::mission::CueWhenLookup;
use crate::config::{Mission, Profile, Robot};
use crate::control::{ControlError, DistanceController};
use crate::geom::Pose2;
use crate::localization::{FieldParams, GridView, LikelihoodField};
use crate::map::OccupancyGrid;
use crate::planning::costmap::Costmap;
use crate::planning::dwa::{Dwa, DwaParams};
use crate::planning::plan::{MissionPlan, PlanError};
use crate::planning::routes::RouteGraph;
use crate::supervisor::{CueEngine, PlannedCueInput, StopCue, Supervisor};
use crate::tracking::{Tracker, UserSelector};
use std::sync::Arc;

/// Why a stack cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum StackError {
    #[error("the mission cannot be planned: {0}")]
    Plan(#[from] PlanError),
    #[error("invalid parameter: {0}")]
    Parameter(String),
    #[error("the distance controller: {0}")]
    Control(#[from] ControlError),
}

/// The maps a stack reads, loaded once per site and shared between runs.
#[derive(Debug, Clone)]
pub struct SiteMaps {
    /// The navigability map (costmap base layer).
    pub navigability: Arc<OccupancyGrid>,
    /// The likelihood field of the localization map (scan matching).
    pub field: Arc<LikelihoodField>,
}

impl SiteMaps {
    /// `localization` is what the LiDAR sees (walls, fixed objects); the
    /// navigability map is used when the site has none.
    pub fn new(
        navigability: OccupancyGrid,
        localization: Option<&OccupancyGrid>,
    ) -> Result<Self, StackError> {
        let loc = localization.unwrap_or(&navigability);
        let occupied: Vec<bool> = loc.cells.iter().map(|&c| c >= 65).collect();
        let field = LikelihoodField::new(
            &GridView {
                width: loc.width,
                height: loc.height,
                resolution_m: loc.resolution_m,
                origin: loc.origin,
                occupied: &occupied,
            },
            &FieldParams::default(),
        )
        .map_err(|e| StackError::Parameter(format!("localization map: {e}")))?;
        Ok(Self {
            navigability: Arc::new(navigability),
            field: Arc::new(field),
        })
    }
}

/// The whole mission's plan (start POI through every stop) and the start
/// pose on it, as the stack drives it: the start POI, heading as the POI says
/// (`yaw_deg`, where a technician stands the robot and the user behind it),
/// else along the route. A route leaving the other way starts with a turn
/// in place (`docs/stops.md`).
pub fn mission_plan(
    mission: &Mission,
    graph: &RouteGraph,
) -> Result<(MissionPlan, Pose2), PlanError> {
    let stops: Vec<&str> = mission.stops.iter().map(|s| s.poi.as_str()).collect();
    let whole = MissionPlan::build(graph, &mission.start, &stops)?;
    let p = whole.point_at(0.0);
    let yaw = graph
        .node_by_name(&mission.start)
        .and_then(|n| n.yaw_rad())
        .unwrap_or_else(|| whole.heading_at(0.0));
    Ok((whole, Pose2::new(p.x, p.y, yaw)))
}

impl Stack {
    /// A stack for `mission` on `graph`, driving `robot` for the person of `profile`.
    pub fn new(
        mission: &Mission,
        graph: &RouteGraph,
        maps: &SiteMaps,
        robot: &Robot,
        profile: &Profile,
        datum: Option<crate::localization::Datum>,
    ) -> Result<Stack, StackError> {
        let params = StackParams::new(robot, profile);
        let stops: Vec<&str> = mission.stops.iter().map(|s| s.poi.as_str()).collect();
        let (whole, start_pose) = mission_plan(mission, graph)?;
        let mut legs = Vec::with_capacity(stops.len());
        let mut from = mission.start.as_str();
        for to in &stops {
            legs.push(MissionPlan::build(graph, from, &[to])?);
            from = to;
        }
        let bad =
            |what: &str, e: &dyn std::fmt::Display| StackError::Parameter(format!("{what}: {e}"));
        let dwa_cruise = Dwa::new(params.dwa.clone()).map_err(|e| bad("dwa", &e))?;
        let mut dwa_low = Dwa::new(DwaParams {
            v_max_mps: params.low_speed_mps,
            ..params.dwa.clone()
        })
        .map_err(|e| bad("dwa", &e))?;
        let costmap = Costmap::new(params.costmap.clone()).map_err(|e| bad("costmap", &e))?;
        let mut scratch = costmap.clone();
        // Sharp turns beside narrow places become pivots (pivot.rs).
        let reach_m = 0.5 * params.dwa.footprint_width_m + params.dwa.narrow_gap_m;
        let (legs, pivots): (Vec<MissionPlan>, Vec<Vec<pivot::Pivot>>) = legs
            .iter()
            .map(|leg| pivot::sharpen(leg, &maps.navigability, &mut scratch, &mut dwa_low, reach_m))
            .unzip();
        let mut station = 0.0;
        let stop_cues: Vec<StopCue> = mission
            .stops
            .iter()
            .zip(&legs)
            .map(|(stop, leg)| {
                station += leg.length_m();
                StopCue {
                    station_m: station,
                    name: stop.poi.clone(),
                    on_start: stop.cue_text(CueWhenLookup::OnStart).map(|(_, t)| t),
                    on_approach: stop
                        .cue_text(CueWhenLookup::OnApproach)
                        .map(|(d, t)| (d.unwrap_or(10.0), t)),
                    on_arrival: stop.cue_text(CueWhenLookup::OnArrival).map(|(_, t)| t),
                }
            })
            .collect();
        let planned: Vec<PlannedCueInput> = whole
            .cues
            .iter()
            .map(|c| PlannedCueInput {
                kind: c.kind,
                station_m: c.station_m,
                text: c.text.clone(),
            })
            .collect();
        let cues = CueEngine::new(params.cues.clone(), planned, stop_cues, whole.length_m());
        let supervisor = Supervisor::new(params.supervisor).map_err(|e| bad("supervisor", &e))?;
        let distance = DistanceController::new(
            params.gains,
            params.controller,
            params.ts_s,
            params.cruise_speed_mps,
        )?;
        Ok(Stack {
            front: LocalizationFront::new(&params, maps.field.clone(), datum, start_pose),
            moving: Vec::new(),
            tracker: Tracker::new(params.tracker),
            user_selector: UserSelector::new(params.user),
            user_missing_s: 0.0,
            costmap,
            costmap_points: Vec::new(),
            free_local: Vec::new(),
            free_points: Vec::new(),
            map: maps.navigability.clone(),
            lidar_x_m: robot.lidar.x_m,
            total_length_m: whole.length_m(),
            whole,
            legs,
            pivots,
            pivots_done: 0,
            pivot_turn_left: None,
            leg: 0,
            station_m: 0.0,
            leg_offset_m: 0.0,
            dwa_low,
            dwa_cruise,
            v_cmd_mps: 0.0,
            omega_cmd_rps: 0.0,
            distance,
            supervisor,
            cues,
            mission_complete: false,
            start_pose,
            departure_pending: true,
            departure: None,
            last_user_obs: None,
            params,
        })
    }
}
