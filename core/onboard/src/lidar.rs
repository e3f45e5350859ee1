//! The RS16 driver: MSOP and DIFOP datagrams on UDP, assembled into one range
//! image per rotation (docs/onboard.md).
//!
//! The packet decoder (`perception::rs16`) bins each block by its azimuth, so
//! the order of packets inside a rotation does not matter to the image; this
//! assembler decides where a rotation ends and counts what went wrong on the
//! wire: packets missing from the azimuth sequence, packets that came back
//! in time, and packets that do not decode.

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use budde_core::perception::RangeImage;
use budde_core::perception::rs16::{
    AZIMUTH_ONE_TURN, BLOCK_LEN, BLOCKS_PER_PACKET, MSOP_HEADER, MSOP_HEADER_LEN, PACKET_LEN,
    Rs16Decoder,
};

use crate::latest::Latest;
use crate::wirelog::{Wire, WireTap};

/// The azimuth of block `b` of an MSOP packet (0.01°), if the packet is long enough.
fn block_azimuth_cdeg(packet: &[u8], b: usize) -> Option<u16> {
    let o = MSOP_HEADER_LEN + b * BLOCK_LEN + 2;
    Some(u16::from_be_bytes([*packet.get(o)?, *packet.get(o + 1)?]))
}

/// Wire counters of the LiDAR link.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct LidarCounters {
    pub packets: u64,
    pub rotations: u64,
    /// Packets that did not decode (length, header, block flag, azimuth).
    pub bad_packets: u64,
    /// Packets missing from the azimuth sequence, estimated from the gap.
    pub dropped_packets: u64,
    /// Packets whose azimuth went back by less than half a turn.
    pub out_of_order: u64,
    pub difop_packets: u64,
}

/// Splits the MSOP stream into rotations.
#[derive(Debug)]
pub struct RotationAssembler {
    decoder: Rs16Decoder,
    sensor_height_m: f64,
    /// First and last block azimuth of the newest packet in sequence.
    prev: Option<(u16, u16)>,
    /// Whether the current rotation holds any packet.
    open: bool,
    pub counters: LidarCounters,
}

impl RotationAssembler {
    pub fn new(sensor_height_m: f64) -> Self {
        Self {
            decoder: Rs16Decoder::new(),
            sensor_height_m,
            prev: None,
            open: false,
            counters: LidarCounters::default(),
        }
    }

    /// A DIFOP packet: its vertical angles replace the defaults.
    pub fn push_difop(&mut self, bytes: &[u8]) {
        match self.decoder.decode_difop(bytes) {
            Ok(_) => self.counters.difop_packets += 1,
            Err(_) => self.counters.bad_packets += 1,
        }
    }

    /// One MSOP packet; returns the rotation it completed, if any. A
    /// rotation ends when a packet's azimuth wraps past 0 (the rotation so
    /// far is returned and the packet starts the next one) or when a packet
    /// holds the last column of the turn.
    pub fn push_msop(&mut self, bytes: &[u8]) -> Option<RangeImage> {
        self.counters.packets += 1;
        if bytes.len() != PACKET_LEN || bytes[..8] != MSOP_HEADER {
            self.counters.bad_packets += 1;
            return None;
        }
        let (Some(first), Some(last)) = (
            block_azimuth_cdeg(bytes, 0),
            block_azimuth_cdeg(bytes, BLOCKS_PER_PACKET - 1),
        ) else {
            self.counters.bad_packets += 1;
            return None;
        };
        let turn = i32::from(AZIMUTH_ONE_TURN);
        let mut finished = None;
        if let Some((p_first, p_last)) = self.prev {
            let span = (i32::from(p_last) - i32::from(p_first)).rem_euclid(turn);
            // Blocks are evenly spaced: the packet spacing is 12/11 of the span.
            let spacing = (span * BLOCKS_PER_PACKET as i32 / (BLOCKS_PER_PACKET as i32 - 1)).max(1);
            let back = i32::from(p_first) - i32::from(first);
            if back > 0 && back < turn / 2 {
                // Late packet of this rotation: the decoder bins it by azimuth.
                self.counters.out_of_order += 1;
                if self.decoder.decode_msop(bytes).is_err() {
                    self.counters.bad_packets += 1;
                }
                return None;
            }
            let gap = (i32::from(first) - i32::from(p_first)).rem_euclid(turn);
            let missing = (gap + spacing / 2) / spacing - 1;
            if missing > 0 {
                self.counters.dropped_packets += missing as u64;
            }
            if first < p_first && self.open {
                finished = Some(self.finish());
            }
        }
        match self.decoder.decode_msop(bytes) {
            Ok(()) => {
                self.open = true;
                self.prev = Some((first, last));
            }
            Err(_) => {
                self.counters.bad_packets += 1;
                return finished;
            }
        }
        // The packet with the turn's last block closes the rotation now
        // rather than when the next one starts (a tenth of a second later).
        let block_step =
            (i32::from(last) - i32::from(first)).rem_euclid(turn) / (BLOCKS_PER_PACKET as i32 - 1);
        if i32::from(last) + block_step >= turn && finished.is_none() {
            finished = Some(self.finish());
            // The next rotation's first packet is not a wrap of this one.
            self.prev = Some((first, last));
        }
        finished
    }

    fn finish(&mut self) -> RangeImage {
        self.open = false;
        self.counters.rotations += 1;
        self.decoder.finish_scan(self.sensor_height_m)
    }
}

