//! The boundary between the TUI and what it drives: a dry
//! run in progress ([`RunSource`]) and the robot driven by keys while
//! recording ([`TeleopSource`]). The simulator implements them
//! (`super::sim_launcher`); [`ScriptedRun`] and [`UnicycleTeleop`] are the
//! simple implementations the screen tests use.

use budde_core::geom::{Pose2, wrap_angle};
use budde_core::sim::GroundTruth;
use budde_core::stack::Outputs;
use budde_recorder::route::{GuidedDrive, GuidedRoute};
use std::collections::VecDeque;
use std::path::Path;

/// One tick of a dry run as the screens need it.
#[derive(Debug, Clone)]
pub struct RunFrame {
    pub t_s: f64,
    pub outputs: Outputs,
    pub truth: Option<GroundTruth>,
}

/// One dry run in progress.
pub trait RunSource {
    /// Advances one tick; `None` when the run is finished.
    fn step(&mut self) -> Option<RunFrame>;
    /// The handle button (space).
    fn acknowledge(&mut self);
    /// The technician's stop key.
    fn manual_stop(&mut self);
    /// A one-paragraph summary, once finished.
    fn summary(&self) -> Option<String>;
    /// A run on the robot's devices: it keeps the wall clock, one tick a
    /// step, whatever the speed keys ask (`step` waits for the tick).
    fn real_time(&self) -> bool {
        false
    }
}

/// The simulated (or real) robot driven by keys while recording.
pub trait TeleopSource {
    /// Drives at `v_mps`, `omega_rps` for `dt_s`; returns the time, the
    /// localized pose and its quality (0..=1).
    fn drive(&mut self, v_mps: f64, omega_rps: f64, dt_s: f64) -> (f64, Pose2, f64);
}

/// Starts runs and teleop sessions, and tells the time for recordings: the
/// only place the app reaches outside itself, so tests can script all of it.
pub trait Launcher {
    fn start_run(&mut self, mission: &Path, profile: &Path) -> Result<Box<dyn RunSource>, String>;
    /// A teleop robot standing at `start`, its clock at `t0_s` (after a
    /// recovered recording's last pose, so new poses keep time increasing);
    /// `Err` says why it cannot (e.g. the start is inside a wall).
    fn start_teleop(&mut self, start: Pose2, t0_s: f64) -> Result<Box<dyn TeleopSource>, String>;
    /// The `recorded_at` stamp written on a new edge (RFC 3339, UTC).
    fn recorded_at(&mut self) -> String;
    /// A guided recording into `routes`: the pilot of `budde record --from
    /// --to` on the simulated robot, ready to step. Launchers without a
    /// simulator cannot.
    fn start_guided(&mut self, routes: &Path, route: &GuidedRoute) -> Result<GuidedDrive, String> {
        let _ = (routes, route);
        Err("guided recording needs the simulator (budde tui)".into())
    }
    /// The app works on another site from now on (one just created).
    fn set_site(&mut self, site_dir: &Path) {
        let _ = site_dir;
    }
}

/// Replays frames built in advance (tests, demos).
#[derive(Debug, Clone)]
pub struct ScriptedRun {
    frames: VecDeque<RunFrame>,
    played: usize,
    acknowledgements: usize,
    stopped_by_technician: bool,
}

impl ScriptedRun {
    pub fn new(frames: Vec<RunFrame>) -> Self {
        Self {
            frames: frames.into(),
            played: 0,
            acknowledgements: 0,
            stopped_by_technician: false,
        }
    }

    /// How many times the handle button was pressed.
    pub fn acknowledgements(&self) -> usize {
        self.acknowledgements
    }
}

impl RunSource for ScriptedRun {
    fn step(&mut self) -> Option<RunFrame> {
        let frame = self.frames.pop_front()?;
        self.played += 1;
        Some(frame)
    }

    fn acknowledge(&mut self) {
        self.acknowledgements += 1;
    }

    fn manual_stop(&mut self) {
        // A scripted run cannot react: stopping ends the replay.
        self.stopped_by_technician = true;
        self.frames.clear();
    }

    fn summary(&self) -> Option<String> {
        self.frames.is_empty().then(|| {
            let how = if self.stopped_by_technician {
                "stopped by the technician"
            } else {
                "finished"
            };
            format!("scripted run {how} after {} ticks", self.played)
        })
    }
}

/// A unicycle integrated exactly (constant v and ω over each step), localized
/// perfectly (quality 1.0).
#[derive(Debug, Clone, Copy)]
pub struct UnicycleTeleop {
    pub t_s: f64,
    pub pose: Pose2,
}

impl UnicycleTeleop {
    pub fn new(start: Pose2) -> Self {
        Self {
            t_s: 0.0,
            pose: start,
        }
    }
}

