//! `budde hil`'s hardware-in-the-loop twin (docs/onboard.md): the simulator
//! in real time as the robot's devices, on the same wires as the robot. RS16
//! datagrams go to loopback; the tether MCU, the GNSS receiver and the SLCAN
//! adapter are pseudo-terminals. The twin acts on the commands it receives
//! as the devices do, including their own safety: the emulated VCU brakes to
//! a stop when the velocity references or the heartbeat stop or arrive
//! wrong, and the emulated tether MCU goes to STOP without a command for
//! 0.2 s. Ground truth is kept here only to score the drive.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use budde_core::control::TetherMode;
use budde_core::perception::rs16::{default_laser_elevation_rad, encode_difop, encode_scan};
use budde_core::sim::{GroundTruth, SimWorld};
use budde_core::stack::{Inputs, TetherSetpoint};
use budde_wire::tether::{self as wire, DownlinkDecoder, TetherDownlink, TetherUplink};
use serde::Serialize;
use serialport::{SerialPort, TTYPort};

use crate::latest::Latest;
use crate::serial::{Reader, Writer};
use crate::stats::{Percentiles, Series};
use crate::twin_vcu::{VcuEvent, VcuTwin};

/// A fault the twin puts on a wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum WireFaultKind {
    /// No RS16 datagram at all.
    LidarSilent,
    /// Every third MSOP datagram dropped.
    LidarDrop,
    /// Random bytes between the tether MCU's frames.
    TetherGarbage,
    /// The tether MCU sends nothing.
    TetherSilent,
    /// Random bytes between the GNSS sentences.
    GnssGarbage,
    /// The VCU sends nothing.
    VcuSilent,
    /// The VCU's frames reach the host with a wrong checksum.
    CanBadChecksum,
}

impl WireFaultKind {
    pub const ALL: [WireFaultKind; 7] = [
        WireFaultKind::LidarSilent,
        WireFaultKind::LidarDrop,
        WireFaultKind::TetherGarbage,
        WireFaultKind::TetherSilent,
        WireFaultKind::GnssGarbage,
        WireFaultKind::VcuSilent,
        WireFaultKind::CanBadChecksum,
    ];

    pub fn name(self) -> &'static str {
        match self {
            WireFaultKind::LidarSilent => "lidar-silent",
            WireFaultKind::LidarDrop => "lidar-drop",
            WireFaultKind::TetherGarbage => "tether-garbage",
            WireFaultKind::TetherSilent => "tether-silent",
            WireFaultKind::GnssGarbage => "gnss-garbage",
            WireFaultKind::VcuSilent => "vcu-silent",
            WireFaultKind::CanBadChecksum => "can-bad-checksum",
        }
    }
}

/// A wire fault over a time window of the twin's clock.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WireFault {
    pub kind: WireFaultKind,
    pub start_s: f64,
    pub duration_s: f64,
}

impl WireFault {
    /// `KIND@START+DURATION`, e.g. `lidar-silent@20+3` (seconds).
    pub fn parse(text: &str) -> Result<WireFault, String> {
        let names = WireFaultKind::ALL.map(WireFaultKind::name).join(", ");
        let (kind, window) = text.split_once('@').ok_or_else(|| {
            format!("`{text}`: expected KIND@START+DURATION, e.g. lidar-silent@20+3")
        })?;
        let kind = WireFaultKind::ALL
            .into_iter()
            .find(|k| k.name() == kind)
            .ok_or_else(|| format!("`{kind}` is not a wire fault; the faults are {names}"))?;
        let (start, duration) = window
            .split_once('+')
            .ok_or_else(|| format!("`{window}`: expected START+DURATION in seconds"))?;
        let num = |s: &str| -> Result<f64, String> {
            match s.trim().parse::<f64>() {
                Ok(v) if (0.0..=86_400.0).contains(&v) => Ok(v),
                _ => Err(format!(
                    "`{s}` is not a time in seconds between 0 and 86400"
                )),
            }
        };
        Ok(WireFault {
            kind,
            start_s: num(start)?,
            duration_s: num(duration)?,
        })
    }

