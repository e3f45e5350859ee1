//! SLCAN, the Lawicel serial-line CAN protocol, as a pure codec
//! (docs/wire-vcu.md).
//!
//! USB-CAN adapters speak it over a serial line; BUDD-e uses it so that the
//! VCU's CAN traffic can also run over a pseudo-terminal where the kernel has
//! no `vcan`. Every item is one ASCII line ended by `\r`:
//!
//! - data frames `tIIILDD…` (standard 11-bit id) and `TIIIIIIIILDD…`
//!   (extended 29-bit id), hex upper case on encode, either case on decode,
//!   with an optional 4-hex-digit timestamp (milliseconds) after the data;
//! - remote frames `rIIIL` / `RIIIIIIIIL`, decoded and reported as
//!   [`SlcanItem::Remote`] (we never send them);
//! - the commands `O` (open the channel), `C` (close it) and `S0`…`S8`
//!   (bit rate, [`Bitrate`]);
//! - the responses: an empty line (`\r`) is OK, a lone BEL (`\x07`, no `\r`)
//!   is an error. `z\r` / `Z\r`, which some adapters send after a transmit,
//!   decode as OK too.
//!
//! Anything else — other commands, bad hex, a wrong length, a DLC above 8,
//! an id out of range, a line longer than [`MAX_LINE_LEN`] — is dropped up to
//! its `\r` and counted in [`SlcanDecoder::bad_lines`]. The decoder's buffer
//! is a fixed array, so its memory is bounded whatever it is fed, and it
//! never panics.

use std::fmt;

use thiserror::Error;

/// The largest standard (11-bit) CAN id.
pub const MAX_STANDARD_ID: u32 = 0x7FF;
/// The largest extended (29-bit) CAN id.
pub const MAX_EXTENDED_ID: u32 = 0x1FFF_FFFF;
/// A classic CAN frame carries at most this many data bytes.
pub const MAX_DLC: u8 = 8;
/// The longest valid SLCAN line without its `\r`: `T`, 8 id digits, the DLC,
/// 16 data digits and a 4-digit timestamp.
pub const MAX_LINE_LEN: usize = 1 + 8 + 1 + 16 + 4;
/// The OK response (and the line terminator).
pub const ACK: u8 = b'\r';
/// The error response, BEL, sent without a `\r`.
pub const NACK: u8 = 0x07;

/// Why a CAN id or frame could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum CanFrameError {
    /// A standard id above 0x7FF.
    #[error("standard CAN id {0:#X} is above 0x7FF")]
    StandardIdOutOfRange(u32),
    /// An extended id above 0x1FFFFFFF.
    #[error("extended CAN id {0:#X} is above 0x1FFFFFFF")]
    ExtendedIdOutOfRange(u32),
    /// More than 8 data bytes.
    #[error("a classic CAN frame carries at most 8 data bytes, not {0}")]
    TooLong(usize),
}

/// A CAN identifier: standard (11-bit) or extended (29-bit), always in
/// range (the constructors check it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct CanId {
    raw: u32,
    extended: bool,
}

impl CanId {
    /// A standard 11-bit id; `Err` above 0x7FF.
    pub fn standard(id: u16) -> Result<Self, CanFrameError> {
        let raw = u32::from(id);
        if raw > MAX_STANDARD_ID {
            return Err(CanFrameError::StandardIdOutOfRange(raw));
        }
        Ok(Self {
            raw,
            extended: false,
        })
    }

    /// An extended 29-bit id; `Err` above 0x1FFFFFFF.
    pub fn extended(id: u32) -> Result<Self, CanFrameError> {
        if id > MAX_EXTENDED_ID {
            return Err(CanFrameError::ExtendedIdOutOfRange(id));
        }
        Ok(Self {
            raw: id,
            extended: true,
        })
    }

    /// The id's numeric value (without any extended-frame flag bit).
    pub fn raw(self) -> u32 {
        self.raw
    }

    /// Whether this is a 29-bit extended id.
    pub fn is_extended(self) -> bool {
        self.extended
    }
}

impl fmt::Display for CanId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.extended {
            write!(f, "0x{:08X}x", self.raw)
        } else {
            write!(f, "0x{:03X}", self.raw)
        }
    }
}

/// A classic CAN data frame: an id and 0 to 8 data bytes. The bytes beyond
/// `len` are always zero, so equality compares only the payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CanFrame {
    id: CanId,
    data: [u8; 8],
    len: u8,
}

