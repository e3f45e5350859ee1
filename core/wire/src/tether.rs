//! The smart tether MCU's serial protocol (docs/wire-tether.md): COBS-framed,
//! CRC-16 protected binary messages between the winch MCU and the navigation
//! computer over a 115200 baud 8N1 line. A pure codec, no I/O.
//!
//! On the wire each frame is `COBS([msg_id][seq][payload…][crc16 LE])`
//! followed by one `0x00` delimiter. The CRC is CRC-16/CCITT-FALSE over
//! `msg_id`, `seq` and the payload. Every message id has one fixed payload
//! length; all multi-byte fields are little-endian.
//!
//! - MCU → host ([`TetherUplink`]): a [`TetherReport`] at 100 Hz, and a
//!   [`FaultCode`] when a fault happens.
//! - Host → MCU ([`TetherDownlink`]): a [`TetherCommand`] every 0.1 s. The
//!   MCU goes to STOP on its own when no valid command has arrived for
//!   [`COMMAND_WATCHDOG_S`] (0.2 s).
//!
//! [`encode`] makes one complete frame; a [`TetherDecoder`] takes the byte
//! stream in chunks of any size, returns the messages with their sequence
//! numbers and counts what it threw away ([`TetherStats`]). It never panics
//! and never buffers more than [`MAX_FRAME_LEN`] bytes, whatever it is fed.
//!
//! Host-side values are SI `f64` (like `budde_core`'s tether model); the wire
//! holds fixed-point integers. Converting to the wire rounds to the nearest
//! step and saturates at the ends of the field's range (a NaN becomes 0, an
//! infinity the matching end), so a value never wraps.
//!
//! A driver sends one lone `0x00` after opening the port (and the MCU after
//! its reset), so that whatever half frame or noise the other end holds is
//! closed off and the first real frame is not lost with it.

use std::marker::PhantomData;

/// Baud rate of the tether serial line (8 data bits, no parity, 1 stop bit).
pub const BAUD_RATE: u32 = 115_200;
/// The MCU sends a [`TetherReport`] every 0.01 s (100 Hz).
pub const REPORT_PERIOD_S: f64 = 0.01;
/// The host sends a [`TetherCommand`] every 0.1 s (10 Hz).
pub const COMMAND_PERIOD_S: f64 = 0.1;
/// With no valid [`TetherCommand`] for this long the MCU goes to STOP on its
/// own and sends [`FaultCode::CommandWatchdog`]. Two command periods: one
/// lost command is tolerated, two are not.
pub const COMMAND_WATCHDOG_S: f64 = 0.2;

/// Longest COBS-encoded frame (the bytes between two `0x00` delimiters) a
/// [`TetherDecoder`] accepts; longer runs are dropped as a framing error and
/// the decoder resynchronises at the next `0x00`. The longest frame in use
/// ([`TetherReport`]) is 12 bytes; the rest is room for later messages.
pub const MAX_FRAME_LEN: usize = 64;

/// Message id of [`TetherUplink::Report`] (MCU → host).
pub const ID_REPORT: u8 = 0x01;
/// Message id of [`TetherUplink::Fault`] (MCU → host).
pub const ID_FAULT: u8 = 0x02;
/// Message id of [`TetherDownlink::Command`] (host → MCU). Host-to-MCU ids
/// have the top bit set, so a frame sent the wrong way (a loop-back or a
/// crossed cable) is an unknown id, never a message.
pub const ID_COMMAND: u8 = 0x81;

/// Payload bytes of a [`TetherReport`]: force i32, cable length u16, status u8.
pub const REPORT_PAYLOAD_LEN: usize = 7;
/// Payload bytes of a fault: one fault code.
pub const FAULT_PAYLOAD_LEN: usize = 1;
/// Payload bytes of a [`TetherCommand`]: mode u8, force setpoint u16.
pub const COMMAND_PAYLOAD_LEN: usize = 3;

/// Bytes of a decoded frame besides the payload: msg id, seq, CRC (2).
const FRAME_OVERHEAD: usize = 4;

/// Report status bit 0: the load cell reads (force_mn is valid).
pub const STATUS_LOAD_CELL_OK: u8 = 1 << 0;
/// Report status bit 1: the cable encoder reads (cable_mm is valid).
pub const STATUS_ENCODER_OK: u8 = 1 << 1;
/// Report status bit 2: the winch is at its maximum pay-out.
pub const STATUS_AT_FULL_TRAVEL: u8 = 1 << 2;
/// Report status bit 3: the cable is fully reeled in.
pub const STATUS_AT_MIN_TRAVEL: u8 = 1 << 3;
/// Report status bit 4: the handle's button is pressed.
pub const STATUS_HANDLE_BUTTON: u8 = 1 << 4;
/// Report status bit 5: the MCU is in STOP (clear: NORMAL).
pub const STATUS_MODE_STOP: u8 = 1 << 5;
/// Report status bit 6: a latched fault is active (see [`FaultCode`]).
pub const STATUS_FAULT_LATCHED: u8 = 1 << 6;

/// Force resolution on the wire: 1 mN (i32, −2 147 483.648 to +2 147 483.647 N).
pub const FORCE_RESOLUTION_N: f64 = 0.001;
/// Cable-length resolution on the wire: 1 mm (u16, 0 to 65.535 m).
pub const CABLE_LENGTH_RESOLUTION_M: f64 = 0.001;
/// Force-setpoint resolution on the wire: 0.01 N (u16, 0 to 655.35 N).
pub const FORCE_SETPOINT_RESOLUTION_N: f64 = 0.01;

/// The winch's mode. NORMAL keeps the handle force at the setpoint; STOP
/// holds the cable length (the hold slips above a force limit, see
/// docs/tether.md). Mirrors `budde_core`'s `TetherMode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TetherMode {
    /// Keep the handle force at the commanded setpoint.
    Normal,
    /// Hold the cable length.
    Stop,
}

