//! WGS-84 geodetic ↔ Earth-centred Earth-fixed coordinates, the one copy used
//! by the localization's GNSS fixes and the simulator's receiver
//! (docs/design.md §4.7, §5).

/// Semi-major axis, m.
pub const A_M: f64 = 6_378_137.0;
/// Flattening.
pub const F: f64 = 1.0 / 298.257_223_563;

/// First eccentricity squared, `f (2 − f)`.
pub fn e2() -> f64 {
    F * (2.0 - F)
}

/// ECEF (m) of a geodetic point: latitude and longitude in degrees,
/// ellipsoidal height in metres.
pub fn ecef_from_geodetic(lat_deg: f64, lon_deg: f64, h_m: f64) -> [f64; 3] {
    let e2 = e2();
    let (sl, cl) = lat_deg.to_radians().sin_cos();
    let (so, co) = lon_deg.to_radians().sin_cos();
    let n = A_M / (1.0 - e2 * sl * sl).sqrt();
    [
        (n + h_m) * cl * co,
        (n + h_m) * cl * so,
        (n * (1.0 - e2) + h_m) * sl,
    ]
}

/// Latitude, longitude (degrees) and ellipsoidal height (m) of an ECEF point,
/// by Bowring's fixed-point iteration (five rounds: < 1e-12 rad at any height
/// a robot reaches).
pub fn geodetic_from_ecef(x: f64, y: f64, z: f64) -> (f64, f64, f64) {
    let e2 = e2();
    let lon = y.atan2(x);
    let rho = x.hypot(y);
    let mut lat = z.atan2(rho * (1.0 - e2));
    let mut h = 0.0;
    for _ in 0..5 {
        let s = lat.sin();
        let nn = A_M / (1.0 - e2 * s * s).sqrt();
        h = rho / lat.cos() - nn;
        lat = z.atan2(rho * (1.0 - e2 * nn / (nn + h)));
    }
    (lat.to_degrees(), lon.to_degrees(), h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_equator_and_the_pole_are_where_the_ellipsoid_puts_them() {
        // Closed forms: on the equator x = a + h; at the pole z = b + h with
        // b = a (1 − f) (6 356 752.3142 m, the published polar radius).
        let p = ecef_from_geodetic(0.0, 0.0, 10.0);
        assert!((p[0] - (A_M + 10.0)).abs() < 1e-6 && p[1].abs() < 1e-9 && p[2].abs() < 1e-9);
        let q = ecef_from_geodetic(90.0, 0.0, 0.0);
        assert!((q[2] - 6_356_752.314_2).abs() < 1e-3, "{}", q[2]);
    }

    #[test]
    fn geodetic_from_ecef_inverts_ecef_from_geodetic() {
        for (lat, lon, h) in [
            (45.5125, 9.188, 150.0),
            (-33.9, 151.2, 20.0),
            (0.0, -179.5, 0.0),
        ] {
            let p = ecef_from_geodetic(lat, lon, h);
            let (lat2, lon2, h2) = geodetic_from_ecef(p[0], p[1], p[2]);
            assert!(
                (lat2 - lat).abs() < 1e-10 && (lon2 - lon).abs() < 1e-10,
                "{lat2} {lon2}"
            );
            assert!((h2 - h).abs() < 1e-5, "{h2}");
        }
    }
}
