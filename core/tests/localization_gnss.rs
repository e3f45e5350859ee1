//! NMEA GGA/RMC parsing and the datum → map conversion (docs/design.md §4.7, GNSS layer).

use budde_core::localization::nmea::{self, NmeaError, NmeaSentence};
use budde_core::localization::{Datum, FixQuality};
use proptest::prelude::*;

/// Independent checksum: XOR of the bytes strictly between '$' and '*'.
fn with_checksum(body: &str) -> String {
    let mut x = 0u8;
    for b in body.as_bytes() {
        x ^= b;
    }
    format!("${body}*{x:02X}")
}

#[test]
fn published_sentences_parse() {
    // The classic examples of the NMEA reference (gpsd's "NMEA revealed"), checksums as published.
    let gga = nmea::parse("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n")
        .expect("valid GGA");
    let NmeaSentence::Gga(g) = gga else {
        panic!("not GGA")
    };
    assert_eq!(g.utc_s, 12.0 * 3600.0 + 35.0 * 60.0 + 19.0);
    // 48° 07.038' = 48.1173°, 11° 31.000' = 11.516667°; 1e-9° tolerance (float parse).
    assert!((g.lat_deg.expect("lat") - 48.1173).abs() < 1e-9);
    assert!((g.lon_deg.expect("lon") - (11.0 + 31.0 / 60.0)).abs() < 1e-9);
    assert_eq!(
        (g.quality, g.satellites, g.hdop, g.altitude_m),
        (FixQuality::Gps, 8, Some(0.9), Some(545.4))
    );

    let rmc = nmea::parse("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A")
        .expect("valid RMC");
    let NmeaSentence::Rmc(r) = rmc else {
        panic!("not RMC")
    };
    assert!(r.is_valid);
    // 22.4 knots = 22.4 · 1852 / 3600 m/s.
    assert!((r.speed_mps.expect("speed") - 22.4 * 1852.0 / 3600.0).abs() < 1e-12);
    assert_eq!(r.date_dmy, Some((23, 3, 94)));
    assert_eq!(r.course_deg, Some(84.4));
}

#[test]
fn receiver_style_sentences_with_computed_checksums() {
    // A multi-constellation receiver (GN talker), southern/western hemisphere, RTK fixed.
    let s = with_checksum(
        "GNGGA,091530.20,3352.12345,S,15112.54321,W,4,24,0.55,12.3,M,22.1,M,1.0,0001",
    );
    let NmeaSentence::Gga(g) = nmea::parse(&s).expect("valid") else {
        panic!("not GGA")
    };
    assert!((g.lat_deg.expect("lat") + (33.0 + 52.12345 / 60.0)).abs() < 1e-9);
    assert!((g.lon_deg.expect("lon") + (151.0 + 12.54321 / 60.0)).abs() < 1e-9);
    assert_eq!(g.quality, FixQuality::RtkFixed);
    // NMEA 4.1 RMC with mode and navigational status fields; no fix yet (status V, empty position).
    let s = with_checksum("GNRMC,000001.00,V,,,,,,,010125,,,N,V");
    let NmeaSentence::Rmc(r) = nmea::parse(&s).expect("valid") else {
        panic!("not RMC")
    };
    assert!(!r.is_valid && r.lat_deg.is_none());
    // GGA without a fix: quality 0, empty fields.
    let s = with_checksum("GPGGA,000001.00,,,,,0,00,,,M,,M,,");
    let NmeaSentence::Gga(g) = nmea::parse(&s).expect("valid") else {
        panic!("not GGA")
    };
    assert_eq!((g.quality, g.hdop), (FixQuality::Invalid, None));
}

