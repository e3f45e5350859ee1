//! The twin's VCU: it reads NAV's frames from the SLCAN line, applies the
//! VCU's own stop rule (docs/wire-vcu.md) and answers with odometry, IMU and
//! its state.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use budde_core::stack::{Imu as StackImu, Odometry as StackOdometry};
use budde_wire::slcan::{self, CanFrame, SlcanDecoder, SlcanItem};
use budde_wire::vcu::{
    CounterCheck, Imu, Odometry, RequestedMode, STOP_TIMEOUT_S, VcuDbc, VcuDecodeError, VcuFaults,
    VcuMessage, VcuMode, VcuState,
};
use serialport::SerialPort;

use crate::latest::Queue;
use crate::serial::{Reader, Writer};

/// What the twin's VCU did that the twin scores.
#[derive(Debug, Clone, PartialEq)]
pub enum VcuEvent {
    /// It started braking on its own.
    Braking {
        reason: String,
        last_command_t_s: f64,
    },
    /// The first valid frame from NAV.
    Started,
}

/// The emulated VCU.
pub struct VcuTwin {
    dbc: VcuDbc,
    inbox: Queue<(CanFrame, Instant)>,
    bad_lines: Arc<AtomicU64>,
    writer: Writer,
    mode: VcuMode,
    faults: VcuFaults,
    /// Braking for a stop-rule cause: cleared by standby, then drive.
    latched: bool,
    standby_seen: bool,
    v_ref_mps: f64,
    omega_ref_radps: f64,
    last_vref_s: Option<f64>,
    last_hb_s: Option<f64>,
    vref_check: CounterCheck,
    hb_check: CounterCheck,
    frames_ok: u64,
    bad_frames: u64,
    counter: u8,
    _reader: Reader,
}

impl std::fmt::Debug for VcuTwin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VcuTwin").field("mode", &self.mode).finish()
    }
}

impl VcuTwin {
    pub fn open(port: Box<dyn SerialPort>) -> Result<VcuTwin, serialport::Error> {
        let dbc = VcuDbc::bundled()
            .map_err(|e| serialport::Error::new(serialport::ErrorKind::Unknown, e.to_string()))?
            .clone();
        // Two frames per 0.1 s from NAV; a second of them is plenty.
        let inbox = Queue::new(64);
        let bad_lines = Arc::new(AtomicU64::new(0));
        let (q, b) = (inbox.clone(), Arc::clone(&bad_lines));
        let mut decoder = SlcanDecoder::new();
        let (reader, writer) = Reader::start(port, None, move |bytes, at| {
            for item in decoder.push(bytes) {
                if let SlcanItem::Frame { frame, .. } = item {
                    q.push((frame, at));
                }
            }
            b.store(decoder.bad_lines(), Ordering::Relaxed);
        })?;
        Ok(VcuTwin {
            dbc,
            inbox,
            bad_lines,
            writer,
            mode: VcuMode::Standby,
            faults: VcuFaults::default(),
            latched: false,
            standby_seen: false,
            v_ref_mps: 0.0,
            omega_ref_radps: 0.0,
            last_vref_s: None,
            last_hb_s: None,
            vref_check: CounterCheck::new(),
            hb_check: CounterCheck::new(),
            frames_ok: 0,
            bad_frames: 0,
            counter: 0,
            _reader: reader,
        })
    }

    fn brake(&mut self, reason: &str, events: &mut Vec<VcuEvent>) {
        if !self.latched {
            events.push(VcuEvent::Braking {
                reason: reason.to_string(),
                last_command_t_s: self
                    .last_vref_s
                    .unwrap_or(0.0)
                    .max(self.last_hb_s.unwrap_or(0.0)),
            });
        }
        self.latched = true;
        self.standby_seen = false;
        self.mode = VcuMode::Braking;
    }

