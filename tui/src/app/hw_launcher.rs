//! The TUI's run screen on the robot (docs/onboard.md): `budde tui
//! --hardware FILE` starts runs on the devices the hardware file names, with
//! `budde drive`'s real-time loop on a thread of its own; the screen shows
//! its ticks as they come. The space key is the acknowledgement (beside the
//! handle button and the joystick), `x` a manual stop, and leaving the screen
//! ends the drive with its stop frames. Teleop and guided recording still
//! drive the simulator.

use super::sim_launcher::{SimLauncher, prepare};
use super::source::{Launcher, RunFrame, RunSource, TeleopSource};
use budde_core::config::hardware::load_hardware;
use budde_core::geom::Pose2;
use budde_core::stack::{Stack, TickRecord, TickSink};
use budde_onboard::drive::{DriveOptions, DriveOutcome, DriveSummary, Operator, drive};
use budde_recorder::route::{GuidedDrive, GuidedRoute};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;

/// Starts runs on the robot; the rest in the simulator.
#[derive(Debug, Clone)]
pub struct HardwareLauncher {
    sim: SimLauncher,
    hardware: PathBuf,
    /// The drive's time limit, s.
    pub max_time_s: f64,
}

impl HardwareLauncher {
    pub fn new(site_dir: &Path, missions_dir: &Path, hardware: &Path) -> Self {
        Self {
            sim: SimLauncher::new(site_dir, missions_dir),
            hardware: hardware.to_path_buf(),
            max_time_s: 3600.0,
        }
    }
}

/// Hands each tick to the screen; a screen that falls behind loses ticks,
/// never the loop its time.
struct FrameSender(SyncSender<RunFrame>);

impl TickSink for FrameSender {
    fn record(&mut self, tick: &TickRecord<'_>) {
        let frame = RunFrame {
            t_s: tick.outputs.t_s,
            outputs: tick.outputs.clone(),
            truth: None,
        };
        match self.0.try_send(frame) {
            Ok(()) | Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {}
        }
    }
}

/// A drive in progress behind the run screen.
pub struct HardwareRun {
    frames: Receiver<RunFrame>,
    operator: Operator,
    interrupted: Arc<AtomicBool>,
    summary: Arc<Mutex<Option<DriveSummary>>>,
    thread: Option<JoinHandle<()>>,
}

impl std::fmt::Debug for HardwareRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HardwareRun").finish_non_exhaustive()
    }
}

impl RunSource for HardwareRun {
    fn step(&mut self) -> Option<RunFrame> {
        // The loop sends a frame every tick; none comes once it has ended.
        self.frames.recv().ok()
    }

    fn acknowledge(&mut self) {
        self.operator.presses.fetch_add(1, Ordering::Relaxed);
    }

    fn manual_stop(&mut self) {
        self.operator.stop.store(true, Ordering::Relaxed);
    }

    fn summary(&self) -> Option<String> {
        let s = self.summary.lock().unwrap_or_else(PoisonError::into_inner);
        s.as_ref().map(|s| {
            let outcome = match s.outcome {
                DriveOutcome::Arrived => "arrived",
                DriveOutcome::Interrupted => "interrupted",
                DriveOutcome::TimeLimit => "time limit reached",
            };
            let latency = s.latency.map_or(String::new(), |l| {
                format!(", tick latency p99 {:.1} ms", l.p99_ms)
            });
            format!(
                "{outcome} on the robot: reached {} ({:.0} s, {} ticks, {} late{latency}, {} watchdog stops)",
                if s.reached.is_empty() {
                    "no stop".to_string()
                } else {
                    s.reached.join(", ")
                },
                s.duration_s,
                s.ticks,
                s.late_ticks,
                s.trips.len()
            )
        })
    }

    fn real_time(&self) -> bool {
        true
    }
}

impl Drop for HardwareRun {
    /// Leaving the screen ends the drive; its loop sends the stop frames.
    fn drop(&mut self) {
        self.interrupted.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Launcher for HardwareLauncher {
    fn start_run(&mut self, mission: &Path, profile: &Path) -> Result<Box<dyn RunSource>, String> {
        let (mission, site, graph) = prepare(mission, profile)?;
        let hw = load_hardware(&self.hardware).map_err(|d| {
            format!(
                "{} is invalid ({} errors): see `budde validate {}`",
                self.hardware.display(),
                d.len(),
                self.hardware.display()
            )
        })?;
        let hw = hw.0;
        if hw.robot != site.robot.name {
            return Err(format!(
                "{} is the hardware of robot `{}`, but the mission runs robot `{}`",
                self.hardware.display(),
                hw.robot,
                site.robot.name
            ));
        }
        let mut stack = Stack::new(
            &mission,
            &graph,
            &site.maps,
            &site.robot,
            &site.profile,
            site.datum,
        )
        .map_err(|e| e.to_string())?;
        let mut devices = budde_onboard::devices::open(
            &hw,
            &self.hardware,
            site.robot.lidar.z_m,
            &budde_onboard::wirelog::WireTap::default(),
        )?;
        let operator = devices.operator.clone();
        let opts = DriveOptions {
            period_s: 0.1,
            max_time_s: self.max_time_s,
            lidar_timeout_s: hw.lidar.timeout_s,
            tether_timeout_s: hw.tether.timeout_s,
            vcu_timeout_s: hw.vcu.timeout_s,
        };
        let stops: Vec<String> = mission.stops.iter().map(|s| s.poi.clone()).collect();
        // A few seconds of ticks: the screen draws at the tick's rate.
        let (tx, frames) = sync_channel(50);
        let interrupted = Arc::new(AtomicBool::new(false));
        let summary = Arc::new(Mutex::new(None));
        let (flag, out) = (Arc::clone(&interrupted), Arc::clone(&summary));
        let thread = std::thread::Builder::new()
            .name("drive".into())
            .spawn(move || {
                let mut sink = FrameSender(tx);
                let mut sinks: Vec<&mut dyn TickSink> = vec![&mut sink];
                let s = drive(
                    &mut stack,
                    &stops,
                    &mut devices,
                    &opts,
                    &flag,
                    &mut sinks,
                    None,
                );
                *out.lock().unwrap_or_else(PoisonError::into_inner) = Some(s);
            })
            .map_err(|e| format!("cannot start the drive loop: {e}"))?;
        Ok(Box::new(HardwareRun {
            frames,
            operator,
            interrupted,
            summary,
            thread: Some(thread),
        }))
    }

    fn start_teleop(&mut self, start: Pose2, t0_s: f64) -> Result<Box<dyn TeleopSource>, String> {
        self.sim.start_teleop(start, t0_s)
    }

    fn start_guided(&mut self, routes: &Path, route: &GuidedRoute) -> Result<GuidedDrive, String> {
        self.sim.start_guided(routes, route)
    }

    fn set_site(&mut self, site_dir: &Path) {
        self.sim.set_site(site_dir);
    }

    fn recorded_at(&mut self) -> String {
        self.sim.recorded_at()
    }
}
