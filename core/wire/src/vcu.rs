//! The VCU's CAN frames, defined by `missions/robots/yape-vcu.dbc`
//! (docs/wire-vcu.md).
//!
//! The VCU is the balancing and speed-tracking microcontroller of the
//! two-wheeled base. The navigation computer (NAV) sends it velocity
//! references and heartbeats at 10 Hz; it returns odometry and IMU frames at
//! 50 Hz and its state at 10 Hz.
//!
//! The signal layout (start bit, length, byte order, sign, factor, offset,
//! range) is read from the DBC file at run time with `can_dbc` and never
//! written in Rust: this module only names the messages and signals it
//! needs, and [`VcuDbc::parse`] fails if one is missing or has the wrong
//! shape. The generic bit packing ([`pack_bits`], [`unpack_bits`]) handles
//! little-endian (Intel) and big-endian (Motorola) signals.
//!
//! Encoding rounds a physical value to the nearest multiple of the signal's
//! factor (after the offset) and clamps it to the signal's `[min|max]`
//! range, so an out-of-range value saturates and never wraps; NaN encodes as
//! 0 (clamped likewise). Decoding rejects raw values outside that range, since
//! a correct sender never produces them.
//!
//! Every VCU message carries a 4-bit `rolling_counter` (+1 modulo 16 per
//! frame of that id) and an 8-bit `checksum`:
//! `((sum of the data bytes with the checksum zeroed + low byte of the id)
//! mod 256) XOR 0xFF`. [`CounterCheck`] follows the counter on the receive
//! side. The VCU brakes to a stop on its own when references or heartbeats
//! stop for [`STOP_TIMEOUT_S`] or arrive with a bad counter or checksum.

use std::sync::OnceLock;

use can_dbc::{
    AttributeValue, Dbc, MessageId, MultiplexIndicator, NumericValue, SignalExtendedValueType,
};
use thiserror::Error;

use crate::slcan::{CanFrame, CanFrameError, CanId, MAX_DLC};

/// The bundled DBC file, `missions/robots/yape-vcu.dbc`.
pub const BUNDLED_DBC: &str = include_str!("../../../missions/robots/yape-vcu.dbc");

/// The VCU brakes to a stop on its own when no valid `NAV_VelocityRef` (while
/// driving) or no valid `NAV_Heartbeat` has arrived for this long, in
/// seconds: two periods of the 10 Hz stream.
pub const STOP_TIMEOUT_S: f64 = 0.2;

/// Rolling counters count modulo this.
pub const COUNTER_MODULUS: u8 = 16;

/// The longest signal [`SignalLayout`] accepts, in bits (the bit packing
/// itself handles up to 64).
pub const MAX_SIGNAL_BITS: u8 = 32;

/// The DBC signal every VCU message carries as its rolling counter.
pub const COUNTER_SIGNAL: &str = "rolling_counter";

/// The DBC signal every VCU message carries as its checksum.
pub const CHECKSUM_SIGNAL: &str = "checksum";

/// The attribute holding a message's period in milliseconds.
const CYCLE_TIME_ATTRIBUTE: &str = "GenMsgCycleTime";

/// Slack, in raw units, when turning a signal's `[min|max]` into raw bounds,
/// so that `1.5 / 0.001 = 1499.9999…` still admits raw 1500.
const RAW_EPS: f64 = 1e-6;

/// How a signal's bits are laid out in the frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ByteOrder {
    /// Intel, `@1` in a DBC: the start bit is the least significant bit and
    /// the signal runs up through the bytes.
    LittleEndian,
    /// Motorola, `@0` in a DBC: the start bit is the most significant bit;
    /// the signal runs down within a byte and on into the next byte's bit 7.
    BigEndian,
}

/// A signal's bits do not fit in the data given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("signal bits {start_bit}|{len} do not fit in {bytes} data bytes (length must be 1..=64)")]
pub struct BitRangeError {
    /// The signal's start bit.
    pub start_bit: u16,
    /// The signal's length in bits.
    pub len: u8,
    /// The data length.
    pub bytes: usize,
}

/// Frame bit position (`byte * 8 + bit`, bit 0 the byte's least significant)
/// of the signal's bit `i` (0 the signal's least significant bit).
fn bit_position(start_bit: u16, len: u8, order: ByteOrder, i: u8) -> usize {
    let start = usize::from(start_bit);
    match order {
        ByteOrder::LittleEndian => start + usize::from(i),
        ByteOrder::BigEndian => {
            // Number the bits in transmission order (byte 0 bit 7 first), where
            // a Motorola signal is a contiguous run from its MSB.
            let seq_start = (start / 8) * 8 + (7 - start % 8);
            let from_msb = usize::from(len).saturating_sub(1 + usize::from(i));
            let seq = seq_start + from_msb;
            (seq / 8) * 8 + (7 - seq % 8)
        }
    }
}

fn bits_fit(bytes: usize, start_bit: u16, len: u8, order: ByteOrder) -> bool {
    (1..=64).contains(&len) && (0..len).all(|i| bit_position(start_bit, len, order, i) / 8 < bytes)
}

/// The bits of a signal, unchecked: bits beyond `data` read as 0.
fn get_bits(data: &[u8], start_bit: u16, len: u8, order: ByteOrder) -> u64 {
    let mut raw = 0u64;
    for i in 0..len.min(64) {
        let pos = bit_position(start_bit, len, order, i);
        let bit = data.get(pos / 8).map_or(0, |b| (b >> (pos % 8)) & 1);
        raw |= u64::from(bit) << i;
    }
    raw
}

/// Writes the low `len` bits of `raw`, unchecked: bits beyond `data` are
/// skipped.
fn put_bits(data: &mut [u8], start_bit: u16, len: u8, order: ByteOrder, raw: u64) {
    for i in 0..len.min(64) {
        let pos = bit_position(start_bit, len, order, i);
        if let Some(byte) = data.get_mut(pos / 8) {
            let mask = 1u8 << (pos % 8);
            if (raw >> i) & 1 == 1 {
                *byte |= mask;
            } else {
                *byte &= !mask;
            }
        }
    }
}

/// Reads the `len`-bit unsigned field at `start_bit` (DBC numbering) from
/// `data`. `Err` if any of its bits lies beyond `data` or `len` is not
/// 1..=64.
pub fn unpack_bits(
    data: &[u8],
    start_bit: u16,
    len: u8,
    order: ByteOrder,
) -> Result<u64, BitRangeError> {
    if !bits_fit(data.len(), start_bit, len, order) {
        return Err(BitRangeError {
            start_bit,
            len,
            bytes: data.len(),
        });
    }
    Ok(get_bits(data, start_bit, len, order))
}

/// Writes the low `len` bits of `raw` as the field at `start_bit` (DBC
/// numbering) into `data`, leaving the other bits alone. `Err`, with `data`
/// untouched, if any of its bits lies beyond `data` or `len` is not 1..=64.
pub fn pack_bits(
    data: &mut [u8],
    start_bit: u16,
    len: u8,
    order: ByteOrder,
    raw: u64,
) -> Result<(), BitRangeError> {
    if !bits_fit(data.len(), start_bit, len, order) {
        return Err(BitRangeError {
            start_bit,
            len,
            bytes: data.len(),
        });
    }
    put_bits(data, start_bit, len, order, raw);
    Ok(())
}

/// Why a signal's layout is not usable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LayoutError {
    /// Length outside 1..=[`MAX_SIGNAL_BITS`].
    #[error("length {0} bits is outside 1..=32")]
    BadLength(u64),
    /// A start bit beyond any frame.
    #[error("start bit {0} is beyond any frame")]
    BadStartBit(u64),
    /// Factor zero or not finite.
    #[error("factor {0} must be finite and non-zero")]
    BadFactor(f64),
    /// Offset not finite.
    #[error("offset {0} must be finite")]
    BadOffset(f64),
    /// `min > max` or not finite.
    #[error("range [{min}|{max}] is not a finite range")]
    BadRange {
        /// The DBC minimum.
        min: f64,
        /// The DBC maximum.
        max: f64,
    },
    /// No raw value of the field maps into `[min|max]`.
    #[error("no raw value of the field falls in [{min}|{max}]")]
    EmptyRange {
        /// The DBC minimum.
        min: f64,
        /// The DBC maximum.
        max: f64,
    },
    /// The bits go past the message's length.
    #[error("its bits do not fit in {dlc} data bytes")]
    DoesNotFit {
        /// The message's length.
        dlc: u8,
    },
    /// The bits overlap another signal's.
    #[error("its bits overlap signal {0}")]
    Overlaps(String),
    /// A multiplexed signal (not supported).
    #[error("multiplexed signals are not supported")]
    Multiplexed,
    /// An IEEE float signal (not supported).
    #[error("IEEE float signals are not supported")]
    Float,
}

