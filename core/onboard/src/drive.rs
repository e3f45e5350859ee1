//! `budde drive`'s real-time loop (docs/onboard.md): a monotonic clock at
//! 10 Hz; each tick takes the newest reading of every device, runs the same
//! `Stack::tick` as a dry run, and sends the commands. Late ticks are
//! counted and skipped, never replayed in a burst. A device that goes quiet
//! trips its watchdog: a protective stop (v = ω = 0, tether STOP) in that
//! tick, a spoken reason, and a manual-stop request to the supervisor, so
//! guidance resumes only with the acknowledgement the FSM asks for once the
//! device is back. However the loop ends (arrival, interruption, a panic),
//! the last frames sent are a stop.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use budde_core::control::TetherMode;
use budde_core::stack::{Buttons, Inputs, Stack, TetherSetpoint, TickRecord, TickSink};
use budde_core::supervisor::SupervisorState;
use serde::Serialize;

use crate::joystick::Joystick;
use crate::lidar::{LidarCounters, LidarDriver};
use crate::links::{GnssLink, TetherLink, TetherStopper};
use crate::speech::Speech;
use crate::stats::{Percentiles, Series};
use crate::vcu_link::{VcuCounters, VcuLink, VcuStopper};
use crate::wirelog::{DriveLog, DriveTick, LoggedTether, WireTap};

/// The loop's timing and watchdog bounds (from the hardware file).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveOptions {
    pub period_s: f64,
    pub max_time_s: f64,
    pub lidar_timeout_s: f64,
    pub tether_timeout_s: f64,
    pub vcu_timeout_s: f64,
}

impl Default for DriveOptions {
    fn default() -> Self {
        Self {
            period_s: 0.1,
            max_time_s: 3600.0,
            lidar_timeout_s: 0.3,
            tether_timeout_s: 0.1,
            vcu_timeout_s: 0.2,
        }
    }
}

/// Every device of the robot, opened.
#[derive(Debug)]
pub struct Devices {
    pub lidar: LidarDriver,
    pub tether: TetherLink,
    pub vcu: VcuLink,
    pub gnss: Option<GnssLink>,
    pub speech: Speech,
    pub joystick: Option<Joystick>,
    /// The technician's keys (the TUI's run screen), beside the handle
    /// button and the joystick.
    pub operator: Operator,
    /// Where the drivers put their traffic for the log (off: nothing kept).
    pub tap: WireTap,
}

/// The technician's acknowledgement and stop keys, shared with whoever
/// reads them (the TUI): a press adds one to `presses`; `stop` asks for a
/// manual stop at the next tick (and is cleared by it).
#[derive(Debug, Clone, Default)]
pub struct Operator {
    pub presses: Arc<AtomicU64>,
    pub stop: Arc<AtomicBool>,
}

/// A device whose silence stops the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Watched {
    Lidar,
    Tether,
    Vcu,
    /// The VCU reports it is braking or in fault on its own (its stop rule).
    VcuStopped,
}

impl Watched {
    fn spoken(self) -> &'static str {
        match self {
            Watched::Lidar => "Stopping: the laser scanner is silent.",
            Watched::Tether => "Stopping: the handle does not answer.",
            Watched::Vcu => "Stopping: the wheels do not answer.",
            Watched::VcuStopped => "Stopping: the wheels stopped on their own.",
        }
    }
}

/// One watchdog trip.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trip {
    pub device: Watched,
    /// Loop time when it tripped, s.
    pub t_s: f64,
    /// How long the device had been silent then, s.
    pub silent_s: f64,
    /// When the device was heard again, s (None: silent to the end).
    pub cleared_t_s: Option<f64>,
}

/// How a drive ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveOutcome {
    Arrived,
    Interrupted,
    TimeLimit,
}

/// What `budde drive` reports at the end.
#[derive(Debug, Clone, Serialize)]
pub struct DriveSummary {
    pub outcome: DriveOutcome,
    pub reached: Vec<String>,
    /// The supervisor's states in the order they were entered.
    pub states: Vec<SupervisorState>,
    pub ticks: u64,
    /// Deadlines missed (each skipped, not replayed).
    pub late_ticks: u64,
    /// From the tick's deadline to its commands sent, ms.
    pub latency: Option<Percentiles>,
    /// How far each tick started after its deadline, ms.
    pub start_jitter: Option<Percentiles>,
    pub trips: Vec<Trip>,
    pub lidar: LidarCounters,
    pub vcu: VcuCounters,
    pub tether_frames_ok: u64,
    pub tether_errors: u64,
    /// NMEA lines received (None: no GNSS receiver in the hardware file).
    pub gnss_sentences: Option<u64>,
    /// NMEA lines dropped: too long, not UTF-8 or not starting with `$`.
    pub gnss_dropped_lines: Option<u64>,
    pub spoken: u64,
    pub speech_dropped: u64,
    /// Wire records the log lost because it fell behind (0 without a log).
    pub log_dropped: u64,
    pub duration_s: f64,
}