impl TeleopSource for UnicycleTeleop {
    fn drive(&mut self, v_mps: f64, omega_rps: f64, dt_s: f64) -> (f64, Pose2, f64) {
        // Hostile input (NaN, negative time) leaves the robot where it is.
        let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
        let (v, w, dt) = (finite(v_mps), finite(omega_rps), finite(dt_s).max(0.0));
        let yaw = self.pose.yaw_rad;
        let (dx, dy) = if (w * dt).abs() < 1e-12 {
            (v * dt * yaw.cos(), v * dt * yaw.sin())
        } else {
            let r = v / w;
            (
                r * ((yaw + w * dt).sin() - yaw.sin()),
                -r * ((yaw + w * dt).cos() - yaw.cos()),
            )
        };
        self.pose = Pose2::new(
            self.pose.x_m + dx,
            self.pose.y_m + dy,
            wrap_angle(yaw + w * dt),
        );
        self.t_s += dt;
        (self.t_s, self.pose, 1.0)
    }
}

/// Replays the same frames for every run and drives a [`UnicycleTeleop`];
/// recordings are stamped with a fixed time.
#[derive(Debug, Clone)]
pub struct ReplayLauncher {
    pub frames: Vec<RunFrame>,
    pub recorded_at: String,
}

impl Launcher for ReplayLauncher {
    fn start_run(
        &mut self,
        _mission: &Path,
        _profile: &Path,
    ) -> Result<Box<dyn RunSource>, String> {
        if self.frames.is_empty() {
            return Err("no simulator runner: dry runs are not available in this build".into());
        }
        Ok(Box::new(ScriptedRun::new(self.frames.clone())))
    }

    fn start_teleop(&mut self, start: Pose2, t0_s: f64) -> Result<Box<dyn TeleopSource>, String> {
        Ok(Box::new(UnicycleTeleop {
            t_s: t0_s,
            pose: start,
        }))
    }

    fn recorded_at(&mut self) -> String {
        self.recorded_at.clone()
    }
}

/// Seconds since the Unix epoch as RFC 3339 UTC (`2001-09-09T01:46:40Z`),
/// by Hinnant's days-to-civil algorithm (no date crate for one stamp).
pub fn rfc3339_utc(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let secs = unix_s % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        (secs / 60) % 60,
        secs % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn unicycle_quarter_circle_matches_the_closed_form() {
        // v = 0.5, ω = 0.5 for π s: a quarter circle of radius v/ω = 1 m,
        // (0, 0, 0) → (1, 1, π/2). Tolerance 1e-12 (exact integration).
        let mut one = UnicycleTeleop::new(Pose2::new(0.0, 0.0, 0.0));
        let (t, p, q) = one.drive(0.5, 0.5, PI);
        assert!((t - PI).abs() < 1e-12 && q == 1.0);
        assert!((p.x_m - 1.0).abs() < 1e-12, "{p:?}");
        assert!((p.y_m - 1.0).abs() < 1e-12, "{p:?}");
        assert!((p.yaw_rad - FRAC_PI_2).abs() < 1e-12, "{p:?}");
        // A second method: 1000 small steps reach the same pose (exact per
        // step, so only rounding differs), within 1e-9.
        let mut many = UnicycleTeleop::new(Pose2::new(0.0, 0.0, 0.0));
        for _ in 0..1000 {
            many.drive(0.5, 0.5, PI / 1000.0);
        }
        assert!((many.pose.x_m - 1.0).abs() < 1e-9 && (many.pose.y_m - 1.0).abs() < 1e-9);
    }

    #[test]
    fn unicycle_ignores_hostile_input() {
        let mut u = UnicycleTeleop::new(Pose2::new(2.0, 3.0, 0.5));
        let (_, p, _) = u.drive(f64::NAN, f64::INFINITY, -1.0);
        assert_eq!((p.x_m, p.y_m, p.yaw_rad), (2.0, 3.0, 0.5));
    }

    #[test]
    fn scripted_run_replays_then_summarises() {
        let mut run = ScriptedRun::new(Vec::new());
        assert!(run.step().is_none());
        assert_eq!(
            run.summary().as_deref(),
            Some("scripted run finished after 0 ticks")
        );
        run.manual_stop();
        assert!(run.summary().is_some_and(|s| s.contains("technician")));
    }

    #[test]
    fn rfc3339_matches_published_instants() {
        // The epoch, the billennium (2001-09-09T01:46:40Z) and a leap day.
        assert_eq!(rfc3339_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(rfc3339_utc(1_000_000_000), "2001-09-09T01:46:40Z");
        assert_eq!(rfc3339_utc(951_782_400), "2000-02-29T00:00:00Z");
    }
}