impl CanFrame {
    /// A frame with this id and payload; `Err` above 8 bytes.
    pub fn new(id: CanId, payload: &[u8]) -> Result<Self, CanFrameError> {
        if payload.len() > usize::from(MAX_DLC) {
            return Err(CanFrameError::TooLong(payload.len()));
        }
        let mut data = [0u8; 8];
        for (slot, byte) in data.iter_mut().zip(payload) {
            *slot = *byte;
        }
        Ok(Self {
            id,
            data,
            len: payload.len() as u8,
        })
    }

    /// A frame with a standard id; `Err` if the id is above 0x7FF or the
    /// payload above 8 bytes.
    pub fn standard(id: u16, payload: &[u8]) -> Result<Self, CanFrameError> {
        Self::new(CanId::standard(id)?, payload)
    }

    /// A frame with an extended id; `Err` if the id is above 0x1FFFFFFF or
    /// the payload above 8 bytes.
    pub fn extended(id: u32, payload: &[u8]) -> Result<Self, CanFrameError> {
        Self::new(CanId::extended(id)?, payload)
    }

    /// The first `len` bytes of `data` (`len` clamped to 8); the rest are
    /// zeroed. Infallible, for codecs that have already checked the length.
    pub(crate) fn from_array(id: CanId, mut data: [u8; 8], len: u8) -> Self {
        let len = len.min(MAX_DLC);
        for byte in data.iter_mut().skip(usize::from(len)) {
            *byte = 0;
        }
        Self { id, data, len }
    }

    /// The frame's id.
    pub fn id(&self) -> CanId {
        self.id
    }

    /// The data length code, 0..=8.
    pub fn len(&self) -> u8 {
        self.len
    }

    /// Whether the frame carries no data bytes.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The payload, `len` bytes.
    pub fn data(&self) -> &[u8] {
        self.data.get(..usize::from(self.len)).unwrap_or(&[])
    }
}

/// The standard SLCAN bit rates, `S0`…`S8`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Bitrate {
    /// `S0`, 10 kbit/s.
    K10,
    /// `S1`, 20 kbit/s.
    K20,
    /// `S2`, 50 kbit/s.
    K50,
    /// `S3`, 100 kbit/s.
    K100,
    /// `S4`, 125 kbit/s.
    K125,
    /// `S5`, 250 kbit/s.
    K250,
    /// `S6`, 500 kbit/s.
    K500,
    /// `S7`, 800 kbit/s.
    K800,
    /// `S8`, 1 Mbit/s.
    M1,
}

impl Bitrate {
    /// All rates in `S` code order.
    pub const ALL: [Bitrate; 9] = [
        Bitrate::K10,
        Bitrate::K20,
        Bitrate::K50,
        Bitrate::K100,
        Bitrate::K125,
        Bitrate::K250,
        Bitrate::K500,
        Bitrate::K800,
        Bitrate::M1,
    ];

    /// The digit after `S`, 0..=8.
    pub fn code(self) -> u8 {
        match self {
            Bitrate::K10 => 0,
            Bitrate::K20 => 1,
            Bitrate::K50 => 2,
            Bitrate::K100 => 3,
            Bitrate::K125 => 4,
            Bitrate::K250 => 5,
            Bitrate::K500 => 6,
            Bitrate::K800 => 7,
            Bitrate::M1 => 8,
        }
    }

    /// The rate of an `S` digit, `None` above 8.
    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.get(usize::from(code)).copied()
    }

    /// The rate of a bit/s figure, `None` if it is not one of the nine.
    pub fn from_bits_per_s(bits_per_s: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.bits_per_s() == bits_per_s)
    }

    /// The rate in bit/s.
    pub fn bits_per_s(self) -> u32 {
        match self {
            Bitrate::K10 => 10_000,
            Bitrate::K20 => 20_000,
            Bitrate::K50 => 50_000,
            Bitrate::K100 => 100_000,
            Bitrate::K125 => 125_000,
            Bitrate::K250 => 250_000,
            Bitrate::K500 => 500_000,
            Bitrate::K800 => 800_000,
            Bitrate::M1 => 1_000_000,
        }
    }
}

/// The SLCAN commands we speak.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SlcanCommand {
    /// `O`: open the CAN channel.
    Open,
    /// `C`: close the CAN channel.
    Close,
    /// `Sn`: set the bit rate (while closed).
    Bitrate(Bitrate),
}