/// One signal's layout and scaling, as read from the DBC:
/// `physical = raw * factor + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalLayout {
    name: String,
    start_bit: u16,
    len: u8,
    byte_order: ByteOrder,
    signed: bool,
    factor: f64,
    offset: f64,
    min: f64,
    max: f64,
    unit: String,
    raw_min: i64,
    raw_max: i64,
}

impl SignalLayout {
    /// A checked layout. `min == max` (the DBC convention for "no range")
    /// leaves the field's whole raw range; otherwise the raw range is the
    /// raw values whose physical value lies in `[min, max]`.
    pub fn new(
        name: &str,
        start_bit: u16,
        len: u8,
        byte_order: ByteOrder,
        signed: bool,
        factor: f64,
        offset: f64,
        min: f64,
        max: f64,
        unit: &str,
    ) -> Result<Self, LayoutError> {
        if !(1..=MAX_SIGNAL_BITS).contains(&len) {
            return Err(LayoutError::BadLength(u64::from(len)));
        }
        if !factor.is_finite() || factor == 0.0 {
            return Err(LayoutError::BadFactor(factor));
        }
        if !offset.is_finite() {
            return Err(LayoutError::BadOffset(offset));
        }
        if !min.is_finite() || !max.is_finite() || min > max {
            return Err(LayoutError::BadRange { min, max });
        }
        let (bit_lo, bit_hi) = if signed {
            (-(1i64 << (len - 1)), (1i64 << (len - 1)) - 1)
        } else {
            (0, (1i64 << len) - 1)
        };
        let (raw_min, raw_max) = if min < max {
            let a = (min - offset) / factor;
            let b = (max - offset) / factor;
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            (
                ((lo - RAW_EPS).ceil() as i64).max(bit_lo),
                ((hi + RAW_EPS).floor() as i64).min(bit_hi),
            )
        } else {
            (bit_lo, bit_hi)
        };
        if raw_min > raw_max {
            return Err(LayoutError::EmptyRange { min, max });
        }
        Ok(Self {
            name: name.to_owned(),
            start_bit,
            len,
            byte_order,
            signed,
            factor,
            offset,
            min,
            max,
            unit: unit.to_owned(),
            raw_min,
            raw_max,
        })
    }

    /// The DBC signal name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The DBC start bit (the LSB for little-endian, the MSB for big-endian).
    pub fn start_bit(&self) -> u16 {
        self.start_bit
    }

    /// The length in bits.
    pub fn len(&self) -> u8 {
        self.len
    }

    /// Always false: a signal has at least one bit.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The byte order.
    pub fn byte_order(&self) -> ByteOrder {
        self.byte_order
    }

    /// Whether the raw value is two's-complement signed.
    pub fn signed(&self) -> bool {
        self.signed
    }

    /// Physical units per raw count.
    pub fn factor(&self) -> f64 {
        self.factor
    }

    /// Physical value of raw 0.
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// The DBC minimum physical value.
    pub fn min(&self) -> f64 {
        self.min
    }

    /// The DBC maximum physical value.
    pub fn max(&self) -> f64 {
        self.max
    }

    /// The DBC unit string.
    pub fn unit(&self) -> &str {
        &self.unit
    }

    /// The raw values encoders produce and decoders accept, inclusive.
    pub fn raw_range(&self) -> (i64, i64) {
        (self.raw_min, self.raw_max)
    }

    /// Whether `raw` is in [`raw_range`](Self::raw_range).
    pub fn raw_in_range(&self, raw: i64) -> bool {
        (self.raw_min..=self.raw_max).contains(&raw)
    }

    /// The raw value of a physical value: rounded to the nearest count and
    /// clamped to the raw range (so to `[min, max]`); NaN counts as 0.
    pub fn to_raw(&self, physical: f64) -> i64 {
        let value = if physical.is_nan() { 0.0 } else { physical };
        let raw = ((value - self.offset) / self.factor).round();
        raw.clamp(self.raw_min as f64, self.raw_max as f64) as i64
    }

    /// The physical value of a raw value.
    pub fn to_physical(&self, raw: i64) -> f64 {
        raw as f64 * self.factor + self.offset
    }

    fn bits_to_raw(&self, bits: u64) -> i64 {
        let len = u32::from(self.len);
        if self.signed && (bits >> (len - 1)) & 1 == 1 {
            bits as i64 - (1i64 << len)
        } else {
            bits as i64
        }
    }

    fn raw_to_bits(&self, raw: i64) -> u64 {
        (raw as u64) & ((1u64 << self.len) - 1)
    }

    fn fits(&self, bytes: usize) -> bool {
        bits_fit(bytes, self.start_bit, self.len, self.byte_order)
    }

    fn err(&self, bytes: usize) -> BitRangeError {
        BitRangeError {
            start_bit: self.start_bit,
            len: self.len,
            bytes,
        }
    }

    fn get_raw(&self, data: &[u8]) -> i64 {
        self.bits_to_raw(get_bits(data, self.start_bit, self.len, self.byte_order))
    }

    fn put_raw(&self, data: &mut [u8], raw: i64) {
        put_bits(
            data,
            self.start_bit,
            self.len,
            self.byte_order,
            self.raw_to_bits(raw),
        );
    }

    /// The raw value (sign-extended if signed) in `data`.
    pub fn read_raw(&self, data: &[u8]) -> Result<i64, BitRangeError> {
        if !self.fits(data.len()) {
            return Err(self.err(data.len()));
        }
        Ok(self.get_raw(data))
    }

    /// Writes a raw value (its low `len` bits, as is) into `data`.
    pub fn write_raw(&self, data: &mut [u8], raw: i64) -> Result<(), BitRangeError> {
        if !self.fits(data.len()) {
            return Err(self.err(data.len()));
        }
        self.put_raw(data, raw);
        Ok(())
    }

    /// The physical value in `data` (not range-checked).
    pub fn read(&self, data: &[u8]) -> Result<f64, BitRangeError> {
        Ok(self.to_physical(self.read_raw(data)?))
    }

    /// Writes a physical value into `data`, rounded and clamped as
    /// [`to_raw`](Self::to_raw) does.
    pub fn write(&self, data: &mut [u8], physical: f64) -> Result<(), BitRangeError> {
        self.write_raw(data, self.to_raw(physical))
    }

    /// The frame bits this signal covers, as a mask over the 64 bits of a
    /// classic frame (bit `byte * 8 + bit`).
    fn mask(&self) -> u64 {
        (0..self.len).fold(0u64, |mask, i| {
            let pos = bit_position(self.start_bit, self.len, self.byte_order, i);
            mask | 1u64.checked_shl(pos as u32).unwrap_or(0)
        })
    }
}

/// One message's layout, as read from the DBC.
#[derive(Debug, Clone, PartialEq)]
pub struct MessageLayout {
    name: String,
    id: CanId,
    dlc: u8,
    period_ms: Option<u32>,
    transmitter: Option<String>,
    comment: Option<String>,
    signals: Vec<SignalLayout>,
}

impl MessageLayout {
    /// The DBC message name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The CAN id.
    pub fn id(&self) -> CanId {
        self.id
    }

    /// The data length in bytes.
    pub fn dlc(&self) -> u8 {
        self.dlc
    }

    /// The period from the DBC's `GenMsgCycleTime` attribute, if set and
    /// non-zero, in milliseconds.
    pub fn period_ms(&self) -> Option<u32> {
        self.period_ms
    }

    /// The sending node.
    pub fn transmitter(&self) -> Option<&str> {
        self.transmitter.as_deref()
    }

    /// The message's `CM_` comment.
    pub fn comment(&self) -> Option<&str> {
        self.comment.as_deref()
    }

    /// Its signals, in DBC order.
    pub fn signals(&self) -> &[SignalLayout] {
        &self.signals
    }

    /// A signal by its DBC name.
    pub fn signal(&self, name: &str) -> Option<&SignalLayout> {
        self.signals.iter().find(|s| s.name == name)
    }

    /// The checksum of a payload under this message's id, per the rule in
    /// the module docs; `None` if the message has no `checksum` signal.
    pub fn checksum(&self, data: &[u8]) -> Option<u8> {
        self.signal(CHECKSUM_SIGNAL)
            .map(|sig| compute_checksum(self.id, data, sig))
    }
}

/// `((sum of the first 8 data bytes with the checksum's bits zeroed + low
/// byte of the id) mod 256) XOR 0xFF`.
fn compute_checksum(id: CanId, data: &[u8], checksum: &SignalLayout) -> u8 {
    let mut copy = [0u8; 8];
    for (slot, byte) in copy.iter_mut().zip(data) {
        *slot = *byte;
    }
    checksum.put_raw(&mut copy, 0);
    let sum = copy
        .iter()
        .fold(id.raw() & 0xFF, |sum, byte| sum + u32::from(*byte));
    ((sum & 0xFF) as u8) ^ 0xFF
}

