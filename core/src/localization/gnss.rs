//! GNSS fixes in the map frame (docs/design.md §4.7, GNSS layer): WGS-84 geodetic →
//! ECEF → local East-North-Up around a datum (exact, no flat-earth
//! approximation), then a fixed planar transform `map_from_enu` for sites whose
//! map is not north-aligned.

use super::nmea::{FixQuality, Gga, NmeaSentence};
use crate::geom::wgs84::ecef_from_geodetic;
use crate::geom::{Pose2, Vec2};

/// The site's geodetic anchor and how the map sits relative to local ENU.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields)]
pub struct Datum {
    /// Latitude of the ENU origin, degrees. Example: 45.0703
    pub lat0_deg: f64,
    /// Longitude of the ENU origin, degrees. Example: 7.6869
    pub lon0_deg: f64,
    /// Height of the ENU origin above the ellipsoid, metres. Example: 240.0
    pub height0_m: f64,
    /// Position of the ENU origin in the map frame, m. Example: 0.0
    pub map_from_enu_x_m: f64,
    /// Example: 0.0
    pub map_from_enu_y_m: f64,
    /// Rotation of ENU in the map frame (0: map x is east, map y is north), rad. Example: 0.0
    pub map_from_enu_yaw_rad: f64,
}

/// A GNSS position in the map frame, ready for the filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fix {
    /// Map-frame position, metres (east/north rotated by `map_from_enu`).
    pub x_m: f64,
    pub y_m: f64,
    pub hdop: f64,
    pub quality: FixQuality,
}

impl Datum {
    /// Pose of the ENU frame in the map frame.
    pub fn map_from_enu(&self) -> Pose2 {
        Pose2::new(
            self.map_from_enu_x_m,
            self.map_from_enu_y_m,
            self.map_from_enu_yaw_rad,
        )
    }

    /// East/north (metres) of a geodetic point relative to the datum.
    pub fn enu_from_geodetic(&self, lat_deg: f64, lon_deg: f64, h_m: f64) -> Vec2 {
        let p = ecef_from_geodetic(lat_deg, lon_deg, h_m);
        let o = ecef_from_geodetic(self.lat0_deg, self.lon0_deg, self.height0_m);
        let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        let (sl, cl) = self.lat0_deg.to_radians().sin_cos();
        let (so, co) = self.lon0_deg.to_radians().sin_cos();
        let east = -so * d[0] + co * d[1];
        let north = -sl * co * d[0] - sl * so * d[1] + cl * d[2];
        Vec2::new(east, north)
    }

    /// Map-frame position of a geodetic point (height taken as the datum's).
    pub fn map_from_geodetic(&self, lat_deg: f64, lon_deg: f64) -> Vec2 {
        self.map_from_enu().transform_point(self.enu_from_geodetic(
            lat_deg,
            lon_deg,
            self.height0_m,
        ))
    }

    /// A usable fix from a GGA sentence; `None` without a satellite fix, HDOP or position.
    pub fn fix_from_gga(&self, gga: &Gga) -> Option<Fix> {
        let (lat, lon, hdop) = (gga.lat_deg?, gga.lon_deg?, gga.hdop?);
        if !(gga.quality.is_satellite_fix() && hdop.is_finite() && hdop > 0.0) {
            return None;
        }
        let p = self.map_from_geodetic(lat, lon);
        Some(Fix {
            x_m: p.x,
            y_m: p.y,
            hdop,
            quality: gga.quality,
        })
    }

    /// As [`Datum::fix_from_gga`] for any parsed sentence (RMC has no HDOP: `None`).
    pub fn fix_from_sentence(&self, s: &NmeaSentence) -> Option<Fix> {
        match s {
            NmeaSentence::Gga(g) => self.fix_from_gga(g),
            NmeaSentence::Rmc(_) => None,
        }
    }
}
