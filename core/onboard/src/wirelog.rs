//! What a drive received and sent, for its log (docs/onboard.md, "The drive
//! log"): every chunk of bytes read from a wire and every frame written to
//! one, with its receive (or send) time, and for each tick a record of what
//! the tick took and commanded. With the tick records and the LiDAR
//! datagrams, `budde drive --replay` runs the same stack on the same inputs
//! and checks every command comes out bit for bit as it was sent.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use budde_core::control::TetherFault;
use budde_core::stack::{Imu, Odometry, TetherReport, TickRecord};
use serde::{Deserialize, Serialize};

/// A wire and its direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Wire {
    LidarMsop,
    LidarDifop,
    TetherRx,
    TetherTx,
    VcuRx,
    VcuTx,
    GnssRx,
}

impl Wire {
    pub const ALL: [Wire; 7] = [
        Wire::LidarMsop,
        Wire::LidarDifop,
        Wire::TetherRx,
        Wire::TetherTx,
        Wire::VcuRx,
        Wire::VcuTx,
        Wire::GnssRx,
    ];

    /// The log's topic for the wire.
    pub fn topic(self) -> &'static str {
        match self {
            Wire::LidarMsop => "/wire/lidar/msop",
            Wire::LidarDifop => "/wire/lidar/difop",
            Wire::TetherRx => "/wire/tether/rx",
            Wire::TetherTx => "/wire/tether/tx",
            Wire::VcuRx => "/wire/vcu/rx",
            Wire::VcuTx => "/wire/vcu/tx",
            Wire::GnssRx => "/wire/gnss/rx",
        }
    }

    /// The bytes' format, as the log's message encoding.
    pub fn encoding(self) -> &'static str {
        match self {
            Wire::LidarMsop | Wire::LidarDifop => "rs16",
            Wire::TetherRx | Wire::TetherTx => "budde-tether-cobs",
            Wire::VcuRx | Wire::VcuTx => "slcan",
            Wire::GnssRx => "nmea0183",
        }
    }
}

/// One chunk of bytes on a wire.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WireRecord {
    pub wire: Wire,
    pub at: Instant,
    pub bytes: Vec<u8>,
}

/// The most records kept between two drains (about 20 s of every wire at
/// once): a log that cannot keep up loses records, counted, never memory.
const TAP_CAP: usize = 200_000;

#[derive(Debug, Default)]
struct TapBuf {
    records: Vec<WireRecord>,
    dropped: u64,
}

/// Where the drivers put what they receive and send; off by default (no
/// copy is made then).
#[derive(Debug, Clone, Default)]
pub struct WireTap {
    inner: Option<Arc<Mutex<TapBuf>>>,
}

impl WireTap {
    /// A tap that keeps records.
    pub fn on() -> WireTap {
        WireTap {
            inner: Some(Arc::default()),
        }
    }

    pub fn is_on(&self) -> bool {
        self.inner.is_some()
    }

    pub fn record(&self, wire: Wire, at: Instant, bytes: &[u8]) {
        let Some(inner) = &self.inner else {
            return;
        };
        let mut b = inner.lock().unwrap_or_else(PoisonError::into_inner);
        if b.records.len() >= TAP_CAP {
            b.dropped += 1;
        } else {
            b.records.push(WireRecord {
                wire,
                at,
                bytes: bytes.to_vec(),
            });
        }
    }

    /// The records since the last drain, in the order they were made.
    pub fn drain(&self) -> Vec<WireRecord> {
        self.inner.as_ref().map_or_else(Vec::new, |inner| {
            std::mem::take(&mut inner.lock().unwrap_or_else(PoisonError::into_inner).records)
        })
    }

    /// Records lost because the log fell behind.
    pub fn dropped(&self) -> u64 {
        self.inner.as_ref().map_or(0, |inner| {
            inner.lock().unwrap_or_else(PoisonError::into_inner).dropped
        })
    }
}