/// One 100 Hz report from the MCU (id [`ID_REPORT`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherReport {
    /// Cable tension from the load cell, newtons, positive when the handle
    /// pulls on the cable. Wire: i32 millinewtons, 1 mN resolution,
    /// −2 147 483.648 to +2 147 483.647 N.
    /// Meaningless when `load_cell_ok` is false (the MCU then sends 0); a
    /// failed or NaN reading is signalled only by that flag. See
    /// [`TetherReport::force_reading_n`].
    pub force_n: f64,
    /// Cable paid out, metres, from the reel encoder. Wire: u16 millimetres,
    /// 1 mm resolution, 0 to 65.535 m. Meaningless when `encoder_ok` is false.
    pub cable_length_m: f64,
    /// Status bit 0: the load cell gives a valid reading.
    pub load_cell_ok: bool,
    /// Status bit 1: the encoder gives a valid reading.
    pub encoder_ok: bool,
    /// Status bit 2: the winch is at its maximum pay-out.
    pub at_full_travel: bool,
    /// Status bit 3: the cable is fully reeled in.
    pub at_min_travel: bool,
    /// Status bit 4: the handle's button is pressed.
    pub handle_button_pressed: bool,
    /// Status bit 6: a latched fault is active, so a lost [`FaultCode`]
    /// frame is still seen in the next report.
    pub fault_latched: bool,
    /// Status bit 5: the mode the MCU is in (its acknowledgement of the
    /// last command, or STOP after its watchdog or a fault).
    pub mode: TetherMode,
}

impl TetherReport {
    /// The force in newtons, or NaN when the load cell is flagged failed:
    /// the form `budde_core`'s tether model reads.
    pub fn force_reading_n(&self) -> f64 {
        if self.load_cell_ok {
            self.force_n
        } else {
            f64::NAN
        }
    }

    /// The cable length in metres, or NaN when the encoder is flagged failed.
    pub fn cable_reading_m(&self) -> f64 {
        if self.encoder_ok {
            self.cable_length_m
        } else {
            f64::NAN
        }
    }

    fn status_byte(&self) -> u8 {
        let bit = |on: bool, mask: u8| if on { mask } else { 0 };
        bit(self.load_cell_ok, STATUS_LOAD_CELL_OK)
            | bit(self.encoder_ok, STATUS_ENCODER_OK)
            | bit(self.at_full_travel, STATUS_AT_FULL_TRAVEL)
            | bit(self.at_min_travel, STATUS_AT_MIN_TRAVEL)
            | bit(self.handle_button_pressed, STATUS_HANDLE_BUTTON)
            | bit(self.mode == TetherMode::Stop, STATUS_MODE_STOP)
            | bit(self.fault_latched, STATUS_FAULT_LATCHED)
    }
}

/// What a fault frame (id [`ID_FAULT`]) reports. The MCU sends one frame when
/// a fault happens; the report's `fault_latched` bit stays set while a
/// latched fault lasts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaultCode {
    /// Code 0x01: the load cell failed (NaN, out of range or stuck).
    /// Latched until the MCU is reset; the MCU holds the reel (STOP).
    LoadCell,
    /// Code 0x02: the cable encoder failed (no signal or an impossible
    /// jump). Latched until the MCU is reset; STOP.
    Encoder,
    /// Code 0x03: the winch motor's current exceeded its limit; the MCU cut
    /// the drive. Latched until the MCU is reset; STOP.
    MotorOverCurrent,
    /// Code 0x04: no valid command for [`COMMAND_WATCHDOG_S`]; the MCU went
    /// to STOP. Not latched: the next valid command is obeyed.
    CommandWatchdog,
    /// A code this build does not know (a newer firmware's, or 0x00 or
    /// 0x05–0xFF). Kept so that a fault is never dropped; treat it as
    /// latched. Encoding `Other(c)` with a known `c` gives that known fault.
    Other(u8),
}

impl FaultCode {
    /// The code's byte on the wire.
    pub fn code(self) -> u8 {
        match self {
            Self::LoadCell => 0x01,
            Self::Encoder => 0x02,
            Self::MotorOverCurrent => 0x03,
            Self::CommandWatchdog => 0x04,
            Self::Other(c) => c,
        }
    }

    /// The fault a wire byte stands for (unknown codes as [`FaultCode::Other`]).
    pub fn from_code(code: u8) -> Self {
        match code {
            0x01 => Self::LoadCell,
            0x02 => Self::Encoder,
            0x03 => Self::MotorOverCurrent,
            0x04 => Self::CommandWatchdog,
            c => Self::Other(c),
        }
    }
}

/// A message from the MCU to the host.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TetherUplink {
    /// The 100 Hz report (id [`ID_REPORT`]).
    Report(TetherReport),
    /// A fault as it happens (id [`ID_FAULT`]).
    Fault(FaultCode),
}

impl From<TetherReport> for TetherUplink {
    fn from(report: TetherReport) -> Self {
        Self::Report(report)
    }
}

impl From<FaultCode> for TetherUplink {
    fn from(code: FaultCode) -> Self {
        Self::Fault(code)
    }
}

/// The host's command to the MCU (id [`ID_COMMAND`]), sent every
/// [`COMMAND_PERIOD_S`]. Without a valid one for [`COMMAND_WATCHDOG_S`] the
/// MCU goes to STOP on its own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherCommand {
    /// The mode to be in. Wire: u8, 0x00 NORMAL, 0x01 STOP; any other value
    /// makes the frame invalid (counted in `bad_values`, not obeyed).
    pub mode: TetherMode,
    /// Handle-force setpoint for NORMAL, newtons. Wire: u16 centinewtons,
    /// 0.01 N resolution, 0 to 655.35 N; negative or NaN values go as 0.
    pub force_setpoint_n: f64,
}

