//! `budde tui [--site maps/niguarda] [--missions missions]` (issue 7 items
//! 2–3): the technician's terminal UI. Exit 0 on quit, 2 on usage or I/O.

use budde_core::geom::Pose2;
use budde_core::run::{AckPolicy, DryRun, RunConfig};
use budde_tui::app::App;
use budde_tui::app::source::{
    Launcher, RunFrame, RunSource, TeleopSource, UnicycleTeleop, rfc3339_utc,
};
use std::path::Path;
use std::process::ExitCode;

/// Dry runs in the simulator through the real stack; teleop drives an exact
/// unicycle (recording works end to end on the map).
#[derive(Debug, Default)]
struct SimLauncher;

/// One dry run behind the TUI's run screen.
struct SimRun {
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
        let frame = RunFrame {
            t_s: outputs.t_s,
            outputs,
            truth: self.run.last_truth().cloned(),
        };
        Some(frame)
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
            format!(
                "{:?}: {} ({:.0} s, {:.0} m)",
                s.outcome, s.reason, s.sim_time_s, s.distance_m
            )
        })
    }
}

impl Launcher for SimLauncher {
    fn start_run(&mut self, mission: &Path, profile: &Path) -> Result<Box<dyn RunSource>, String> {
        let prepared = super::run::prepare(mission, Some(profile))
            .map_err(|_| format!("{} is invalid: see `budde validate`", mission.display()))?;
        let b = &prepared.bundle;
        // The technician presses the handle button (space) in the TUI.
        let config = RunConfig {
            ack: AckPolicy::Never,
            stuck_after_s: f64::INFINITY,
            ..RunConfig::default()
        };
        let run = DryRun::new(
            &b.mission,
            &b.site.graph,
            &prepared.maps,
            prepared.world.as_ref(),
            &b.robot,
            &prepared.profile,
            b.site.site.gnss_datum,
            config,
        )
        .map_err(|e| e.to_string())?;
        Ok(Box::new(SimRun {
            run,
            acknowledge: false,
            stop: false,
        }))
    }

    fn start_teleop(&mut self, start: Pose2, t0_s: f64) -> Box<dyn TeleopSource> {
        Box::new(UnicycleTeleop {
            t_s: t0_s,
            pose: start,
        })
    }

    fn recorded_at(&mut self) -> String {
        let unix_s = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        rfc3339_utc(unix_s)
    }
}

/// `budde tui`.
pub fn run(site: &Path, missions: &Path) -> ExitCode {
    for p in [site, missions] {
        if !p.is_dir() {
            eprintln!("error: {} is not a folder", p.display());
            eprintln!(
                "  help: run from the project root, or pass --site maps/<site> --missions missions"
            );
            return ExitCode::from(2);
        }
    }
    let mut app = App::new(site, missions, Box::new(SimLauncher));
    match budde_tui::app::terminal::run(&mut app) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: the terminal failed: {e}");
            ExitCode::from(2)
        }
    }
}