    fn active(&self, t_s: f64) -> bool {
        t_s >= self.start_s && t_s < self.start_s + self.duration_s
    }
}

/// How the twin runs.
#[derive(Debug, Clone, PartialEq)]
pub struct TwinOptions {
    /// The twin stops after this much time, s.
    pub max_time_s: f64,
    /// It also stops this long after the host's commands stopped (the drive
    /// ended), s.
    pub idle_exit_s: f64,
    /// The simulated person presses the handle button after the robot has
    /// stood this long with its tether commanded to STOP, s.
    pub ack_delay_s: f64,
    pub faults: Vec<WireFault>,
    /// Where the RS16 datagrams go.
    pub msop: SocketAddr,
    pub difop: SocketAddr,
}

/// The device files and ports a hardware file needs to reach the twin.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct TwinPorts {
    pub tether: String,
    pub gnss: String,
    pub slcan: String,
    pub msop_port: u16,
    pub difop_port: u16,
}

/// One protective stop the twin's devices made on their own.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DeviceStop {
    pub device: &'static str,
    pub reason: String,
    /// Twin time of the last valid command before the stop, s.
    pub last_command_t_s: f64,
    /// When the device decided to stop, s.
    pub t_s: f64,
    /// When the robot stood still (speed < 0.05 m/s) after it, s.
    pub standstill_t_s: Option<f64>,
}

/// How the host answered a device going silent: measured on the twin's
/// clock from the start of the fault to the first zero command the wheels
/// received, and to the robot standing still.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultReaction {
    pub kind: WireFaultKind,
    pub start_s: f64,
    /// Whether the robot was moving (over 0.1 m/s) when the fault began;
    /// only then is the reaction a measure of the watchdog.
    pub moving_at_start: bool,
    /// From the fault's start to the first zero velocity reference, s.
    pub stop_commanded_after_s: Option<f64>,
    /// From the fault's start to standstill (under 0.05 m/s), s.
    pub standstill_after_s: Option<f64>,
}

/// What the twin measured, from the ground truth.
#[derive(Debug, Clone, Serialize)]
pub struct TwinSummary {
    pub why_ended: String,
    pub t_s: f64,
    pub robot_collisions: u64,
    pub user_collisions: u64,
    /// Minimum clearance of the robot to walls and passers-by while moving, m.
    pub min_clearance_moving_m: f64,
    pub force_max_n: f64,
    pub force_p95_n: f64,
    /// Distance the robot travelled, m.
    pub distance_m: f64,
    pub device_stops: Vec<DeviceStop>,
    pub step_time: Option<Percentiles>,
    pub late_steps: u64,
    /// The host's answer to each silence fault (LiDAR, tether, VCU).
    pub fault_reactions: Vec<FaultReaction>,
    pub host_frames_ok: u64,
    pub host_frame_errors: u64,
}

/// The twin's wires.
pub struct Twin {
    world: SimWorld,
    opts: TwinOptions,
    udp: UdpSocket,
    tether_out: Writer,
    tether_in: Latest<(wire::TetherCommand, u64)>,
    tether_errors: std::sync::Arc<std::sync::atomic::AtomicU64>,
    gnss_out: Writer,
    vcu: VcuTwin,
    ports: TwinPorts,
    // The slaves stay open here so the masters never read a hang-up before
    // the host opens them.
    _slaves: Vec<TTYPort>,
    _readers: Vec<Reader>,
}

impl std::fmt::Debug for Twin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Twin").field("ports", &self.ports).finish()
    }
}

fn pty() -> Result<(TTYPort, TTYPort, String), serialport::Error> {
    let (master, slave) = TTYPort::pair()?;
    let name = slave.name().unwrap_or_default();
    Ok((master, slave, name))
}