/// One decoded SLCAN line (or BEL).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SlcanItem {
    /// A data frame, with the adapter's timestamp (ms) if it sent one.
    Frame {
        /// The frame.
        frame: CanFrame,
        /// The 4-hex-digit timestamp suffix, in milliseconds, if present.
        timestamp_ms: Option<u16>,
    },
    /// A remote (RTR) frame: an id and a requested DLC, no data. We decode
    /// and report these but never act on them.
    Remote {
        /// The requested id.
        id: CanId,
        /// The requested data length, 0..=8.
        dlc: u8,
        /// The timestamp suffix, in milliseconds, if present.
        timestamp_ms: Option<u16>,
    },
    /// A command to the adapter.
    Command(SlcanCommand),
    /// OK: an empty line (`\r`), or `z\r` / `Z\r` after a transmit.
    Ack,
    /// Error: a lone BEL (`\x07`).
    Nack,
}

impl SlcanItem {
    /// The item's SLCAN bytes. A `Remote` DLC above 8 is written as 8; an
    /// `Ack` is written as a bare `\r`.
    pub fn encode(&self) -> Vec<u8> {
        match self {
            SlcanItem::Frame {
                frame,
                timestamp_ms,
            } => encode_frame(frame, *timestamp_ms),
            SlcanItem::Remote {
                id,
                dlc,
                timestamp_ms,
            } => encode_remote(*id, *dlc, *timestamp_ms),
            SlcanItem::Command(command) => encode_command(*command),
            SlcanItem::Ack => vec![ACK],
            SlcanItem::Nack => vec![NACK],
        }
    }
}

const HEX: &[u8; 16] = b"0123456789ABCDEF";

fn push_hex(out: &mut Vec<u8>, value: u32, digits: u32) {
    for shift in (0..digits).rev() {
        let nibble = (value >> (shift * 4)) & 0xF;
        out.push(HEX.get(nibble as usize).copied().unwrap_or(b'0'));
    }
}

fn push_id_and_dlc(out: &mut Vec<u8>, id: CanId, dlc: u8, standard: u8, extended: u8) {
    if id.is_extended() {
        out.push(extended);
        push_hex(out, id.raw(), 8);
    } else {
        out.push(standard);
        push_hex(out, id.raw(), 3);
    }
    out.push(b'0' + dlc.min(MAX_DLC));
}

/// A data frame as an SLCAN line, `tIIIL…\r` or `TIIIIIIIIL…\r`, hex upper
/// case, with the timestamp suffix if given.
pub fn encode_frame(frame: &CanFrame, timestamp_ms: Option<u16>) -> Vec<u8> {
    let mut out = Vec::with_capacity(MAX_LINE_LEN + 1);
    push_id_and_dlc(&mut out, frame.id(), frame.len(), b't', b'T');
    for byte in frame.data() {
        push_hex(&mut out, u32::from(*byte), 2);
    }
    if let Some(ts) = timestamp_ms {
        push_hex(&mut out, u32::from(ts), 4);
    }
    out.push(ACK);
    out
}

/// A remote frame as an SLCAN line, `rIIIL\r` or `RIIIIIIIIL\r` (a DLC above
/// 8 is written as 8).
pub fn encode_remote(id: CanId, dlc: u8, timestamp_ms: Option<u16>) -> Vec<u8> {
    let mut out = Vec::with_capacity(15);
    push_id_and_dlc(&mut out, id, dlc, b'r', b'R');
    if let Some(ts) = timestamp_ms {
        push_hex(&mut out, u32::from(ts), 4);
    }
    out.push(ACK);
    out
}

/// A command as an SLCAN line: `O\r`, `C\r` or `Sn\r`.
pub fn encode_command(command: SlcanCommand) -> Vec<u8> {
    match command {
        SlcanCommand::Open => b"O\r".to_vec(),
        SlcanCommand::Close => b"C\r".to_vec(),
        SlcanCommand::Bitrate(rate) => vec![b'S', b'0' + rate.code(), ACK],
    }
}

/// A streaming SLCAN decoder: feed it bytes as they arrive, in any chunks,
/// and it returns the complete items. Its line buffer is a fixed
/// [`MAX_LINE_LEN`]-byte array: a longer line is dropped up to its `\r` and
/// counted as bad.
#[derive(Debug, Clone, Default)]
pub struct SlcanDecoder {
    buf: [u8; MAX_LINE_LEN],
    len: usize,
    overflow: bool,
    bad_lines: u64,
}