/// A number that may be NaN (a failed load cell): JSON has no NaN, so it is
/// written as `null` and read back as NaN.
fn opt(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The tether report a tick took.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LoggedTether {
    pub force_n: Option<f64>,
    pub cable_length_m: Option<f64>,
    pub at_full_travel: bool,
    pub fault: Option<TetherFault>,
}

impl LoggedTether {
    pub fn of(r: &TetherReport) -> Self {
        Self {
            force_n: opt(r.force_n),
            cable_length_m: opt(r.cable_length_m),
            at_full_travel: r.at_full_travel,
            fault: r.fault,
        }
    }

    pub fn report(&self) -> TetherReport {
        TetherReport {
            force_n: self.force_n.unwrap_or(f64::NAN),
            cable_length_m: self.cable_length_m.unwrap_or(f64::NAN),
            at_full_travel: self.at_full_travel,
            fault: self.fault,
        }
    }
}

/// What one tick of the drive took and sent (topic `/drive/tick`, JSON).
/// Floats are written in their shortest exact form and read back exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveTick {
    pub tick: u64,
    pub t_s: f64,
    pub dt_s: f64,
    /// When the tick began, ns since the drive started.
    pub begun_ns: u64,
    /// The receive time of the rotation's last datagram (ns since the
    /// start), when the tick took a rotation.
    pub scan_at_ns: Option<u64>,
    pub v_meas_mps: f64,
    pub yaw_rate_meas_rps: f64,
    pub imu_yaw_rate_rps: f64,
    pub imu_pitch_rad: f64,
    pub imu_roll_rad: f64,
    pub imu_accel_x_mps2: f64,
    pub tether: LoggedTether,
    pub nmea: Vec<String>,
    pub acknowledge: bool,
    pub manual_stop: bool,
    /// A watchdog held: the commands were a protective stop.
    pub tripped: bool,
    /// What the stack answered, and what was sent.
    pub state: String,
    pub v_ref_mps: f64,
    pub omega_ref_rps: f64,
    pub tether_stop: bool,
    pub force_ref_n: f64,
    pub v_sent_mps: f64,
    pub omega_sent_rps: f64,
}

impl DriveTick {
    pub fn odometry(&self) -> Odometry {
        Odometry {
            v_mps: self.v_meas_mps,
            yaw_rate_rps: self.yaw_rate_meas_rps,
        }
    }

    pub fn imu(&self) -> Imu {
        Imu {
            yaw_rate_rps: self.imu_yaw_rate_rps,
            pitch_rad: self.imu_pitch_rad,
            roll_rad: self.imu_roll_rad,
            accel_x_mps2: self.imu_accel_x_mps2,
        }
    }
}

/// Where a drive's log goes: the wire records drained each tick, then the
/// tick's record, with the stack's own record of the tick (for the views a
/// run log has). Times are ns since the drive started.
pub trait DriveLog {
    fn wire(&mut self, wire: Wire, t_ns: u64, bytes: &[u8]);
    fn tick(&mut self, t_ns: u64, record: &TickRecord<'_>, tick: &DriveTick);
}

/// The topic of the tick records.
pub const DRIVE_TICK_TOPIC: &str = "/drive/tick";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_off_tap_keeps_nothing_and_an_on_tap_keeps_order() {
        let off = WireTap::default();
        off.record(Wire::VcuRx, Instant::now(), b"t1");
        assert!(off.drain().is_empty());
        let on = WireTap::on();
        let t = Instant::now();
        on.record(Wire::VcuRx, t, b"a");
        on.clone().record(Wire::TetherTx, t, b"b");
        let got = on.drain();
        assert_eq!(got.len(), 2);
        assert_eq!((got[0].wire, &got[0].bytes[..]), (Wire::VcuRx, &b"a"[..]));
        assert_eq!(
            (got[1].wire, &got[1].bytes[..]),
            (Wire::TetherTx, &b"b"[..])
        );
        assert!(on.drain().is_empty());
    }

    #[test]
    fn a_tick_record_round_trips_exactly_nan_included() {
        let t = DriveTick {
            tick: 7,
            t_s: 0.7000000000000001,
            dt_s: 0.1,
            begun_ns: 700_000_123,
            scan_at_ns: Some(690_000_001),
            v_meas_mps: 0.1 + 0.2,
            yaw_rate_meas_rps: -1.0e-17,
            imu_yaw_rate_rps: std::f64::consts::PI,
            imu_pitch_rad: 2.2250738585072014e-308,
            imu_roll_rad: -0.0,
            imu_accel_x_mps2: 1.0 / 3.0,
            tether: LoggedTether::of(&TetherReport {
                force_n: f64::NAN,
                cable_length_m: 1.2345678901234567,
                at_full_travel: false,
                fault: Some(TetherFault::NanReading),
            }),
            nmea: vec!["$GPGGA,1".into()],
            acknowledge: true,
            manual_stop: false,
            tripped: false,
            state: "CRUISE".into(),
            v_ref_mps: 0.9876543210987654,
            omega_ref_rps: -0.123456789012345,
            tether_stop: false,
            force_ref_n: 4.9,
            v_sent_mps: 0.9876543210987654,
            omega_sent_rps: -0.123456789012345,
        };
        let back: DriveTick =
            serde_json::from_str(&serde_json::to_string(&t).expect("json")).expect("parse");
        for (a, b) in [
            (t.t_s, back.t_s),
            (t.v_meas_mps, back.v_meas_mps),
            (t.imu_pitch_rad, back.imu_pitch_rad),
            (t.imu_accel_x_mps2, back.imu_accel_x_mps2),
            (t.v_ref_mps, back.v_ref_mps),
            (t.omega_ref_rps, back.omega_ref_rps),
        ] {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert!(back.tether.report().force_n.is_nan());
        assert_eq!(back.tether.report().cable_length_m, 1.2345678901234567);
        assert_eq!(back.scan_at_ns, t.scan_at_ns);
    }
}
