//! Recording through the simulated robot (docs/design.md §3 "Route graph",
//! §4.8, §5): the technician's velocity commands (a teleop script or the
//! TUI's keys) drive `SimWorld` — the robot file's dynamics, its sensors with
//! noise, the guided user on the tether, no crowd — and the recorder gets the
//! *localized* pose and quality from the sensor boundary, never the truth.

use std::path::Path;
use std::sync::Arc;

use budde_core::config::validate::Validator;
use budde_core::config::{Profile, Robot};
use budde_core::control::TetherMode;
use budde_core::geom::Pose2;
use budde_core::localization::Datum;
use budde_core::planning::routes::RouteGraph;
use budde_core::sim::{CrowdLevel, SimScenario, SimWorld, World, WorldConfig};
use budde_core::stack::{LocalizationFront, SiteMaps, StackParams, TetherSetpoint};

use super::{
    RecordedRoute, RecorderError, RecorderParams, RecordingSession, StartPoint, TeleopScript,
};

/// One control tick of a scripted drive, s (the stack's 10 Hz).
pub const DRIVE_DT_S: f64 = 0.1;

/// What the simulator needs of a site: its world, maps, GNSS datum, and the
/// robot and the person on the tether.
#[derive(Debug, Clone)]
pub struct SimSite {
    pub world: Option<WorldConfig>,
    pub maps: SiteMaps,
    pub datum: Option<Datum>,
    pub robot: Arc<Robot>,
    pub profile: Arc<Profile>,
}

fn first_error(v: Validator, what: &Path) -> RecorderError {
    let report = v.finish();
    let why = report
        .diagnostics
        .iter()
        .find(|d| d.is_error())
        .map_or_else(
            || "it does not load".to_string(),
            |d| {
                format!(
                    "{}:{}:{}: {}",
                    d.file.display(),
                    d.line,
                    d.column,
                    d.message
                )
            },
        );
    RecorderError::Simulation(format!("{}: {why}", what.display()))
}

impl SimSite {
    /// Loads `site.toml` (its maps and world), the robot and the profile, checked
    /// as `budde validate` checks them.
    pub fn load(site_toml: &Path, robot: &Path, profile: &Path) -> Result<Self, RecorderError> {
        let mut v = Validator::default();
        let Some(site) = v.site(site_toml) else {
            return Err(first_error(v, site_toml));
        };
        let Some(robot_cfg) = v.robot(robot) else {
            return Err(first_error(v, robot));
        };
        let Some((profile_cfg, _)) = v.profile(profile) else {
            return Err(first_error(v, profile));
        };
        let world = match &site.world_path {
            Some(p) => {
                Some(WorldConfig::load(p).map_err(|e| RecorderError::Simulation(e.to_string()))?)
            }
            None => None,
        };
        let maps = SiteMaps::new(site.map.clone(), site.localization_map.as_ref())
            .map_err(|e| RecorderError::Simulation(e.to_string()))?;
        Ok(Self {
            world,
            maps,
            datum: site.site.gnss_datum,
            robot: robot_cfg,
            profile: profile_cfg,
        })
    }
}

/// One tick of a simulated drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrivenPose {
    pub t_s: f64,
    /// The localizer's pose: what is recorded.
    pub pose: Pose2,
    /// The localizer's quality in [0, 1].
    pub quality: f64,
    /// Ground truth, for scoring and for the technician's eyes (a generator's
    /// pure pursuit), never recorded.
    pub truth: Pose2,
    pub collided: bool,
}

/// The simulated robot under teleop, localized from its sensors.
#[derive(Debug, Clone)]
pub struct SimTeleop {
    sim: SimWorld,
    /// The stack's own front end (perception → slice → GNSS → localizer),
    /// fed only from the sensor boundary.
    localizer: LocalizationFront,
    force_ref_n: f64,
    t0_s: f64,
    last: DrivenPose,
}

impl SimTeleop {
    /// The robot at rest at `start` (the user d0 behind it), its clock at
    /// `t0_s`; `seed` seeds every noise stream.
    pub fn new(site: &SimSite, start: Pose2, seed: u64, t0_s: f64) -> Result<Self, RecorderError> {
        let scenario = SimScenario {
            seed,
            // Recording is done in a quiet hospital: nobody but the user.
            crowd: CrowdLevel::None,
            ..SimScenario::default()
        };
        let sim_err = |e: &dyn std::fmt::Display| RecorderError::Simulation(e.to_string());
        let (robot, profile) = (&*site.robot, &*site.profile);
        let sim = match &site.world {
            Some(w) => SimWorld::from_config(w, robot, profile, start, &scenario, site.datum)
                .map_err(|e| sim_err(&e))?,
            None => {
                // As the dry run does without a world file: the map extruded 2 m.
                let w =
                    World::extruded_from_map(&site.maps.navigability).map_err(|e| sim_err(&e))?;
                SimWorld::new(w, robot, profile, start, &scenario, site.datum)
                    .map_err(|e| sim_err(&e))?
            }
        };
        let params = StackParams::new(robot, profile);
        Ok(Self {
            localizer: LocalizationFront::new(&params, site.maps.field.clone(), site.datum, start),
            sim,
            force_ref_n: profile.force_ref_n,
            t0_s,
            last: DrivenPose {
                t_s: t0_s,
                pose: start,
                quality: 1.0,
                truth: start,
                collided: false,
            },
        })
    }

