//! RS16 DIFOP (device info) packets: RPM and the per-laser vertical angle
//! calibration (`pitch_cali`, 16 × 3 bytes, unsigned 0.0001°, the sign implied by
//! the laser id as in `rs_driver`: ids 0–7 negative, 8–15 positive).

use super::layout::{DIFOP_HEADER, LASERS, PACKET_LEN, PacketError, Rs16Packet, check_len};

const RPM_OFFSET: usize = 8;
/// `pitch_cali` sits 48 + 33 reserved + 2 tail bytes before the end.
const PITCH_CALI_OFFSET: usize = PACKET_LEN - 2 - 33 - 48;
const DIFOP_TAIL: [u8; 2] = [0x0F, 0xF0];

/// What a DIFOP packet tells the decoder.
#[derive(Debug, Clone, PartialEq)]
pub struct DifopInfo {
    pub rpm: u16,
    /// Calibrated vertical angles by laser id, or `None` when the packet carries
    /// no calibration (all-0x00/0xFF bytes, as `rs_driver` checks).
    pub laser_elevation_rad: Option<[f64; LASERS]>,
}

/// Encodes a DIFOP packet with the given RPM and per-laser vertical angles (by
/// laser id). Magnitudes are rounded to 0.0001°; the sign is implied by the id.
pub fn encode_difop(rpm: u16, laser_elevation_rad: &[f64; LASERS]) -> Rs16Packet {
    let mut p = [0u8; PACKET_LEN];
    p[..8].copy_from_slice(&DIFOP_HEADER);
    p[RPM_OFFSET..RPM_OFFSET + 2].copy_from_slice(&rpm.to_be_bytes());
    for (id, e) in laser_elevation_rad.iter().enumerate() {
        // 24 bits hold up to 1677°: any finite angle's magnitude fits after the clamp.
        let raw = (e.to_degrees().abs() * 1e4)
            .round()
            .clamp(0.0, 16_777_215.0) as u32;
        let o = PITCH_CALI_OFFSET + 3 * id;
        p[o] = (raw >> 16) as u8;
        p[o + 1] = (raw >> 8) as u8;
        p[o + 2] = raw as u8;
    }
    p[PACKET_LEN - 2..].copy_from_slice(&DIFOP_TAIL);
    p
}

/// Decodes a DIFOP packet.
pub fn decode_difop(bytes: &[u8]) -> Result<DifopInfo, PacketError> {
    check_len(bytes)?;
    if bytes[..8] != DIFOP_HEADER {
        return Err(PacketError::BadHeader);
    }
    let rpm = u16::from_be_bytes([bytes[RPM_OFFSET], bytes[RPM_OFFSET + 1]]);
    let cali = &bytes[PITCH_CALI_OFFSET..PITCH_CALI_OFFSET + 3 * LASERS];
    let uncalibrated = cali[..4].iter().all(|&b| b == 0x00 || b == 0xFF);
    let laser_elevation_rad = if uncalibrated {
        None
    } else {
        let mut angles = [0.0; LASERS];
        for (id, a) in angles.iter_mut().enumerate() {
            let raw = (u32::from(cali[3 * id]) << 16)
                | (u32::from(cali[3 * id + 1]) << 8)
                | u32::from(cali[3 * id + 2]);
            let sign = if id < 8 { -1.0 } else { 1.0 };
            *a = (sign * f64::from(raw) * 1e-4).to_radians();
        }
        Some(angles)
    };
    Ok(DifopInfo {
        rpm,
        laser_elevation_rad,
    })
}

#[cfg(test)]
mod tests {
    use super::super::layout::default_laser_elevation_rad;
    use super::*;

    #[test]
    fn difop_round_trips_calibration_to_1e_4_degrees() {
        let mut angles = [0.0; LASERS];
        for (id, a) in angles.iter_mut().enumerate() {
            // Default angles perturbed by a few hundredths of a degree.
            *a = default_laser_elevation_rad(id) + (0.0123 * id as f64 - 0.07).to_radians() * 0.5;
        }
        let info = decode_difop(&encode_difop(600, &angles)).expect("valid DIFOP");
        assert_eq!(info.rpm, 600);
        let got = info.laser_elevation_rad.expect("calibrated");
        for (g, a) in got.iter().zip(&angles) {
            // Tolerance: half the 0.0001° quantum.
            assert!((g - a).abs().to_degrees() <= 0.5e-4 + 1e-12, "{g} vs {a}");
        }
    }

    #[test]
    fn blank_calibration_and_bad_packets() {
        let mut p = encode_difop(600, &[0.0; LASERS]);
        assert_eq!(decode_difop(&p).expect("ok").laser_elevation_rad, None);
        p[0] = 0;
        assert_eq!(decode_difop(&p), Err(PacketError::BadHeader));
        assert_eq!(
            decode_difop(&p[..100]),
            Err(PacketError::Truncated { len: 100 })
        );
    }
}
