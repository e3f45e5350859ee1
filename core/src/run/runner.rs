//! The dry-run loop (docs/design.md §2): `world.sense() → stack.tick() → world.actuate()
//! → world.step()`, every tick handed to the sinks. The simulated person
//! presses the handle button as a person would (when stopped and holding the
//! handle); that decision reads the simulated person's own state, never the
//! stack's inputs.

use super::summary::{Outcome, RunSummary, SummaryBuilder, SummaryHead};
use crate::config::{Mission, Profile, Robot};
use crate::localization::Datum;
use crate::planning::routes::RouteGraph;
use crate::sim::{GroundTruth, SimError, SimScenario, SimWorld, World, WorldConfig};
use crate::stack::{Inputs, Outputs, SiteMaps, Stack, StackError, TickRecord, TickSink};
use crate::supervisor::{SupervisorState, Transition};

/// When the simulated person presses the handle button.
#[derive(Debug, Clone, PartialEq)]
pub enum AckPolicy {
    /// After standing `delay_s` in STOPPED HUMAN while holding the handle.
    Auto { delay_s: f64 },
    /// Only at these times (s).
    At(Vec<f64>),
    /// Never: the robot waits forever after a stop.
    Never,
}

/// How a dry run is set up.
#[derive(Debug, Clone)]
pub struct RunConfig {
    pub scenario: SimScenario,
    pub ack: AckPolicy,
    /// The run ends after this much simulated time, s.
    pub max_time_s: f64,
    /// The run ends after standing this long in a stopped state with nothing
    /// left to wait for (no acknowledgement coming), s.
    pub stuck_after_s: f64,
    pub lidar: bool,
    pub ts_s: f64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            scenario: SimScenario::default(),
            ack: AckPolicy::Auto { delay_s: 1.0 },
            max_time_s: 900.0,
            stuck_after_s: 60.0,
            lidar: true,
            ts_s: 0.1,
        }
    }
}

