//! The localization dry run (docs/design.md §4.7, §5): the robot is driven
//! along a mission's planned path as a technician would drive it, with no
//! guidance stack and no user on the handle (the user lets go at the start and
//! stays behind), while the stack's own localization front
//! ([`LocalizationFront`]: perception → slice → scan matcher, odometry, IMU,
//! NMEA) estimates the pose from the simulator's sensor readings alone. Each
//! tick is scored against the ground truth ([`LocalizationTick`]) and the run
//! ends in a [`LocalizationReport`].

use super::localize_report::{
    LocalizationBar, LocalizationReport, LocalizationTick, ReportHead, TickContext, near_any,
};
use super::pursuit::{PurePursuit, PursuitParams};
use crate::config::{Mission, Profile, Robot};
use crate::control::TetherMode;
use crate::geom::{Pose2, Vec2};
use crate::localization::Datum;
use crate::planning::plan::MissionPlan;
use crate::planning::routes::RouteGraph;
use crate::sim::sensors::{SensorNoise, point_in_polygon};
use crate::sim::sim_world::indoor_polygons;
use crate::sim::{CrowdLevel, LetGo, SimScenario, SimWorld, WorldConfig};
use crate::stack::{LocalizationFront, SiteMaps, StackParams, TetherSetpoint, mission_plan};

use super::RunError;

/// Doors count as "near" within this distance of their centre, m (±2 m of a door is a door transition).
pub const DOOR_RADIUS_M: f64 = 2.0;

/// The technician stops while a pedestrian is this far ahead of the robot's
/// centre, m, and within this half-width of its heading line, m.
const YIELD_AHEAD_M: f64 = 2.0;
const YIELD_HALF_WIDTH_M: f64 = 0.8;

/// How a localization dry run is set up.
#[derive(Debug, Clone)]
pub struct LocalizeConfig {
    /// Seed, crowd level and faults (the user's scripted behaviour is replaced:
    /// nobody holds the handle).
    pub scenario: SimScenario,
    pub driver: PursuitParams,
    /// The odometry/IMU/GNSS error model (the simulator's default: 2 % wheel
    /// scale error, yaw-rate biases).
    pub noise: SensorNoise,
    /// Drive only this far along the plan, m (`None`: the whole plan).
    pub max_distance_m: Option<f64>,
    /// The drive ends after this much simulated time, s.
    pub max_time_s: f64,
    pub ts_s: f64,
    pub bar: LocalizationBar,
}

impl Default for LocalizeConfig {
    fn default() -> Self {
        Self {
            scenario: SimScenario::default(),
            driver: PursuitParams::default(),
            noise: SensorNoise::default(),
            max_distance_m: None,
            max_time_s: 900.0,
            ts_s: 0.1,
            bar: LocalizationBar::default(),
        }
    }
}

/// A localization dry run in progress.
#[derive(Debug)]
pub struct LocalizationRun {
    world: SimWorld,
    front: LocalizationFront,
    plan: MissionPlan,
    driver: PurePursuit,
    end_station_m: f64,
    indoor: Vec<Vec<Vec2>>,
    doors: Vec<Vec2>,
    lost_below: f64,
    config: LocalizeConfig,
    mission: String,
    ticks: Vec<LocalizationTick>,
    finished: Option<(bool, String)>,
}

impl LocalizationRun {
    /// A drive along `mission`'s plan in `world`.
    #[allow(clippy::too_many_arguments)] // the same inputs as a DryRun
    pub fn new(
        mission: &Mission,
        graph: &RouteGraph,
        maps: &SiteMaps,
        world: &WorldConfig,
        robot: &Robot,
        profile: &Profile,
        datum: Option<Datum>,
        config: LocalizeConfig,
    ) -> Result<Self, RunError> {
        let (plan, start) = mission_plan(mission, graph).map_err(|e| RunError::Stack(e.into()))?;
        let params = StackParams::new(robot, profile);
        let front = LocalizationFront::new(&params, maps.field.clone(), datum, start);
        let mut scenario = config.scenario.clone();
        // Nobody on the handle: the user lets go before the first step.
        scenario.user_lets_go = Some(LetGo {
            at_s: 0.0,
            duration_s: f64::MAX,
        });
        let mut sim = SimWorld::from_config(world, robot, profile, start, &scenario, datum)?;
        sim.set_sensor_noise(config.noise);
        sim.set_lidar_enabled(true);
        let end_station_m = config
            .max_distance_m
            .filter(|d| d.is_finite() && *d > 0.0)
            .map_or(plan.length_m(), |d| d.min(plan.length_m()));
        let doors = world
            .doors
            .iter()
            .map(|d| Vec2::new(0.5 * (d.a[0] + d.b[0]), 0.5 * (d.a[1] + d.b[1])))
            .collect();
        Ok(Self {
            world: sim,
            front,
            driver: PurePursuit::new(config.driver, end_station_m),
            plan,
            end_station_m,
            indoor: indoor_polygons(world),
            doors,
            lost_below: params.supervisor.quality_poor,
            mission: mission.name.clone(),
            config,
            ticks: Vec::new(),
            finished: None,
        })
    }

