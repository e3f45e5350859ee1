//! The drivers of the serial devices: each turns its wire into the pieces of
//! the stack's `Inputs` (the newest reading with its receive time) and sends
//! the stack's commands back.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use budde_core::control::{TetherFault, TetherMode};
use budde_core::stack::{TetherReport, TetherSetpoint};
use budde_wire::tether::{
    self as wire, TetherCommand, TetherDownlink, TetherStats, TetherUplink, UplinkDecoder,
};

use crate::latest::{Latest, Queue};
use crate::serial::{self, PortLog, Reader, Writer};
use crate::wirelog::{Wire, WireTap};

/// What the drive loop reads of the tether: the stack's report and the
/// handle button.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherReading {
    pub report: TetherReport,
    pub handle_button: bool,
}

/// The stack's view of one MCU report (docs/wire-tether.md): a failed load
/// cell reads NaN, a failed encoder or a latched fault is a tether fault.
pub fn reading_of(r: &wire::TetherReport) -> TetherReading {
    let fault = if !r.load_cell_ok {
        Some(TetherFault::NanReading)
    } else if !r.encoder_ok {
        Some(TetherFault::EncoderFault)
    } else if r.fault_latched {
        Some(TetherFault::StuckLoadCell)
    } else {
        None
    };
    TetherReading {
        report: TetherReport {
            force_n: r.force_reading_n(),
            cable_length_m: r.cable_reading_m(),
            at_full_travel: r.at_full_travel,
            fault,
        },
        handle_button: r.handle_button_pressed,
    }
}

/// The MCU's report of a tether state, the inverse of [`reading_of`] (the
/// twin's MCU and the benchmark send it): a NaN reading goes as a failed
/// sensor, a stuck load cell as a latched fault.
pub fn wire_report_of(
    r: &TetherReport,
    handle_button_pressed: bool,
    mode: TetherMode,
) -> wire::TetherReport {
    let finite_or_zero = |x: f64| if x.is_finite() { x } else { 0.0 };
    wire::TetherReport {
        force_n: finite_or_zero(r.force_n),
        cable_length_m: finite_or_zero(r.cable_length_m),
        load_cell_ok: r.force_n.is_finite() && r.fault != Some(TetherFault::NanReading),
        encoder_ok: r.cable_length_m.is_finite() && r.fault != Some(TetherFault::EncoderFault),
        at_full_travel: r.at_full_travel,
        at_min_travel: false,
        handle_button_pressed,
        fault_latched: r.fault == Some(TetherFault::StuckLoadCell),
        mode: match mode {
            TetherMode::Normal => wire::TetherMode::Normal,
            TetherMode::Stop => wire::TetherMode::Stop,
        },
    }
}

/// The wire form of the stack's tether setpoint.
pub fn command_of(setpoint: &TetherSetpoint) -> TetherCommand {
    TetherCommand {
        mode: match setpoint.mode {
            TetherMode::Normal => wire::TetherMode::Normal,
            TetherMode::Stop => wire::TetherMode::Stop,
        },
        force_setpoint_n: setpoint.force_ref_n,
    }
}

/// The Smart Tether MCU on its serial line.
#[derive(Debug)]
pub struct TetherLink {
    pub readings: Latest<TetherReading>,
    /// Rising edges of the handle button since the link started.
    pub presses: Arc<AtomicU64>,
    stats: Arc<Mutex<TetherStats>>,
    writer: Writer,
    seq: u8,
    /// The sequence number the stop sender continues from.
    stop_seq: Arc<std::sync::atomic::AtomicU8>,
    _reader: Reader,
}

/// Sends the tether MCU a STOP, from wherever the loop ends.
#[derive(Debug, Clone)]
pub struct TetherStopper {
    writer: Writer,
    seq: Arc<std::sync::atomic::AtomicU8>,
}

impl TetherStopper {
    pub fn send_stop(&self) {
        let stop = TetherCommand {
            mode: wire::TetherMode::Stop,
            force_setpoint_n: 0.0,
        };
        let seq = self.seq.fetch_add(1, Ordering::Relaxed);
        let _ = self
            .writer
            .send(&wire::encode(&TetherDownlink::Command(stop), seq));
    }
}

impl TetherLink {
    /// Opens the MCU's line; with `tap` on, its traffic is logged.
    pub fn open(path: &str, baud: u32, tap: &WireTap) -> Result<TetherLink, serialport::Error> {
        let port = serial::open(path, baud)?;
        let readings = Latest::default();
        let presses = Arc::new(AtomicU64::new(0));
        let stats = Arc::new(Mutex::new(TetherStats::default()));
        let (r, p, s) = (readings.clone(), Arc::clone(&presses), Arc::clone(&stats));
        let mut decoder = UplinkDecoder::new();
        let mut was_pressed = false;
        let log = tap.is_on().then(|| PortLog {
            tap: tap.clone(),
            rx: Wire::TetherRx,
            tx: Wire::TetherTx,
        });
        let (reader, writer) = Reader::start(port, log, move |bytes, at| {
            for frame in decoder.push(bytes) {
                if let TetherUplink::Report(report) = frame.msg {
                    let reading = reading_of(&report);
                    if reading.handle_button && !was_pressed {
                        p.fetch_add(1, Ordering::Relaxed);
                    }
                    was_pressed = reading.handle_button;
                    r.put(reading, at);
                }
            }
            *s.lock().unwrap_or_else(PoisonError::into_inner) = decoder.stats();
        })?;
        // A lone delimiter ends whatever the line held before we opened it.
        let _ = writer.send(&[0]);
        Ok(TetherLink {
            readings,
            presses,
            stats,
            writer,
            seq: 0,
            stop_seq: Arc::new(std::sync::atomic::AtomicU8::new(0)),
            _reader: reader,
        })
    }