/// Sends a stop on the wheels and the tether when dropped: at the end of
/// the loop, on an early return and during a panic's unwinding.
struct StopOnDrop {
    vcu: VcuStopper,
    tether: TetherStopper,
}

impl Drop for StopOnDrop {
    fn drop(&mut self) {
        for _ in 0..3 {
            self.vcu.send_stop();
            self.tether.send_stop();
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

/// Runs `stack` on the devices until the mission is complete, the time
/// limit, or `interrupted` is set (SIGINT, SIGTERM).
pub fn drive(
    stack: &mut Stack,
    stop_names: &[String],
    dev: &mut Devices,
    opts: &DriveOptions,
    interrupted: &AtomicBool,
    sinks: &mut [&mut dyn TickSink],
    mut log: Option<&mut dyn DriveLog>,
) -> DriveSummary {
    let period = Duration::from_secs_f64(opts.period_s);
    let start = Instant::now();
    let guard = StopOnDrop {
        vcu: dev.vcu.stopper(),
        tether: dev.tether.stopper(),
    };
    let mut latency = Series::default();
    let mut jitter = Series::default();
    let mut late_ticks = 0u64;
    let mut ticks = 0u64;
    let mut index = 0u64;
    let mut prev_index = 0u64;
    let mut trips: Vec<Trip> = Vec::new();
    let mut tripped: [Option<usize>; 4] = [None; 4];
    let mut states: Vec<SupervisorState> = Vec::new();
    let mut last_state: Option<SupervisorState> = None;
    let mut reached = Vec::new();
    let mut presses_seen = 0u64;
    let mut outcome = DriveOutcome::TimeLimit;
    let mut last_scan_at = start;
    let mut gnss_sentences = 0u64;
    loop {
        let deadline = start + period.mul_f64(index as f64);
        let now = Instant::now();
        if now < deadline {
            std::thread::sleep(deadline - now);
        }
        let begun = Instant::now();
        jitter.push(begun.saturating_duration_since(deadline).as_secs_f64() * 1e3);
        let t_s = index as f64 * opts.period_s;
        let dt = (index - prev_index).max(1) as f64 * opts.period_s;
        prev_index = index;

        // Newest readings.
        let imu = dev.vcu.imu.get();
        let mut scan_at = None;
        let mut scan = dev.lidar.scans.take().map(|(s, at)| {
            last_scan_at = at;
            scan_at = Some(at);
            s
        });
        if let (Some(s), Some((imu, _))) = (scan.as_mut(), imu) {
            s.col_pitch_rad.fill(imu.pitch_rad);
            s.col_roll_rad.fill(imu.roll_rad);
        }
        let odometry = dev.vcu.odometry.get();
        let tether = dev.tether.readings.get();
        let nmea = dev
            .gnss
            .as_ref()
            .map(|g| g.sentences.drain())
            .unwrap_or_default();
        gnss_sentences += nmea.len() as u64;
        let presses = dev.tether.presses.load(Ordering::Relaxed)
            + dev
                .joystick
                .as_ref()
                .map_or(0, |j| j.presses.load(Ordering::Relaxed))
            + dev.operator.presses.load(Ordering::Relaxed);
        let operator_stop = dev.operator.stop.swap(false, Ordering::Relaxed);
        let acknowledge = presses > presses_seen;
        presses_seen = presses;

        // Watchdogs: silence since the last message (since the start when
        // none came yet).
        let silent = |at: Option<Instant>| {
            begun
                .saturating_duration_since(at.unwrap_or(start))
                .as_secs_f64()
        };
        let silences = [
            (
                Watched::Lidar,
                silent(Some(last_scan_at)),
                opts.lidar_timeout_s,
            ),
            (
                Watched::Tether,
                silent(tether.map(|t| t.1)),
                opts.tether_timeout_s,
            ),
            (
                Watched::Vcu,
                silent(odometry.map(|o| o.1)).max(silent(imu.map(|i| i.1))),
                opts.vcu_timeout_s,
            ),
            // Not a silence: tripped while the VCU says it stopped itself.
            (
                Watched::VcuStopped,
                if dev.vcu.stopped_on_its_own() {
                    1.0
                } else {
                    0.0
                },
                0.5,
            ),
        ];
        let mut any_tripped = false;
        for (slot, (device, silent_s, bound)) in silences.into_iter().enumerate() {
            match (tripped[slot], silent_s > bound) {
                (None, true) => {
                    tripped[slot] = Some(trips.len());
                    trips.push(Trip {
                        device,
                        t_s,
                        silent_s,
                        cleared_t_s: None,
                    });
                    dev.speech.say(device.spoken());
                }
                (Some(i), false) => {
                    trips[i].cleared_t_s = Some(t_s);
                    tripped[slot] = None;
                }
                _ => {}
            }
            any_tripped |= tripped[slot].is_some();
        }

        let inputs = Inputs {
            t_s,
            scan,
            odometry: odometry.map(|o| o.0).unwrap_or_default(),
            imu: imu.map(|i| i.0).unwrap_or_default(),
            nmea,
            tether: tether
                .map(|t| t.0.report)
                .unwrap_or(budde_core::stack::TetherReport {
                    force_n: f64::NAN,
                    ..Default::default()
                }),
            buttons: Buttons {
                acknowledge,
                manual_stop: any_tripped || operator_stop,
            },
        };
        let outputs = stack.tick(&inputs, dt);

        // Commands: a protective stop overrides the stack while a watchdog holds.
        let (v, w, setpoint) = if any_tripped {
            (
                0.0,
                0.0,
                TetherSetpoint {
                    mode: TetherMode::Stop,
                    force_ref_n: outputs.tether.force_ref_n,
                },
            )
        } else {
            (outputs.v_ref_mps, outputs.omega_ref_rps, outputs.tether)
        };
        let _ = dev.vcu.send(v, w, !any_tripped);
        let _ = dev.tether.send(&setpoint);
        for cue in &outputs.cues {
            dev.speech.say(&cue.text);
        }
        latency.push(
            Instant::now()
                .saturating_duration_since(deadline)
                .as_secs_f64()
                * 1e3,
        );

        if last_state != Some(outputs.state) {
            states.push(outputs.state);
            last_state = Some(outputs.state);
        }
        if let Some(t) = &outputs.transition
            && t.transition == budde_core::supervisor::Transition::T5DestinationReached
            && let Some(name) = stop_names.get(reached.len())
        {
            reached.push(name.clone());
        }
        let record = TickRecord {
            tick: ticks,
            inputs: &inputs,
            outputs: &outputs,
            truth: None,
        };
        for s in sinks.iter_mut() {
            s.record(&record);
        }
        if let Some(log) = log.as_deref_mut() {
            let ns = |at: Instant| at.saturating_duration_since(start).as_nanos() as u64;
            for r in dev.tap.drain() {
                log.wire(r.wire, ns(r.at), &r.bytes);
            }
            log.tick(
                ns(begun),
                &record,
                &DriveTick {
                    tick: ticks,
                    t_s,
                    dt_s: dt,
                    begun_ns: ns(begun),
                    scan_at_ns: scan_at.map(ns),
                    v_meas_mps: inputs.odometry.v_mps,
                    yaw_rate_meas_rps: inputs.odometry.yaw_rate_rps,
                    imu_yaw_rate_rps: inputs.imu.yaw_rate_rps,
                    imu_pitch_rad: inputs.imu.pitch_rad,
                    imu_roll_rad: inputs.imu.roll_rad,
                    imu_accel_x_mps2: inputs.imu.accel_x_mps2,
                    tether: LoggedTether::of(&inputs.tether),
                    nmea: inputs.nmea.clone(),
                    acknowledge,
                    manual_stop: inputs.buttons.manual_stop,
                    tripped: any_tripped,
                    state: outputs.state.paper_name().to_string(),
                    v_ref_mps: outputs.v_ref_mps,
                    omega_ref_rps: outputs.omega_ref_rps,
                    tether_stop: setpoint.mode == TetherMode::Stop,
                    force_ref_n: setpoint.force_ref_n,
                    v_sent_mps: v,
                    omega_sent_rps: w,
                },
            );
        }
        ticks += 1;
        if outputs.mission_complete {
            outcome = DriveOutcome::Arrived;
            break;
        }
        if interrupted.load(Ordering::Relaxed) {
            outcome = DriveOutcome::Interrupted;
            break;
        }
        if t_s >= opts.max_time_s {
            break;
        }
        // The next deadline still ahead; the ones already passed are late.
        index += 1;
        let behind = Instant::now().saturating_duration_since(start + period.mul_f64(index as f64));
        if behind > Duration::ZERO {
            let missed = (behind.as_secs_f64() / opts.period_s).ceil() as u64;
            late_ticks += missed;
            index += missed;
        }
    }
    // The stop frames go out now, before the summary is printed; the log
    // keeps them too.
    drop(guard);
    if let Some(log) = log {
        for r in dev.tap.drain() {
            log.wire(
                r.wire,
                r.at.saturating_duration_since(start).as_nanos() as u64,
                &r.bytes,
            );
        }
    }
    let ts = dev.tether.stats();
    DriveSummary {
        outcome,
        reached,
        states,
        ticks,
        late_ticks,
        latency: latency.percentiles(),
        start_jitter: jitter.percentiles(),
        trips,
        lidar: dev.lidar.counters(),
        vcu: dev.vcu.counters(),
        tether_frames_ok: ts.frames_ok,
        tether_errors: ts.crc_errors
            + ts.framing_errors
            + ts.unknown_ids
            + ts.bad_lengths
            + ts.bad_values,
        gnss_sentences: Some(gnss_sentences).filter(|_| dev.gnss.is_some()),
        gnss_dropped_lines: dev
            .gnss
            .as_ref()
            .map(|g| g.dropped_lines.load(Ordering::Relaxed)),
        spoken: dev.speech.spoken(),
        speech_dropped: dev.speech.dropped.load(Ordering::Relaxed),
        log_dropped: dev.tap.dropped(),
        duration_s: start.elapsed().as_secs_f64(),
    }
}
