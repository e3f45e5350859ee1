//! Decodes RS16 MSOP packets (and optional DIFOP calibration) into a range image.

use super::difop::{DifopInfo, decode_difop};
use super::layout::{
    AZIMUTH_ONE_TURN, BLOCK_FLAG, BLOCK_LEN, BLOCKS_PER_PACKET, CHANNEL_LEN, DISTANCE_RESOLUTION_M,
    LASERS, MSOP_HEADER, MSOP_HEADER_LEN, PacketError, check_len, default_laser_elevation_rad,
    read_u16_be,
};
use crate::perception::range_image::{RS16_COLS, RangeImage, clockwise_col_azimuths_rad};

/// Accumulates packets of one rotation into a 16 × 1800 range image.
///
/// Columns are found from the block azimuth (0.2° bins), so packet order and
/// loss do not matter; splitting the stream into rotations is the caller's
/// (e.g. when the first block azimuth wraps). Pitch and roll are not in the
/// packets: the image comes out level and the caller fills them from the IMU.
#[derive(Debug, Clone)]
pub struct Rs16Decoder {
    laser_elevation_rad: [f64; LASERS],
    /// Image row of each laser id (lasers sorted by descending elevation).
    row_of_laser: [usize; LASERS],
    ranges_m: Vec<f32>,
    calibrated: bool,
}

impl Default for Rs16Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Rs16Decoder {
    /// A decoder with the default −15°…+15° angles.
    pub fn new() -> Self {
        let mut d = Self {
            laser_elevation_rad: [0.0; LASERS],
            row_of_laser: [0; LASERS],
            ranges_m: vec![0.0; LASERS * RS16_COLS],
            calibrated: false,
        };
        let defaults = std::array::from_fn(default_laser_elevation_rad);
        d.set_laser_elevations(defaults);
        d
    }

    /// Whether DIFOP calibration has been applied.
    pub fn is_calibrated(&self) -> bool {
        self.calibrated
    }

    /// Reads a DIFOP packet; its vertical angles (when present) replace the defaults.
    pub fn decode_difop(&mut self, bytes: &[u8]) -> Result<DifopInfo, PacketError> {
        let info = decode_difop(bytes)?;
        if let Some(angles) = info.laser_elevation_rad {
            self.set_laser_elevations(angles);
            self.calibrated = true;
        }
        Ok(info)
    }

    fn set_laser_elevations(&mut self, angles: [f64; LASERS]) {
        self.laser_elevation_rad = angles;
        let mut ids: [usize; LASERS] = std::array::from_fn(|i| i);
        // Stable sort, top laser first; total_cmp keeps NaN-free order deterministic.
        ids.sort_by(|&a, &b| angles[b].total_cmp(&angles[a]));
        for (row, &id) in ids.iter().enumerate() {
            self.row_of_laser[id] = row;
        }
    }

    /// Decodes one MSOP packet into the current rotation. The whole packet is
    /// checked before anything is written, so a bad packet leaves no trace.
    pub fn decode_msop(&mut self, bytes: &[u8]) -> Result<(), PacketError> {
        check_len(bytes)?;
        if bytes[..8] != MSOP_HEADER {
            return Err(PacketError::BadHeader);
        }
        for block in 0..BLOCKS_PER_PACKET {
            let o = MSOP_HEADER_LEN + block * BLOCK_LEN;
            if bytes[o..o + 2] != BLOCK_FLAG {
                return Err(PacketError::BadBlockFlag { block });
            }
            let azimuth_cdeg = read_u16_be(bytes, o + 2);
            if azimuth_cdeg >= AZIMUTH_ONE_TURN {
                return Err(PacketError::BadAzimuth {
                    block,
                    azimuth_cdeg,
                });
            }
        }
        let cols = RS16_COLS;
        let cdeg_per_col = u32::from(AZIMUTH_ONE_TURN) / cols as u32;
        for block in 0..BLOCKS_PER_PACKET {
            let o = MSOP_HEADER_LEN + block * BLOCK_LEN;
            let az = u32::from(read_u16_be(bytes, o + 2));
            let col0 = ((az + cdeg_per_col / 2) / cdeg_per_col) as usize % cols;
            for seq in 0..2 {
                // The second firing sequence is half a block (one column) later.
                let col = (col0 + seq) % cols;
                for id in 0..LASERS {
                    let c = o + 4 + (seq * LASERS + id) * CHANNEL_LEN;
                    let raw = read_u16_be(bytes, c);
                    let row = self.row_of_laser[id];
                    self.ranges_m[row * cols + col] =
                        (f64::from(raw) * DISTANCE_RESOLUTION_M) as f32;
                }
            }
        }
        Ok(())
    }

    /// Returns the rotation decoded so far and starts a new one.
    pub fn finish_scan(&mut self, sensor_height_m: f64) -> RangeImage {
        let mut row_elevation_rad = vec![0.0; LASERS];
        for (id, &row) in self.row_of_laser.iter().enumerate() {
            row_elevation_rad[row] = self.laser_elevation_rad[id];
        }
        let ranges_m = std::mem::replace(&mut self.ranges_m, vec![0.0; LASERS * RS16_COLS]);
        RangeImage {
            rows: LASERS,
            cols: RS16_COLS,
            ranges_m,
            row_elevation_rad,
            col_azimuth_rad: clockwise_col_azimuths_rad(RS16_COLS),
            col_pitch_rad: vec![0.0; RS16_COLS],
            col_roll_rad: vec![0.0; RS16_COLS],
            sensor_height_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::encode::encode_scan;
    use super::*;

    #[test]
    fn bad_block_flag_and_azimuth_are_reported() {
        let mut img = RangeImage::empty_rs16(1.0);
        img.ranges_m[5] = 3.0;
        let mut p = encode_scan(&img, 7).expect("encodes")[0];
        let mut d = Rs16Decoder::new();
        assert!(d.decode_msop(&p).is_ok());
        let o = MSOP_HEADER_LEN + 3 * BLOCK_LEN;
        p[o + 2..o + 4].copy_from_slice(&36000u16.to_be_bytes());
        assert_eq!(
            d.decode_msop(&p),
            Err(PacketError::BadAzimuth {
                block: 3,
                azimuth_cdeg: 36000
            })
        );
        p[o] = 0xFE;
        assert_eq!(
            d.decode_msop(&p),
            Err(PacketError::BadBlockFlag { block: 3 })
        );
        p[1] = 0;
        assert_eq!(d.decode_msop(&p), Err(PacketError::BadHeader));
    }
}