impl Twin {
    /// Opens the pseudo-terminals and the UDP socket.
    pub fn open(world: SimWorld, opts: TwinOptions) -> Result<Twin, String> {
        let err = |e: serialport::Error| format!("cannot open a pseudo-terminal: {e}");
        let (tether_m, tether_s, tether_name) = pty().map_err(err)?;
        let (gnss_m, gnss_s, gnss_name) = pty().map_err(err)?;
        let (can_m, can_s, can_name) = pty().map_err(err)?;
        let udp =
            UdpSocket::bind("127.0.0.1:0").map_err(|e| format!("cannot open a UDP socket: {e}"))?;

        let tether_in: Latest<(wire::TetherCommand, u64)> = Latest::default();
        let tether_errors = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
        let (ti, te) = (tether_in.clone(), std::sync::Arc::clone(&tether_errors));
        let mut decoder = DownlinkDecoder::new();
        let mut n = 0u64;
        let (tether_reader, tether_out) =
            Reader::start(Box::new(tether_m), None, move |bytes, at| {
                for frame in decoder.push(bytes) {
                    let TetherDownlink::Command(c) = frame.msg;
                    n += 1;
                    ti.put((c, n), at);
                }
                let s = decoder.stats();
                te.store(
                    s.crc_errors + s.framing_errors + s.unknown_ids + s.bad_lengths + s.bad_values,
                    Ordering::Relaxed,
                );
            })
            .map_err(err)?;
        let (gnss_reader, gnss_out) =
            Reader::start(Box::new(gnss_m), None, |_, _| {}).map_err(err)?;
        let vcu = VcuTwin::open(Box::new(can_m)).map_err(err)?;
        let ports = TwinPorts {
            tether: tether_name,
            gnss: gnss_name,
            slcan: can_name,
            msop_port: opts.msop.port(),
            difop_port: opts.difop.port(),
        };
        Ok(Twin {
            world,
            opts,
            udp,
            tether_out,
            tether_in,
            tether_errors,
            gnss_out,
            vcu,
            ports,
            _slaves: vec![tether_s, gnss_s, can_s],
            _readers: vec![tether_reader, gnss_reader],
        })
    }

    pub fn ports(&self) -> &TwinPorts {
        &self.ports
    }

    fn fault(&self, kind: WireFaultKind, t_s: f64) -> bool {
        self.opts
            .faults
            .iter()
            .any(|f| f.kind == kind && f.active(t_s))
    }