/// Why a DBC file is not a usable VCU definition.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum VcuDbcError {
    /// `can_dbc` rejected the text.
    #[error("the DBC does not parse: {0}")]
    Parse(String),
    /// A message id out of range.
    #[error("message {message}: {source}")]
    BadId {
        /// The DBC message name.
        message: String,
        /// Why.
        source: CanFrameError,
    },
    /// A message longer than 8 bytes.
    #[error("message {message} is {size} bytes; classic CAN carries at most 8")]
    BadDlc {
        /// The DBC message name.
        message: String,
        /// Its DBC size.
        size: u64,
    },
    /// Two messages with one id.
    #[error("two messages share CAN id {0}")]
    DuplicateId(CanId),
    /// A signal whose layout is not usable.
    #[error("signal {message}.{signal}: {source}")]
    Signal {
        /// The DBC message name.
        message: String,
        /// The DBC signal name.
        signal: String,
        /// Why.
        source: LayoutError,
    },
    /// A message the VCU needs is missing.
    #[error("the DBC has no message {0}")]
    MissingMessage(&'static str),
    /// A signal the VCU needs is missing.
    #[error("message {message} has no signal {signal}")]
    MissingSignal {
        /// The message.
        message: &'static str,
        /// The missing signal.
        signal: &'static str,
    },
    /// A signal has the wrong shape for its role.
    #[error("signal {message}.{signal} must be {expected}")]
    WrongShape {
        /// The message.
        message: &'static str,
        /// The signal.
        signal: &'static str,
        /// What it must be.
        expected: &'static str,
    },
    /// An enum signal's `VAL_` table does not match the Rust enum.
    #[error("signal {message}.{signal}: its VAL_ table must be exactly {expected}")]
    ValueTable {
        /// The message.
        message: &'static str,
        /// The signal.
        signal: &'static str,
        /// The table expected.
        expected: String,
    },
}

/// Why a CAN frame is not a valid VCU message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum VcuDecodeError {
    /// No VCU message has this id.
    #[error("CAN id {0} is not a VCU message")]
    UnknownId(CanId),
    /// The frame is not the message asked for.
    #[error("{message} has id {expected}, the frame {got}")]
    WrongId {
        /// The message asked for.
        message: &'static str,
        /// Its id.
        expected: CanId,
        /// The frame's id.
        got: CanId,
    },
    /// The frame's length is not the message's.
    #[error("{message} carries {expected} bytes, the frame {got}")]
    WrongDlc {
        /// The message.
        message: &'static str,
        /// Its length.
        expected: u8,
        /// The frame's length.
        got: u8,
    },
    /// The checksum does not match.
    #[error("{message}: checksum {got:#04X}, expected {expected:#04X}")]
    BadChecksum {
        /// The message.
        message: &'static str,
        /// The checksum of the payload.
        expected: u8,
        /// The checksum in the frame.
        got: u8,
    },
    /// A raw value outside the signal's DBC range.
    #[error("{message}.{signal}: raw value {raw} is outside the DBC range")]
    OutOfRange {
        /// The message.
        message: &'static str,
        /// The signal.
        signal: &'static str,
        /// The raw value.
        raw: i64,
    },
    /// An enum signal's raw value names no variant.
    #[error("{message}.{signal}: raw value {raw} is not in its value table")]
    BadEnum {
        /// The message.
        message: &'static str,
        /// The signal.
        signal: &'static str,
        /// The raw value.
        raw: i64,
    },
}

/// A signal the typed codecs use, resolved by name at parse time.
#[derive(Debug, Clone, PartialEq)]
struct Field {
    message: &'static str,
    name: &'static str,
    layout: SignalLayout,
}

impl Field {
    fn put(&self, data: &mut [u8], physical: f64) {
        self.layout.put_raw(data, self.layout.to_raw(physical));
    }

    fn put_raw(&self, data: &mut [u8], raw: i64) {
        let (lo, hi) = self.layout.raw_range();
        self.layout.put_raw(data, raw.clamp(lo, hi));
    }

    fn raw(&self, data: &[u8]) -> Result<i64, VcuDecodeError> {
        let raw = self.layout.get_raw(data);
        if self.layout.raw_in_range(raw) {
            Ok(raw)
        } else {
            Err(VcuDecodeError::OutOfRange {
                message: self.message,
                signal: self.name,
                raw,
            })
        }
    }

    fn physical(&self, data: &[u8]) -> Result<f64, VcuDecodeError> {
        Ok(self.layout.to_physical(self.raw(data)?))
    }

    fn flag(&self, data: &[u8]) -> Result<bool, VcuDecodeError> {
        Ok(self.raw(data)? != 0)
    }

    fn expect(
        &self,
        ok: impl Fn(&SignalLayout) -> bool,
        expected: &'static str,
    ) -> Result<(), VcuDbcError> {
        if ok(&self.layout) {
            Ok(())
        } else {
            Err(VcuDbcError::WrongShape {
                message: self.message,
                signal: self.name,
                expected,
            })
        }
    }
}

/// A message the typed codecs use, with its `N` payload signals resolved.
#[derive(Debug, Clone, PartialEq)]
struct Resolved<const N: usize> {
    message: &'static str,
    id: CanId,
    dlc: u8,
    fields: [Field; N],
    counter: Field,
    checksum: Field,
}

impl<const N: usize> Resolved<N> {
    fn new(
        messages: &[MessageLayout],
        message: &'static str,
        names: [&'static str; N],
    ) -> Result<Self, VcuDbcError> {
        let layout = messages
            .iter()
            .find(|m| m.name == message)
            .ok_or(VcuDbcError::MissingMessage(message))?;
        let field = |name: &'static str| {
            layout
                .signal(name)
                .map(|sig| Field {
                    message,
                    name,
                    layout: sig.clone(),
                })
                .ok_or(VcuDbcError::MissingSignal {
                    message,
                    signal: name,
                })
        };
        let mut fields = Vec::with_capacity(N);
        for name in names {
            fields.push(field(name)?);
        }
        let fields: [Field; N] = fields.try_into().map_err(|_| VcuDbcError::MissingSignal {
            message,
            signal: "(payload)",
        })?;
        let counter = field(COUNTER_SIGNAL)?;
        counter.expect(|s| s.len == 4 && !s.signed, "4 unsigned bits")?;
        let checksum = field(CHECKSUM_SIGNAL)?;
        checksum.expect(|s| s.len == 8 && !s.signed, "8 unsigned bits")?;
        Ok(Self {
            message,
            id: layout.id,
            dlc: layout.dlc,
            fields,
            counter,
            checksum,
        })
    }

    /// The frame of a payload: counter (mod 16) and checksum filled in.
    fn finish(&self, mut data: [u8; 8], counter: u8) -> CanFrame {
        self.counter
            .layout
            .put_raw(&mut data, i64::from(counter % COUNTER_MODULUS));
        let len = usize::from(self.dlc);
        let sum = compute_checksum(
            self.id,
            data.get(..len).unwrap_or(&data),
            &self.checksum.layout,
        );
        self.checksum.layout.put_raw(&mut data, i64::from(sum));
        CanFrame::from_array(self.id, data, self.dlc)
    }

    /// The payload of a frame of this message, after the id, length and
    /// checksum checks.
    fn check<'f>(&self, frame: &'f CanFrame) -> Result<&'f [u8], VcuDecodeError> {
        if frame.id() != self.id {
            return Err(VcuDecodeError::WrongId {
                message: self.message,
                expected: self.id,
                got: frame.id(),
            });
        }
        if frame.len() != self.dlc {
            return Err(VcuDecodeError::WrongDlc {
                message: self.message,
                expected: self.dlc,
                got: frame.len(),
            });
        }
        let data = frame.data();
        let expected = compute_checksum(self.id, data, &self.checksum.layout);
        let got = (self.checksum.layout.get_raw(data) & 0xFF) as u8;
        if got != expected {
            return Err(VcuDecodeError::BadChecksum {
                message: self.message,
                expected,
                got,
            });
        }
        Ok(data)
    }

    fn counter(&self, data: &[u8]) -> u8 {
        (self.counter.layout.get_raw(data) & 0x0F) as u8
    }
}

/// The five VCU messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VcuMessageKind {
    /// `NAV_VelocityRef`, NAV → VCU.
    VelocityRef,
    /// `NAV_Heartbeat`, NAV → VCU.
    Heartbeat,
    /// `VCU_Odometry`, VCU → NAV.
    Odometry,
    /// `VCU_Imu`, VCU → NAV.
    Imu,
    /// `VCU_State`, VCU → NAV.
    State,
}

impl VcuMessageKind {
    /// All five.
    pub const ALL: [VcuMessageKind; 5] = [
        VcuMessageKind::VelocityRef,
        VcuMessageKind::Heartbeat,
        VcuMessageKind::Odometry,
        VcuMessageKind::Imu,
        VcuMessageKind::State,
    ];

