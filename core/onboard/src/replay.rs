//! Drive logs read back (docs/onboard.md, "The drive log"): the LiDAR
//! datagrams go through the driver's rotation assembler again, in the order
//! the driver took them; each tick record gives what the tick took of the
//! other devices. [`read_log`] yields those events; [`replay`] ticks a stack
//! on them and compares every command, bit for bit, with the one the drive
//! sent. A malformed log is an error, never a panic (fuzzed,
//! tests/tests/fuzz_parsers.rs).

use std::collections::BTreeMap;
use std::ops::ControlFlow;

use budde_core::control::TetherMode;
use budde_core::perception::RangeImage;
use budde_core::stack::{Buttons, Inputs, Stack};
use serde::Serialize;

use crate::lidar::RotationAssembler;
use crate::wirelog::{DRIVE_TICK_TOPIC, DriveTick, Wire};

/// What a drive log holds, in order.
#[derive(Debug)]
pub enum LogEvent {
    /// A rotation, complete at the receive time of its last datagram.
    Rotation {
        at_ns: u64,
        scan: RangeImage,
    },
    Tick(DriveTick),
}

/// The MCAP magic that opens and closes a file.
const MAGIC: &[u8] = b"\x89MCAP0\r\n";
const OP_CHANNEL: u8 = 0x04;
const OP_MESSAGE: u8 = 0x05;
const OP_CHUNK: u8 = 0x06;
/// The largest chunk a log may hold once decompressed, bytes (the drive's
/// writer makes chunks of about a megabyte).
const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// A little-endian integer of `N` bytes at `at`, if there are that many.
fn le<const N: usize>(b: &[u8], at: usize) -> Option<u64> {
    let bytes: [u8; N] = b.get(at..at.checked_add(N)?)?.try_into().ok()?;
    let mut v = 0u64;
    for (i, x) in bytes.iter().enumerate() {
        v |= u64::from(*x) << (8 * i);
    }
    Some(v)
}

/// The `len`-prefixed (u32) bytes at `at`, and where they end.
fn prefixed(b: &[u8], at: usize) -> Option<(&[u8], usize)> {
    let len = usize::try_from(le::<4>(b, at)?).ok()?;
    let start = at.checked_add(4)?;
    let end = start.checked_add(len)?;
    Some((b.get(start..end)?, end))
}

/// What a walk over records does with each (opcode, content).
type OnRecord<'a> = dyn FnMut(u8, &[u8]) -> Result<ControlFlow<()>, String> + 'a;
/// What a walk over messages does with each (topic, log time, data).
type OnMessage<'a> = dyn FnMut(&str, u64, &[u8]) -> ControlFlow<()> + 'a;

/// Walks `b`, a run of records (opcode u8, length u64, content), handing
/// each to `on`; an error when the framing does not hold.
fn each_record(mut b: &[u8], on: &mut OnRecord<'_>) -> Result<ControlFlow<()>, String> {
    while !b.is_empty() {
        let (Some(&op), Some(len)) = (b.first(), le::<8>(b, 1)) else {
            return Err("a record is cut short".into());
        };
        let end = usize::try_from(len)
            .ok()
            .and_then(|l| l.checked_add(9))
            .filter(|&e| e <= b.len())
            .ok_or_else(|| {
                format!("a record (opcode {op:#04x}) claims {len} bytes, more than are left")
            })?;
        if on(op, &b[9..end])?.is_break() {
            return Ok(ControlFlow::Break(()));
        }
        b = &b[end..];
    }
    Ok(ControlFlow::Continue(()))
}

