//! Encodes a range image into RS16 MSOP packets (the simulator's packet source).

use thiserror::Error;

use super::layout::{
    AZIMUTH_ONE_TURN, BLOCK_FLAG, BLOCK_LEN, BLOCKS_PER_PACKET, CHANNEL_LEN, DISTANCE_RESOLUTION_M,
    LASERS, MSOP_HEADER, MSOP_HEADER_LEN, MSOP_INDEX_OFFSET, MSOP_TAIL, MSOP_TAIL_OFFSET,
    PACKET_LEN, Rs16Packet, laser_of_row,
};
use crate::perception::range_image::{RangeImage, RangeImageError, is_return};

/// Why an image cannot be encoded as RS16 packets.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EncodeError {
    #[error("RS16 packets need 16 rows and a multiple of 24 columns, got {rows} x {cols}")]
    NotRs16Layout { rows: usize, cols: usize },
    #[error(transparent)]
    InvalidImage(#[from] RangeImageError),
}

/// Columns per packet: 12 blocks × 2 firing sequences.
const COLS_PER_PACKET: usize = BLOCKS_PER_PACKET * 2;

/// Encodes `image` (16 rows top-first with the default laser order, columns in
/// firing order) into MSOP packets, one block per two columns. Ranges beyond
/// the u16 field (327.675 m), NaN or ≤ 0 are sent as 0 (no return). The block
/// azimuth is the first column's, as the clockwise packet azimuth (−atan2).
pub fn encode_scan(image: &RangeImage, intensity: u8) -> Result<Vec<Rs16Packet>, EncodeError> {
    image.validate()?;
    if image.rows != LASERS || !image.cols.is_multiple_of(COLS_PER_PACKET) {
        return Err(EncodeError::NotRs16Layout {
            rows: image.rows,
            cols: image.cols,
        });
    }
    let n_packets = image.cols / COLS_PER_PACKET;
    let mut packets = Vec::with_capacity(n_packets);
    for k in 0..n_packets {
        let mut p = [0u8; PACKET_LEN];
        p[..8].copy_from_slice(&MSOP_HEADER);
        for b in 0..BLOCKS_PER_PACKET {
            let col0 = k * COLS_PER_PACKET + 2 * b;
            let o = MSOP_HEADER_LEN + b * BLOCK_LEN;
            p[o..o + 2].copy_from_slice(&BLOCK_FLAG);
            p[o + 2..o + 4]
                .copy_from_slice(&packet_azimuth_cdeg(image.col_azimuth_rad[col0]).to_be_bytes());
            for seq in 0..2 {
                let col = col0 + seq;
                for row in 0..LASERS {
                    let ch = seq * LASERS + laser_of_row(row);
                    let c = o + 4 + ch * CHANNEL_LEN;
                    let d = image.range_at(row, col);
                    let raw = distance_raw(d);
                    p[c..c + 2].copy_from_slice(&raw.to_be_bytes());
                    p[c + 2] = if raw == 0 { 0 } else { intensity };
                }
            }
        }
        // k < cols / 24 and cols came from a Vec length: fits u32 for any real scan.
        p[MSOP_INDEX_OFFSET..MSOP_INDEX_OFFSET + 4]
            .copy_from_slice(&u32::try_from(k).unwrap_or(u32::MAX).to_be_bytes());
        p[MSOP_TAIL_OFFSET..].copy_from_slice(&MSOP_TAIL);
        packets.push(p);
    }
    Ok(packets)
}

fn distance_raw(range_m: f32) -> u16 {
    if !is_return(range_m) {
        return 0;
    }
    let raw = (f64::from(range_m) / DISTANCE_RESOLUTION_M).round();
    if raw > f64::from(u16::MAX) {
        0
    } else {
        raw as u16
    }
}

/// Clockwise packet azimuth in 0.01° of an atan2 azimuth.
fn packet_azimuth_cdeg(azimuth_rad: f64) -> u16 {
    let cdeg = ((-azimuth_rad).to_degrees() * 100.0)
        .round()
        .rem_euclid(f64::from(AZIMUTH_ONE_TURN));
    // rem_euclid keeps it in [0, 36000]; 36000 itself (rounding) wraps to 0.
    (cdeg as u32 % u32::from(AZIMUTH_ONE_TURN)) as u16
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn azimuth_is_clockwise_centidegrees() {
        assert_eq!(packet_azimuth_cdeg(0.0), 0);
        assert_eq!(packet_azimuth_cdeg(-std::f64::consts::FRAC_PI_2), 9000);
        assert_eq!(packet_azimuth_cdeg(std::f64::consts::FRAC_PI_2), 27000);
        assert_eq!(packet_azimuth_cdeg(-1e-9), 0);
    }

    #[test]
    fn distance_quantizes_to_5_mm() {
        assert_eq!(distance_raw(1.0), 200);
        assert_eq!(distance_raw(1.0024), 200);
        assert_eq!(distance_raw(1.0026), 201);
        assert_eq!(distance_raw(f32::NAN), 0);
        assert_eq!(distance_raw(400.0), 0);
    }

    #[test]
    fn rejects_wrong_shapes() {
        let mut img = RangeImage::empty_rs16(1.0);
        img.rows = 15;
        img.ranges_m.truncate(15 * 1800);
        img.row_elevation_rad.pop();
        assert!(matches!(
            encode_scan(&img, 10),
            Err(EncodeError::NotRs16Layout { rows: 15, .. })
        ));
        let packets = encode_scan(&RangeImage::empty_rs16(1.0), 10).expect("encodes");
        assert_eq!(packets.len(), 75);
    }
}