    /// The message's name in the DBC.
    pub fn dbc_name(self) -> &'static str {
        match self {
            VcuMessageKind::VelocityRef => "NAV_VelocityRef",
            VcuMessageKind::Heartbeat => "NAV_Heartbeat",
            VcuMessageKind::Odometry => "VCU_Odometry",
            VcuMessageKind::Imu => "VCU_Imu",
            VcuMessageKind::State => "VCU_State",
        }
    }
}

const VELOCITY_REF_SIGNALS: [&str; 2] = ["v_ref", "omega_ref"];
const HEARTBEAT_SIGNALS: [&str; 1] = ["requested_mode"];
const ODOMETRY_SIGNALS: [&str; 2] = ["v_meas", "yaw_rate_meas"];
const IMU_SIGNALS: [&str; 4] = ["pitch", "roll", "yaw_rate", "accel_x"];
const STATE_SIGNALS: [&str; 8] = [
    "vcu_mode",
    "fault_vref_timeout",
    "fault_heartbeat_timeout",
    "fault_bad_checksum",
    "fault_bad_counter",
    "fault_motor",
    "fault_tilt",
    "bad_frames",
];

/// The VCU's CAN definition, parsed from a DBC file: every message's layout,
/// and the five the typed codecs use resolved and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct VcuDbc {
    messages: Vec<MessageLayout>,
    velocity_ref: Resolved<2>,
    heartbeat: Resolved<1>,
    odometry: Resolved<2>,
    imu: Resolved<4>,
    state: Resolved<8>,
}

fn numeric(value: NumericValue) -> f64 {
    match value {
        NumericValue::Uint(u) => u as f64,
        NumericValue::Int(i) => i as f64,
        NumericValue::Double(d) => d,
    }
}

fn signal_layout(
    dbc: &Dbc,
    message: &can_dbc::Message,
    signal: &can_dbc::Signal,
) -> Result<SignalLayout, LayoutError> {
    if signal.multiplexer_indicator != MultiplexIndicator::Plain {
        return Err(LayoutError::Multiplexed);
    }
    if let Some(kind) = dbc.extended_value_type_for_signal(message.id, &signal.name)
        && *kind != SignalExtendedValueType::SignedOrUnsignedInteger
    {
        return Err(LayoutError::Float);
    }
    let start_bit = u16::try_from(signal.start_bit)
        .ok()
        .filter(|s| *s < 64)
        .ok_or(LayoutError::BadStartBit(signal.start_bit))?;
    let len = u8::try_from(signal.size).map_err(|_| LayoutError::BadLength(signal.size))?;
    SignalLayout::new(
        &signal.name,
        start_bit,
        len,
        match signal.byte_order {
            can_dbc::ByteOrder::LittleEndian => ByteOrder::LittleEndian,
            can_dbc::ByteOrder::BigEndian => ByteOrder::BigEndian,
        },
        signal.value_type == can_dbc::ValueType::Signed,
        signal.factor,
        signal.offset,
        numeric(signal.min),
        numeric(signal.max),
        &signal.unit,
    )
}

fn message_layout(dbc: &Dbc, message: &can_dbc::Message) -> Result<MessageLayout, VcuDbcError> {
    let id = match message.id {
        MessageId::Standard(id) => CanId::standard(id),
        MessageId::Extended(id) => CanId::extended(id),
    }
    .map_err(|source| VcuDbcError::BadId {
        message: message.name.clone(),
        source,
    })?;
    let dlc = u8::try_from(message.size)
        .ok()
        .filter(|d| *d <= MAX_DLC)
        .ok_or(VcuDbcError::BadDlc {
            message: message.name.clone(),
            size: message.size,
        })?;
    let period_ms = match dbc.message_attribute(message.id, CYCLE_TIME_ATTRIBUTE) {
        Some(AttributeValue::Uint(u)) => u32::try_from(*u).ok(),
        Some(AttributeValue::Int(i)) => u32::try_from(*i).ok(),
        _ => None,
    }
    .filter(|p| *p > 0);
    let signal_error = |signal: &str, source| VcuDbcError::Signal {
        message: message.name.clone(),
        signal: signal.to_owned(),
        source,
    };
    let mut signals: Vec<SignalLayout> = Vec::with_capacity(message.signals.len());
    for signal in &message.signals {
        let layout =
            signal_layout(dbc, message, signal).map_err(|e| signal_error(&signal.name, e))?;
        if !layout.fits(usize::from(dlc)) {
            return Err(signal_error(&signal.name, LayoutError::DoesNotFit { dlc }));
        }
        if let Some(other) = signals.iter().find(|o| o.mask() & layout.mask() != 0) {
            return Err(signal_error(
                &signal.name,
                LayoutError::Overlaps(other.name.clone()),
            ));
        }
        signals.push(layout);
    }
    Ok(MessageLayout {
        name: message.name.clone(),
        id,
        dlc,
        period_ms,
        transmitter: message.transmitter.clone(),
        comment: dbc.message_comment(message.id).map(str::to_owned),
        signals,
    })
}

/// Checks that an enum signal's `VAL_` table is exactly `expected`.
fn check_value_table(
    dbc: &Dbc,
    id: CanId,
    message: &'static str,
    signal: &'static str,
    expected: &[(i64, &str)],
) -> Result<(), VcuDbcError> {
    let message_id = if id.is_extended() {
        MessageId::Extended(id.raw())
    } else {
        MessageId::Standard(u16::try_from(id.raw()).unwrap_or(u16::MAX))
    };
    let table = dbc
        .value_descriptions_for_signal(message_id, signal)
        .unwrap_or(&[]);
    let matches = table.len() == expected.len()
        && expected
            .iter()
            .all(|(raw, name)| table.iter().any(|d| d.id == *raw && d.description == *name));
    if matches {
        Ok(())
    } else {
        Err(VcuDbcError::ValueTable {
            message,
            signal,
            expected: expected
                .iter()
                .map(|(raw, name)| format!("{raw} \"{name}\""))
                .collect::<Vec<_>>()
                .join(" "),
        })
    }
}

impl VcuDbc {
    /// Parses and checks a DBC text: every message and signal must have a
    /// usable layout (at most 8 bytes, signals inside the frame and not
    /// overlapping, integer, not multiplexed), the five VCU messages must
    /// have their signals, a 4-bit `rolling_counter` and an 8-bit
    /// `checksum`, the fault signals must be 1 bit, and the enum signals'
    /// `VAL_` tables must match [`RequestedMode`] and [`VcuMode`].
    pub fn parse(text: &str) -> Result<Self, VcuDbcError> {
        let dbc = Dbc::try_from(text).map_err(|e| VcuDbcError::Parse(e.to_string()))?;
        let mut messages: Vec<MessageLayout> = Vec::with_capacity(dbc.messages.len());
        for message in &dbc.messages {
            let layout = message_layout(&dbc, message)?;
            if messages.iter().any(|m| m.id == layout.id) {
                return Err(VcuDbcError::DuplicateId(layout.id));
            }
            messages.push(layout);
        }
        let velocity_ref = Resolved::new(
            &messages,
            VcuMessageKind::VelocityRef.dbc_name(),
            VELOCITY_REF_SIGNALS,
        )?;
        let heartbeat = Resolved::new(
            &messages,
            VcuMessageKind::Heartbeat.dbc_name(),
            HEARTBEAT_SIGNALS,
        )?;
        let odometry = Resolved::new(
            &messages,
            VcuMessageKind::Odometry.dbc_name(),
            ODOMETRY_SIGNALS,
        )?;
        let imu = Resolved::new(&messages, VcuMessageKind::Imu.dbc_name(), IMU_SIGNALS)?;
        let state = Resolved::new(&messages, VcuMessageKind::State.dbc_name(), STATE_SIGNALS)?;
        let [mode, flags @ .., bad_frames] = &state.fields;
        for flag in flags {
            flag.expect(|s| s.len == 1 && !s.signed, "1 unsigned bit")?;
        }
        bad_frames.expect(|s| !s.signed && s.len <= 16, "unsigned, at most 16 bits")?;
        let [requested_mode] = &heartbeat.fields;
        check_value_table(
            &dbc,
            heartbeat.id,
            heartbeat.message,
            requested_mode.name,
            &RequestedMode::ALL.map(|m| (m.raw(), m.dbc_name())),
        )?;
        check_value_table(
            &dbc,
            state.id,
            state.message,
            mode.name,
            &VcuMode::ALL.map(|m| (m.raw(), m.dbc_name())),
        )?;
        Ok(Self {
            messages,
            velocity_ref,
            heartbeat,
            odometry,
            imu,
            state,
        })
    }