/// Every message of an MCAP file, in file order, with its channel's topic
/// and its log time. Written by hand over the format's records (Channel,
/// Message and Chunk; the rest skipped) rather than with the `mcap` crate's
/// reader: version 0.26 overflows on an uncompressed chunk whose inner
/// record claims more than the chunk holds, and allocates whatever a
/// corrupt compressed chunk claims (both found by this project's fuzzing).
/// Here every length is checked against the bytes there are, and a chunk is
/// decompressed into at most the size its header claims, itself at most
/// [`MAX_CHUNK_BYTES`]. Chunks are uncompressed or zstd (what the drive's
/// writer makes); lz4 chunks are refused.
fn each_message(bytes: &[u8], on: &mut OnMessage<'_>) -> Result<(), String> {
    if bytes.len() < 2 * MAGIC.len() || !bytes.starts_with(MAGIC) || !bytes.ends_with(MAGIC) {
        return Err("not an MCAP file (no MCAP magic at its start and end)".into());
    }
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut record = |op: u8, c: &[u8]| -> Result<ControlFlow<()>, String> {
        match op {
            OP_CHANNEL => {
                let bad = || "a channel record is cut short".to_string();
                let id = le::<2>(c, 0).ok_or_else(bad)? as u16;
                let (topic, _) = prefixed(c, 4).ok_or_else(bad)?;
                topics.insert(id, String::from_utf8_lossy(topic).into_owned());
                Ok(ControlFlow::Continue(()))
            }
            OP_MESSAGE => {
                let bad = || "a message record is cut short".to_string();
                let channel = le::<2>(c, 0).ok_or_else(bad)? as u16;
                let log_time = le::<8>(c, 6).ok_or_else(bad)?;
                let data = c.get(22..).ok_or_else(bad)?;
                let topic = topics
                    .get(&channel)
                    .ok_or_else(|| format!("a message on channel {channel}, never declared"))?;
                Ok(on(topic, log_time, data))
            }
            _ => Ok(ControlFlow::Continue(())),
        }
    };
    let body = &bytes[MAGIC.len()..bytes.len() - MAGIC.len()];
    // A break is the consumer's: it has read enough.
    let _ = each_record(body, &mut |op, c| {
        if op != OP_CHUNK {
            return record(op, c);
        }
        // start u64, end u64, uncompressed size u64, crc u32, compression
        // (u32-prefixed text), records (u64-prefixed bytes).
        let bad = || "a chunk's header is cut short".to_string();
        let size = le::<8>(c, 16).ok_or_else(bad)?;
        let (compression, at) = prefixed(c, 28).ok_or_else(bad)?;
        let rlen = le::<8>(c, at).ok_or_else(bad)?;
        let inner = usize::try_from(rlen)
            .ok()
            .and_then(|r| r.checked_add(at + 8))
            .and_then(|end| c.get(at + 8..end))
            .ok_or_else(|| format!("a chunk claims {rlen} bytes of records, more than it holds"))?;
        if size > MAX_CHUNK_BYTES {
            return Err(format!(
                "a chunk claims {size} bytes decompressed, above the limit of {MAX_CHUNK_BYTES}"
            ));
        }
        let decompressed;
        let records = match compression {
            b"" => inner,
            b"zstd" => {
                decompressed = zstd::bulk::decompress(inner, size as usize)
                    .map_err(|e| format!("a zstd chunk does not decompress: {e}"))?;
                &decompressed[..]
            }
            other => {
                return Err(format!(
                    "a chunk is compressed with `{}`; drive logs are uncompressed or zstd",
                    String::from_utf8_lossy(other)
                ));
            }
        };
        each_record(records, &mut record)
    })?;
    Ok(())
}

/// Reads the events of a drive log (its bytes, MCAP), handing each to `on`
/// until it breaks; `sensor_height_m` is the robot's LiDAR height. Returns
/// the tick records read.
pub fn read_log(
    bytes: &[u8],
    sensor_height_m: f64,
    mut on: impl FnMut(LogEvent) -> ControlFlow<()>,
) -> Result<u64, String> {
    let mut assembler = RotationAssembler::new(sensor_height_m);
    let mut ticks = 0;
    let mut failure = None;
    each_message(bytes, &mut |topic, log_time, data| {
        let event = if topic == Wire::LidarMsop.topic() {
            match assembler.push_msop(data) {
                Some(scan) => LogEvent::Rotation {
                    at_ns: log_time,
                    scan,
                },
                None => return ControlFlow::Continue(()),
            }
        } else if topic == Wire::LidarDifop.topic() {
            assembler.push_difop(data);
            return ControlFlow::Continue(());
        } else if topic == DRIVE_TICK_TOPIC {
            match serde_json::from_slice(data) {
                Ok(t) => {
                    ticks += 1;
                    LogEvent::Tick(t)
                }
                Err(e) => {
                    failure = Some(format!("a tick record does not read: {e}"));
                    return ControlFlow::Break(());
                }
            }
        } else {
            return ControlFlow::Continue(());
        };
        on(event)
    })?;
    if let Some(why) = failure {
        return Err(why);
    }
    Ok(ticks)
}