    /// Runs in real time until the time limit, `interrupted`, or the host
    /// has been silent `idle_exit_s` after it started commanding.
    pub fn run(&mut self, interrupted: &AtomicBool) -> TwinSummary {
        const SUB_STEPS: u64 = 5;
        let step_s = 0.1;
        let sub = Duration::from_secs_f64(step_s / SUB_STEPS as f64);
        let start = Instant::now();
        let t_of = |at: Instant| at.saturating_duration_since(start).as_secs_f64();
        let mut step_time = Series::default();
        let mut forces = Vec::new();
        let mut summary = TwinSummary {
            why_ended: String::new(),
            t_s: 0.0,
            robot_collisions: 0,
            user_collisions: 0,
            min_clearance_moving_m: f64::INFINITY,
            force_max_n: 0.0,
            force_p95_n: 0.0,
            distance_m: 0.0,
            device_stops: Vec::new(),
            step_time: None,
            late_steps: 0,
            fault_reactions: Vec::new(),
            host_frames_ok: 0,
            host_frame_errors: 0,
        };
        let mut inputs: Inputs = self.world.sense();
        let mut truth: GroundTruth = self.world.truth();
        let mut tether_seq = 0u8;
        let mut tether_mode = TetherMode::Stop;
        let mut tether_force_ref_n = 0.0;
        let mut last_tether_cmd: Option<f64> = None;
        let mut tether_stopped_own = false;
        let mut standing_stop_s = 0.0;
        let mut press_until_s = f64::NEG_INFINITY;
        let mut last_press_s = f64::NEG_INFINITY;
        let mut drop_counter = 0u64;
        let mut rng = 0x9E37_79B9_7F4A_7C15u64;
        let mut garbage = move || {
            // xorshift: fault bytes need no statistics, only variety.
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng.to_le_bytes()
        };
        let difop = encode_difop(600, &std::array::from_fn(default_laser_elevation_rad));
        let mut k = 0u64;
        let mut prev_pos = truth.robot.position();
        let mut host_started = false;
        loop {
            let deadline = start + sub.mul_f64(k as f64);
            let now = Instant::now();
            if now < deadline {
                std::thread::sleep(deadline - now);
            }
            let t_s = k as f64 * sub.as_secs_f64();

            // Commands in.
            let (v_cmd, w_cmd, vcu_events) = self.vcu.poll(t_s, start);
            // The host's answer to a silence: the first zero reference after it began.
            for f in &self.opts.faults {
                let silence = matches!(
                    f.kind,
                    WireFaultKind::LidarSilent
                        | WireFaultKind::TetherSilent
                        | WireFaultKind::VcuSilent
                );
                if silence
                    && t_s >= f.start_s
                    && !summary
                        .fault_reactions
                        .iter()
                        .any(|r| r.kind == f.kind && r.start_s == f.start_s)
                {
                    summary.fault_reactions.push(FaultReaction {
                        kind: f.kind,
                        start_s: f.start_s,
                        moving_at_start: truth.robot_speed_mps.abs() > 0.1,
                        stop_commanded_after_s: None,
                        standstill_after_s: None,
                    });
                }
            }
            for r in summary.fault_reactions.iter_mut() {
                if r.stop_commanded_after_s.is_none() && v_cmd == 0.0 && w_cmd == 0.0 {
                    r.stop_commanded_after_s = Some(t_s - r.start_s);
                }
                if r.standstill_after_s.is_none() && truth.robot_speed_mps.abs() < 0.05 {
                    r.standstill_after_s = Some(t_s - r.start_s);
                }
            }
            for e in vcu_events {
                match e {
                    VcuEvent::Braking {
                        reason,
                        last_command_t_s,
                    } => summary.device_stops.push(DeviceStop {
                        device: "vcu",
                        reason,
                        last_command_t_s,
                        t_s,
                        standstill_t_s: None,
                    }),
                    VcuEvent::Started => host_started = true,
                }
            }
            if let Some((cmd, at)) = self.tether_in.get() {
                let cmd_t = t_of(at);
                if last_tether_cmd != Some(cmd_t) {
                    last_tether_cmd = Some(cmd_t);
                    tether_mode = match cmd.0.mode {
                        wire::TetherMode::Normal => TetherMode::Normal,
                        wire::TetherMode::Stop => TetherMode::Stop,
                    };
                    tether_force_ref_n = cmd.0.force_setpoint_n;
                    tether_stopped_own = false;
                }
            }
            // The MCU's own watchdog.
            if let Some(c) = last_tether_cmd
                && t_s - c > wire::COMMAND_WATCHDOG_S
                && !tether_stopped_own
            {
                tether_stopped_own = true;
                tether_mode = TetherMode::Stop;
                summary.device_stops.push(DeviceStop {
                    device: "tether",
                    reason: format!("no command for {} s", wire::COMMAND_WATCHDOG_S),
                    last_command_t_s: c,
                    t_s,
                    standstill_t_s: None,
                });
            }

            // The world, every fifth sub-step.
            if k.is_multiple_of(SUB_STEPS) && k > 0 {
                let began = Instant::now();
                self.world.command(
                    v_cmd,
                    w_cmd,
                    TetherSetpoint {
                        mode: tether_mode,
                        force_ref_n: tether_force_ref_n,
                    },
                );
                self.world.step(step_s);
                inputs = self.world.sense();
                truth = self.world.truth();
                step_time.push(began.elapsed().as_secs_f64() * 1e3);
                // Scoring.
                let pos = truth.robot.position();
                summary.distance_m += (pos - prev_pos).norm();
                prev_pos = pos;
                summary.robot_collisions += u64::from(truth.robot_collision);
                summary.user_collisions += u64::from(truth.user_collision);
                if truth.robot_speed_mps.abs() > 0.05 {
                    summary.min_clearance_moving_m =
                        summary.min_clearance_moving_m.min(truth.robot_clearance_m);
                }
                if truth.user_holds_handle {
                    forces.push(truth.handle_force_n);
                }
                for s in summary.device_stops.iter_mut() {
                    if s.standstill_t_s.is_none() && truth.robot_speed_mps.abs() < 0.05 {
                        s.standstill_t_s = Some(t_s);
                    }
                }
                if truth.robot_speed_mps.abs() < 0.05 && tether_mode == TetherMode::Stop {
                    standing_stop_s += step_s;
                } else {
                    standing_stop_s = 0.0;
                }
                // The simulated person presses the handle button as a person
                // would: standing at the handle of a robot that stopped.
                if standing_stop_s >= self.opts.ack_delay_s
                    && truth.user_holds_handle
                    && t_s - last_press_s > 2.0
                {
                    last_press_s = t_s;
                    press_until_s = t_s + 0.25;
                }
                // Sensors out.
                if let Some(scan) = &inputs.scan
                    && !self.fault(WireFaultKind::LidarSilent, t_s)
                    && let Ok(packets) = encode_scan(scan, 100)
                {
                    let _ = self.udp.send_to(&difop, self.opts.difop);
                    for p in packets {
                        drop_counter += 1;
                        if self.fault(WireFaultKind::LidarDrop, t_s)
                            && drop_counter.is_multiple_of(3)
                        {
                            continue;
                        }
                        let _ = self.udp.send_to(&p, self.opts.msop);
                    }
                }
                for s in &inputs.nmea {
                    if self.fault(WireFaultKind::GnssGarbage, t_s) {
                        let _ = self.gnss_out.send(&garbage());
                    }
                    let _ = self.gnss_out.send(format!("{s}\r\n").as_bytes());
                }
            }
            // Fast devices, every sub-step.
            if !self.fault(WireFaultKind::VcuSilent, t_s) {
                self.vcu.send_feedback(
                    &inputs.odometry,
                    &inputs.imu,
                    self.fault(WireFaultKind::CanBadChecksum, t_s),
                );
            }
            if !self.fault(WireFaultKind::TetherSilent, t_s) {
                let report =
                    crate::links::wire_report_of(&inputs.tether, t_s < press_until_s, tether_mode);
                if self.fault(WireFaultKind::TetherGarbage, t_s) {
                    let _ = self.tether_out.send(&garbage());
                }
                let _ = self
                    .tether_out
                    .send(&wire::encode(&TetherUplink::Report(report), tether_seq));
                tether_seq = tether_seq.wrapping_add(1);
            }

            k += 1;
            summary.t_s = t_s;
            if interrupted.load(Ordering::Relaxed) {
                summary.why_ended = "interrupted".into();
                break;
            }
            if t_s >= self.opts.max_time_s {
                summary.why_ended = format!("time limit of {} s", self.opts.max_time_s);
                break;
            }
            if host_started && self.vcu.silent_for_s(t_s) > self.opts.idle_exit_s {
                summary.why_ended = format!("the host was silent for {} s", self.opts.idle_exit_s);
                break;
            }
            let behind = Instant::now().saturating_duration_since(start + sub.mul_f64(k as f64));
            if behind > sub {
                let missed = (behind.as_secs_f64() / sub.as_secs_f64()) as u64;
                summary.late_steps += missed;
                k += missed;
            }
        }
        forces.sort_by(f64::total_cmp);
        summary.force_max_n = forces.last().copied().unwrap_or(0.0);
        summary.force_p95_n = forces
            .get(((forces.len() as f64 * 0.95).ceil() as usize).saturating_sub(1))
            .copied()
            .unwrap_or(0.0);
        summary.step_time = step_time.percentiles();
        let (ok, bad) = self.vcu.host_frames();
        summary.host_frames_ok = ok + self.tether_in.get().map_or(0, |c| c.0.1);
        summary.host_frame_errors = bad + self.tether_errors.load(Ordering::Relaxed);
        summary
    }
}
