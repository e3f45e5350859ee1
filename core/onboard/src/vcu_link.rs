//! The VCU on CAN through an SLCAN adapter (a serial line): velocity
//! references and the heartbeat out at 10 Hz, odometry, IMU and the VCU's
//! state back (docs/wire-vcu.md). The frames' layout comes from the DBC.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use budde_core::stack::{Imu, Odometry};
use budde_wire::slcan::{self, Bitrate, SlcanCommand, SlcanDecoder, SlcanItem};
use budde_wire::vcu::{
    CounterCheck, Heartbeat, RequestedMode, VcuDbc, VcuMessage, VcuMode, VcuState, VelocityRef,
};
use serde::Serialize;

use crate::latest::Latest;
use crate::serial::{self, PortLog, Reader, Writer};
use crate::wirelog::{Wire, WireTap};

/// Counters of the CAN link.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct VcuCounters {
    pub frames_ok: u64,
    /// SLCAN lines that did not parse.
    pub bad_lines: u64,
    /// Frames that did not decode (unknown id, length, checksum, range).
    pub bad_frames: u64,
    /// Counters repeated or skipped in the VCU's frames.
    pub counter_errors: u64,
}

/// The VCU as the drive loop sees it.
#[derive(Debug)]
pub struct VcuLink {
    pub odometry: Latest<Odometry>,
    pub imu: Latest<Imu>,
    pub state: Latest<VcuState>,
    counters: Arc<[AtomicU64; 4]>,
    writer: Writer,
    dbc: VcuDbc,
    /// The rolling counter of NAV's frames, shared with the stop sender.
    counter: Arc<std::sync::atomic::AtomicU8>,
    _reader: Reader,
}

/// Sends the VCU a stop (zero speed, a heartbeat asking to brake) with the
/// next counter, from wherever the loop ends.
#[derive(Debug, Clone)]
pub struct VcuStopper {
    writer: Writer,
    dbc: VcuDbc,
    counter: Arc<std::sync::atomic::AtomicU8>,
}

impl VcuStopper {
    pub fn send_stop(&self) {
        let c = next(&self.counter);
        let _ = self
            .writer
            .send(&frames(&self.dbc, 0.0, 0.0, RequestedMode::BrakeToStop, c));
    }
}

/// Takes the counter and advances it, mod 16.
fn next(counter: &std::sync::atomic::AtomicU8) -> u8 {
    let mut c = counter.load(Ordering::Relaxed);
    loop {
        match counter.compare_exchange(c, (c + 1) % 16, Ordering::Relaxed, Ordering::Relaxed) {
            Ok(_) => return c,
            Err(now) => c = now,
        }
    }
}

/// A velocity reference and a heartbeat with counter `c`, as SLCAN lines.
fn frames(dbc: &VcuDbc, v_mps: f64, omega_rps: f64, mode: RequestedMode, c: u8) -> Vec<u8> {
    let vref = VelocityRef {
        v_ref_mps: v_mps,
        omega_ref_radps: omega_rps,
        counter: c,
    }
    .encode(dbc);
    let hb = Heartbeat { mode, counter: c }.encode(dbc);
    let mut bytes = slcan::encode_frame(&vref, None);
    bytes.extend(slcan::encode_frame(&hb, None));
    bytes
}