    /// The bundled `missions/robots/yape-vcu.dbc`, parsed once.
    pub fn bundled() -> Result<&'static VcuDbc, VcuDbcError> {
        static BUNDLED: OnceLock<Result<VcuDbc, VcuDbcError>> = OnceLock::new();
        BUNDLED
            .get_or_init(|| VcuDbc::parse(BUNDLED_DBC))
            .as_ref()
            .map_err(Clone::clone)
    }

    /// Every message in the DBC, in file order.
    pub fn messages(&self) -> &[MessageLayout] {
        &self.messages
    }

    /// A message by its DBC name.
    pub fn message(&self, name: &str) -> Option<&MessageLayout> {
        self.messages.iter().find(|m| m.name == name)
    }

    /// A message by its CAN id.
    pub fn message_by_id(&self, id: CanId) -> Option<&MessageLayout> {
        self.messages.iter().find(|m| m.id == id)
    }

    /// The layout of one of the five VCU messages.
    pub fn layout(&self, kind: VcuMessageKind) -> Option<&MessageLayout> {
        self.message(kind.dbc_name())
    }

    /// The CAN id of one of the five VCU messages.
    pub fn id(&self, kind: VcuMessageKind) -> CanId {
        match kind {
            VcuMessageKind::VelocityRef => self.velocity_ref.id,
            VcuMessageKind::Heartbeat => self.heartbeat.id,
            VcuMessageKind::Odometry => self.odometry.id,
            VcuMessageKind::Imu => self.imu.id,
            VcuMessageKind::State => self.state.id,
        }
    }

    /// Which VCU message a CAN id carries, if any.
    pub fn kind_of(&self, id: CanId) -> Option<VcuMessageKind> {
        VcuMessageKind::ALL.into_iter().find(|k| self.id(*k) == id)
    }
}

/// The next rolling counter value: `(counter + 1) mod 16`.
pub fn next_counter(counter: u8) -> u8 {
    (counter % COUNTER_MODULUS + 1) % COUNTER_MODULUS
}

/// What a received rolling counter says about the stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CounterStatus {
    /// The first counter seen (nothing to compare with).
    First,
    /// The previous counter plus 1 modulo 16.
    InSequence,
    /// The same counter as the previous frame: a stale or stuck sender.
    Repeated,
    /// `missed` counter values (1..=14) were skipped: lost frames.
    Skipped {
        /// How many values were skipped.
        missed: u8,
    },
}

impl CounterStatus {
    /// `First` or `InSequence`.
    pub fn is_ok(self) -> bool {
        matches!(self, CounterStatus::First | CounterStatus::InSequence)
    }
}

/// Follows one stream's rolling counter. Every call remembers the counter it
/// was given, so after a skip or a repeat the stream is back in sequence
/// from the frame that caused it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CounterCheck {
    last: Option<u8>,
}

impl CounterCheck {
    /// A check that has seen nothing.
    pub fn new() -> Self {
        Self::default()
    }

    /// Checks the next counter (taken mod 16) against the previous one.
    pub fn check(&mut self, counter: u8) -> CounterStatus {
        let counter = counter % COUNTER_MODULUS;
        let status = match self.last {
            None => CounterStatus::First,
            Some(last) if counter == last => CounterStatus::Repeated,
            Some(last) if counter == next_counter(last) => CounterStatus::InSequence,
            Some(last) => CounterStatus::Skipped {
                missed: (counter + COUNTER_MODULUS - last - 1) % COUNTER_MODULUS,
            },
        };
        self.last = Some(counter);
        status
    }

    /// Forgets the previous counter (after a timeout, say): the next one is
    /// `First`.
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// The previous counter, if any.
    pub fn last(&self) -> Option<u8> {
        self.last
    }
}

/// The mode NAV asks for in its heartbeat (`requested_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RequestedMode {
    /// 0: balance in place, ignore velocity references.
    Standby,
    /// 1: track `NAV_VelocityRef`.
    Drive,
    /// 2: decelerate to a stand.
    BrakeToStop,
}

impl RequestedMode {
    /// All modes, by raw value.
    pub const ALL: [RequestedMode; 3] = [
        RequestedMode::Standby,
        RequestedMode::Drive,
        RequestedMode::BrakeToStop,
    ];

    /// The raw value on the wire.
    pub fn raw(self) -> i64 {
        match self {
            RequestedMode::Standby => 0,
            RequestedMode::Drive => 1,
            RequestedMode::BrakeToStop => 2,
        }
    }

    /// The mode of a raw value.
    pub fn from_raw(raw: i64) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.raw() == raw)
    }

    /// Its name in the DBC's `VAL_` table.
    pub fn dbc_name(self) -> &'static str {
        match self {
            RequestedMode::Standby => "standby",
            RequestedMode::Drive => "drive",
            RequestedMode::BrakeToStop => "brake_to_stop",
        }
    }
}

/// The VCU's own mode (`vcu_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VcuMode {
    /// 0: balancing in place, references ignored.
    Standby,
    /// 1: tracking the velocity references.
    Driving,
    /// 2: braking to a stop, on request or by the stop rule.
    Braking,
    /// 3: motors safe after a motor or tilt fault.
    Fault,
}

impl VcuMode {
    /// All modes, by raw value.
    pub const ALL: [VcuMode; 4] = [
        VcuMode::Standby,
        VcuMode::Driving,
        VcuMode::Braking,
        VcuMode::Fault,
    ];

    /// The raw value on the wire.
    pub fn raw(self) -> i64 {
        match self {
            VcuMode::Standby => 0,
            VcuMode::Driving => 1,
            VcuMode::Braking => 2,
            VcuMode::Fault => 3,
        }
    }

    /// The mode of a raw value.
    pub fn from_raw(raw: i64) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.raw() == raw)
    }

    /// Its name in the DBC's `VAL_` table.
    pub fn dbc_name(self) -> &'static str {
        match self {
            VcuMode::Standby => "standby",
            VcuMode::Driving => "driving",
            VcuMode::Braking => "braking",
            VcuMode::Fault => "fault",
        }
    }
}

/// `NAV_VelocityRef`: the speed and yaw rate the VCU should track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityRef {
    /// Forward speed, m/s, positive forward.
    pub v_ref_mps: f64,
    /// Yaw rate, rad/s, positive turning left.
    pub omega_ref_radps: f64,
    /// Rolling counter, 0..=15 (taken mod 16 on encode).
    pub counter: u8,
}

impl VelocityRef {
    /// The frame, with counter and checksum; values rounded and clamped to
    /// the DBC ranges.
    pub fn encode(&self, dbc: &VcuDbc) -> CanFrame {
        let r = &dbc.velocity_ref;
        let [v_ref, omega_ref] = &r.fields;
        let mut data = [0u8; 8];
        v_ref.put(&mut data, self.v_ref_mps);
        omega_ref.put(&mut data, self.omega_ref_radps);
        r.finish(data, self.counter)
    }

    /// Decodes a frame: `Err` on another id, a wrong length, a bad checksum
    /// or a value outside the DBC range.
    pub fn decode(frame: &CanFrame, dbc: &VcuDbc) -> Result<Self, VcuDecodeError> {
        let r = &dbc.velocity_ref;
        let data = r.check(frame)?;
        let [v_ref, omega_ref] = &r.fields;
        Ok(Self {
            v_ref_mps: v_ref.physical(data)?,
            omega_ref_radps: omega_ref.physical(data)?,
            counter: r.counter(data),
        })
    }
}

/// `NAV_Heartbeat`: NAV's liveness and the mode it asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Heartbeat {
    /// The mode asked for.
    pub mode: RequestedMode,
    /// Rolling counter, 0..=15 (taken mod 16 on encode).
    pub counter: u8,
}

impl Heartbeat {
    /// The frame, with counter and checksum.
    pub fn encode(&self, dbc: &VcuDbc) -> CanFrame {
        let r = &dbc.heartbeat;
        let [mode] = &r.fields;
        let mut data = [0u8; 8];
        mode.put_raw(&mut data, self.mode.raw());
        r.finish(data, self.counter)
    }

    /// Decodes a frame: `Err` on another id, a wrong length, a bad checksum
    /// or an unknown mode.
    pub fn decode(frame: &CanFrame, dbc: &VcuDbc) -> Result<Self, VcuDecodeError> {
        let r = &dbc.heartbeat;
        let data = r.check(frame)?;
        let [mode] = &r.fields;
        let raw = mode.raw(data)?;
        Ok(Self {
            mode: RequestedMode::from_raw(raw).ok_or(VcuDecodeError::BadEnum {
                message: r.message,
                signal: mode.name,
                raw,
            })?,
            counter: r.counter(data),
        })
    }
}

/// `VCU_Odometry`: the base's measured motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Odometry {
    /// Measured forward speed, m/s.
    pub v_meas_mps: f64,
    /// Yaw rate from the wheel speeds, rad/s, positive turning left.
    pub yaw_rate_meas_radps: f64,
    /// Rolling counter, 0..=15 (taken mod 16 on encode).
    pub counter: u8,
}