/// A message from the host to the MCU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TetherDownlink {
    /// The 10 Hz command (id [`ID_COMMAND`]).
    Command(TetherCommand),
}

impl From<TetherCommand> for TetherDownlink {
    fn from(command: TetherCommand) -> Self {
        Self::Command(command)
    }
}

/// A decoded message with the sequence number its frame carried.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherFrame<M> {
    /// The sender's frame counter: +1 (wrapping) per frame sent in that
    /// direction, whatever the message.
    pub seq: u8,
    /// The message.
    pub msg: M,
}

/// Why one frame was thrown away.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// The bytes between two delimiters are not valid COBS.
    #[error("invalid COBS encoding")]
    Cobs,
    /// More than [`MAX_FRAME_LEN`] bytes without a delimiter.
    #[error("frame longer than {MAX_FRAME_LEN} bytes")]
    Oversize,
    /// Decoded, the frame is too short to hold id, seq and CRC.
    #[error("frame of {len} bytes is too short")]
    TooShort {
        /// Decoded length.
        len: usize,
    },
    /// The CRC does not match.
    #[error("CRC mismatch: computed {computed:#06x}, received {received:#06x}")]
    Crc {
        /// CRC of the received id, seq and payload.
        computed: u16,
        /// CRC the frame carried.
        received: u16,
    },
    /// A message id not defined for this direction.
    #[error("unknown message id {0:#04x}")]
    UnknownId(u8),
    /// A known id with the wrong payload length.
    #[error("message id {id:#04x}: payload of {len} bytes, expected {expected}")]
    BadLength {
        /// Message id.
        id: u8,
        /// Payload length received.
        len: usize,
        /// Payload length defined for the id.
        expected: usize,
    },
    /// A field holds a value the protocol does not define.
    #[error("message id {id:#04x}: invalid {field}")]
    BadValue {
        /// Message id.
        id: u8,
        /// Which field.
        field: &'static str,
    },
}

/// A message type of one direction of the tether line: how it maps to a
/// message id and a fixed-length payload. Implemented by [`TetherUplink`]
/// and [`TetherDownlink`].
pub trait TetherMessage: Sized {
    /// The message's id byte.
    fn msg_id(&self) -> u8;
    /// Appends the payload (little-endian fields) to `out`.
    fn write_payload(&self, out: &mut Vec<u8>);
    /// Parses a payload received under `id` (the CRC already checked).
    /// Errors: [`FrameError::UnknownId`], [`FrameError::BadLength`] or
    /// [`FrameError::BadValue`].
    fn parse(id: u8, payload: &[u8]) -> Result<Self, FrameError>;
}

fn expect_len<const N: usize>(id: u8, payload: &[u8]) -> Result<[u8; N], FrameError> {
    payload.try_into().map_err(|_| FrameError::BadLength {
        id,
        len: payload.len(),
        expected: N,
    })
}

/// Newtons to i32 millinewtons: rounded, saturating, NaN as 0.
fn force_to_mn(force_n: f64) -> i32 {
    // `as` from float saturates at the integer's range and maps NaN to 0.
    (force_n * 1000.0).round() as i32
}

/// Metres to u16 millimetres: rounded, saturating (negative as 0), NaN as 0.
fn length_to_mm(length_m: f64) -> u16 {
    (length_m * 1000.0).round() as u16
}

/// Newtons to u16 centinewtons: rounded, saturating (negative as 0), NaN as 0.
fn setpoint_to_cn(force_n: f64) -> u16 {
    (force_n * 100.0).round() as u16
}

impl TetherMessage for TetherUplink {
    fn msg_id(&self) -> u8 {
        match self {
            Self::Report(_) => ID_REPORT,
            Self::Fault(_) => ID_FAULT,
        }
    }

    fn write_payload(&self, out: &mut Vec<u8>) {
        match self {
            Self::Report(r) => {
                out.extend_from_slice(&force_to_mn(r.force_n).to_le_bytes());
                out.extend_from_slice(&length_to_mm(r.cable_length_m).to_le_bytes());
                out.push(r.status_byte());
            }
            Self::Fault(code) => out.push(code.code()),
        }
    }

    fn parse(id: u8, payload: &[u8]) -> Result<Self, FrameError> {
        match id {
            ID_REPORT => {
                let [f0, f1, f2, f3, l0, l1, status] =
                    expect_len::<REPORT_PAYLOAD_LEN>(id, payload)?;
                let force_mn = i32::from_le_bytes([f0, f1, f2, f3]);
                let cable_mm = u16::from_le_bytes([l0, l1]);
                // Bit 7 is reserved: sent as 0, ignored here so that a later
                // firmware may use it without breaking this host.
                let on = |mask: u8| status & mask != 0;
                Ok(Self::Report(TetherReport {
                    force_n: f64::from(force_mn) / 1000.0,
                    cable_length_m: f64::from(cable_mm) / 1000.0,
                    load_cell_ok: on(STATUS_LOAD_CELL_OK),
                    encoder_ok: on(STATUS_ENCODER_OK),
                    at_full_travel: on(STATUS_AT_FULL_TRAVEL),
                    at_min_travel: on(STATUS_AT_MIN_TRAVEL),
                    handle_button_pressed: on(STATUS_HANDLE_BUTTON),
                    fault_latched: on(STATUS_FAULT_LATCHED),
                    mode: if on(STATUS_MODE_STOP) {
                        TetherMode::Stop
                    } else {
                        TetherMode::Normal
                    },
                }))
            }
            ID_FAULT => {
                let [code] = expect_len::<FAULT_PAYLOAD_LEN>(id, payload)?;
                Ok(Self::Fault(FaultCode::from_code(code)))
            }
            _ => Err(FrameError::UnknownId(id)),
        }
    }
}

