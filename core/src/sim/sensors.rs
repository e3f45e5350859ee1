//! The simulated robot's sensors (docs/design.md §5): wheel odometry with a scale error,
//! yaw-rate bias and noise; the IMU (yaw rate, pitch, roll, forward specific
//! force); GNSS as NMEA GGA sentences with checksums, only outdoors; the RS16
//! wrapped so the column poses follow the robot's motion over the sweep and the
//! scan is handed over as the stack's [`RangeImage`].

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::config::Robot;
use crate::geom::{Pose2, Vec2, wrap_angle};
use crate::localization::Datum;
use crate::perception::RangeImage;
use crate::sim::robot::{GRAVITY_MPS2, RobotSample};
use crate::sim::{LidarMount, PersonShape, Rs16Params, Rs16Sim, SensorPose, World};
use crate::stack::{Imu, Odometry};

fn gauss(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
    sigma * Distribution::<f64>::sample(&StandardNormal, rng)
}

/// Error model of the wheel odometry and the IMU (ours; typical MEMS/encoder figures).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorNoise {
    /// Relative scale error of the wheel speed (wheel radius mismatch).
    pub odom_scale_error: f64,
    /// Bias of the wheel yaw rate (track-width mismatch), rad/s.
    pub odom_yaw_bias_rps: f64,
    pub odom_speed_sigma_mps: f64,
    pub odom_yaw_sigma_rps: f64,
    pub imu_yaw_bias_rps: f64,
    pub imu_yaw_sigma_rps: f64,
    pub imu_angle_sigma_rad: f64,
    pub imu_accel_sigma_mps2: f64,
    /// GNSS horizontal noise per axis, m.
    pub gnss_sigma_m: f64,
    pub gnss_hdop: f64,
    pub gnss_rate_hz: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            odom_scale_error: 0.02,
            odom_yaw_bias_rps: 0.003,
            odom_speed_sigma_mps: 0.01,
            odom_yaw_sigma_rps: 0.005,
            imu_yaw_bias_rps: 0.001,
            imu_yaw_sigma_rps: 0.002,
            imu_angle_sigma_rad: 0.002,
            imu_accel_sigma_mps2: 0.02,
            gnss_sigma_m: 0.3,
            gnss_hdop: 0.9,
            gnss_rate_hz: 5.0,
        }
    }
}

/// Wheel odometry over a step of `dt_s` in which the robot moved `distance_m`
/// and turned `yaw_change_rad`; `slip_scale` > 1 over-reads (wheel slip).
pub fn odometry(
    noise: &SensorNoise,
    distance_m: f64,
    yaw_change_rad: f64,
    dt_s: f64,
    slip_scale: f64,
    rng: &mut ChaCha8Rng,
) -> Odometry {
    let (v, w) = if dt_s > 0.0 {
        (distance_m / dt_s, yaw_change_rad / dt_s)
    } else {
        (0.0, 0.0)
    };
    Odometry {
        v_mps: v * (1.0 + noise.odom_scale_error) * slip_scale
            + gauss(rng, noise.odom_speed_sigma_mps),
        yaw_rate_rps: w + noise.odom_yaw_bias_rps + gauss(rng, noise.odom_yaw_sigma_rps),
    }
}

/// The IMU at the end of a step. The forward specific force of a body pitched
/// θ nose down while accelerating at a is a·cos θ − g·sin θ (gravity's component
/// along the tilted x axis): a balanced lean reads ≈ 0.
pub fn imu(
    noise: &SensorNoise,
    yaw_rate_rps: f64,
    pitch_rad: f64,
    accel_mps2: f64,
    rng: &mut ChaCha8Rng,
) -> Imu {
    Imu {
        yaw_rate_rps: yaw_rate_rps + noise.imu_yaw_bias_rps + gauss(rng, noise.imu_yaw_sigma_rps),
        pitch_rad: pitch_rad + gauss(rng, noise.imu_angle_sigma_rad),
        roll_rad: gauss(rng, noise.imu_angle_sigma_rad),
        accel_x_mps2: accel_mps2 * pitch_rad.cos() - GRAVITY_MPS2 * pitch_rad.sin()
            + gauss(rng, noise.imu_accel_sigma_mps2),
    }
}