impl SlcanDecoder {
    /// An empty decoder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feed bytes; returns the items completed by them, in order. A partial
    /// line is kept for the next call. A `\n` at the start of a line is
    /// skipped (so `\r\n` line ends are tolerated). A BEL is a [`SlcanItem::Nack`]
    /// wherever it comes; a partial line before it is dropped and counted.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<SlcanItem> {
        let mut out = Vec::new();
        for &byte in bytes {
            match byte {
                ACK => {
                    if self.overflow {
                        self.bad_lines += 1;
                    } else {
                        match parse_line(self.buf.get(..self.len).unwrap_or(&[])) {
                            Some(item) => out.push(item),
                            None => self.bad_lines += 1,
                        }
                    }
                    self.len = 0;
                    self.overflow = false;
                }
                NACK => {
                    if self.overflow || self.len > 0 {
                        self.bad_lines += 1;
                    }
                    self.len = 0;
                    self.overflow = false;
                    out.push(SlcanItem::Nack);
                }
                b'\n' if self.len == 0 && !self.overflow => {}
                _ => {
                    if self.overflow {
                        continue;
                    }
                    match self.buf.get_mut(self.len) {
                        Some(slot) => {
                            *slot = byte;
                            self.len += 1;
                        }
                        None => {
                            self.overflow = true;
                            self.len = 0;
                        }
                    }
                }
            }
        }
        out
    }

    /// Lines dropped so far: not understood, malformed or too long.
    pub fn bad_lines(&self) -> u64 {
        self.bad_lines
    }

    /// Bytes of a partial line held for the next [`push`](Self::push); never
    /// more than [`MAX_LINE_LEN`].
    pub fn buffered(&self) -> usize {
        self.len
    }
}

fn hex_digit(byte: u8) -> Option<u32> {
    match byte {
        b'0'..=b'9' => Some(u32::from(byte - b'0')),
        b'A'..=b'F' => Some(u32::from(byte - b'A' + 10)),
        b'a'..=b'f' => Some(u32::from(byte - b'a' + 10)),
        _ => None,
    }
}

/// The value of a run of at most 8 hex digits.
fn hex_value(digits: &[u8]) -> Option<u32> {
    if digits.is_empty() || digits.len() > 8 {
        return None;
    }
    digits
        .iter()
        .try_fold(0u32, |acc, &d| Some((acc << 4) | hex_digit(d)?))
}

fn parse_line(line: &[u8]) -> Option<SlcanItem> {
    let Some((&kind, rest)) = line.split_first() else {
        return Some(SlcanItem::Ack);
    };
    match kind {
        b'O' if rest.is_empty() => Some(SlcanItem::Command(SlcanCommand::Open)),
        b'C' if rest.is_empty() => Some(SlcanItem::Command(SlcanCommand::Close)),
        b'S' => match rest {
            [digit @ b'0'..=b'8'] => Bitrate::from_code(digit - b'0')
                .map(|r| SlcanItem::Command(SlcanCommand::Bitrate(r))),
            _ => None,
        },
        b'z' | b'Z' if rest.is_empty() => Some(SlcanItem::Ack),
        b't' => parse_frame(rest, false, false),
        b'T' => parse_frame(rest, true, false),
        b'r' => parse_frame(rest, false, true),
        b'R' => parse_frame(rest, true, true),
        _ => None,
    }
}