impl TetherMessage for TetherDownlink {
    fn msg_id(&self) -> u8 {
        match self {
            Self::Command(_) => ID_COMMAND,
        }
    }

    fn write_payload(&self, out: &mut Vec<u8>) {
        match self {
            Self::Command(c) => {
                out.push(match c.mode {
                    TetherMode::Normal => 0x00,
                    TetherMode::Stop => 0x01,
                });
                out.extend_from_slice(&setpoint_to_cn(c.force_setpoint_n).to_le_bytes());
            }
        }
    }

    fn parse(id: u8, payload: &[u8]) -> Result<Self, FrameError> {
        match id {
            ID_COMMAND => {
                let [mode, s0, s1] = expect_len::<COMMAND_PAYLOAD_LEN>(id, payload)?;
                // The mode is a value, not a bit field: a command the MCU
                // would have to guess at is no command (the watchdog runs on).
                let mode = match mode {
                    0x00 => TetherMode::Normal,
                    0x01 => TetherMode::Stop,
                    _ => return Err(FrameError::BadValue { id, field: "mode" }),
                };
                Ok(Self::Command(TetherCommand {
                    mode,
                    force_setpoint_n: f64::from(u16::from_le_bytes([s0, s1])) / 100.0,
                }))
            }
            _ => Err(FrameError::UnknownId(id)),
        }
    }
}