#[test]
fn malformed_sentences_are_rejected() {
    let good = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
    type Case = (String, fn(&NmeaError) -> bool);
    let cases: Vec<Case> = vec![
        (String::new(), |e| matches!(e, NmeaError::Empty)),
        ("\r\n".into(), |e| matches!(e, NmeaError::Empty)),
        (format!("${good}*48"), |e| {
            matches!(
                e,
                NmeaError::ChecksumMismatch {
                    computed: 0x47,
                    given: 0x48
                }
            )
        }),
        (format!("${good}"), |e| {
            matches!(e, NmeaError::MissingChecksum)
        }),
        (format!("${good}*4"), |e| {
            matches!(e, NmeaError::MalformedChecksum(_))
        }),
        (format!("${good}*ZZ"), |e| {
            matches!(e, NmeaError::MalformedChecksum(_))
        }),
        (with_checksum(good).replacen('$', "", 1), |e| {
            matches!(e, NmeaError::MissingStart)
        }),
        (with_checksum("GPGGA,123519,4807.038,N"), |e| {
            matches!(e, NmeaError::Truncated { expected: 15, .. })
        }),
        (
            with_checksum("GPGGA,123519,48O7.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            |e| {
                matches!(
                    e,
                    NmeaError::InvalidField {
                        field: "latitude",
                        ..
                    }
                )
            },
        ),
        (
            with_checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,abc,545.4,M,46.9,M,,"),
            |e| matches!(e, NmeaError::InvalidField { field: "hdop", .. }),
        ),
        (
            with_checksum("GPGGA,123519,4807.038,X,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            |e| {
                matches!(
                    e,
                    NmeaError::InvalidField {
                        field: "hemisphere",
                        ..
                    }
                )
            },
        ),
        (
            with_checksum("GPGGA,123519,4867.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            |e| {
                matches!(
                    e,
                    NmeaError::InvalidField {
                        field: "latitude",
                        ..
                    }
                )
            },
        ),
        (
            with_checksum("GPGGA,126019,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            |e| matches!(e, NmeaError::InvalidField { field: "time", .. }),
        ),
        (
            with_checksum("GPGGA,123519,4807.038,N,01131.000,E,9,08,0.9,545.4,M,46.9,M,,"),
            |e| {
                matches!(
                    e,
                    NmeaError::InvalidField {
                        field: "quality",
                        ..
                    }
                )
            },
        ),
        (
            with_checksum("GPGGA,123519,,,,,1,08,0.9,545.4,M,46.9,M,,"),
            |e| matches!(e, NmeaError::InvalidField { .. }),
        ),
        (
            with_checksum("GPRMC,123519,X,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W"),
            |e| {
                matches!(
                    e,
                    NmeaError::InvalidField {
                        field: "status",
                        ..
                    }
                )
            },
        ),
        (
            with_checksum("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,2303,003.1,W"),
            |e| matches!(e, NmeaError::InvalidField { field: "date", .. }),
        ),
        (with_checksum("GPGSV,3,1,11,03,03,111,00"), |e| {
            matches!(e, NmeaError::Unsupported(_))
        }),
        (format!("${good}\u{e9}*47"), |e| {
            matches!(e, NmeaError::InvalidCharacter)
        }),
        (format!("${},{}*00", good, "9".repeat(100)), |e| {
            matches!(e, NmeaError::TooLong)
        }),
    ];
    for (s, is_expected) in &cases {
        match nmea::parse(s) {
            Ok(v) => panic!("{s:?} accepted as {v:?}"),
            Err(e) => assert!(is_expected(&e), "{s:?}: unexpected error {e}"),
        }
    }
}

proptest! {
    #[test]
    fn parser_never_panics(s in "\\PC{0,120}") {
        let _ = nmea::parse(&s);
    }

    #[test]
    fn parser_never_panics_on_checksummed_garbage(body in "G[PN](GGA|RMC),[0-9A-Z.,-]{0,90}") {
        let _ = nmea::parse(&with_checksum(&body));
    }
}

fn datum(yaw_rad: f64) -> Datum {
    Datum {
        lat0_deg: 45.0703,
        lon0_deg: 7.6869,
        height0_m: 240.0,
        map_from_enu_x_m: 10.0,
        map_from_enu_y_m: -5.0,
        map_from_enu_yaw_rad: yaw_rad,
    }
}

#[test]
fn enu_matches_local_radii_of_curvature() {
    // Reference: meridian radius M and prime-vertical radius N of WGS-84 at lat0
    // (closed form); within 100 m the tangent-plane error is ≲ d²/R ≈ 2 mm: tolerance 5 mm.
    let d = datum(0.0);
    let (a, f) = (6_378_137.0f64, 1.0 / 298.257_223_563);
    let e2 = f * (2.0 - f);
    let s = d.lat0_deg.to_radians().sin();
    let m = a * (1.0 - e2) / (1.0 - e2 * s * s).powf(1.5);
    let n = a / (1.0 - e2 * s * s).sqrt();
    let (dlat, dlon) = (0.0006f64, -0.0009f64);
    let enu = d.enu_from_geodetic(d.lat0_deg + dlat, d.lon0_deg + dlon, d.height0_m);
    let north_ref = m * dlat.to_radians();
    let east_ref = n * d.lat0_deg.to_radians().cos() * dlon.to_radians();
    assert!((enu.y - north_ref).abs() < 5e-3, "{} vs {north_ref}", enu.y);
    assert!((enu.x - east_ref).abs() < 5e-3, "{} vs {east_ref}", enu.x);
    // The datum itself is the origin (1e-9 m).
    assert!(
        d.enu_from_geodetic(d.lat0_deg, d.lon0_deg, d.height0_m)
            .norm()
            < 1e-9
    );
}

#[test]
fn fix_in_map_frame_applies_offset_and_rotation() {
    // A map rotated 90°: a point due east ends up along map +y, plus the offset (1e-9 m).
    let d = datum(std::f64::consts::FRAC_PI_2);
    let enu = d.enu_from_geodetic(d.lat0_deg, d.lon0_deg + 0.001, d.height0_m);
    let sentence =
        with_checksum("GPGGA,101500.00,4504.2180,N,00741.27400,E,2,12,1.5,240.0,M,47.0,M,,");
    let parsed = nmea::parse(&sentence).expect("valid GGA");
    let fix = d.fix_from_sentence(&parsed).expect("fix");
    let NmeaSentence::Gga(g) = parsed else {
        panic!("not GGA")
    };
    let expected = d.map_from_geodetic(g.lat_deg.expect("lat"), g.lon_deg.expect("lon"));
    assert!((fix.x_m - expected.x).abs() < 1e-9 && (fix.y_m - expected.y).abs() < 1e-9);
    assert_eq!((fix.hdop, fix.quality), (1.5, FixQuality::Dgps));
    let p = d.map_from_geodetic(d.lat0_deg, d.lon0_deg + 0.001);
    assert!(
        (p.x - (10.0 - enu.y)).abs() < 1e-9 && (p.y - (-5.0 + enu.x)).abs() < 1e-9,
        "{p:?}"
    );
    // On the same parallel, 78 m east, the tangent plane's north is only the curvature drop (< 1 mm).
    assert!(enu.y.abs() < 1e-3 && (enu.x - 78.7).abs() < 0.5, "{enu:?}");
    // No fix → no Fix.
    let none = nmea::parse(&with_checksum("GPGGA,000001.00,,,,,0,00,,,M,,M,,")).expect("valid");
    assert!(d.fix_from_sentence(&none).is_none());
}