impl Odometry {
    /// The frame, with counter and checksum; values rounded and clamped.
    pub fn encode(&self, dbc: &VcuDbc) -> CanFrame {
        let r = &dbc.odometry;
        let [v_meas, yaw_rate_meas] = &r.fields;
        let mut data = [0u8; 8];
        v_meas.put(&mut data, self.v_meas_mps);
        yaw_rate_meas.put(&mut data, self.yaw_rate_meas_radps);
        r.finish(data, self.counter)
    }

    /// Decodes a frame: `Err` on another id, a wrong length, a bad checksum
    /// or a value outside the DBC range.
    pub fn decode(frame: &CanFrame, dbc: &VcuDbc) -> Result<Self, VcuDecodeError> {
        let r = &dbc.odometry;
        let data = r.check(frame)?;
        let [v_meas, yaw_rate_meas] = &r.fields;
        Ok(Self {
            v_meas_mps: v_meas.physical(data)?,
            yaw_rate_meas_radps: yaw_rate_meas.physical(data)?,
            counter: r.counter(data),
        })
    }
}

/// `VCU_Imu`: attitude and rates from the VCU's IMU (x forward, y left,
/// z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imu {
    /// Pitch from upright, rad, positive leaning forward.
    pub pitch_rad: f64,
    /// Roll, rad, positive lowering the right side.
    pub roll_rad: f64,
    /// Gyro yaw rate, rad/s, positive turning left.
    pub yaw_rate_radps: f64,
    /// Specific force along x, m/s², positive forward.
    pub accel_x_mps2: f64,
    /// Rolling counter, 0..=15 (taken mod 16 on encode).
    pub counter: u8,
}

impl Imu {
    /// The frame, with counter and checksum; values rounded and clamped.
    pub fn encode(&self, dbc: &VcuDbc) -> CanFrame {
        let r = &dbc.imu;
        let [pitch, roll, yaw_rate, accel_x] = &r.fields;
        let mut data = [0u8; 8];
        pitch.put(&mut data, self.pitch_rad);
        roll.put(&mut data, self.roll_rad);
        yaw_rate.put(&mut data, self.yaw_rate_radps);
        accel_x.put(&mut data, self.accel_x_mps2);
        r.finish(data, self.counter)
    }

    /// Decodes a frame: `Err` on another id, a wrong length, a bad checksum
    /// or a value outside the DBC range.
    pub fn decode(frame: &CanFrame, dbc: &VcuDbc) -> Result<Self, VcuDecodeError> {
        let r = &dbc.imu;
        let data = r.check(frame)?;
        let [pitch, roll, yaw_rate, accel_x] = &r.fields;
        Ok(Self {
            pitch_rad: pitch.physical(data)?,
            roll_rad: roll.physical(data)?,
            yaw_rate_radps: yaw_rate.physical(data)?,
            accel_x_mps2: accel_x.physical(data)?,
            counter: r.counter(data),
        })
    }
}

/// The VCU's fault bits.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct VcuFaults {
    /// No valid `NAV_VelocityRef` for [`STOP_TIMEOUT_S`] while driving.
    pub vref_timeout: bool,
    /// No valid `NAV_Heartbeat` for [`STOP_TIMEOUT_S`].
    pub heartbeat_timeout: bool,
    /// A NAV frame arrived with a bad checksum.
    pub bad_checksum: bool,
    /// A NAV frame arrived with a repeated or skipped counter.
    pub bad_counter: bool,
    /// A motor driver reports a fault.
    pub motor: bool,
    /// Pitch or roll beyond recovery.
    pub tilt: bool,
}

impl VcuFaults {
    /// Whether any bit is set.
    pub fn any(&self) -> bool {
        self.vref_timeout
            || self.heartbeat_timeout
            || self.bad_checksum
            || self.bad_counter
            || self.motor
            || self.tilt
    }
}

/// `VCU_State`: the VCU's mode, faults and receive statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VcuState {
    /// The VCU's mode.
    pub mode: VcuMode,
    /// Its fault bits.
    pub faults: VcuFaults,
    /// NAV frames it rejected since power-up (saturating).
    pub bad_frames: u16,
    /// Rolling counter, 0..=15 (taken mod 16 on encode).
    pub counter: u8,
}

impl VcuState {
    /// The frame, with counter and checksum.
    pub fn encode(&self, dbc: &VcuDbc) -> CanFrame {
        let r = &dbc.state;
        let [
            mode,
            vref,
            heartbeat,
            bad_checksum,
            bad_counter,
            motor,
            tilt,
            bad_frames,
        ] = &r.fields;
        let f = &self.faults;
        let mut data = [0u8; 8];
        mode.put_raw(&mut data, self.mode.raw());
        for (field, bit) in [
            (vref, f.vref_timeout),
            (heartbeat, f.heartbeat_timeout),
            (bad_checksum, f.bad_checksum),
            (bad_counter, f.bad_counter),
            (motor, f.motor),
            (tilt, f.tilt),
        ] {
            field.put_raw(&mut data, i64::from(bit));
        }
        bad_frames.put_raw(&mut data, i64::from(self.bad_frames));
        r.finish(data, self.counter)
    }

    /// Decodes a frame: `Err` on another id, a wrong length, a bad checksum
    /// or an unknown mode.
    pub fn decode(frame: &CanFrame, dbc: &VcuDbc) -> Result<Self, VcuDecodeError> {
        let r = &dbc.state;
        let data = r.check(frame)?;
        let [
            mode,
            vref,
            heartbeat,
            bad_checksum,
            bad_counter,
            motor,
            tilt,
            bad_frames,
        ] = &r.fields;
        let raw_mode = mode.raw(data)?;
        let raw_bad = bad_frames.raw(data)?;
        Ok(Self {
            mode: VcuMode::from_raw(raw_mode).ok_or(VcuDecodeError::BadEnum {
                message: r.message,
                signal: mode.name,
                raw: raw_mode,
            })?,
            faults: VcuFaults {
                vref_timeout: vref.flag(data)?,
                heartbeat_timeout: heartbeat.flag(data)?,
                bad_checksum: bad_checksum.flag(data)?,
                bad_counter: bad_counter.flag(data)?,
                motor: motor.flag(data)?,
                tilt: tilt.flag(data)?,
            },
            bad_frames: u16::try_from(raw_bad).map_err(|_| VcuDecodeError::OutOfRange {
                message: r.message,
                signal: bad_frames.name,
                raw: raw_bad,
            })?,
            counter: r.counter(data),
        })
    }
}

/// Any VCU message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VcuMessage {
    /// `NAV_VelocityRef`.
    VelocityRef(VelocityRef),
    /// `NAV_Heartbeat`.
    Heartbeat(Heartbeat),
    /// `VCU_Odometry`.
    Odometry(Odometry),
    /// `VCU_Imu`.
    Imu(Imu),
    /// `VCU_State`.
    State(VcuState),
}

impl VcuMessage {
    /// Which message this is.
    pub fn kind(&self) -> VcuMessageKind {
        match self {
            VcuMessage::VelocityRef(_) => VcuMessageKind::VelocityRef,
            VcuMessage::Heartbeat(_) => VcuMessageKind::Heartbeat,
            VcuMessage::Odometry(_) => VcuMessageKind::Odometry,
            VcuMessage::Imu(_) => VcuMessageKind::Imu,
            VcuMessage::State(_) => VcuMessageKind::State,
        }
    }

    /// Its rolling counter.
    pub fn counter(&self) -> u8 {
        match self {
            VcuMessage::VelocityRef(m) => m.counter,
            VcuMessage::Heartbeat(m) => m.counter,
            VcuMessage::Odometry(m) => m.counter,
            VcuMessage::Imu(m) => m.counter,
            VcuMessage::State(m) => m.counter,
        }
    }

    /// The frame, with counter and checksum.
    pub fn encode(&self, dbc: &VcuDbc) -> CanFrame {
        match self {
            VcuMessage::VelocityRef(m) => m.encode(dbc),
            VcuMessage::Heartbeat(m) => m.encode(dbc),
            VcuMessage::Odometry(m) => m.encode(dbc),
            VcuMessage::Imu(m) => m.encode(dbc),
            VcuMessage::State(m) => m.encode(dbc),
        }
    }