/// The LiDAR driver's threads: one per UDP port.
#[derive(Debug)]
pub struct LidarDriver {
    pub scans: Latest<RangeImage>,
    counters: Arc<[AtomicU64; 6]>,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

impl LidarDriver {
    /// Binds the MSOP and DIFOP ports and starts receiving.
    /// With `tap` on, every datagram is logged (in the order the assembler
    /// takes them, with the receive time the rotation carries).
    pub fn start(
        msop: SocketAddr,
        difop: SocketAddr,
        sensor_height_m: f64,
        tap: &WireTap,
    ) -> std::io::Result<LidarDriver> {
        let msop_sock = UdpSocket::bind(msop)?;
        let difop_sock = UdpSocket::bind(difop)?;
        for s in [&msop_sock, &difop_sock] {
            s.set_read_timeout(Some(Duration::from_millis(50)))?;
        }
        let scans = Latest::default();
        let stop = Arc::new(AtomicBool::new(false));
        let counters: Arc<[AtomicU64; 6]> = Arc::new(std::array::from_fn(|_| AtomicU64::new(0)));
        let assembler = Arc::new(std::sync::Mutex::new(RotationAssembler::new(
            sensor_height_m,
        )));
        let mut threads = Vec::new();
        for (sock, is_msop) in [(msop_sock, true), (difop_sock, false)] {
            let (scans, stop, counters, assembler, tap) = (
                scans.clone(),
                Arc::clone(&stop),
                Arc::clone(&counters),
                Arc::clone(&assembler),
                tap.clone(),
            );
            threads.push(std::thread::spawn(move || {
                let mut buf = vec![0u8; 2048];
                while !stop.load(Ordering::Relaxed) {
                    let Ok(n) = sock.recv(&mut buf) else { continue };
                    let at = Instant::now();
                    let mut a = assembler
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner);
                    let wire = if is_msop {
                        Wire::LidarMsop
                    } else {
                        Wire::LidarDifop
                    };
                    tap.record(wire, at, &buf[..n]);
                    if is_msop {
                        if let Some(scan) = a.push_msop(&buf[..n]) {
                            scans.put(scan, at);
                        }
                    } else {
                        a.push_difop(&buf[..n]);
                    }
                    let c = a.counters;
                    for (slot, v) in counters.iter().zip([
                        c.packets,
                        c.rotations,
                        c.bad_packets,
                        c.dropped_packets,
                        c.out_of_order,
                        c.difop_packets,
                    ]) {
                        slot.store(v, Ordering::Relaxed);
                    }
                }
            }));
        }
        Ok(LidarDriver {
            scans,
            counters,
            stop,
            threads,
        })
    }

    pub fn counters(&self) -> LidarCounters {
        let c = |i: usize| self.counters[i].load(Ordering::Relaxed);
        LidarCounters {
            packets: c(0),
            rotations: c(1),
            bad_packets: c(2),
            dropped_packets: c(3),
            out_of_order: c(4),
            difop_packets: c(5),
        }
    }
}

impl Drop for LidarDriver {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use budde_core::perception::rs16::encode_scan;

    fn rotation(range_m: f32) -> Vec<[u8; PACKET_LEN]> {
        let mut img = RangeImage::empty_rs16(0.9);
        for r in img.ranges_m.iter_mut() {
            *r = range_m;
        }
        encode_scan(&img, 9).expect("an RS16 image encodes")
    }

    #[test]
    fn each_rotation_is_closed_by_its_last_packet() {
        let mut a = RotationAssembler::new(0.9);
        let first = rotation(4.0);
        let n = first.len();
        assert_eq!(n, 75, "1800 columns in packets of 24");
        let mut scans = Vec::new();
        for p in first.iter().chain(rotation(6.0).iter()) {
            scans.extend(a.push_msop(p));
        }
        assert_eq!(scans.len(), 2);
        assert!(scans[0].ranges_m.iter().all(|&r| (r - 4.0).abs() < 0.003));
        assert!(scans[1].ranges_m.iter().all(|&r| (r - 6.0).abs() < 0.003));
        assert_eq!(a.counters.dropped_packets, 0);
        assert_eq!(a.counters.out_of_order, 0);
        assert_eq!(a.counters.rotations, 2);
    }

    #[test]
    fn drops_reorders_and_garbage_are_counted() {
        let mut a = RotationAssembler::new(0.9);
        let mut packets = rotation(3.0);
        // Lose packets 10 and 11, swap 20 and 21, and insert garbage.
        packets.swap(20, 21);
        let mut sent = 0;
        let mut scans = 0;
        for (i, p) in packets.iter().enumerate() {
            if i == 10 || i == 11 {
                continue;
            }
            scans += usize::from(a.push_msop(p).is_some());
            sent += 1;
        }
        assert_eq!(a.push_msop(&[0x55; 100]), None);
        assert_eq!(scans, 1);
        assert_eq!(a.counters.packets, sent + 1);
        assert_eq!(
            a.counters.dropped_packets,
            2 + 1,
            "two lost, one skipped by the swap"
        );
        assert_eq!(a.counters.out_of_order, 1);
        assert_eq!(a.counters.bad_packets, 1);
    }

    #[test]
    fn a_rotation_cut_short_ends_at_the_wrap() {
        let mut a = RotationAssembler::new(0.9);
        let r1 = rotation(2.0);
        let r2 = rotation(5.0);
        let mut scans = Vec::new();
        // The first rotation loses its last ten packets.
        for p in r1[..65].iter().chain(r2.iter()) {
            scans.extend(a.push_msop(p));
        }
        assert_eq!(scans.len(), 2);
        let cols = scans[0].cols;
        // Columns past packet 65 have no return in the first scan.
        assert_eq!(scans[0].ranges_m[cols - 1], 0.0);
        assert!((scans[0].ranges_m[0] - 2.0).abs() < 0.003);
        assert!((scans[1].ranges_m[cols - 1] - 5.0).abs() < 0.003);
        assert_eq!(a.counters.dropped_packets, 10);
    }
}
