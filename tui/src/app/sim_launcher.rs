//! The simulator behind the TUI (docs/design.md §2, §5): dry runs
//! of the real stack in `SimWorld` ([`SimRun`]) and record mode's teleop
//! driving the simulated robot, localized from its sensors
//! (`budde_recorder::route::SimTeleop`), and guided recordings by the pilot
//! of `budde record --from --to` (`GuidedDrive`). `budde tui` uses it; so do
//! the end-to-end and guided-recording tests, with a quiet scenario.

use super::source::{Launcher, RunFrame, RunSource, TeleopSource, rfc3339_utc};
use budde_core::config::validate::Validator;
use budde_core::geom::Pose2;
use budde_core::run::{AckPolicy, DryRun, Outcome, RunConfig};
use budde_core::sim::{SimScenario, WorldConfig};
use budde_core::stack::SiteMaps;
use budde_recorder::route::{GuidedDrive, GuidedRoute, PilotParams, SimSite, SimTeleop};
use std::path::{Path, PathBuf};

/// Starts dry runs and teleop sessions in the simulator.
#[derive(Debug, Clone)]
pub struct SimLauncher {
    site_dir: PathBuf,
    missions_dir: PathBuf,
    /// The scenario of every dry run (its crowd, faults, seed).
    pub scenario: SimScenario,
    /// Seed of the teleop robot's sensor noise.
    pub teleop_seed: u64,
    /// A fixed `recorded_at` stamp (tests); `None`: the clock.
    pub recorded_at: Option<String>,
    teleop_site: Option<SimSite>,
}

impl SimLauncher {
    pub fn new(site_dir: &Path, missions_dir: &Path) -> Self {
        Self {
            site_dir: site_dir.to_path_buf(),
            missions_dir: missions_dir.to_path_buf(),
            scenario: SimScenario::default(),
            teleop_seed: 1,
            recorded_at: None,
            teleop_site: None,
        }
    }

    /// The robot and the person on the tether for teleop: the first robot
    /// and profile files of the missions folder (by name).
    fn teleop_site(&mut self) -> Result<&SimSite, String> {
        if self.teleop_site.is_none() {
            let first = |sub: &str| -> Result<PathBuf, String> {
                let dir = self.missions_dir.join(sub);
                let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
                    .map_err(|e| format!("cannot list {}: {e}", dir.display()))?
                    .flatten()
                    .map(|e| e.path())
                    .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                    // Hardware files sit beside the robots: not robots themselves.
                    .filter(|p| sub != "robots" || budde_core::config::validate::is_robot_file(p))
                    .collect();
                files.sort();
                files
                    .into_iter()
                    .next()
                    .ok_or_else(|| format!("no {sub} file in {}", dir.display()))
            };
            let site = SimSite::load(
                &self.site_dir.join("site.toml"),
                &first("robots")?,
                &first("profiles")?,
            )
            .map_err(|e| e.to_string())?;
            self.teleop_site = Some(site);
        }
        self.teleop_site
            .as_ref()
            .ok_or_else(|| "the teleop site did not load".to_string())
    }
}

/// A mission checked as `budde validate` checks it, with what the simulator needs.
pub(crate) fn prepare(
    mission: &Path,
    profile: &Path,
) -> Result<
    (
        budde_core::config::Mission,
        SimSite,
        budde_core::planning::routes::RouteGraph,
    ),
    String,
> {
    let mut v = Validator::default();
    let bundle = v.load_mission(mission);
    let profile = v.profile(profile);
    let report = v.finish();
    let invalid = || format!("{} is invalid: see `budde validate`", mission.display());
    let (Some(b), Some((profile, _)), 0) = (bundle, profile, report.error_count()) else {
        return Err(invalid());
    };
    let world = match &b.site.world_path {
        Some(p) => Some(WorldConfig::load(p).map_err(|e| e.to_string())?),
        None => None,
    };
    let maps = SiteMaps::new(b.site.map.clone(), b.site.localization_map.as_ref())
        .map_err(|e| e.to_string())?;
    let site = SimSite {
        world,
        maps,
        datum: b.site.site.gnss_datum,
        robot: b.robot.clone(),
        profile,
    };
    Ok((b.mission, site, b.site.graph.clone()))
}

/// One dry run behind the TUI's run screen.
#[derive(Debug)]
pub struct SimRun {
    run: DryRun,
    acknowledge: bool,
    stop: bool,
}

impl RunSource for SimRun {
    fn step(&mut self) -> Option<RunFrame> {
        if std::mem::take(&mut self.acknowledge) {
            self.run.press_acknowledge();
        }
        if std::mem::take(&mut self.stop) {
            self.run.press_manual_stop();
        }
        if self.run.is_finished() {
            return None;
        }
        self.run.step(&mut []);
        let outputs = self.run.last_outputs()?.clone();
        Some(RunFrame {
            t_s: outputs.t_s,
            outputs,
            truth: self.run.last_truth().cloned(),
        })
    }

    fn acknowledge(&mut self) {
        self.acknowledge = true;
    }

    fn manual_stop(&mut self) {
        self.stop = true;
    }

    fn summary(&self) -> Option<String> {
        self.run.is_finished().then(|| {
            let s = self.run.summary(0.0);
            let outcome = match s.outcome {
                Outcome::Arrived => "completed",
                Outcome::Stopped => "stopped",
                Outcome::Aborted => "aborted",
            };
            format!(
                "{outcome}: {} ({:.0} s, {:.0} m)",
                s.reason, s.sim_time_s, s.distance_m
            )
        })
    }
}

impl TeleopSource for SimTeleop {
    fn drive(&mut self, v_mps: f64, omega_rps: f64, dt_s: f64) -> (f64, Pose2, f64) {
        let d = SimTeleop::drive(self, v_mps, omega_rps, dt_s);
        (d.t_s, d.pose, d.quality)
    }
}

impl Launcher for SimLauncher {
    fn start_run(&mut self, mission: &Path, profile: &Path) -> Result<Box<dyn RunSource>, String> {
        let (mission, site, graph) = prepare(mission, profile)?;
        // The technician presses the handle button (space) in the TUI.
        let config = RunConfig {
            scenario: self.scenario.clone(),
            ack: AckPolicy::Never,
            stuck_after_s: f64::INFINITY,
            ..RunConfig::default()
        };
        let run = DryRun::new(
            &mission,
            &graph,
            &site.maps,
            site.world.as_ref(),
            &site.robot,
            &site.profile,
            site.datum,
            config,
        )
        .map_err(|e| e.to_string())?;
        Ok(Box::new(SimRun {
            run,
            acknowledge: false,
            stop: false,
        }))
    }

    fn start_teleop(&mut self, start: Pose2, t0_s: f64) -> Result<Box<dyn TeleopSource>, String> {
        let seed = self.teleop_seed;
        let site = self.teleop_site()?;
        let teleop = SimTeleop::new(site, start, seed, t0_s).map_err(|e| e.to_string())?;
        Ok(Box::new(teleop))
    }

    fn start_guided(&mut self, routes: &Path, route: &GuidedRoute) -> Result<GuidedDrive, String> {
        let seed = self.teleop_seed;
        let site = self.teleop_site()?;
        GuidedDrive::start(site, routes, route, seed, &PilotParams::default())
            .map_err(|e| e.to_string())
    }

    fn set_site(&mut self, site_dir: &Path) {
        self.site_dir = site_dir.to_path_buf();
        self.teleop_site = None;
    }

    fn recorded_at(&mut self) -> String {
        if let Some(s) = &self.recorded_at {
            return s.clone();
        }
        let unix_s = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        rfc3339_utc(unix_s)
    }
}