    /// The last tick (at first: the start pose at rest).
    pub fn last(&self) -> DrivenPose {
        self.last
    }

    /// Holds `v_mps`, `omega_rps` for one tick of `dt_s` and localizes.
    pub fn drive(&mut self, v_mps: f64, omega_rps: f64, dt_s: f64) -> DrivenPose {
        let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
        // The reel pays out and takes in as the user follows (normal mode).
        let tether = TetherSetpoint {
            mode: TetherMode::Normal,
            force_ref_n: self.force_ref_n,
        };
        self.sim.command(finite(v_mps), finite(omega_rps), tether);
        self.sim.step(dt_s);
        let inputs = self.sim.sense();
        let loc = self.localizer.step(&inputs, dt_s).localization;
        let truth = self.sim.truth();
        self.last = DrivenPose {
            t_s: self.t0_s + self.sim.t_s(),
            pose: loc.pose,
            quality: loc.quality.clamp(0.0, 1.0),
            truth: truth.robot,
            collided: truth.robot_collision,
        };
        self.last
    }
}

/// Where a script's drive starts: the start node's position, the script's heading.
pub fn script_start_pose(
    graph: &RouteGraph,
    script: &TeleopScript,
) -> Result<Pose2, RecorderError> {
    let node = match script.start_point() {
        StartPoint::ExistingNode(id) => graph
            .node_by_id(id)
            .ok_or(RecorderError::UnknownNode { id })?,
        StartPoint::ExistingPoi(name) => graph
            .node_by_name(&name)
            .ok_or_else(|| RecorderError::UnknownPoi { name: name.clone() })?,
        StartPoint::NewPoi(_) | StartPoint::Auto => {
            return Err(RecorderError::Simulation(
                "a scripted drive starts from an existing POI or node: set `start = \"<poi>\"`"
                    .into(),
            ));
        }
    };
    Ok(Pose2::new(
        node.position.x,
        node.position.y,
        script.start_yaw_rad,
    ))
}

/// Drives `script` in the simulator from its start node and records the
/// localized poses into a session on `routes` (journaled as the TUI's);
/// returns the finished route, ready to commit, and the drive's ticks.
pub fn record_script(
    site: &SimSite,
    routes: &Path,
    script: &TeleopScript,
    seed: u64,
    recorded_at: String,
    map_sha256: String,
) -> Result<(RecordedRoute, Vec<DrivenPose>), RecorderError> {
    let graph = RouteGraph::load(routes)?;
    let start = script_start_pose(&graph, script)?;
    let mut teleop = SimTeleop::new(site, start, seed, 0.0)?;
    let mut session =
        RecordingSession::start(routes, RecorderParams::default(), script.start_point())?;
    let driven = drive_script(&mut teleop, &mut session, script, start).and_then(|ticks| {
        let route = session.finish(script.end_point(), script.two_way, recorded_at, map_sha256)?;
        Ok((route, ticks))
    });
    // A drive that failed (a collision, a bad end) leaves nothing worth
    // recovering: its journal would only block the next recording.
    if driven.is_err()
        && let Some(journal) = session.journal_path()
    {
        let _ = std::fs::remove_file(journal);
    }
    driven
}

fn drive_script(
    teleop: &mut SimTeleop,
    session: &mut RecordingSession,
    script: &TeleopScript,
    start: Pose2,
) -> Result<Vec<DrivenPose>, RecorderError> {
    session.set_environment(script.environment())?;
    session.push_pose(0.0, start, 1.0)?;
    let mut ticks = vec![teleop.last()];
    for c in &script.commands {
        if let Some(cue) = &c.cue {
            session.annotate(cue.kind.into(), cue.text.clone())?;
        }
        // Durations are whole ticks as a 10 Hz joystick sends them (rounded).
        let n = (c.duration_s / DRIVE_DT_S).round().max(1.0) as usize;
        for _ in 0..n {
            let d = teleop.drive(c.v_mps, c.omega_rps, DRIVE_DT_S);
            if d.collided {
                return Err(RecorderError::Simulation(format!(
                    "the robot hit something at ({:.2}, {:.2}) m, t = {:.1} s",
                    d.truth.x_m, d.truth.y_m, d.t_s
                )));
            }
            session.push_pose(d.t_s, d.pose, d.quality)?;
            ticks.push(d);
        }
    }
    Ok(ticks)
}