/// Why a dry run could not start.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Stack(#[from] StackError),
    #[error("simulator: {0}")]
    Sim(#[from] SimError),
    #[error("world: {0}")]
    World(#[from] crate::sim::WorldError),
}

/// One dry run in progress.
#[derive(Debug)]
pub struct DryRun {
    pub stack: Stack,
    pub world: SimWorld,
    config: RunConfig,
    summary: SummaryBuilder,
    tick: u64,
    stopped_human_s: f64,
    stuck_s: f64,
    reached: Vec<String>,
    stop_names: Vec<String>,
    mission: String,
    profile: String,
    finished: Option<(Outcome, String)>,
    last_outputs: Option<Outputs>,
    last_truth: Option<GroundTruth>,
}

impl DryRun {
    /// A dry run of `mission` for `profile` in the simulated `world`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        mission: &Mission,
        graph: &RouteGraph,
        maps: &SiteMaps,
        world: Option<&WorldConfig>,
        robot: &Robot,
        profile: &Profile,
        datum: Option<Datum>,
        config: RunConfig,
    ) -> Result<DryRun, RunError> {
        let stack = Stack::new(mission, graph, maps, robot, profile, datum)?;
        let start = stack.start_pose();
        let mut sim = match world {
            Some(w) => SimWorld::from_config(w, robot, profile, start, &config.scenario, datum)?,
            None => {
                let w = World::extruded_from_map(&maps.navigability)?;
                SimWorld::new(w, robot, profile, start, &config.scenario, datum)?
            }
        };
        sim.set_lidar_enabled(config.lidar);
        let summary = SummaryBuilder::new(profile.d0_m, Some(maps.navigability.clone()));
        Ok(DryRun {
            stack,
            world: sim,
            summary,
            tick: 0,
            stopped_human_s: 0.0,
            stuck_s: 0.0,
            reached: Vec::new(),
            stop_names: mission.stops.iter().map(|s| s.poi.clone()).collect(),
            mission: mission.name.clone(),
            profile: profile.name.clone(),
            finished: None,
            last_outputs: None,
            last_truth: None,
            config,
        })
    }

    pub fn is_finished(&self) -> bool {
        self.finished.is_some()
    }

    pub fn last_outputs(&self) -> Option<&Outputs> {
        self.last_outputs.as_ref()
    }

    pub fn last_truth(&self) -> Option<&GroundTruth> {
        self.last_truth.as_ref()
    }

    /// The simulated world alone, set up as this run's (the hardware-in-the-
    /// loop twin plays it against a stack in another process).
    pub fn into_world(self) -> SimWorld {
        self.world
    }

    /// The technician's keys (the TUI): acknowledge and stop.
    pub fn press_acknowledge(&mut self) {
        self.world.press_acknowledge();
    }

    pub fn press_manual_stop(&mut self) {
        self.world.press_manual_stop();
    }

    /// One tick; `false` once the run has finished.
    pub fn step(&mut self, sinks: &mut [&mut dyn TickSink]) -> bool {
        if self.finished.is_some() {
            return false;
        }
        let dt = self.config.ts_s;
        self.maybe_acknowledge();
        let inputs: Inputs = self.world.sense();
        // Scoring only: the world as the scan saw it (the record's truth is after the step).
        let truth_at_scan = self.world.truth();
        let outputs = self.stack.tick(&inputs, dt);
        self.summary
            .record_tracking(&outputs.telemetry, &truth_at_scan);
        self.world.actuate(&outputs);
        self.world.step(dt);
        let truth = self.world.truth();
        let record = TickRecord {
            tick: self.tick,
            inputs: &inputs,
            outputs: &outputs,
            truth: Some(&truth),
        };
        self.summary.record(&record);
        for s in sinks.iter_mut() {
            s.record(&record);
        }
        self.tick += 1;
        self.bookkeeping(&outputs, &truth, dt);
        self.last_outputs = Some(outputs);
        self.last_truth = Some(truth);
        self.finished.is_none()
    }

    /// Runs to the end and returns the summary. The loop runs on one of
    /// rayon's threads (in place when called from one), so the parallel
    /// stages of the simulator and the stack share their work with it
    /// instead of waking the pool from outside at every one.
    pub fn run(&mut self, sinks: &mut [&mut dyn TickSink]) -> RunSummary {
        rayon::scope(|_| while self.step(sinks) {});
        self.summary(0.0)
    }

    /// The summary so far (`wall_time_s` is measured by the caller).
    pub fn summary(&self, wall_time_s: f64) -> RunSummary {
        let (outcome, reason) = self
            .finished
            .clone()
            .unwrap_or((Outcome::Stopped, "still running".to_string()));
        self.summary.finish(SummaryHead {
            mission: self.mission.clone(),
            profile: self.profile.clone(),
            seed: self.config.scenario.seed,
            outcome,
            reason,
            reached: self.reached.clone(),
            wall_time_s,
        })
    }

    fn maybe_acknowledge(&mut self) {
        let state = self.stack.state();
        let t = self.world.t_s();
        let press = match &self.config.ack {
            AckPolicy::Never => false,
            AckPolicy::At(times) => times
                .iter()
                .any(|&at| (t - at).abs() < self.config.ts_s / 2.0),
            AckPolicy::Auto { delay_s } => {
                let holds = self
                    .last_truth
                    .as_ref()
                    .is_none_or(|tr| tr.user_holds_handle);
                state == SupervisorState::StoppedHuman
                    && self.stopped_human_s >= *delay_s
                    && holds
                    && !self.stack.is_complete()
            }
        };
        if press {
            self.world.press_acknowledge();
            self.stopped_human_s = 0.0;
        }
    }

    fn bookkeeping(&mut self, out: &Outputs, truth: &GroundTruth, dt: f64) {
        if out.state == SupervisorState::StoppedHuman {
            self.stopped_human_s += dt;
        } else {
            self.stopped_human_s = 0.0;
        }
        if let Some(t) = &out.transition
            && t.transition == Transition::T5DestinationReached
            && let Some(name) = self.stop_names.get(self.reached.len())
        {
            self.reached.push(name.clone());
        }
        // Stuck: standing still, whatever the state says (a moving state at
        // zero speed is a deadlock too).
        if out.state.is_moving() && truth.robot_speed_mps.abs() > 0.05 {
            self.stuck_s = 0.0;
        } else {
            self.stuck_s += dt;
        }
        if out.mission_complete {
            self.finished = Some((
                Outcome::Arrived,
                format!("reached {}", self.reached.join(", ")),
            ));
        } else if truth.robot_collision {
            self.finished = Some((
                Outcome::Aborted,
                format!(
                    "the robot collided at ({:.2}, {:.2}) m",
                    truth.robot.x_m, truth.robot.y_m
                ),
            ));
        } else if out.t_s >= self.config.max_time_s {
            self.finished = Some((
                Outcome::Stopped,
                format!(
                    "time limit of {} s reached in {}",
                    self.config.max_time_s, out.state
                ),
            ));
        } else if self.stuck_s >= self.config.stuck_after_s {
            let why = self
                .stack
                .supervisor()
                .transitions()
                .last()
                .map_or_else(|| "never started".to_string(), |t| t.reason.clone());
            let why = if out.state.is_moving() {
                format!(
                    "standing still although the state allows motion (v_ref {:.2} m/s, distance controller {:.2} m/s)",
                    out.v_ref_mps, out.telemetry.v_dist_mps
                )
            } else {
                why
            };
            self.finished = Some((
                Outcome::Stopped,
                format!("standing in {} for {:.0} s: {why}", out.state, self.stuck_s),
            ));
        }
    }
}
