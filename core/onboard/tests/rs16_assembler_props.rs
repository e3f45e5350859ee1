//! The RS16 rotation assembler (`budde_onboard::lidar`) over generated wire
//! streams: whole rotations with packets lost, pairs swapped and garbage
//! datagrams mixed in. Its counts must equal what was done to the stream,
//! every rotation must come out once, and each column must hold its
//! packet's range, or no return where the packet was lost.

use budde_core::perception::RangeImage;
use budde_core::perception::rs16::{PACKET_LEN, encode_scan};
use budde_onboard::lidar::RotationAssembler;
use proptest::prelude::*;

/// Packets of one rotation (75 of 24 columns) at range `range_m` everywhere.
fn rotation(range_m: f32) -> Vec<[u8; PACKET_LEN]> {
    let mut img = RangeImage::empty_rs16(0.9);
    img.ranges_m.iter_mut().for_each(|r| *r = range_m);
    encode_scan(&img, 9).expect("an RS16 image encodes")
}

/// What happens to one packet of a rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fate {
    Sent,
    Lost,
    /// Sent after the next packet (which is `Sent`).
    SwappedWithNext,
}

/// Fates for the 75 packets: at most `n` lost or swapped, none within three
/// packets of another or in the last three (the last packet closes the
/// rotation; the counts of neighbouring faults are not separable).
fn fates(picks: &[(usize, bool)]) -> Vec<Fate> {
    let mut f = vec![Fate::Sent; 75];
    let mut last: Option<usize> = None;
    for &(i, lost) in picks {
        if !(1..72).contains(&i) || last.is_some_and(|l| i.abs_diff(l) < 4) {
            continue;
        }
        f[i] = if lost {
            Fate::Lost
        } else {
            Fate::SwappedWithNext
        };
        last = Some(i);
    }
    f
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn counts_and_columns_match_what_was_done_to_the_stream(
        faults in prop::collection::vec(
            prop::collection::vec((0usize..75, any::<bool>()), 0..6), 2..4),
        garbage in prop::collection::vec(
            (0usize..300, prop::collection::vec(any::<u8>(), 0..PACKET_LEN)), 0..6),
    ) {
        let mut a = RotationAssembler::new(0.9);
        let mut stream: Vec<Vec<u8>> = Vec::new();
        let mut lost_cols: Vec<Vec<bool>> = Vec::new();
        let (mut lost, mut swaps) = (0u64, 0u64);
        for (k, picks) in faults.iter().enumerate() {
            let packets = rotation(2.0 + k as f32);
            let f = fates(picks);
            let mut cols = vec![false; 1800];
            let mut i = 0;
            while i < packets.len() {
                match f[i] {
                    Fate::Sent => stream.push(packets[i].to_vec()),
                    Fate::Lost => {
                        lost += 1;
                        cols[i * 24..(i + 1) * 24].iter_mut().for_each(|c| *c = true);
                    }
                    Fate::SwappedWithNext => {
                        swaps += 1;
                        stream.push(packets[i + 1].to_vec());
                        stream.push(packets[i].to_vec());
                        i += 1;
                    }
                }
                i += 1;
            }
            lost_cols.push(cols);
        }
        // Garbage datagrams, shorter than a packet, anywhere in the stream.
        for (at, bytes) in &garbage {
            let at = (*at).min(stream.len());
            stream.insert(at, bytes.clone());
        }
        let scans: Vec<RangeImage> = stream.iter().filter_map(|p| a.push_msop(p)).collect();
        prop_assert_eq!(scans.len(), faults.len());
        prop_assert_eq!(a.counters.rotations, faults.len() as u64);
        prop_assert_eq!(a.counters.packets, stream.len() as u64);
        prop_assert_eq!(a.counters.bad_packets, garbage.len() as u64);
        // A swapped pair reads as one packet skipped, then one late.
        prop_assert_eq!(a.counters.dropped_packets, lost + swaps);
        prop_assert_eq!(a.counters.out_of_order, swaps);
        for (k, (scan, lost)) in scans.iter().zip(&lost_cols).enumerate() {
            let want = 2.0 + k as f32;
            prop_assert_eq!(lost.len(), scan.cols);
            for row in 0..scan.rows {
                for (col, &col_lost) in lost.iter().enumerate().take(scan.cols) {
                    let r = scan.ranges_m[row * scan.cols + col];
                    if col_lost {
                        prop_assert_eq!(r, 0.0, "rotation {} column {} was lost", k, col);
                    } else {
                        prop_assert!((r - want).abs() < 0.003,
                            "rotation {} row {} column {}: {} m, not {} m", k, row, col, r, want);
                    }
                }
            }
        }
    }
}