    /// Reads NAV's frames and applies the stop rule; the speed and yaw-rate
    /// references the wheels get now.
    pub fn poll(&mut self, t_s: f64, start: Instant) -> (f64, f64, Vec<VcuEvent>) {
        let mut events = Vec::new();
        for (frame, at) in self.inbox.drain() {
            let at_s = at.saturating_duration_since(start).as_secs_f64();
            match VcuMessage::decode(&frame, &self.dbc) {
                Ok(VcuMessage::VelocityRef(m)) => {
                    if !self.vref_check.check(m.counter).is_ok() {
                        self.faults.bad_counter = true;
                        self.bad_frames += 1;
                        self.brake("velocity reference with a bad counter", &mut events);
                        continue;
                    }
                    self.frames_ok += 1;
                    if self.last_vref_s.is_none() && self.last_hb_s.is_none() {
                        events.push(VcuEvent::Started);
                    }
                    self.last_vref_s = Some(at_s);
                    self.v_ref_mps = m.v_ref_mps;
                    self.omega_ref_radps = m.omega_ref_radps;
                }
                Ok(VcuMessage::Heartbeat(m)) => {
                    if !self.hb_check.check(m.counter).is_ok() {
                        self.faults.bad_counter = true;
                        self.bad_frames += 1;
                        self.brake("heartbeat with a bad counter", &mut events);
                        continue;
                    }
                    self.frames_ok += 1;
                    if self.last_vref_s.is_none() && self.last_hb_s.is_none() {
                        events.push(VcuEvent::Started);
                    }
                    self.last_hb_s = Some(at_s);
                    match m.mode {
                        RequestedMode::Standby => {
                            self.standby_seen = true;
                            if !self.latched || self.mode != VcuMode::Braking {
                                self.mode = VcuMode::Standby;
                            } else {
                                // Standby asked while latched: the first half of the restart.
                                self.mode = VcuMode::Standby;
                            }
                        }
                        RequestedMode::Drive => {
                            if !self.latched || self.standby_seen {
                                self.latched = false;
                                self.faults = VcuFaults::default();
                                self.mode = VcuMode::Driving;
                            }
                        }
                        RequestedMode::BrakeToStop => self.mode = VcuMode::Braking,
                    }
                }
                Ok(_) => self.bad_frames += 1,
                Err(VcuDecodeError::BadChecksum { .. }) => {
                    self.bad_frames += 1;
                    self.faults.bad_checksum = true;
                    self.brake("a frame with a bad checksum", &mut events);
                }
                Err(_) => self.bad_frames += 1,
            }
        }
        if let Some(hb) = self.last_hb_s
            && t_s - hb > STOP_TIMEOUT_S
            && !self.latched
        {
            self.faults.heartbeat_timeout = true;
            self.brake("no heartbeat for 0.2 s", &mut events);
        }
        if self.mode == VcuMode::Driving
            && self.last_vref_s.is_none_or(|v| t_s - v > STOP_TIMEOUT_S)
        {
            self.faults.vref_timeout = true;
            self.brake("no velocity reference for 0.2 s", &mut events);
        }
        let (v, w) = match self.mode {
            VcuMode::Driving => (self.v_ref_mps, self.omega_ref_radps),
            _ => (0.0, 0.0),
        };
        (v, w, events)
    }

    /// Seconds since the last valid frame from NAV (0 before the first).
    pub fn silent_for_s(&self, t_s: f64) -> f64 {
        match (self.last_vref_s, self.last_hb_s) {
            (None, None) => 0.0,
            (a, b) => {
                t_s - a
                    .unwrap_or(f64::NEG_INFINITY)
                    .max(b.unwrap_or(f64::NEG_INFINITY))
            }
        }
    }

    /// Valid and rejected frames from NAV.
    pub fn host_frames(&self) -> (u64, u64) {
        (
            self.frames_ok,
            self.bad_frames + self.bad_lines.load(Ordering::Relaxed),
        )
    }

    /// Odometry, IMU and state frames out; `corrupt` spoils their checksums.
    pub fn send_feedback(&mut self, odo: &StackOdometry, imu: &StackImu, corrupt: bool) {
        let c = self.counter;
        self.counter = (self.counter + 1) % 16;
        let frames = [
            Odometry {
                v_meas_mps: odo.v_mps,
                yaw_rate_meas_radps: odo.yaw_rate_rps,
                counter: c,
            }
            .encode(&self.dbc),
            Imu {
                pitch_rad: imu.pitch_rad,
                roll_rad: imu.roll_rad,
                yaw_rate_radps: imu.yaw_rate_rps,
                accel_x_mps2: imu.accel_x_mps2,
                counter: c,
            }
            .encode(&self.dbc),
            VcuState {
                mode: self.mode,
                faults: self.faults,
                bad_frames: u16::try_from(self.bad_frames).unwrap_or(u16::MAX),
                counter: c,
            }
            .encode(&self.dbc),
        ];
        let mut bytes = Vec::new();
        for f in frames {
            let f = if corrupt {
                let mut data = [0u8; 8];
                let n = usize::from(f.len());
                data[..n].copy_from_slice(f.data());
                data[n - 1] ^= 0x5A;
                CanFrame::new(f.id(), &data[..n]).unwrap_or(f)
            } else {
                f
            };
            bytes.extend(slcan::encode_frame(&f, None));
        }
        let _ = self.writer.send(&bytes);
    }
}