/// CRC-16/CCITT-FALSE: polynomial 0x1021, initial value 0xFFFF, no input or
/// output reflection, no final XOR. Check value: `"123456789"` → 0x29B1.
pub fn crc16_ccitt_false(data: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &byte in data {
        crc ^= u16::from(byte) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

// COBS (Cheshire & Baker, "Consistent Overhead Byte Stuffing", 1999) by hand:
// it is some 40 lines and not worth a dependency. Each block is a code byte
// `c` (1..=0xFF) and `c - 1` non-zero data bytes; a block with `c < 0xFF`
// stands for its data and a 0x00, except at the very end of the frame. So
// the encoded bytes hold no 0x00, which is left free as the frame delimiter.

/// COBS-encodes `data` onto `out` (no delimiter). The result holds no 0x00
/// and is at most `data.len() + 1 + data.len() / 254` bytes.
pub fn cobs_encode(data: &[u8], out: &mut Vec<u8>) {
    let mut code_at = out.len();
    out.push(0);
    let mut code: u8 = 1;
    // After a full block (254 data bytes) the next block is opened only if
    // data follows: then 254 non-zero bytes encode as 0xFF and the bytes.
    let mut open = true;
    for &byte in data {
        if !open {
            code_at = out.len();
            out.push(0);
            code = 1;
            open = true;
        }
        if byte == 0 {
            out[code_at] = code;
            code_at = out.len();
            out.push(0);
            code = 1;
        } else {
            out.push(byte);
            code += 1;
            if code == 0xFF {
                out[code_at] = code;
                open = false;
            }
        }
    }
    if open {
        out[code_at] = code;
    }
}

/// COBS-decodes one frame (without its delimiter) onto `out`. Errors (and
/// leaves `out` partly written) if the frame is empty, holds a 0x00 or a
/// code byte points past its end.
pub fn cobs_decode(encoded: &[u8], out: &mut Vec<u8>) -> Result<(), FrameError> {
    if encoded.is_empty() {
        return Err(FrameError::Cobs);
    }
    let mut rest = encoded;
    while let Some((&code, tail)) = rest.split_first() {
        if code == 0 {
            return Err(FrameError::Cobs);
        }
        let run = usize::from(code) - 1;
        let (block, after) = tail.split_at_checked(run).ok_or(FrameError::Cobs)?;
        if block.contains(&0) {
            return Err(FrameError::Cobs);
        }
        out.extend_from_slice(block);
        rest = after;
        if code != 0xFF && !rest.is_empty() {
            out.push(0);
        }
    }
    Ok(())
}

/// Appends one complete frame for `msg` with sequence number `seq` to `out`:
/// COBS of `[id][seq][payload][crc16 LE]`, then the 0x00 delimiter.
pub fn encode_into<M: TetherMessage>(msg: &M, seq: u8, out: &mut Vec<u8>) {
    let mut raw = Vec::with_capacity(FRAME_OVERHEAD + REPORT_PAYLOAD_LEN);
    raw.push(msg.msg_id());
    raw.push(seq);
    msg.write_payload(&mut raw);
    let crc = crc16_ccitt_false(&raw);
    raw.extend_from_slice(&crc.to_le_bytes());
    cobs_encode(&raw, out);
    out.push(0);
}

/// One complete frame for `msg` with sequence number `seq`, ending with the
/// 0x00 delimiter.
pub fn encode<M: TetherMessage>(msg: &M, seq: u8) -> Vec<u8> {
    let mut out = Vec::with_capacity(MAX_FRAME_LEN);
    encode_into(msg, seq, &mut out);
    out
}

/// Decodes one frame given without its 0x00 delimiter, checking COBS, length,
/// CRC, id, payload length and values, in that order.
pub fn decode_frame<M: TetherMessage>(encoded: &[u8]) -> Result<TetherFrame<M>, FrameError> {
    let mut scratch = Vec::with_capacity(encoded.len());
    decode_with(encoded, &mut scratch)
}

fn decode_with<M: TetherMessage>(
    encoded: &[u8],
    scratch: &mut Vec<u8>,
) -> Result<TetherFrame<M>, FrameError> {
    if encoded.len() > MAX_FRAME_LEN {
        return Err(FrameError::Oversize);
    }
    scratch.clear();
    cobs_decode(encoded, scratch)?;
    let len = scratch.len();
    let Some((body, crc)) = scratch.split_last_chunk::<2>() else {
        return Err(FrameError::TooShort { len });
    };
    let [id, seq, payload @ ..] = body else {
        return Err(FrameError::TooShort { len });
    };
    let received = u16::from_le_bytes(*crc);
    let computed = crc16_ccitt_false(body);
    if computed != received {
        return Err(FrameError::Crc { computed, received });
    }
    Ok(TetherFrame {
        seq: *seq,
        msg: M::parse(*id, payload)?,
    })
}

/// What a [`TetherDecoder`] has seen. Every run of bytes ended by a 0x00 is
/// counted once: in `frames_ok` or in one of the error counters. Empty
/// frames (0x00 right after 0x00) are padding and not counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TetherStats {
    /// Frames decoded into a message.
    pub frames_ok: u64,
    /// Frames whose CRC did not match.
    pub crc_errors: u64,
    /// Frames that were not valid COBS, too short to hold id, seq and CRC,
    /// or longer than [`MAX_FRAME_LEN`].
    pub framing_errors: u64,
    /// Frames with a valid CRC and an id not defined for this direction.
    pub unknown_ids: u64,
    /// Frames with a valid CRC, a known id and the wrong payload length.
    pub bad_lengths: u64,
    /// Frames with a valid CRC and a field value the protocol does not
    /// define (a command's mode byte other than 0 or 1).
    pub bad_values: u64,
    /// Sequence numbers missed between consecutive good frames, modulo 256:
    /// one lost frame adds 1, 255 → 0 adds nothing. A restart of the sender
    /// or 256 lost frames cannot be told from a shorter gap.
    pub seq_gaps: u64,
}

/// Streaming decoder for one direction: [`UplinkDecoder`] on the host,
/// [`DownlinkDecoder`] on the MCU (or its twin). Feed it the received bytes
/// in chunks of any size; memory stays bounded by [`MAX_FRAME_LEN`].
#[derive(Debug, Clone)]
pub struct TetherDecoder<M> {
    /// Bytes of the frame being received (never more than `MAX_FRAME_LEN`).
    buf: Vec<u8>,
    /// Dropping an oversize frame until the next 0x00.
    discarding: bool,
    scratch: Vec<u8>,
    last_seq: Option<u8>,
    last_error: Option<FrameError>,
    stats: TetherStats,
    _msg: PhantomData<fn() -> M>,
}

/// Decoder of MCU → host frames.
pub type UplinkDecoder = TetherDecoder<TetherUplink>;
/// Decoder of host → MCU frames.
pub type DownlinkDecoder = TetherDecoder<TetherDownlink>;

impl<M: TetherMessage> Default for TetherDecoder<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: TetherMessage> TetherDecoder<M> {
    /// A decoder with empty buffers and counters.
    pub fn new() -> Self {
        Self {
            buf: Vec::with_capacity(MAX_FRAME_LEN),
            discarding: false,
            scratch: Vec::with_capacity(MAX_FRAME_LEN),
            last_seq: None,
            last_error: None,
            stats: TetherStats::default(),
            _msg: PhantomData,
        }
    }

    /// Takes the next received bytes and returns the messages completed by
    /// them, in order. Bytes before the first 0x00 seen are a frame like any
    /// other (usually the tail of one cut by opening the port: counted).
    pub fn push(&mut self, bytes: &[u8]) -> Vec<TetherFrame<M>> {
        let mut out = Vec::new();
        for &byte in bytes {
            if byte == 0 {
                if self.discarding {
                    self.discarding = false;
                } else if !self.buf.is_empty() {
                    out.extend(self.finish_frame());
                }
                self.buf.clear();
            } else if self.discarding {
                // Skipping the rest of an oversize frame.
            } else if self.buf.len() >= MAX_FRAME_LEN {
                self.count_error(FrameError::Oversize);
                self.buf.clear();
                self.discarding = true;
            } else {
                self.buf.push(byte);
            }
        }
        out
    }

    fn finish_frame(&mut self) -> Option<TetherFrame<M>> {
        match decode_with::<M>(&self.buf, &mut self.scratch) {
            Ok(frame) => {
                self.stats.frames_ok += 1;
                if let Some(last) = self.last_seq {
                    let missed = frame.seq.wrapping_sub(last).wrapping_sub(1);
                    self.stats.seq_gaps += u64::from(missed);
                }
                self.last_seq = Some(frame.seq);
                Some(frame)
            }
            Err(e) => {
                self.count_error(e);
                None
            }
        }
    }

    fn count_error(&mut self, e: FrameError) {
        let counter = match e {
            FrameError::Cobs | FrameError::Oversize | FrameError::TooShort { .. } => {
                &mut self.stats.framing_errors
            }
            FrameError::Crc { .. } => &mut self.stats.crc_errors,
            FrameError::UnknownId(_) => &mut self.stats.unknown_ids,
            FrameError::BadLength { .. } => &mut self.stats.bad_lengths,
            FrameError::BadValue { .. } => &mut self.stats.bad_values,
        };
        *counter += 1;
        self.last_error = Some(e);
    }

    /// The counters so far.
    pub fn stats(&self) -> TetherStats {
        self.stats
    }

    /// The latest frame error, for a log line.
    pub fn last_error(&self) -> Option<FrameError> {
        self.last_error
    }

    /// Sequence number of the latest good frame.
    pub fn last_seq(&self) -> Option<u8> {
        self.last_seq
    }

    /// Bytes held for the frame being received; never above [`MAX_FRAME_LEN`].
    pub fn buffered_len(&self) -> usize {
        self.buf.len()
    }

    /// Forgets the partial frame and the last sequence number (as after
    /// reopening the port); the counters are kept.
    pub fn resync(&mut self) {
        self.buf.clear();
        self.discarding = false;
        self.last_seq = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> TetherReport {
        TetherReport {
            force_n: 12.345,
            cable_length_m: 1.5,
            load_cell_ok: true,
            encoder_ok: true,
            at_full_travel: false,
            at_min_travel: false,
            handle_button_pressed: false,
            fault_latched: false,
            mode: TetherMode::Normal,
        }
    }

    fn command() -> TetherCommand {
        TetherCommand {
            mode: TetherMode::Normal,
            force_setpoint_n: 5.0,
        }
    }

    fn cobs(data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        cobs_encode(data, &mut out);
        out
    }

    fn uncobs(encoded: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        cobs_decode(encoded, &mut out).unwrap();
        out
    }

    fn hex(bytes: &[u8]) -> String {
        bytes
            .iter()
            .map(|b| format!("{b:02X}"))
            .collect::<Vec<_>>()
            .join(" ")
    }

    #[test]
    fn crc_check_value() {
        assert_eq!(crc16_ccitt_false(b"123456789"), 0x29B1);
        assert_eq!(crc16_ccitt_false(b""), 0xFFFF);
    }

    #[test]
    fn cobs_paper_and_wikipedia_vectors() {
        let cases: Vec<(Vec<u8>, Vec<u8>)> = vec![
            (vec![], vec![0x01]),
            (vec![0x00], vec![0x01, 0x01]),
            (vec![0x00, 0x00], vec![0x01, 0x01, 0x01]),
            (vec![0x00, 0x11, 0x00], vec![0x01, 0x02, 0x11, 0x01]),
            (
                vec![0x11, 0x22, 0x00, 0x33],
                vec![0x03, 0x11, 0x22, 0x02, 0x33],
            ),
            (
                vec![0x11, 0x22, 0x33, 0x44],
                vec![0x05, 0x11, 0x22, 0x33, 0x44],
            ),
            (
                vec![0x11, 0x00, 0x00, 0x00],
                vec![0x02, 0x11, 0x01, 0x01, 0x01],
            ),
            // 01..=FE (254 non-zero bytes) → FF 01..=FE.
            (
                (0x01..=0xFE).collect(),
                std::iter::once(0xFF).chain(0x01..=0xFE).collect(),
            ),
            // 00..=FE → 01 FF 01..=FE.
            (
                (0x00..=0xFE).collect(),
                [0x01, 0xFF].into_iter().chain(0x01..=0xFE).collect(),
            ),
            // 01..=FF → FF 01..=FE 02 FF.
            (
                (0x01..=0xFF).collect(),
                std::iter::once(0xFF)
                    .chain(0x01..=0xFE)
                    .chain([0x02, 0xFF])
                    .collect(),
            ),
            // 02..=FF 00 → FF 02..=FF 01 01.
            (
                (0x02..=0xFF).chain([0x00]).collect(),
                std::iter::once(0xFF)
                    .chain(0x02..=0xFF)
                    .chain([0x01, 0x01])
                    .collect(),
            ),
            // 03..=FF 00 01 → FE 03..=FF 02 01.
            (
                (0x03..=0xFF).chain([0x00, 0x01]).collect(),
                std::iter::once(0xFE)
                    .chain(0x03..=0xFF)
                    .chain([0x02, 0x01])
                    .collect(),
            ),
        ];
        for (data, encoded) in cases {
            assert_eq!(cobs(&data), encoded, "encoding {}", hex(&data));
            assert_eq!(uncobs(&encoded), data, "decoding {}", hex(&encoded));
        }
    }

    #[test]
    fn cobs_rejects_malformed() {
        let mut out = Vec::new();
        assert_eq!(cobs_decode(&[], &mut out), Err(FrameError::Cobs));
        assert_eq!(cobs_decode(&[0x03, 0x11], &mut out), Err(FrameError::Cobs));
        assert_eq!(cobs_decode(&[0x02, 0x00], &mut out), Err(FrameError::Cobs));
        assert_eq!(cobs_decode(&[0x01, 0x00], &mut out), Err(FrameError::Cobs));
    }

    /// The worked examples of docs/wire-tether.md, byte for byte.
    #[test]
    fn doc_worked_examples() {
        // Report, seq 0x2A: 12.345 N, 1.500 m, load cell and encoder ok, NORMAL.
        let frame = encode(&TetherUplink::Report(report()), 0x2A);
        println!("report frame: {}", hex(&frame));
        let mut raw = Vec::new();
        cobs_decode(&frame[..frame.len() - 1], &mut raw).unwrap();
        assert_eq!(hex(&raw), "01 2A 39 30 00 00 DC 05 03 EB 9B");
        assert_eq!(crc16_ccitt_false(&raw[..9]), 0x9BEB);
        assert_eq!(hex(&frame), "05 01 2A 39 30 01 06 DC 05 03 EB 9B 00");
        // Command, seq 0x07: NORMAL, 5.00 N.
        let cmd = encode(&TetherDownlink::Command(command()), 0x07);
        println!("command frame: {}", hex(&cmd));
        assert_eq!(hex(&cmd), "03 81 07 05 F4 01 84 07 00");
    }

    #[test]
    fn round_trip_each_message() {
        let uplinks = [
            TetherUplink::Report(report()),
            TetherUplink::Report(TetherReport {
                force_n: -3.2,
                cable_length_m: 2.999,
                load_cell_ok: false,
                encoder_ok: true,
                at_full_travel: true,
                at_min_travel: true,
                handle_button_pressed: true,
                fault_latched: true,
                mode: TetherMode::Stop,
            }),
            TetherUplink::Fault(FaultCode::LoadCell),
            TetherUplink::Fault(FaultCode::Encoder),
            TetherUplink::Fault(FaultCode::MotorOverCurrent),
            TetherUplink::Fault(FaultCode::CommandWatchdog),
            TetherUplink::Fault(FaultCode::Other(0x7E)),
        ];
        for (i, msg) in (0u8..).zip(uplinks) {
            let seq = 250u8.wrapping_add(i); // crosses 255 → 0
            let frame = encode(&msg, seq);
            assert_eq!(frame.last(), Some(&0));
            assert!(!frame[..frame.len() - 1].contains(&0));
            let got: TetherFrame<TetherUplink> = decode_frame(&frame[..frame.len() - 1]).unwrap();
            assert_eq!(got, TetherFrame { seq, msg });
        }
        for mode in [TetherMode::Normal, TetherMode::Stop] {
            let msg = TetherDownlink::Command(TetherCommand {
                mode,
                force_setpoint_n: 4.56,
            });
            let frame = encode(&msg, 9);
            let mut dec = DownlinkDecoder::new();
            assert_eq!(dec.push(&frame), vec![TetherFrame { seq: 9, msg }]);
        }
    }

    #[test]
    fn conversions_saturate() {
        let r = |force_n, cable_length_m| {
            let frame = encode(
                &TetherUplink::Report(TetherReport {
                    force_n,
                    cable_length_m,
                    ..report()
                }),
                0,
            );
            match decode_frame(&frame[..frame.len() - 1]) {
                Ok(TetherFrame {
                    msg: TetherUplink::Report(r),
                    ..
                }) => (r.force_n, r.cable_length_m),
                other => panic!("{other:?}"),
            }
        };
        assert_eq!(r(1e12, 1e9), (2_147_483.647, 65.535));
        assert_eq!(r(-1e12, -1.0), (-2_147_483.648, 0.0));
        assert_eq!(r(f64::INFINITY, f64::INFINITY), (2_147_483.647, 65.535));
        assert_eq!(r(f64::NAN, f64::NAN), (0.0, 0.0));
        assert_eq!(r(0.0004, 0.0006), (0.0, 0.001));
        let c = |force_setpoint_n| {
            let frame = encode(
                &TetherDownlink::Command(TetherCommand {
                    mode: TetherMode::Stop,
                    force_setpoint_n,
                }),
                0,
            );
            let TetherDownlink::Command(c) = decode_frame(&frame[..frame.len() - 1]).unwrap().msg;
            c.force_setpoint_n
        };
        assert_eq!(c(1e6), 655.35);
        assert_eq!(c(-5.0), 0.0);
        assert_eq!(c(f64::NAN), 0.0);
        assert_eq!(c(5.004), 5.0);
    }

    #[test]
    fn readings_are_nan_when_flagged_failed() {
        let ok = report();
        assert_eq!(ok.force_reading_n(), 12.345);
        assert_eq!(ok.cable_reading_m(), 1.5);
        let failed = TetherReport {
            load_cell_ok: false,
            encoder_ok: false,
            ..ok
        };
        assert!(failed.force_reading_n().is_nan());
        assert!(failed.cable_reading_m().is_nan());
    }

    #[test]
    fn frame_split_byte_by_byte() {
        let msg = TetherUplink::Report(report());
        let frame = encode(&msg, 3);
        let mut dec = UplinkDecoder::new();
        let mut got = Vec::new();
        for (i, b) in frame.iter().enumerate() {
            let out = dec.push(std::slice::from_ref(b));
            if i + 1 < frame.len() {
                assert!(out.is_empty());
            }
            got.extend(out);
        }
        assert_eq!(got, vec![TetherFrame { seq: 3, msg }]);
        assert_eq!(dec.stats().frames_ok, 1);
        assert_eq!(dec.buffered_len(), 0);
    }

    #[test]
    fn two_frames_in_one_push() {
        let a = TetherUplink::Report(report());
        let b = TetherUplink::Fault(FaultCode::MotorOverCurrent);
        let mut bytes = encode(&a, 0);
        encode_into(&b, 1, &mut bytes);
        let mut dec = UplinkDecoder::new();
        assert_eq!(
            dec.push(&bytes),
            vec![
                TetherFrame { seq: 0, msg: a },
                TetherFrame { seq: 1, msg: b }
            ]
        );
        assert_eq!(
            dec.stats(),
            TetherStats {
                frames_ok: 2,
                ..TetherStats::default()
            }
        );
    }

    #[test]
    fn garbage_before_a_valid_frame() {
        let msg = TetherUplink::Report(report());
        // Port opened mid-frame: the tail of one frame, then a whole one.
        let whole = encode(&msg, 5);
        let mut bytes = whole[4..].to_vec();
        bytes.extend_from_slice(&whole);
        let mut dec = UplinkDecoder::new();
        assert_eq!(dec.push(&bytes), vec![TetherFrame { seq: 5, msg }]);
        let s = dec.stats();
        assert_eq!((s.frames_ok, s.framing_errors + s.crc_errors), (1, 1));

        // Line noise ending in 0x00, then a frame.
        let mut dec = UplinkDecoder::new();
        let mut bytes = b"\xFF\x13noise\x00".to_vec();
        bytes.extend_from_slice(&whole);
        assert_eq!(dec.push(&bytes), vec![TetherFrame { seq: 5, msg }]);
        assert_eq!(dec.stats().frames_ok, 1);
        assert_eq!(dec.stats().framing_errors, 1);
        assert_eq!(dec.last_error(), Some(FrameError::Cobs));

        // Noise with no 0x00 runs into the next frame and costs it (this is
        // why a sender starts with a lone 0x00); the one after is intact.
        let mut dec = UplinkDecoder::new();
        let mut bytes = b"noise".to_vec();
        bytes.extend_from_slice(&whole);
        bytes.extend_from_slice(&encode(&msg, 6));
        assert_eq!(dec.push(&bytes), vec![TetherFrame { seq: 6, msg }]);
        assert_eq!(dec.stats().frames_ok, 1);
        assert_eq!(dec.stats().framing_errors + dec.stats().crc_errors, 1);
    }

    #[test]
    fn flipped_bit_is_a_crc_error() {
        let frame = encode(&TetherUplink::Report(report()), 1);
        // Every single-bit flip of a payload byte that leaves it non-zero
        // (a zero would split the frame) is caught by the CRC.
        for i in 0..frame.len() - 1 {
            for bit in 0..8 {
                let mut bad = frame.clone();
                bad[i] ^= 1 << bit;
                if bad[i] == 0 {
                    continue;
                }
                let mut dec = UplinkDecoder::new();
                assert!(dec.push(&bad).is_empty(), "byte {i} bit {bit}");
                let s = dec.stats();
                assert_eq!(s.frames_ok, 0);
                assert_eq!(s.crc_errors + s.framing_errors, 1, "byte {i} bit {bit}");
            }
        }
        // A flip inside a data byte (no code byte) is a CRC error exactly.
        let mut bad = frame.clone();
        bad[4] ^= 0x10;
        let mut dec = UplinkDecoder::new();
        assert!(dec.push(&bad).is_empty());
        assert_eq!(dec.stats().crc_errors, 1);
        assert!(matches!(dec.last_error(), Some(FrameError::Crc { .. })));
    }

    #[test]
    fn dropped_frame_is_a_seq_gap_of_one() {
        let msg = TetherUplink::Report(report());
        let mut dec = UplinkDecoder::new();
        dec.push(&encode(&msg, 10));
        dec.push(&encode(&msg, 11));
        dec.push(&encode(&msg, 13));
        assert_eq!(dec.stats().seq_gaps, 1);
        assert_eq!(dec.stats().frames_ok, 3);
        assert_eq!(dec.last_seq(), Some(13));
    }

    #[test]
    fn seq_wrap_is_no_gap() {
        let msg = TetherUplink::Fault(FaultCode::CommandWatchdog);
        let mut dec = UplinkDecoder::new();
        for seq in [253, 254, 255, 0, 1] {
            assert_eq!(dec.push(&encode(&msg, seq)).len(), 1);
        }
        assert_eq!(dec.stats().seq_gaps, 0);
        dec.push(&encode(&msg, 255));
        assert_eq!(dec.stats().seq_gaps, 253);
    }

    fn raw_frame(body: &[u8]) -> Vec<u8> {
        let mut raw = body.to_vec();
        raw.extend_from_slice(&crc16_ccitt_false(body).to_le_bytes());
        let mut out = cobs(&raw);
        out.push(0);
        out
    }

    #[test]
    fn unknown_ids_bad_lengths_and_values_are_counted() {
        let mut up = UplinkDecoder::new();
        // A command sent to the host, an undefined id, a short report.
        assert!(
            up.push(&encode(&TetherDownlink::Command(command()), 0))
                .is_empty()
        );
        assert!(up.push(&raw_frame(&[0x55, 1, 2, 3])).is_empty());
        assert!(up.push(&raw_frame(&[ID_REPORT, 2, 1, 2, 3])).is_empty());
        assert!(up.push(&raw_frame(&[ID_FAULT, 3, 1, 2])).is_empty());
        assert!(up.push(&raw_frame(&[1])).is_empty());
        let s = up.stats();
        assert_eq!((s.unknown_ids, s.bad_lengths, s.framing_errors), (2, 2, 1));
        assert_eq!(s.frames_ok, 0);
        assert_eq!(
            up.last_error(),
            Some(FrameError::TooShort { len: 3 }),
            "{}",
            up.last_error().map(|e| e.to_string()).unwrap_or_default()
        );

        let mut down = DownlinkDecoder::new();
        assert!(
            down.push(&raw_frame(&[ID_COMMAND, 0, 0x02, 0xF4, 0x01]))
                .is_empty()
        );
        assert!(
            down.push(&encode(&TetherUplink::Report(report()), 0))
                .is_empty()
        );
        let s = down.stats();
        assert_eq!((s.bad_values, s.unknown_ids), (1, 1));
    }

    #[test]
    fn oversize_frame_resynchronises_at_next_delimiter() {
        let msg = TetherUplink::Report(report());
        let mut dec = UplinkDecoder::new();
        let junk = vec![0x5A; 1000];
        assert!(dec.push(&junk).is_empty());
        assert!(dec.buffered_len() <= MAX_FRAME_LEN);
        assert_eq!(dec.stats().framing_errors, 1);
        let mut tail = vec![0x00];
        tail.extend_from_slice(&encode(&msg, 1));
        assert_eq!(dec.push(&tail), vec![TetherFrame { seq: 1, msg }]);
        assert_eq!(dec.stats().framing_errors, 1);
        assert_eq!(
            decode_frame::<TetherUplink>(&junk),
            Err(FrameError::Oversize)
        );
    }

    #[test]
    fn empty_frames_are_padding() {
        let msg = TetherUplink::Report(report());
        let mut bytes = vec![0, 0, 0];
        bytes.extend_from_slice(&encode(&msg, 1));
        bytes.extend_from_slice(&[0, 0]);
        let mut dec = UplinkDecoder::new();
        assert_eq!(dec.push(&bytes).len(), 1);
        assert_eq!(
            dec.stats(),
            TetherStats {
                frames_ok: 1,
                ..TetherStats::default()
            }
        );
    }

    #[test]
    fn resync_forgets_partial_frame_and_seq() {
        let msg = TetherUplink::Report(report());
        let frame = encode(&msg, 7);
        let mut dec = UplinkDecoder::new();
        dec.push(&encode(&msg, 1));
        dec.push(&frame[..5]);
        dec.resync();
        assert_eq!(dec.buffered_len(), 0);
        assert_eq!(dec.push(&frame).len(), 1);
        assert_eq!(dec.stats().seq_gaps, 0);
    }
}
