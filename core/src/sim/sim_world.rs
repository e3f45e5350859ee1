//! The simulated world the stack runs against (docs/design.md §5, §2): the robot, the
//! tether, the guided user, the crowd, the doors and the faults, stepped
//! together; [`SimWorld::sense`] produces the stack's [`Inputs`] and
//! [`SimWorld::actuate`] takes its [`Outputs`]. Ground truth is only for
//! scoring ([`SimWorld::truth`]). Deterministic: one ChaCha8 stream per
//! subsystem derived from the scenario's seed, no hash-order iteration.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::config::{Profile, Robot};
use crate::control::TetherMode;
use crate::geom::{Pose2, Vec2};
use crate::localization::Datum;
use crate::model::ModelError;
use crate::sim::people::{Body, Crowd, GuidedUser, UserTraits};
use crate::sim::robot::{RobotDynamicsParams, RobotSim};
use crate::sim::scenario::{FaultKind, SimScenario};
use crate::sim::sensors::{self, GnssSim, SensorNoise, convex_hull, polygon_area_m2};
use crate::sim::tether_sim::{
    LoadCellFault, TetherSim, attachment_point, hand_point, tether_params,
};
use crate::sim::{CrowdConfig, Rs16Sim, World, WorldConfig, WorldError};
use crate::stack::{Buttons, Outputs, TetherSetpoint};