/// The first difference between the drive and its replay.
#[derive(Debug, Clone, Serialize)]
pub struct Divergence {
    pub tick: u64,
    pub t_s: f64,
    pub what: String,
    pub logged: String,
    pub replayed: String,
}

/// What a replay found.
#[derive(Debug, Clone, Serialize)]
pub struct ReplaySummary {
    pub ticks: u64,
    pub rotations: u64,
    pub identical: bool,
    pub divergence: Option<Divergence>,
}

/// Replays the log `bytes` on `stack`; `sensor_height_m` is the robot's
/// LiDAR height.
pub fn replay(
    stack: &mut Stack,
    sensor_height_m: f64,
    bytes: &[u8],
) -> Result<ReplaySummary, String> {
    // Rotations by the receive time of their last datagram, until a tick takes them.
    let mut rotations = BTreeMap::new();
    let mut out = ReplaySummary {
        ticks: 0,
        rotations: 0,
        identical: true,
        divergence: None,
    };
    let mut failure = None;
    read_log(bytes, sensor_height_m, |event| {
        let t = match event {
            LogEvent::Rotation { at_ns, scan } => {
                rotations.insert(at_ns, scan);
                out.rotations += 1;
                return ControlFlow::Continue(());
            }
            LogEvent::Tick(t) => t,
        };
        let mut scan = match t.scan_at_ns {
            Some(at) => match rotations.remove(&at) {
                Some(s) => Some(s),
                None => {
                    failure = Some(format!(
                        "tick {} took a rotation completed at {at} ns that the datagrams do not give",
                        t.tick
                    ));
                    return ControlFlow::Break(());
                }
            },
            None => None,
        };
        // Older rotations were never taken (the drive took the newest).
        if let Some(at) = t.scan_at_ns {
            rotations.retain(|&k, _| k > at);
        }
        let imu = t.imu();
        if let Some(s) = scan.as_mut() {
            s.col_pitch_rad.fill(imu.pitch_rad);
            s.col_roll_rad.fill(imu.roll_rad);
        }
        let inputs = Inputs {
            t_s: t.t_s,
            scan,
            odometry: t.odometry(),
            imu,
            nmea: t.nmea.clone(),
            tether: t.tether.report(),
            buttons: Buttons {
                acknowledge: t.acknowledge,
                manual_stop: t.manual_stop,
            },
        };
        let o = stack.tick(&inputs, t.dt_s);
        let (v, w) = if t.tripped {
            (0.0, 0.0)
        } else {
            (o.v_ref_mps, o.omega_ref_rps)
        };
        let stop = t.tripped || o.tether.mode == TetherMode::Stop;
        let float = |x: f64| format!("{x:?}");
        let checks = [
            ("state", t.state.clone(), o.state.paper_name().to_string()),
            ("v_ref_mps", float(t.v_ref_mps), float(o.v_ref_mps)),
            (
                "omega_ref_rps",
                float(t.omega_ref_rps),
                float(o.omega_ref_rps),
            ),
            ("v_sent_mps", float(t.v_sent_mps), float(v)),
            ("omega_sent_rps", float(t.omega_sent_rps), float(w)),
            ("tether_stop", t.tether_stop.to_string(), stop.to_string()),
            (
                "force_ref_n",
                float(t.force_ref_n),
                float(o.tether.force_ref_n),
            ),
        ];
        out.ticks += 1;
        // `{:?}` of an f64 is its shortest exact form: equal strings are equal bits.
        if let Some((what, logged, replayed)) = checks.into_iter().find(|c| c.1 != c.2) {
            out.identical = false;
            out.divergence = Some(Divergence {
                tick: t.tick,
                t_s: t.t_s,
                what: what.to_string(),
                logged,
                replayed,
            });
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    })?;
    if let Some(why) = failure {
        return Err(why);
    }
    if out.ticks == 0 {
        return Err("it holds no tick records".into());
    }
    Ok(out)
}
