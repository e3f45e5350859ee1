//! Map → geodetic, the inverse of `Datum::map_from_geodetic` (docs/design.md §5 GNSS
//! simulation): map → ENU by the datum's planar transform, ENU → ECEF, then
//! ECEF → WGS-84 latitude/longitude by Bowring's iteration (converges to
//! < 1e-12 rad in 3 iterations at any height a robot reaches).

use crate::geom::Vec2;
use crate::localization::Datum;

use crate::geom::wgs84::{ecef_from_geodetic, geodetic_from_ecef};

/// Latitude, longitude (degrees) and ellipsoidal height (m) of a map point at
/// height `up_m` above the datum's origin height.
pub fn geodetic_from_map(datum: &Datum, p: Vec2, up_m: f64) -> (f64, f64, f64) {
    let enu = datum.map_from_enu().inverse_transform_point(p);
    let o = ecef_from_geodetic(datum.lat0_deg, datum.lon0_deg, datum.height0_m);
    let (sl, cl) = datum.lat0_deg.to_radians().sin_cos();
    let (so, co) = datum.lon0_deg.to_radians().sin_cos();
    let (e, n, u) = (enu.x, enu.y, up_m);
    // Transpose of the ECEF → ENU rotation of `Datum::enu_from_geodetic`.
    let x = o[0] - so * e - sl * co * n + cl * co * u;
    let y = o[1] + co * e - sl * so * n + cl * so * u;
    let z = o[2] + cl * n + sl * u;
    geodetic_from_ecef(x, y, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverts_map_from_geodetic() {
        // Round trip through the localization's forward transform: < 1 mm.
        let datum = Datum {
            lat0_deg: 45.5125,
            lon0_deg: 9.1880,
            height0_m: 150.0,
            map_from_enu_x_m: 12.0,
            map_from_enu_y_m: -4.0,
            map_from_enu_yaw_rad: 0.3,
        };
        for p in [
            Vec2::new(0.0, 0.0),
            Vec2::new(120.0, 80.0),
            Vec2::new(-300.0, 55.0),
        ] {
            let (lat, lon, _) = geodetic_from_map(&datum, p, 0.0);
            let back = datum.map_from_geodetic(lat, lon);
            assert!((back - p).norm() < 1e-3, "{p:?} → {back:?}");
        }
    }
}