/// Why a simulation cannot start.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("robot model: {0}")]
    Model(#[from] ModelError),
    #[error("world: {0}")]
    World(#[from] WorldError),
    #[error("invalid start: {0}")]
    InvalidStart(String),
}

mod sense;

/// Smallest closed-wall hull counted as a building for the GNSS outage, m².
const MIN_BUILDING_AREA_M2: f64 = 20.0;

/// Independent random streams, one per subsystem (adding draws to one never
/// shifts another's sequence).
#[derive(Debug, Clone)]
struct Streams {
    sensors: ChaCha8Rng,
    lidar: ChaCha8Rng,
    gnss: ChaCha8Rng,
    user: ChaCha8Rng,
    crowd: ChaCha8Rng,
}

fn stream(seed: u64, k: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(k);
    r
}

/// Buildings of a world file: the convex hull of every wall polyline of at
/// least three points enclosing ≥ 20 m² (simplified: a courtyard inside an
/// L-shaped wall would count as indoor).
pub fn indoor_polygons(config: &WorldConfig) -> Vec<Vec<Vec2>> {
    config
        .walls
        .iter()
        .filter(|w| w.polyline.len() >= 3)
        .map(|w| {
            convex_hull(
                &w.polyline
                    .iter()
                    .map(|p| Vec2::new(p[0], p[1]))
                    .collect::<Vec<_>>(),
            )
        })
        .filter(|h| h.len() >= 3 && polygon_area_m2(h) >= MIN_BUILDING_AREA_M2)
        .collect()
}

/// Centre distance within which a user holding the handle feels the robot's
/// body, m (the robot's half length, the user's radius, a forearm).
const ARMS_LENGTH_M: f64 = 1.0;

/// The simulator.
#[derive(Debug, Clone)]
pub struct SimWorld {
    world: World,
    robot: RobotSim,
    tether: TetherSim,
    user: GuidedUser,
    crowd: Crowd,
    lidar: Rs16Sim,
    lidar_enabled: bool,
    gnss: Option<GnssSim>,
    noise: SensorNoise,
    scenario: SimScenario,
    streams: Streams,
    t_s: f64,
    v_ref_mps: f64,
    omega_ref_rps: f64,
    setpoint: TetherSetpoint,
    buttons: Buttons,
    kidnaps_done: Vec<bool>,
    robot_collision: bool,
    user_collision: bool,
    robot_clearance_m: f64,
}

impl SimWorld {
    /// A simulation in `world` (no crowd, everywhere outdoors: see
    /// [`SimWorld::from_config`] for the world file's crowd and buildings).
    /// The user starts d0 behind the robot, holding the handle at F_ref.
    pub fn new(
        world: World,
        robot: &Robot,
        profile: &Profile,
        start: Pose2,
        scenario: &SimScenario,
        datum: Option<Datum>,
    ) -> Result<SimWorld, SimError> {
        if ![start.x_m, start.y_m, start.yaw_rad]
            .iter()
            .all(|x| x.is_finite())
        {
            return Err(SimError::InvalidStart("non-finite start pose".into()));
        }
        let robot_sim = RobotSim::new(robot, start, RobotDynamicsParams::default())?;
        if robot_sim.footprint_hits(start, &world, &[]) {
            return Err(SimError::InvalidStart(format!(
                "the robot's footprint at ({:.2}, {:.2}) overlaps a solid",
                start.x_m, start.y_m
            )));
        }
        let seed = scenario.seed;
        let mut streams = Streams {
            sensors: stream(seed, 1),
            lidar: stream(seed, 2),
            gnss: stream(seed, 3),
            user: stream(seed, 4),
            crowd: stream(seed, 5),
        };
        let user_pos = start.transform_point(Vec2::new(-profile.d0_m, 0.0));
        let traits = UserTraits::draw(profile.vision, &mut streams.user);
        let user = GuidedUser::new(traits, user_pos, profile.d0_m, profile.force_ref_n);
        if world.is_blocked_2d(user_pos, user.radius_m) {
            return Err(SimError::InvalidStart(format!(
                "the user's start ({:.2}, {:.2}), d0 behind the robot, is inside a solid",
                user_pos.x, user_pos.y
            )));
        }
        let attach = attachment_point(start);
        let path = (attach - hand_point(user_pos, attach)).norm();
        let tether = TetherSim::new(
            tether_params(robot),
            path,
            profile.force_ref_n,
            seed ^ 0x7e7e,
        );
        let crowd = Crowd::new(
            &CrowdConfig::default(),
            scenario,
            user_pos,
            start.yaw_rad,
            &world,
            &mut streams.crowd,
        );
        Ok(SimWorld {
            robot: robot_sim,
            tether,
            user,
            crowd,
            lidar: Rs16Sim::new(sensors::rs16_params(robot)),
            lidar_enabled: true,
            gnss: datum.map(|d| GnssSim::new(d, Vec::new())),
            noise: SensorNoise::default(),
            kidnaps_done: vec![false; scenario.faults.len()],
            scenario: scenario.clone(),
            streams,
            t_s: 0.0,
            v_ref_mps: 0.0,
            omega_ref_rps: 0.0,
            setpoint: TetherSetpoint {
                mode: TetherMode::Stop,
                force_ref_n: profile.force_ref_n,
            },
            buttons: Buttons::default(),
            robot_collision: false,
            user_collision: false,
            robot_clearance_m: f64::INFINITY,
            world,
        })
    }

    /// As [`SimWorld::new`] from a world file: its crowd (scaled by the
    /// scenario's level) and its buildings (no GNSS inside) included.
    pub fn from_config(
        config: &WorldConfig,
        robot: &Robot,
        profile: &Profile,
        start: Pose2,
        scenario: &SimScenario,
        datum: Option<Datum>,
    ) -> Result<SimWorld, SimError> {
        let world = World::from_config(config)?;
        let mut sim = SimWorld::new(world, robot, profile, start, scenario, datum)?;
        sim.set_crowd(&config.crowd);
        sim.set_indoor_polygons(indoor_polygons(config));
        Ok(sim)
    }

    /// Replaces the crowd by the one of `config` (scenario level and actors kept).
    pub fn set_crowd(&mut self, config: &CrowdConfig) {
        let heading = self.robot.pose().yaw_rad;
        self.crowd = Crowd::new(
            config,
            &self.scenario,
            self.user.position,
            heading,
            &self.world,
            &mut self.streams.crowd,
        );
    }

    /// Buildings where GNSS has no fix.
    pub fn set_indoor_polygons(&mut self, polygons: Vec<Vec<Vec2>>) {
        if let Some(g) = &mut self.gnss {
            *g = GnssSim::new(g.datum(), polygons);
        }
    }

    /// Turns the LiDAR simulation off (fast tests): `Inputs.scan` is then `None`.
    pub fn set_lidar_enabled(&mut self, enabled: bool) {
        self.lidar_enabled = enabled;
    }

    /// Replaces the sensor error model.
    pub fn set_sensor_noise(&mut self, noise: SensorNoise) {
        self.noise = noise;
    }

    pub fn t_s(&self) -> f64 {
        self.t_s
    }
    pub fn world(&self) -> &World {
        &self.world
    }
    pub fn robot(&self) -> &RobotSim {
        &self.robot
    }
    pub fn user(&self) -> &GuidedUser {
        &self.user
    }
    pub fn crowd(&self) -> &Crowd {
        &self.crowd
    }
    pub fn tether(&self) -> &TetherSim {
        &self.tether
    }

    /// The handle button (or the technician's key), reported at the next `sense`.
    pub fn press_acknowledge(&mut self) {
        self.buttons.acknowledge = true;
    }
    /// A manual stop request, reported at the next `sense`.
    pub fn press_manual_stop(&mut self) {
        self.buttons.manual_stop = true;
    }

    /// Takes the stack's commands; they hold until the next `actuate`.
    pub fn actuate(&mut self, outputs: &Outputs) {
        self.command(outputs.v_ref_mps, outputs.omega_ref_rps, outputs.tether);
    }

    /// As [`SimWorld::actuate`] with the three commands alone.
    pub fn command(&mut self, v_ref_mps: f64, omega_ref_rps: f64, tether: TetherSetpoint) {
        self.v_ref_mps = v_ref_mps;
        self.omega_ref_rps = omega_ref_rps;
        self.setpoint = tether;
    }

    fn fault(&self, t_s: f64, pred: impl Fn(&FaultKind) -> bool) -> bool {
        self.scenario.fault_active(t_s, pred)
    }

    fn robot_body(&self) -> Body {
        let (_, hw) = self.robot.half_extents_m();
        Body {
            position: self.robot.pose().position(),
            velocity: {
                let y = self.robot.pose().yaw_rad;
                Vec2::new(y.cos(), y.sin()) * self.robot.speed_mps()
            },
            radius_m: hw,
        }
    }

    /// Advances the whole world by `dt_s` (0.1 s nominal).
    pub fn step(&mut self, dt_s: f64) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        let t = self.t_s;
        self.apply_kidnaps(t, dt_s);
        let shapes = self.people_shapes();
        self.robot.step(
            t,
            self.v_ref_mps,
            self.omega_ref_rps,
            dt_s,
            &self.world,
            &shapes,
        );
        let robot_pose = self.robot.pose();
        let let_go = self
            .scenario
            .user_lets_go
            .is_some_and(|l| t >= l.at_s && t < l.at_s + l.duration_s);
        self.user.holding = !let_go;
        let user_stop = self
            .scenario
            .user_stops
            .iter()
            .any(|s| t >= s.at_s && t < s.at_s + s.duration_s);
        let mut others: Vec<Body> = self
            .crowd
            .people
            .iter()
            .map(|p| Body {
                position: p.position,
                velocity: p.velocity,
                radius_m: p.radius_m,
            })
            .collect();
        // Within arm's length the robot is a body the user feels and does not
        // let the crowd push them into; farther off the tether alone governs
        // (a standing user holding the handle does not drift away from it).
        let robot = self.robot_body();
        if !self.user.holding || (robot.position - self.user.position).norm() < ARMS_LENGTH_M {
            others.push(robot);
        }
        let felt = self.tether.handle_force_n();
        let user_before = self.user.position;
        self.user.step(
            t,
            dt_s,
            felt,
            robot_pose,
            self.robot.speed_mps(),
            user_stop,
            &others,
            &self.world,
            &mut self.streams.user,
        );
        // Nobody walks through the robot: a step into its footprint is undone.
        if self
            .robot
            .distance_to_footprint(robot_pose, self.user.position)
            < self.user.radius_m
        {
            self.user.position = user_before;
            self.user.velocity = Vec2::zeros();
        }
        let robot_body = self.robot_body();
        self.crowd.step(
            t,
            dt_s,
            robot_pose,
            robot_body,
            self.user.body(),
            &self.world,
            &mut self.streams.crowd,
        );
        let attach = attachment_point(robot_pose);
        let path = self
            .user
            .holding
            .then(|| (attach - hand_point(self.user.position, attach)).norm());
        let t_mid = t + 0.5 * dt_s;
        let cell = if self.fault(t_mid, |k| matches!(k, FaultKind::LoadCellNan)) {
            LoadCellFault::Nan
        } else if self.fault(t_mid, |k| matches!(k, FaultKind::LoadCellStuck)) {
            LoadCellFault::Stuck
        } else {
            LoadCellFault::None
        };
        self.tether.step(self.setpoint, path, dt_s, cell);
        let mut bodies = vec![robot_pose.position(), self.user.position];
        bodies.extend(self.crowd.people.iter().map(|p| p.position));
        self.world.step_doors(dt_s, &bodies);
        self.update_contacts();
        self.t_s = t + dt_s;
    }

    fn apply_kidnaps(&mut self, t: f64, dt_s: f64) {
        for (i, f) in self.scenario.faults.iter().enumerate() {
            if let FaultKind::Kidnap {
                dx_m,
                dy_m,
                dyaw_rad,
            } = f.kind
                && !self.kidnaps_done[i]
                // Tick [t, t + dt) with 1e-9 s slack for sums of 0.1 s.
                && f.at_s < t + dt_s - 1e-9
                && f.at_s >= t - 1e-9
            {
                self.kidnaps_done[i] = true;
                let p = self.robot.pose();
                let moved = Pose2::new(
                    p.x_m + dx_m,
                    p.y_m + dy_m,
                    crate::geom::wrap_angle(p.yaw_rad + dyaw_rad),
                );
                let user_moved = self.user.position + Vec2::new(dx_m, dy_m);
                // The pair moves together, if both land free (else the kidnap is skipped).
                if !self.robot.footprint_hits(moved, &self.world, &[])
                    && !self.world.is_blocked_2d(user_moved, self.user.radius_m)
                {
                    self.robot.teleport(moved);
                    self.user.position = user_moved;
                }
            }
        }
    }
}