/// The part of a frame line after its letter: id, DLC, data (not for a
/// remote frame), optional timestamp.
fn parse_frame(rest: &[u8], extended: bool, remote: bool) -> Option<SlcanItem> {
    let id_digits = if extended { 8 } else { 3 };
    let id_hex = rest.get(..id_digits)?;
    let dlc_byte = *rest.get(id_digits)?;
    let payload = rest.get(id_digits + 1..)?;
    let raw_id = hex_value(id_hex)?;
    let id = if extended {
        CanId::extended(raw_id).ok()?
    } else {
        CanId::standard(u16::try_from(raw_id).ok()?).ok()?
    };
    let dlc = match dlc_byte {
        b'0'..=b'8' => dlc_byte - b'0',
        _ => return None,
    };
    let data_digits = if remote { 0 } else { 2 * usize::from(dlc) };
    let (data_hex, ts_hex) = if payload.len() == data_digits {
        (payload, None)
    } else if payload.len() == data_digits + 4 {
        let (d, t) = payload.split_at(data_digits);
        (d, Some(t))
    } else {
        return None;
    };
    let timestamp_ms = match ts_hex {
        Some(t) => Some(u16::try_from(hex_value(t)?).ok()?),
        None => None,
    };
    if remote {
        return Some(SlcanItem::Remote {
            id,
            dlc,
            timestamp_ms,
        });
    }
    let mut data = [0u8; 8];
    for (slot, pair) in data.iter_mut().zip(data_hex.chunks_exact(2)) {
        *slot = u8::try_from(hex_value(pair)?).ok()?;
    }
    Some(SlcanItem::Frame {
        frame: CanFrame::from_array(id, data, dlc),
        timestamp_ms,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(id: u16, data: &[u8]) -> CanFrame {
        CanFrame::standard(id, data).unwrap()
    }

    #[test]
    fn ids_out_of_range_are_rejected() {
        assert!(CanId::standard(0x7FF).is_ok());
        assert_eq!(
            CanId::standard(0x800),
            Err(CanFrameError::StandardIdOutOfRange(0x800))
        );
        assert!(CanId::extended(0x1FFF_FFFF).is_ok());
        assert_eq!(
            CanId::extended(0x2000_0000),
            Err(CanFrameError::ExtendedIdOutOfRange(0x2000_0000))
        );
        assert_eq!(
            CanFrame::standard(0x10, &[0; 9]),
            Err(CanFrameError::TooLong(9))
        );
    }

    #[test]
    fn standard_frame_encodes_and_decodes() {
        let f = frame(0x123, &[0x11, 0x22, 0x33]);
        assert_eq!(encode_frame(&f, None), b"t1233112233\r");
        let mut dec = SlcanDecoder::new();
        assert_eq!(
            dec.push(b"t1233112233\r"),
            vec![SlcanItem::Frame {
                frame: f,
                timestamp_ms: None
            }]
        );
        assert_eq!(dec.bad_lines(), 0);
    }

    #[test]
    fn extended_and_empty_frames() {
        let f = CanFrame::extended(0x1ABC_DEF0, &[0xDE, 0xAD, 0xBE, 0xEF, 0, 1, 2, 0xFF]).unwrap();
        assert_eq!(encode_frame(&f, None), b"T1ABCDEF08DEADBEEF000102FF\r");
        let empty = frame(0x7FF, &[]);
        assert_eq!(encode_frame(&empty, None), b"t7FF0\r");
        let mut dec = SlcanDecoder::new();
        let items = dec.push(b"T1ABCDEF08DEADBEEF000102FF\rt7FF0\r");
        assert_eq!(
            items,
            vec![
                SlcanItem::Frame {
                    frame: f,
                    timestamp_ms: None
                },
                SlcanItem::Frame {
                    frame: empty,
                    timestamp_ms: None
                },
            ]
        );
        // Lower-case hex is accepted on decode.
        assert_eq!(
            dec.push(b"T1abcdef08deadbeef000102ff\r"),
            vec![SlcanItem::Frame {
                frame: f,
                timestamp_ms: None
            }]
        );
    }

    #[test]
    fn timestamp_suffix() {
        let f = frame(0x100, &[0xAA]);
        assert_eq!(encode_frame(&f, Some(0xEA5F)), b"t1001AAEA5F\r");
        let mut dec = SlcanDecoder::new();
        assert_eq!(
            dec.push(b"t1001AAEA5F\rT000001000\r"),
            vec![
                SlcanItem::Frame {
                    frame: f,
                    timestamp_ms: Some(0xEA5F)
                },
                SlcanItem::Frame {
                    frame: CanFrame::extended(0x100, &[]).unwrap(),
                    timestamp_ms: None
                },
            ]
        );
        // The longest valid line: T + 8 + 1 + 16 + 4 = 30 characters.
        let long = b"T1FFFFFFF80011223344556677FFFF\r";
        assert_eq!(long.len(), MAX_LINE_LEN + 1);
        let items = dec.push(long);
        assert_eq!(items.len(), 1);
        assert_eq!(dec.bad_lines(), 0);
    }

    #[test]
    fn commands_and_responses() {
        assert_eq!(encode_command(SlcanCommand::Open), b"O\r");
        assert_eq!(encode_command(SlcanCommand::Close), b"C\r");
        assert_eq!(
            encode_command(SlcanCommand::Bitrate(Bitrate::K500)),
            b"S6\r"
        );
        assert_eq!(SlcanItem::Ack.encode(), b"\r");
        assert_eq!(SlcanItem::Nack.encode(), b"\x07");
        assert_eq!(Bitrate::from_code(8), Some(Bitrate::M1));
        assert_eq!(Bitrate::from_code(9), None);
        assert_eq!(Bitrate::K10.bits_per_s(), 10_000);
        for rate in Bitrate::ALL {
            assert_eq!(Bitrate::from_code(rate.code()), Some(rate));
            assert_eq!(Bitrate::from_bits_per_s(rate.bits_per_s()), Some(rate));
        }
        assert_eq!(Bitrate::from_bits_per_s(500_000), Some(Bitrate::K500));
        assert_eq!(Bitrate::from_bits_per_s(400_000), None);
        let mut dec = SlcanDecoder::new();
        assert_eq!(
            dec.push(b"S8\rO\r\r\x07C\rz\rZ\r"),
            vec![
                SlcanItem::Command(SlcanCommand::Bitrate(Bitrate::M1)),
                SlcanItem::Command(SlcanCommand::Open),
                SlcanItem::Ack,
                SlcanItem::Nack,
                SlcanItem::Command(SlcanCommand::Close),
                SlcanItem::Ack,
                SlcanItem::Ack,
            ]
        );
        assert_eq!(dec.bad_lines(), 0);
    }

    #[test]
    fn remote_frames_are_reported() {
        let id = CanId::standard(0x201).unwrap();
        assert_eq!(encode_remote(id, 8, None), b"r2018\r");
        let mut dec = SlcanDecoder::new();
        assert_eq!(
            dec.push(b"r2018\rR0000020101234\r"),
            vec![
                SlcanItem::Remote {
                    id,
                    dlc: 8,
                    timestamp_ms: None
                },
                SlcanItem::Remote {
                    id: CanId::extended(0x201).unwrap(),
                    dlc: 0,
                    timestamp_ms: Some(0x1234)
                },
            ]
        );
    }

    #[test]
    fn a_line_split_over_many_pushes() {
        let line = b"t2008F40106FF000030D5\r";
        let mut dec = SlcanDecoder::new();
        let mut items = Vec::new();
        for byte in line {
            items.extend(dec.push(std::slice::from_ref(byte)));
        }
        assert_eq!(items.len(), 1);
        let mut dec = SlcanDecoder::new();
        assert!(dec.push(&line[..7]).is_empty());
        assert_eq!(dec.buffered(), 7);
        assert!(dec.push(&line[7..15]).is_empty());
        assert_eq!(dec.push(&line[15..]), items);
        assert_eq!(dec.buffered(), 0);
    }

    #[test]
    fn garbage_lines_are_counted() {
        let mut dec = SlcanDecoder::new();
        let bad: &[&[u8]] = &[
            b"t12G1AA\r",                   // not hex
            b"t1232AA\r",                   // DLC 2, one byte
            b"t1239AABBCCDDEEFF00112233\r", // DLC 9
            b"t8001AA\r",                   // standard id above 0x7FF
            b"T200000001AA\r",              // extended id above 0x1FFFFFFF
            b"t1231AAB\r",                  // an odd digit: neither data nor timestamp
            b"S9\r",                        // no such bit rate
            b"V\r",                         // unsupported command
            b"O1\r",                        // trailing junk
            b"\xFF\x00\r",                  // binary
        ];
        for line in bad {
            assert!(
                dec.push(line).is_empty(),
                "{:?}",
                String::from_utf8_lossy(line)
            );
        }
        assert_eq!(dec.bad_lines(), bad.len() as u64);
        // A good line after garbage still decodes.
        assert_eq!(dec.push(b"t1230\r").len(), 1);
    }

    #[test]
    fn a_too_long_line_is_dropped_to_its_cr() {
        let mut dec = SlcanDecoder::new();
        let mut long = vec![b'T'; 200];
        long.push(b'\r');
        long.extend_from_slice(b"t1230\r");
        let items = dec.push(&long[..100]);
        assert!(items.is_empty());
        assert!(dec.buffered() <= MAX_LINE_LEN);
        let items = dec.push(&long[100..]);
        assert_eq!(
            items,
            vec![SlcanItem::Frame {
                frame: frame(0x123, &[]),
                timestamp_ms: None
            }]
        );
        assert_eq!(dec.bad_lines(), 1);
    }

    #[test]
    fn crlf_and_bel_inside_a_line() {
        let mut dec = SlcanDecoder::new();
        assert_eq!(dec.push(b"O\r\nC\r\n").len(), 2);
        assert_eq!(dec.bad_lines(), 0);
        assert_eq!(dec.push(b"t12\x07"), vec![SlcanItem::Nack]);
        assert_eq!(dec.bad_lines(), 1);
        assert_eq!(dec.buffered(), 0);
    }
}
