//! RS16 packets (docs/design.md §4.5): encoder → decoder round trip, DIFOP calibration,
//! and hostile bytes never panic the decoder.

use budde_core::perception::rs16::{
    MSOP_HEADER, PACKET_LEN, PacketError, Rs16Decoder, default_laser_elevation_rad, encode_difop,
    encode_scan,
};
use budde_core::perception::testscene::{Cylinder, Scene};
use proptest::prelude::*;

fn scene_image(quantization_m: f64) -> budde_core::perception::RangeImage {
    Scene {
        cylinders: vec![Cylinder::person(-2.0, 0.0), Cylinder::person(4.0, 1.0)],
        quantization_m,
        ..Scene::default()
    }
    .render(21)
    .image
}

#[test]
fn round_trip_through_packets_within_quantization() {
    // Unquantized ranges: the decoder must return each within half the 5 mm
    // step (2.5 mm, plus 1e-5 m of f32 rounding), and keep every no-return.
    let image = scene_image(0.0);
    let packets = encode_scan(&image, 50).expect("RS16 layout");
    assert_eq!(packets.len(), 75);
    let mut decoder = Rs16Decoder::new();
    // Reverse order: columns come from the azimuth, not the arrival order.
    for p in packets.iter().rev() {
        decoder.decode_msop(p).expect("valid packet");
    }
    let decoded = decoder.finish_scan(image.sensor_height_m);
    assert_eq!(decoded.row_elevation_rad.len(), 16);
    for (a, b) in decoded
        .row_elevation_rad
        .iter()
        .zip(&image.row_elevation_rad)
    {
        assert!((a - b).abs() < 1e-12);
    }
    for (a, b) in decoded.col_azimuth_rad.iter().zip(&image.col_azimuth_rad) {
        assert!((a - b).abs() < 1e-12);
    }
    let mut worst = 0.0_f32;
    let mut returns = 0;
    for (d, o) in decoded.ranges_m.iter().zip(&image.ranges_m) {
        if *o == 0.0 {
            assert_eq!(*d, 0.0);
        } else {
            returns += 1;
            worst = worst.max((d - o).abs());
        }
    }
    println!("{returns} returns, worst error {worst} m");
    assert!(returns > 10_000);
    assert!(worst <= 0.0025 + 1e-5, "{worst}");
    // Already-quantized ranges (the simulator's) come back to the f32 bit.
    let image = scene_image(0.005);
    let mut decoder = Rs16Decoder::new();
    for p in encode_scan(&image, 50).expect("RS16 layout") {
        decoder.decode_msop(&p).expect("valid packet");
    }
    let decoded = decoder.finish_scan(1.0);
    for (d, o) in decoded.ranges_m.iter().zip(&image.ranges_m) {
        assert!((d - o).abs() < 1e-5, "{d} vs {o}");
    }
}

#[test]
fn difop_calibration_reorders_rows() {
    // Calibrated angles that swap the two topmost lasers (ids 8 and 9): the
    // decoder must sort rows by calibrated elevation, so rows 0 and 1 swap.
    let mut angles: [f64; 16] = std::array::from_fn(default_laser_elevation_rad);
    angles.swap(8, 9);
    let image = scene_image(0.005);
    let packets = encode_scan(&image, 50).expect("RS16 layout");
    let mut decoder = Rs16Decoder::new();
    assert!(!decoder.is_calibrated());
    decoder
        .decode_difop(&encode_difop(600, &angles))
        .expect("valid DIFOP");
    assert!(decoder.is_calibrated());
    for p in &packets {
        decoder.decode_msop(p).expect("valid packet");
    }
    let decoded = decoder.finish_scan(1.0);
    assert!((decoded.row_elevation_rad[0].to_degrees() - 15.0).abs() < 1e-4);
    let cols = image.cols;
    assert_eq!(decoded.ranges_m[..cols], image.ranges_m[cols..2 * cols]);
    assert_eq!(decoded.ranges_m[cols..2 * cols], image.ranges_m[..cols]);
}

#[test]
fn truncated_packets_are_typed_errors() {
    let image = scene_image(0.005);
    let p = encode_scan(&image, 50).expect("RS16 layout")[0];
    let mut decoder = Rs16Decoder::new();
    for len in [0, 1, 42, 1247] {
        assert_eq!(
            decoder.decode_msop(&p[..len]),
            Err(PacketError::Truncated { len })
        );
    }
    let mut long = p.to_vec();
    long.push(0);
    assert_eq!(
        decoder.decode_msop(&long),
        Err(PacketError::Truncated { len: 1249 })
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..1400)) {
        let mut decoder = Rs16Decoder::new();
        let _ = decoder.decode_msop(&bytes);
        let _ = decoder.decode_difop(&bytes);
        let img = decoder.finish_scan(1.0);
        prop_assert_eq!(img.ranges_m.len(), 16 * 1800);
    }

    #[test]
    fn corrupted_valid_packets_never_panic(
        flips in proptest::collection::vec((0usize..PACKET_LEN, any::<u8>()), 1..20),
        cut in 0usize..=PACKET_LEN,
    ) {
        let image = scene_image(0.005);
        let mut p = encode_scan(&image, 50).expect("RS16 layout")[3];
        for (i, b) in flips {
            p[i] = b;
        }
        let mut decoder = Rs16Decoder::new();
        let full = decoder.decode_msop(&p);
        // Independent check of what makes a packet acceptable.
        let acceptable = p[..8] == MSOP_HEADER
            && (0..12).all(|b| {
                let o = 42 + 100 * b;
                p[o] == 0xFF && p[o + 1] == 0xEE && u16::from_be_bytes([p[o + 2], p[o + 3]]) < 36000
            });
        prop_assert_eq!(full.is_ok(), acceptable);
        let cut_result = decoder.decode_msop(&p[..cut]);
        if cut < PACKET_LEN {
            prop_assert_eq!(cut_result, Err(PacketError::Truncated { len: cut }));
        }
        let mut difop = encode_difop(600, &std::array::from_fn(default_laser_elevation_rad));
        difop[cut.min(PACKET_LEN - 1)] ^= 0x5A;
        let _ = decoder.decode_difop(&difop);
        let _ = decoder.finish_scan(1.0);
    }
}