impl VcuLink {
    /// Opens the SLCAN adapter, sets the bit rate and opens the channel.
    pub fn open_slcan(
        path: &str,
        baud: u32,
        bitrate: Bitrate,
        dbc: VcuDbc,
        tap: &WireTap,
    ) -> Result<VcuLink, serialport::Error> {
        let port = serial::open(path, baud)?;
        let odometry = Latest::default();
        let imu = Latest::default();
        let state = Latest::default();
        let counters: Arc<[AtomicU64; 4]> = Arc::new(std::array::from_fn(|_| AtomicU64::new(0)));
        let (o, i, s, c) = (
            odometry.clone(),
            imu.clone(),
            state.clone(),
            Arc::clone(&counters),
        );
        let rx_dbc = dbc.clone();
        let mut decoder = SlcanDecoder::new();
        let mut checks: [CounterCheck; 3] = std::array::from_fn(|_| CounterCheck::new());
        let log = tap.is_on().then(|| PortLog {
            tap: tap.clone(),
            rx: Wire::VcuRx,
            tx: Wire::VcuTx,
        });
        let (reader, writer) = Reader::start(port, log, move |bytes, at: Instant| {
            for item in decoder.push(bytes) {
                let SlcanItem::Frame { frame, .. } = item else {
                    continue;
                };
                match VcuMessage::decode(&frame, &rx_dbc) {
                    Ok(msg) => {
                        c[0].fetch_add(1, Ordering::Relaxed);
                        let slot = match &msg {
                            VcuMessage::Odometry(m) => {
                                o.put(
                                    Odometry {
                                        v_mps: m.v_meas_mps,
                                        yaw_rate_rps: m.yaw_rate_meas_radps,
                                    },
                                    at,
                                );
                                Some(0)
                            }
                            VcuMessage::Imu(m) => {
                                i.put(
                                    Imu {
                                        yaw_rate_rps: m.yaw_rate_radps,
                                        pitch_rad: m.pitch_rad,
                                        roll_rad: m.roll_rad,
                                        accel_x_mps2: m.accel_x_mps2,
                                    },
                                    at,
                                );
                                Some(1)
                            }
                            VcuMessage::State(m) => {
                                s.put(*m, at);
                                Some(2)
                            }
                            // NAV's own frames echoed on the bus are not ours to read.
                            _ => None,
                        };
                        if let Some(k) = slot
                            && !checks[k].check(msg.counter()).is_ok()
                        {
                            c[3].fetch_add(1, Ordering::Relaxed);
                        }
                    }
                    Err(_) => {
                        c[2].fetch_add(1, Ordering::Relaxed);
                    }
                }
            }
            c[1].store(decoder.bad_lines(), Ordering::Relaxed);
        })?;
        for cmd in [
            SlcanCommand::Close,
            SlcanCommand::Bitrate(bitrate),
            SlcanCommand::Open,
        ] {
            writer.send(&slcan::encode_command(cmd)).map_err(|e| {
                serialport::Error::new(serialport::ErrorKind::Io(e.kind()), e.to_string())
            })?;
        }
        Ok(VcuLink {
            odometry,
            imu,
            state,
            counters,
            writer,
            dbc,
            counter: Arc::new(std::sync::atomic::AtomicU8::new(0)),
            _reader: reader,
        })
    }

    /// Sends one velocity reference and one heartbeat (mode drive when
    /// `drive`, standby otherwise).
    pub fn send(&mut self, v_mps: f64, omega_rps: f64, drive: bool) -> std::io::Result<()> {
        let mode = if drive {
            RequestedMode::Drive
        } else {
            RequestedMode::Standby
        };
        let c = next(&self.counter);
        self.writer
            .send(&frames(&self.dbc, v_mps, omega_rps, mode, c))
    }

    /// The sender of the stop frames used when the loop ends.
    pub fn stopper(&self) -> VcuStopper {
        VcuStopper {
            writer: self.writer.clone(),
            dbc: self.dbc.clone(),
            counter: Arc::clone(&self.counter),
        }
    }

    /// Whether the VCU says it stopped on its own (braking or fault).
    pub fn stopped_on_its_own(&self) -> bool {
        self.state
            .get()
            .is_some_and(|(s, _)| matches!(s.mode, VcuMode::Braking | VcuMode::Fault))
    }

    pub fn counters(&self) -> VcuCounters {
        let c = |i: usize| self.counters[i].load(Ordering::Relaxed);
        VcuCounters {
            frames_ok: c(0),
            bad_lines: c(1),
            bad_frames: c(2),
            counter_errors: c(3),
        }
    }
}
