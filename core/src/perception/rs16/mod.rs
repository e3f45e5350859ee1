//! RoboSense RS16 packet driver (docs/design.md §4.5): the MSOP/DIFOP byte layout, the
//! simulator's encoder and the decoder into a [`RangeImage`](super::RangeImage).
//!
//! Layout as in RoboSense's `rs_driver` (`decoder_RS16.hpp`): multi-byte fields
//! big-endian. Simplifications, all deliberate: single return mode only; all 16
//! lasers of a firing sequence are binned into one column (the ~0.15° intra-
//! sequence azimuth offset of the real sensor is below one 0.2° column); header
//! timestamps, temperature and the DIFOP fields other than RPM and the vertical
//! calibration are written as zeros and ignored when read.

mod decode;
mod difop;
mod encode;
mod layout;

pub use decode::Rs16Decoder;
pub use difop::{DifopInfo, decode_difop, encode_difop};
pub use encode::{EncodeError, encode_scan};
pub use layout::{
    AZIMUTH_ONE_TURN, BLOCK_LEN, BLOCKS_PER_PACKET, DIFOP_HEADER, MSOP_HEADER, MSOP_HEADER_LEN,
    PACKET_LEN, PacketError, Rs16Packet, default_laser_elevation_rad, laser_of_row,
};