    /// Sends the stack's setpoint.
    pub fn send(&mut self, setpoint: &TetherSetpoint) -> std::io::Result<()> {
        let frame = wire::encode(&TetherDownlink::Command(command_of(setpoint)), self.seq);
        self.seq = self.seq.wrapping_add(1);
        self.stop_seq.store(self.seq, Ordering::Relaxed);
        self.writer.send(&frame)
    }

    /// The sender of the STOP command used when the loop ends.
    pub fn stopper(&self) -> TetherStopper {
        TetherStopper {
            writer: self.writer.clone(),
            seq: Arc::clone(&self.stop_seq),
        }
    }

    pub fn stats(&self) -> TetherStats {
        *self.stats.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// Longest NMEA 0183 sentence is 82 characters; longer lines are noise.
const MAX_NMEA_LINE: usize = 120;

/// Splits a byte stream into NMEA lines, bounded: a line without an end is
/// dropped once it passes [`MAX_NMEA_LINE`].
#[derive(Debug, Default)]
pub struct NmeaLines {
    line: Vec<u8>,
    overlong: bool,
    pub dropped_lines: u64,
}

impl NmeaLines {
    pub fn push(&mut self, bytes: &[u8], mut on_line: impl FnMut(String)) {
        for &b in bytes {
            if b == b'\n' || b == b'\r' {
                if self.overlong {
                    self.dropped_lines += 1;
                } else if !self.line.is_empty() {
                    match std::str::from_utf8(&self.line) {
                        Ok(s) if s.starts_with('$') => on_line(s.to_string()),
                        _ => self.dropped_lines += 1,
                    }
                }
                self.line.clear();
                self.overlong = false;
            } else if self.line.len() >= MAX_NMEA_LINE {
                self.overlong = true;
            } else {
                self.line.push(b);
            }
        }
    }
}

/// A GNSS receiver speaking NMEA 0183 on a serial line.
#[derive(Debug)]
pub struct GnssLink {
    pub sentences: Queue<String>,
    pub last_at: Latest<()>,
    pub dropped_lines: Arc<AtomicU64>,
    _reader: Reader,
    _writer: Writer,
}

impl GnssLink {
    /// Opens the receiver's line; with `tap` on, what it sends is logged.
    pub fn open(path: &str, baud: u32, tap: &WireTap) -> Result<GnssLink, serialport::Error> {
        let port = serial::open(path, baud)?;
        // A receiver sends a few sentences per fix; 64 is seconds of them.
        let sentences = Queue::new(64);
        let last_at = Latest::default();
        let dropped_lines = Arc::new(AtomicU64::new(0));
        let (q, l, d) = (
            sentences.clone(),
            last_at.clone(),
            Arc::clone(&dropped_lines),
        );
        let mut lines = NmeaLines::default();
        let log = tap.is_on().then(|| PortLog {
            tap: tap.clone(),
            rx: Wire::GnssRx,
            tx: Wire::GnssRx,
        });
        let (reader, writer) = Reader::start(port, log, move |bytes, at| {
            lines.push(bytes, |s| {
                q.push(s);
                l.put((), at);
            });
            d.store(lines.dropped_lines, Ordering::Relaxed);
        })?;
        Ok(GnssLink {
            sentences,
            last_at,
            dropped_lines,
            _reader: reader,
            _writer: writer,
        })
    }
}

/// The time of `at` on the loop's clock, s.
pub fn since(start: Instant, at: Instant) -> f64 {
    at.saturating_duration_since(start).as_secs_f64()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nmea_lines_are_split_and_bounded() {
        let mut l = NmeaLines::default();
        let mut got = Vec::new();
        l.push(b"$GPGGA,1,2*00\r\n$GPR", |s| got.push(s));
        l.push(b"MC,3*11\r\ngarbage\n", |s| got.push(s));
        l.push(&[b'$'; 500], |s| got.push(s));
        l.push(b"\n$GPGGA,ok*00\n", |s| got.push(s));
        assert_eq!(got, vec!["$GPGGA,1,2*00", "$GPRMC,3*11", "$GPGGA,ok*00"]);
        assert_eq!(l.dropped_lines, 2);
    }

    #[test]
    fn a_failed_load_cell_reads_nan_and_faults() {
        let r = wire::TetherReport {
            force_n: 3.0,
            cable_length_m: 1.2,
            load_cell_ok: false,
            encoder_ok: true,
            at_full_travel: false,
            at_min_travel: false,
            handle_button_pressed: true,
            fault_latched: false,
            mode: wire::TetherMode::Normal,
        };
        let got = reading_of(&r);
        assert!(got.report.force_n.is_nan());
        assert_eq!(got.report.fault, Some(TetherFault::NanReading));
        assert!(got.handle_button);
        let ok = reading_of(&wire::TetherReport {
            load_cell_ok: true,
            ..r
        });
        assert_eq!(ok.report.force_n, 3.0);
        assert_eq!(ok.report.fault, None);
    }
}
