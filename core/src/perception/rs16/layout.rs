//! RS16 MSOP/DIFOP byte layout and laser ordering (after `rs_driver`).

use thiserror::Error;

/// Both MSOP and DIFOP packets are 1248 bytes.
pub const PACKET_LEN: usize = 1248;
/// One packet as bytes.
pub type Rs16Packet = [u8; PACKET_LEN];

/// MSOP header magic (first 8 bytes).
pub const MSOP_HEADER: [u8; 8] = [0x55, 0xAA, 0x05, 0x0A, 0x5A, 0xA5, 0x50, 0xA0];
/// DIFOP header magic (first 8 bytes).
pub const DIFOP_HEADER: [u8; 8] = [0xA5, 0xFF, 0x00, 0x5A, 0x11, 0x11, 0x55, 0x55];
/// MSOP header length before the first block.
pub const MSOP_HEADER_LEN: usize = 42;
/// Data blocks per MSOP packet.
pub const BLOCKS_PER_PACKET: usize = 12;
/// Block: flag (2) + azimuth (2) + 32 channels × 3 bytes.
pub const BLOCK_LEN: usize = 4 + CHANNELS_PER_BLOCK * CHANNEL_LEN;
/// Two firing sequences of the 16 lasers.
pub const CHANNELS_PER_BLOCK: usize = 32;
/// Distance u16 + intensity u8.
pub const CHANNEL_LEN: usize = 3;
/// Block flag.
pub const BLOCK_FLAG: [u8; 2] = [0xFF, 0xEE];
/// Offset of the packet index (u32) and the tail (u16) after the blocks.
pub const MSOP_INDEX_OFFSET: usize = MSOP_HEADER_LEN + BLOCKS_PER_PACKET * BLOCK_LEN;
pub const MSOP_TAIL_OFFSET: usize = MSOP_INDEX_OFFSET + 4;
pub const MSOP_TAIL: [u8; 2] = [0x00, 0xFF];
/// Distance unit of a channel record.
pub const DISTANCE_RESOLUTION_M: f64 = 0.005;
/// Azimuth unit: 0.01°, one turn = 36000.
pub const AZIMUTH_ONE_TURN: u16 = 36000;
/// Lasers per firing sequence.
pub const LASERS: usize = 16;

/// Why a packet was rejected.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum PacketError {
    #[error("packet has {len} bytes, expected 1248")]
    Truncated { len: usize },
    #[error("packet header magic does not match")]
    BadHeader,
    #[error("block {block} does not start with FF EE")]
    BadBlockFlag { block: usize },
    #[error("block {block} azimuth {azimuth_cdeg} (0.01°) is not below 36000")]
    BadAzimuth { block: usize, azimuth_cdeg: u16 },
}

/// Default vertical angle of laser `id` as `rs_driver` orders them: ids 0–7 are
/// −15°…−1°, ids 8–15 are +15°…+1°.
pub fn default_laser_elevation_rad(id: usize) -> f64 {
    let deg = if id < 8 {
        -15.0 + 2.0 * id as f64
    } else {
        15.0 - 2.0 * (id as f64 - 8.0)
    };
    deg.to_radians()
}

/// The laser id that fills image row `row` (rows top-first, default angles).
pub fn laser_of_row(row: usize) -> usize {
    if row < 8 { 8 + row } else { 15 - row }
}

pub(super) fn read_u16_be(bytes: &[u8], offset: usize) -> u16 {
    u16::from_be_bytes([bytes[offset], bytes[offset + 1]])
}

pub(super) fn check_len(bytes: &[u8]) -> Result<(), PacketError> {
    if bytes.len() == PACKET_LEN {
        Ok(())
    } else {
        Err(PacketError::Truncated { len: bytes.len() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_adds_up_to_1248_bytes() {
        assert_eq!(BLOCK_LEN, 100);
        assert_eq!(MSOP_TAIL_OFFSET + 2, PACKET_LEN);
    }

    #[test]
    fn rows_map_to_lasers_by_descending_elevation() {
        let mut seen = [false; 16];
        for row in 0..16 {
            let id = laser_of_row(row);
            seen[id] = true;
            let expected_deg = 15.0 - 2.0 * row as f64;
            assert!((default_laser_elevation_rad(id).to_degrees() - expected_deg).abs() < 1e-12);
        }
        assert!(seen.iter().all(|&s| s));
    }
}