pub use crate::geom::point_in_polygon;

/// Convex hull of `points`, counter-clockwise (the kernel's,
/// `geom::hull::convex_hull`, on the finite points).
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = points
        .iter()
        .copied()
        .filter(|p| p.iter().all(|c| c.is_finite()))
        .collect();
    let mut hull = Vec::new();
    crate::geom::hull::convex_hull(&mut pts, &mut hull);
    hull
}

/// Area of a simple polygon, m² (absolute).
pub fn polygon_area_m2(poly: &[Vec2]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        .abs()
        * 0.5
}

/// The NMEA checksum framing: `$body*HH`.
fn frame(body: &str) -> String {
    format!("${body}*{:02X}", crate::localization::nmea::checksum(body))
}

fn ddmm(deg: f64, is_lat: bool) -> (String, char) {
    let hemi = match (is_lat, deg >= 0.0) {
        (true, true) => 'N',
        (true, false) => 'S',
        (false, true) => 'E',
        (false, false) => 'W',
    };
    let a = deg.abs();
    let d = a.floor();
    let m = (a - d) * 60.0;
    let s = if is_lat {
        format!("{:02}{:09.6}", d as u32, m)
    } else {
        format!("{:03}{:09.6}", d as u32, m)
    };
    (s, hemi)
}

/// A GGA sentence with a GPS fix at `t_s` (seconds since midnight UTC, wrapped).
pub fn gga_sentence(t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64, hdop: f64) -> String {
    let t = t_s.rem_euclid(86_400.0);
    let (h, m) = ((t / 3600.0).floor(), ((t % 3600.0) / 60.0).floor());
    let s = t - h * 3600.0 - m * 60.0;
    let (lat, ns) = ddmm(lat_deg, true);
    let (lon, ew) = ddmm(lon_deg, false);
    let body = format!(
        "GPGGA,{:02}{:02}{:05.2},{lat},{ns},{lon},{ew},1,10,{hdop:.1},{alt_m:.2},M,0.0,M,,",
        h as u32, m as u32, s
    );
    frame(&body)
}

/// GNSS receiver: noisy fixes of the antenna (the robot's centre) at its rate.
#[derive(Debug, Clone)]
pub struct GnssSim {
    datum: Datum,
    /// Buildings: no fix inside them.
    indoor: Vec<Vec<Vec2>>,
    next_epoch_s: f64,
}

impl GnssSim {
    pub fn new(datum: Datum, indoor: Vec<Vec<Vec2>>) -> Self {
        Self {
            datum,
            indoor,
            next_epoch_s: 0.0,
        }
    }

    pub fn is_indoor(&self, p: Vec2) -> bool {
        self.indoor.iter().any(|poly| point_in_polygon(p, poly))
    }

    /// Sentences of the epochs in (t0, t1]; `position_at(t)` is the true antenna
    /// position; `available` false on a GNSS-loss fault (no output at all).
    pub fn sentences(
        &mut self,
        t1_s: f64,
        position_at: impl Fn(f64) -> Vec2,
        available: bool,
        noise: &SensorNoise,
        rng: &mut ChaCha8Rng,
    ) -> Vec<String> {
        let period = 1.0 / noise.gnss_rate_hz.max(0.1);
        let mut out = Vec::new();
        while self.next_epoch_s <= t1_s + 1e-9 {
            let t = self.next_epoch_s;
            self.next_epoch_s += period;
            let p = position_at(t);
            if !available || self.is_indoor(p) {
                continue;
            }
            let noisy = p + Vec2::new(
                gauss(rng, noise.gnss_sigma_m),
                gauss(rng, noise.gnss_sigma_m),
            );
            let (lat, lon, h) = super::geodetic::geodetic_from_map(&self.datum, noisy, 0.0);
            out.push(gga_sentence(t, lat, lon, h, noise.gnss_hdop));
        }
        out
    }
}