    pub fn is_finished(&self) -> bool {
        self.finished.is_some()
    }

    pub fn ticks(&self) -> &[LocalizationTick] {
        &self.ticks
    }

    pub fn world(&self) -> &SimWorld {
        &self.world
    }

    /// One tick: sense → localize → drive (on the truth) → step; `false` once finished.
    pub fn step(&mut self) -> bool {
        if self.finished.is_some() {
            return false;
        }
        let dt = self.config.ts_s;
        let inputs = self.world.sense();
        let front = self.front.step(&inputs, dt);
        // The technician's hands: steered from where the robot really is.
        let truth = self.world.truth();
        let truth_now = truth.robot;
        let cmd = self.driver.command(&self.plan, truth_now);
        // ...and eyes: the technician waits while someone is in the way.
        let is_blocked = truth.pedestrians.iter().any(|p| {
            let local = truth_now.inverse_transform_point(p.position);
            (0.0..=YIELD_AHEAD_M).contains(&local.x) && local.y.abs() <= YIELD_HALF_WIDTH_M
        });
        self.world.command(
            if is_blocked { 0.0 } else { cmd.v_mps },
            cmd.omega_rps,
            TetherSetpoint {
                mode: TetherMode::Normal,
                force_ref_n: 1.0,
            },
        );
        // Scored at the time of the inputs: the estimate is of the pose the
        // sensors saw, before this step moves the robot.
        let estimate: Pose2 = front.localization.pose;
        let quality = front.localization.quality;
        let previous = self.ticks.last().map(|t| (t.truth, t.estimate));
        let tick = LocalizationTick::score(
            inputs.t_s,
            truth_now,
            estimate,
            previous,
            TickContext {
                is_indoor: self
                    .indoor
                    .iter()
                    .any(|poly| point_in_polygon(truth_now.position(), poly)),
                is_near_door: near_any(truth_now.position(), &self.doors, DOOR_RADIUS_M),
                quality,
                is_lost: quality < self.lost_below,
                match_score: front.localization.match_score,
                is_match_accepted: front
                    .localization
                    .match_outcome
                    .is_some_and(|o| o.is_accepted()),
            },
        );
        self.ticks.push(tick);
        self.world.step(dt);
        let truth = self.world.truth();
        if self.end_station_m - self.driver.station_m() < 0.1 && truth.robot_speed_mps.abs() < 0.05
        {
            self.finished = Some((
                true,
                format!("drove {:.1} m of the plan", self.driver.station_m()),
            ));
        } else if self.world.robot().world_clearance_m(self.world.world()) < 0.0 {
            // Only the world ends the drive: a pedestrian brushing the waiting
            // robot does not change what the localizer is measured on.
            self.finished = Some((
                false,
                format!(
                    "the robot hit the world at ({:.2}, {:.2}) m",
                    truth.robot.x_m, truth.robot.y_m
                ),
            ));
        } else if self.world.t_s() >= self.config.max_time_s {
            self.finished = Some((
                false,
                format!(
                    "time limit of {:.0} s reached at station {:.1} m",
                    self.config.max_time_s,
                    self.driver.station_m()
                ),
            ));
        }
        self.finished.is_none()
    }

    /// Drives to the end and reports (`wall_time_s` is measured by the caller).
    pub fn run(&mut self) -> LocalizationReport {
        while self.step() {}
        self.report(0.0)
    }

    /// The report so far.
    pub fn report(&self, wall_time_s: f64) -> LocalizationReport {
        let (is_complete, end_reason) = self
            .finished
            .clone()
            .unwrap_or((false, "still running".to_string()));
        LocalizationReport::of(
            ReportHead {
                mission: self.mission.clone(),
                seed: self.config.scenario.seed,
                crowd: crowd_name(self.config.scenario.crowd).to_string(),
                end_reason,
                is_complete,
                sim_time_s: self.world.t_s(),
                wall_time_s,
                lost_threshold: self.lost_below,
            },
            &self.ticks,
            self.config.bar,
        )
    }
}

fn crowd_name(level: CrowdLevel) -> &'static str {
    match level {
        CrowdLevel::None => "none",
        CrowdLevel::Nominal => "nominal",
        CrowdLevel::Dense => "dense",
    }
}