    /// Decodes any VCU frame: `Err` on an id that is no VCU message, a wrong
    /// length, a bad checksum or a value the DBC does not allow.
    pub fn decode(frame: &CanFrame, dbc: &VcuDbc) -> Result<Self, VcuDecodeError> {
        match dbc.kind_of(frame.id()) {
            Some(VcuMessageKind::VelocityRef) => {
                VelocityRef::decode(frame, dbc).map(VcuMessage::VelocityRef)
            }
            Some(VcuMessageKind::Heartbeat) => {
                Heartbeat::decode(frame, dbc).map(VcuMessage::Heartbeat)
            }
            Some(VcuMessageKind::Odometry) => {
                Odometry::decode(frame, dbc).map(VcuMessage::Odometry)
            }
            Some(VcuMessageKind::Imu) => Imu::decode(frame, dbc).map(VcuMessage::Imu),
            Some(VcuMessageKind::State) => VcuState::decode(frame, dbc).map(VcuMessage::State),
            None => Err(VcuDecodeError::UnknownId(frame.id())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slcan::encode_frame;

    fn dbc() -> &'static VcuDbc {
        VcuDbc::bundled().expect("the bundled DBC parses")
    }

    #[test]
    fn the_bundled_dbc_parses() {
        let dbc = VcuDbc::parse(BUNDLED_DBC).unwrap();
        assert_eq!(dbc.messages().len(), 5);
        let ids: Vec<u32> = VcuMessageKind::ALL
            .iter()
            .map(|k| dbc.id(*k).raw())
            .collect();
        assert_eq!(ids, [0x100, 0x101, 0x200, 0x201, 0x210]);
        let periods: Vec<Option<u32>> = VcuMessageKind::ALL
            .iter()
            .map(|k| dbc.layout(*k).unwrap().period_ms())
            .collect();
        assert_eq!(
            periods,
            [Some(100), Some(100), Some(20), Some(20), Some(100)]
        );
        for m in dbc.messages() {
            assert_eq!(m.dlc(), 8, "{}", m.name());
            assert!(m.comment().is_some(), "{}", m.name());
        }
        let vref = dbc.layout(VcuMessageKind::VelocityRef).unwrap();
        assert_eq!(vref.transmitter(), Some("NAV"));
        let v = vref.signal("v_ref").unwrap();
        assert_eq!(
            (v.start_bit(), v.len(), v.byte_order(), v.signed()),
            (0, 16, ByteOrder::LittleEndian, true)
        );
        assert_eq!(
            (v.factor(), v.offset(), v.min(), v.max()),
            (0.001, 0.0, -1.5, 1.5)
        );
        assert_eq!(v.unit(), "m/s");
        assert_eq!(v.raw_range(), (-1500, 1500));
        assert_eq!(
            dbc.kind_of(CanId::standard(0x201).unwrap()),
            Some(VcuMessageKind::Imu)
        );
        assert_eq!(dbc.kind_of(CanId::extended(0x201).unwrap()), None);
    }

    #[test]
    fn a_bad_dbc_is_an_error() {
        assert!(matches!(
            VcuDbc::parse("this is no DBC"),
            Err(VcuDbcError::Parse(_))
        ));
        // Drop the heartbeat's mode signal.
        let text = BUNDLED_DBC.replace(" SG_ requested_mode ", " SG_ requested_mode_x ");
        assert_eq!(
            VcuDbc::parse(&text),
            Err(VcuDbcError::MissingSignal {
                message: "NAV_Heartbeat",
                signal: "requested_mode"
            })
        );
        // A counter of the wrong size.
        let text =
            BUNDLED_DBC.replacen("rolling_counter : 52|4@1+", "rolling_counter : 52|3@1+", 1);
        assert!(matches!(
            VcuDbc::parse(&text),
            Err(VcuDbcError::WrongShape {
                signal: "rolling_counter",
                ..
            })
        ));
        // Overlapping signals.
        let text = BUNDLED_DBC.replace("omega_ref : 16|16@1-", "omega_ref : 15|16@1-");
        assert!(matches!(
            VcuDbc::parse(&text),
            Err(VcuDbcError::Signal {
                source: LayoutError::Overlaps(_),
                ..
            })
        ));
        // A VAL_ table that disagrees with the Rust enum.
        let text = BUNDLED_DBC.replace("3 \"fault\"", "3 \"broken\"");
        assert!(matches!(
            VcuDbc::parse(&text),
            Err(VcuDbcError::ValueTable { .. })
        ));
    }

    #[test]
    fn little_endian_known_vectors() {
        // 0xABC at 4|12@1+: bits 4..15. Bits 0..3 of the value (0xC) go to
        // byte 0 bits 4..7 -> byte 0 = 0xC0; bits 4..11 (0xAB) fill byte 1.
        let mut data = [0u8; 2];
        pack_bits(&mut data, 4, 12, ByteOrder::LittleEndian, 0xABC).unwrap();
        assert_eq!(data, [0xC0, 0xAB]);
        assert_eq!(
            unpack_bits(&data, 4, 12, ByteOrder::LittleEndian),
            Ok(0xABC)
        );
        // -250 in 16 signed bits is 65536 - 250 = 65286 = 0xFF06 -> 06 FF.
        let sig = SignalLayout::new(
            "w",
            0,
            16,
            ByteOrder::LittleEndian,
            true,
            0.001,
            0.0,
            -1.0,
            1.0,
            "rad/s",
        )
        .unwrap();
        let mut data = [0u8; 2];
        sig.write(&mut data, -0.25).unwrap();
        assert_eq!(data, [0x06, 0xFF]);
        assert_eq!(sig.read_raw(&data), Ok(-250));
        // Bits outside the data are an error and leave it untouched.
        assert!(pack_bits(&mut data, 12, 8, ByteOrder::LittleEndian, 0xFF).is_err());
        assert_eq!(data, [0x06, 0xFF]);
        assert!(unpack_bits(&data, 0, 0, ByteOrder::LittleEndian).is_err());
        assert_eq!(
            unpack_bits(&[0xFF; 8], 0, 64, ByteOrder::LittleEndian),
            Ok(u64::MAX)
        );
    }

    #[test]
    fn big_endian_known_vectors() {
        // 0x1234 at 7|16@0+: MSB is byte 0 bit 7 -> plain big-endian 12 34.
        let mut data = [0u8; 2];
        pack_bits(&mut data, 7, 16, ByteOrder::BigEndian, 0x1234).unwrap();
        assert_eq!(data, [0x12, 0x34]);
        // 0xABC at 3|12@0+: MSB at byte 0 bit 3, so the top nibble 0xA fills
        // byte 0 bits 3..0 -> 0x0A, and the low byte 0xBC fills byte 1.
        let mut data = [0u8; 2];
        pack_bits(&mut data, 3, 12, ByteOrder::BigEndian, 0xABC).unwrap();
        assert_eq!(data, [0x0A, 0xBC]);
        assert_eq!(unpack_bits(&data, 3, 12, ByteOrder::BigEndian), Ok(0xABC));
        // 5 bits at 1|5@0+ (value 0b10110): byte 0 bits 1,0 = 1,0; byte 1
        // bits 7,6,5 = 1,1,0 -> [0x02, 0xC0].
        let mut data = [0u8; 2];
        pack_bits(&mut data, 1, 5, ByteOrder::BigEndian, 0b10110).unwrap();
        assert_eq!(data, [0x02, 0xC0]);
        assert!(pack_bits(&mut [0u8; 1], 3, 12, ByteOrder::BigEndian, 1).is_err());
    }

    #[test]
    fn rounding_and_clamping() {
        let dbc = dbc();
        let v = dbc
            .layout(VcuMessageKind::VelocityRef)
            .unwrap()
            .signal("v_ref")
            .unwrap();
        assert_eq!(v.to_raw(0.0014), 1);
        assert_eq!(v.to_raw(0.0016), 2);
        assert_eq!(v.to_raw(-0.0016), -2);
        assert_eq!(v.to_raw(1.5), 1500);
        assert_eq!(v.to_raw(7.0), 1500);
        assert_eq!(v.to_raw(f64::NEG_INFINITY), -1500);
        assert_eq!(v.to_raw(f64::NAN), 0);
        let frame = VelocityRef {
            v_ref_mps: 40.0,
            omega_ref_radps: -40.0,
            counter: 0,
        }
        .encode(dbc);
        let back = VelocityRef::decode(&frame, dbc).unwrap();
        assert_eq!((back.v_ref_mps, back.omega_ref_radps), (1.5, -1.0));
    }

    /// The worked example of docs/wire-vcu.md.
    #[test]
    fn the_documented_example_frame() {
        let dbc = dbc();
        let frame = VelocityRef {
            v_ref_mps: 0.5,
            omega_ref_radps: -0.25,
            counter: 3,
        }
        .encode(dbc);
        assert_eq!(frame.id().raw(), 0x100);
        assert_eq!(
            frame.data(),
            [0xF4, 0x01, 0x06, 0xFF, 0x00, 0x00, 0x30, 0xD5]
        );
        assert_eq!(encode_frame(&frame, None), b"t1008F40106FF000030D5\r");
    }

    /// Hand-computed IMU frame (14- and 12-bit signals across byte edges):
    /// pitch 0.1 rad -> raw 200 = 0x00C8 (14 bits); roll -0.05 rad -> raw
    /// -100 -> 16384 - 100 = 0x3F9C (14 bits) at bit 14; yaw rate 0.5 rad/s
    /// -> raw 250 = 0x0FA (12 bits) at bit 28; accel -1 m/s² -> raw -100 ->
    /// 4096 - 100 = 0xF9C (12 bits) at bit 40; counter 5 at bit 52.
    /// The 64-bit little-endian word: 0xC8 + 0x3F9C<<14 + 0x0FA<<28 +
    /// 0xF9C<<40 + 5<<52 = 0x005F_9C0F_AFE7_00C8 -> bytes C8 00 E7 AF 0F 9C
    /// 5F. Checksum: 0xC8+0x00+0xE7+0xAF+0x0F+0x9C+0x5F + 0x01 (id low
    /// byte) = 873 = 0x369 -> 0x69 XOR 0xFF = 0x96.
    #[test]
    fn the_imu_known_vector() {
        let dbc = dbc();
        let imu = Imu {
            pitch_rad: 0.1,
            roll_rad: -0.05,
            yaw_rate_radps: 0.5,
            accel_x_mps2: -1.0,
            counter: 5,
        };
        let frame = imu.encode(dbc);
        assert_eq!(
            frame.data(),
            [0xC8, 0x00, 0xE7, 0xAF, 0x0F, 0x9C, 0x5F, 0x96]
        );
        let back = Imu::decode(&frame, dbc).unwrap();
        assert!((back.pitch_rad - 0.1).abs() < 1e-12);
        assert!((back.roll_rad + 0.05).abs() < 1e-12);
        assert!((back.yaw_rate_radps - 0.5).abs() < 1e-12);
        assert!((back.accel_x_mps2 + 1.0).abs() < 1e-12);
        assert_eq!(back.counter, 5);
    }

    #[test]
    fn every_message_round_trips() {
        let dbc = dbc();
        let close = |a: f64, b: f64, factor: f64| (a - b).abs() <= factor / 2.0 + 1e-12;
        let v = VelocityRef {
            v_ref_mps: 1.2345,
            omega_ref_radps: -0.777,
            counter: 15,
        };
        let VcuMessage::VelocityRef(back) = VcuMessage::decode(&v.encode(dbc), dbc).unwrap() else {
            panic!("wrong kind");
        };
        assert!(close(back.v_ref_mps, v.v_ref_mps, 0.001));
        assert!(close(back.omega_ref_radps, v.omega_ref_radps, 0.001));
        assert_eq!(back.counter, 15);

        for mode in RequestedMode::ALL {
            let h = Heartbeat { mode, counter: 7 };
            assert_eq!(
                VcuMessage::decode(&h.encode(dbc), dbc),
                Ok(VcuMessage::Heartbeat(h))
            );
        }

        let o = Odometry {
            v_meas_mps: -0.4321,
            yaw_rate_meas_radps: 2.5,
            counter: 0,
        };
        let VcuMessage::Odometry(back) = VcuMessage::decode(&o.encode(dbc), dbc).unwrap() else {
            panic!("wrong kind");
        };
        assert!(close(back.v_meas_mps, o.v_meas_mps, 0.001));
        assert!(close(
            back.yaw_rate_meas_radps,
            o.yaw_rate_meas_radps,
            0.001
        ));

        let i = Imu {
            pitch_rad: -0.2,
            roll_rad: 3.0,
            yaw_rate_radps: -3.3,
            accel_x_mps2: 9.81,
            counter: 9,
        };
        let VcuMessage::Imu(back) = VcuMessage::decode(&i.encode(dbc), dbc).unwrap() else {
            panic!("wrong kind");
        };
        assert!(close(back.pitch_rad, i.pitch_rad, 0.0005));
        assert!(close(back.roll_rad, i.roll_rad, 0.0005));
        assert!(close(back.yaw_rate_radps, i.yaw_rate_radps, 0.002));
        assert!(close(back.accel_x_mps2, i.accel_x_mps2, 0.01));

        for mode in VcuMode::ALL {
            let s = VcuState {
                mode,
                faults: VcuFaults {
                    vref_timeout: true,
                    heartbeat_timeout: false,
                    bad_checksum: true,
                    bad_counter: false,
                    motor: false,
                    tilt: true,
                },
                bad_frames: 65535,
                counter: 12,
            };
            let msg = VcuMessage::State(s);
            assert_eq!(VcuMessage::decode(&msg.encode(dbc), dbc), Ok(msg));
            assert_eq!(msg.kind(), VcuMessageKind::State);
            assert_eq!(msg.counter(), 12);
        }
        // Each fault bit lands on its own signal.
        let one = VcuState {
            mode: VcuMode::Braking,
            faults: VcuFaults {
                bad_counter: true,
                ..VcuFaults::default()
            },
            bad_frames: 3,
            counter: 1,
        };
        let frame = one.encode(dbc);
        assert_eq!(frame.data()[..4], [0x02, 0x08, 0x03, 0x00]);
        assert!(one.faults.any() && !VcuFaults::default().any());
    }

    #[test]
    fn corrupted_frames_are_rejected() {
        let dbc = dbc();
        let frame = VelocityRef {
            v_ref_mps: 0.5,
            omega_ref_radps: -0.25,
            counter: 3,
        }
        .encode(dbc);
        for byte in 0..8 {
            let mut data = [0u8; 8];
            data.copy_from_slice(frame.data());
            data[byte] ^= 0x10;
            let bad = CanFrame::new(frame.id(), &data).unwrap();
            assert!(
                matches!(
                    VcuMessage::decode(&bad, dbc),
                    Err(VcuDecodeError::BadChecksum { .. })
                ),
                "byte {byte}"
            );
        }
        let short = CanFrame::new(frame.id(), &frame.data()[..7]).unwrap();
        assert_eq!(
            VcuMessage::decode(&short, dbc),
            Err(VcuDecodeError::WrongDlc {
                message: "NAV_VelocityRef",
                expected: 8,
                got: 7
            })
        );
        let other = CanFrame::standard(0x300, frame.data()).unwrap();
        assert_eq!(
            VcuMessage::decode(&other, dbc),
            Err(VcuDecodeError::UnknownId(other.id()))
        );
        assert!(matches!(
            Odometry::decode(&frame, dbc),
            Err(VcuDecodeError::WrongId {
                message: "VCU_Odometry",
                ..
            })
        ));
        // The same payload under the heartbeat's id fails its checksum (the
        // id's low byte is in the sum).
        let moved = CanFrame::standard(0x101, frame.data()).unwrap();
        assert!(matches!(
            VcuMessage::decode(&moved, dbc),
            Err(VcuDecodeError::BadChecksum { .. })
        ));
    }

    #[test]
    fn out_of_range_and_unknown_enum_values_are_rejected() {
        let dbc = dbc();
        let layout = dbc.layout(VcuMessageKind::Heartbeat).unwrap();
        let sig = layout.signal("requested_mode").unwrap();
        let mut data = [0u8; 8];
        sig.write_raw(&mut data, 3).unwrap();
        data[7] = layout.checksum(&data).unwrap();
        let frame = CanFrame::new(layout.id(), &data).unwrap();
        assert_eq!(
            Heartbeat::decode(&frame, dbc),
            Err(VcuDecodeError::OutOfRange {
                message: "NAV_Heartbeat",
                signal: "requested_mode",
                raw: 3
            })
        );
        let layout = dbc.layout(VcuMessageKind::VelocityRef).unwrap();
        let mut data = [0u8; 8];
        layout
            .signal("v_ref")
            .unwrap()
            .write_raw(&mut data, 1501)
            .unwrap();
        data[7] = layout.checksum(&data).unwrap();
        let frame = CanFrame::new(layout.id(), &data).unwrap();
        assert!(matches!(
            VelocityRef::decode(&frame, dbc),
            Err(VcuDecodeError::OutOfRange {
                signal: "v_ref",
                raw: 1501,
                ..
            })
        ));
    }

    #[test]
    fn the_counter_check() {
        assert_eq!(next_counter(14), 15);
        assert_eq!(next_counter(15), 0);
        let mut check = CounterCheck::new();
        assert_eq!(check.check(14), CounterStatus::First);
        assert_eq!(check.check(15), CounterStatus::InSequence);
        assert_eq!(check.check(0), CounterStatus::InSequence);
        assert_eq!(check.check(0), CounterStatus::Repeated);
        assert_eq!(check.check(3), CounterStatus::Skipped { missed: 2 });
        assert_eq!(check.check(4), CounterStatus::InSequence);
        assert_eq!(check.check(3), CounterStatus::Skipped { missed: 14 });
        assert_eq!(check.last(), Some(3));
        assert!(!CounterStatus::Repeated.is_ok() && CounterStatus::First.is_ok());
        check.reset();
        assert_eq!(check.check(9), CounterStatus::First);
        // Counters in frames follow the sequence.
        let dbc = dbc();
        let mut check = CounterCheck::new();
        let mut counter = 13;
        for _ in 0..40 {
            let frame = Heartbeat {
                mode: RequestedMode::Drive,
                counter,
            }
            .encode(dbc);
            let msg = VcuMessage::decode(&frame, dbc).unwrap();
            assert!(check.check(msg.counter()).is_ok());
            counter = next_counter(counter);
        }
    }
}