/// RS16 parameters from the robot file.
pub fn rs16_params(robot: &Robot) -> Rs16Params {
    let l = &robot.lidar;
    let mut p = Rs16Params::default();
    let n = p.lasers_elevation_deg.len();
    for (i, e) in p.lasers_elevation_deg.iter_mut().enumerate() {
        *e = l.min_elevation_deg
            + (l.max_elevation_deg - l.min_elevation_deg) * i as f64 / (n - 1) as f64;
    }
    p.columns = l.columns.max(1) as usize;
    p.max_range_m = l.max_range_m;
    p.range_noise_sigma_m = l.range_noise_m;
    p.mount = LidarMount {
        x_m: l.x_m,
        y_m: 0.0,
        z_m: l.z_m,
        pitch_rad: l.pitch_deg.to_radians(),
        yaw_rad: 0.0,
    };
    p
}

/// Linear interpolation of the robot's samples at time `t_s` (clamped to their span).
pub fn sample_at(samples: &[RobotSample], t_s: f64) -> (Pose2, f64) {
    let Some(first) = samples.first() else {
        return (Pose2::default(), 0.0);
    };
    if samples.len() == 1 || t_s <= first.t_s {
        return (first.pose, first.pitch_rad);
    }
    let i = samples
        .partition_point(|s| s.t_s < t_s)
        .clamp(1, samples.len() - 1);
    let (a, b) = (samples[i - 1], samples[i]);
    let span = b.t_s - a.t_s;
    let f = if span > 0.0 {
        ((t_s - a.t_s) / span).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let pose = Pose2::new(
        a.pose.x_m + f * (b.pose.x_m - a.pose.x_m),
        a.pose.y_m + f * (b.pose.y_m - a.pose.y_m),
        wrap_angle(a.pose.yaw_rad + f * wrap_angle(b.pose.yaw_rad - a.pose.yaw_rad)),
    );
    (pose, a.pitch_rad + f * (b.pitch_rad - a.pitch_rad))
}

/// One revolution over the robot's last step (the sweep spans the step's
/// samples), converted to the stack's range image.
pub fn lidar_scan(
    lidar: &Rs16Sim,
    world: &World,
    people: &[PersonShape],
    samples: &[RobotSample],
    rng: &mut ChaCha8Rng,
) -> RangeImage {
    let t0 = samples.first().map_or(0.0, |s| s.t_s);
    let ground_z = samples
        .first()
        .map_or(0.0, |s| world.ground_height_at(s.pose.position()));
    let scan = lidar.scan_ranges(
        world,
        people,
        |c| {
            let (pose, pitch) = sample_at(samples, t0 + lidar.column_time_s(c));
            SensorPose {
                x_m: pose.x_m,
                y_m: pose.y_m,
                yaw_rad: pose.yaw_rad,
                pitch_rad: pitch,
                roll_rad: 0.0,
                ground_z_m: ground_z,
            }
        },
        rng,
    );
    RangeImage {
        rows: scan.rows,
        cols: scan.cols,
        ranges_m: scan.ranges_m,
        row_elevation_rad: scan.row_elevation_rad,
        col_azimuth_rad: scan.col_azimuth_rad,
        col_pitch_rad: scan.col_pitch_rad,
        col_roll_rad: scan.col_roll_rad,
        sensor_height_m: lidar.params().mount.z_m,
    }
}

/// A uniform draw in [lo, hi] (hi < lo swaps).
pub fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if b > a { rng.random_range(a..=b) } else { a }
}

impl GnssSim {
    /// The datum the sentences are generated with.
    pub fn datum(&self) -> Datum {
        self.datum
    }
}
