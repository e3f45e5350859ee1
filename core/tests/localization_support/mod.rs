//! Test helpers for the localization tests: synthetic occupancy maps drawn into
//! a bool grid, a 2-D LiDAR by exact grid ray casting (Amanatides–Woo), a
//! waypoint-following ground truth and drifting odometry / IMU / GNSS.
#![allow(dead_code)]

use budde_core::geom::{Pose2, Vec2, wrap_angle};
use budde_core::localization::{
    FieldParams, Fix, FixQuality, GridView, LikelihoodField, LocalizationInput, LocalizationParams,
    Localizer,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

pub const RES_M: f64 = 0.05;

#[derive(Debug, Clone)]
pub struct Grid {
    pub width: u32,
    pub height: u32,
    pub resolution_m: f64,
    pub origin: Pose2,
    pub occupied: Vec<bool>,
}

impl Grid {
    pub fn new(width_m: f64, height_m: f64, filled: bool) -> Self {
        let (w, h) = (
            (width_m / RES_M).round() as u32,
            (height_m / RES_M).round() as u32,
        );
        Self {
            width: w,
            height: h,
            resolution_m: RES_M,
            origin: Pose2::default(),
            occupied: vec![filled; (w * h) as usize],
        }
    }

    /// Sets the cells whose centres lie in [x0, x1] × [y0, y1] (metres, grid frame).
    pub fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, value: bool) {
        for iy in 0..self.height {
            for ix in 0..self.width {
                let (cx, cy) = ((ix as f64 + 0.5) * RES_M, (iy as f64 + 0.5) * RES_M);
                if cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1 {
                    self.occupied[(iy * self.width + ix) as usize] = value;
                }
            }
        }
    }

    pub fn is_occupied(&self, ix: i64, iy: i64) -> bool {
        if ix < 0 || iy < 0 || ix >= self.width as i64 || iy >= self.height as i64 {
            return false;
        }
        self.occupied[(iy as u32 * self.width + ix as u32) as usize]
    }

    pub fn view(&self) -> GridView<'_> {
        GridView {
            width: self.width,
            height: self.height,
            resolution_m: self.resolution_m,
            origin: self.origin,
            occupied: &self.occupied,
        }
    }

    pub fn field(&self) -> LikelihoodField {
        LikelihoodField::new(&self.view(), &FieldParams::default()).expect("valid synthetic grid")
    }

    /// Exact first hit of a ray (grid frame, origin at `o`, unit direction `d`), metres.
    pub fn cast(&self, o: Vec2, d: Vec2, max_range_m: f64) -> Option<f64> {
        let (mut ix, mut iy) = ((o.x / RES_M).floor() as i64, (o.y / RES_M).floor() as i64);
        let step_x = if d.x > 0.0 { 1 } else { -1 };
        let step_y = if d.y > 0.0 { 1 } else { -1 };
        let next_boundary = |i: i64, s: i64| (if s > 0 { i + 1 } else { i }) as f64 * RES_M;
        let mut t_max_x = if d.x != 0.0 {
            (next_boundary(ix, step_x) - o.x) / d.x
        } else {
            f64::INFINITY
        };
        let mut t_max_y = if d.y != 0.0 {
            (next_boundary(iy, step_y) - o.y) / d.y
        } else {
            f64::INFINITY
        };
        let t_dx = if d.x != 0.0 {
            RES_M / d.x.abs()
        } else {
            f64::INFINITY
        };
        let t_dy = if d.y != 0.0 {
            RES_M / d.y.abs()
        } else {
            f64::INFINITY
        };
        let mut t = 0.0;
        while t <= max_range_m {
            if self.is_occupied(ix, iy) {
                return Some(t);
            }
            if t_max_x < t_max_y {
                t = t_max_x;
                t_max_x += t_dx;
                ix += step_x;
            } else {
                t = t_max_y;
                t_max_y += t_dy;
                iy += step_y;
            }
        }
        None
    }

    /// A 360-beam scan at `pose` (map frame = grid frame here), range noise `sigma_m`.
    pub fn scan(
        &self,
        pose: Pose2,
        beams: usize,
        max_range_m: f64,
        sigma_m: f64,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec2> {
        let noise = Normal::new(0.0, sigma_m).expect("valid sigma");
        (0..beams)
            .filter_map(|i| {
                let a = i as f64 * std::f64::consts::TAU / beams as f64;
                let world = pose.yaw_rad + a;
                let r = self.cast(
                    pose.position(),
                    Vec2::new(world.cos(), world.sin()),
                    max_range_m,
                )? + noise.sample(rng);
                Some(Vec2::new(r * a.cos(), r * a.sin()))
            })
            .collect()
    }
}

/// Indoor test site, 32 × 22 m: a 2.4 m ring corridor around four rooms with
/// doors, alcoves and pillars (so that the corridor is not featureless).
pub fn indoor_map() -> Grid {
    let mut g = Grid::new(32.0, 22.0, true);
    // Ring corridor.
    g.rect(2.0, 2.0, 30.0, 4.4, false);
    g.rect(2.0, 17.6, 30.0, 20.0, false);
    g.rect(2.0, 2.0, 4.4, 20.0, false);
    g.rect(27.6, 2.0, 30.0, 20.0, false);
    // Rooms.
    g.rect(6.0, 5.0, 12.0, 16.0, false);
    g.rect(13.5, 5.0, 19.5, 10.5, false);
    g.rect(13.5, 11.5, 19.5, 16.0, false);
    g.rect(21.0, 5.0, 26.0, 16.0, false);
    // Doors from the corridor.
    g.rect(8.0, 4.3, 9.0, 5.1, false);
    g.rect(16.0, 4.3, 17.2, 5.1, false);
    g.rect(15.0, 15.9, 16.0, 17.7, false);
    g.rect(26.0, 9.0, 27.7, 10.2, false);
    g.rect(4.3, 12.0, 6.1, 13.0, false);
    // Alcoves in the outer walls.
    for &(x, w) in &[(6.0, 0.8), (13.0, 1.5), (21.0, 0.6), (25.0, 1.0)] {
        g.rect(x, 1.2, x + w, 2.1, false);
        g.rect(x + 1.0, 19.9, x + 1.0 + w, 20.7, false);
    }
    for &(y, w) in &[(7.0, 1.0), (14.0, 0.7)] {
        g.rect(1.3, y, 2.1, y + w, false);
        g.rect(29.9, y + 1.5, 30.7, y + 1.5 + w, false);
    }
    // Pillars.
    for &(x, y) in &[
        (11.0, 2.3),
        (19.0, 4.0),
        (29.6, 6.0),
        (24.0, 19.6),
        (12.0, 18.0),
        (2.4, 16.0),
    ] {
        g.rect(x, y, x + 0.3, y + 0.3, true);
    }
    g
}

/// Ground truth driven through waypoints at `speed_mps`, yaw rate capped at 0.8 rad/s.
pub fn drive(
    start: Pose2,
    waypoints: &[Vec2],
    speed_mps: f64,
    dt_s: f64,
    max_distance_m: f64,
) -> Vec<(Pose2, f64, f64)> {
    let mut pose = start;
    let mut out = Vec::new();
    let (mut travelled, mut wp) = (0.0, 0);
    while travelled < max_distance_m && wp < waypoints.len() {
        let to = waypoints[wp] - pose.position();
        if to.norm() < 0.4 {
            wp += 1;
            continue;
        }
        let err = wrap_angle(to.y.atan2(to.x) - pose.yaw_rad);
        let w = (2.0 * err).clamp(-0.8, 0.8);
        let v = if err.abs() > 0.5 { 0.3 } else { speed_mps };
        let mid = pose.yaw_rad + 0.5 * w * dt_s;
        pose = Pose2::new(
            pose.x_m + v * dt_s * mid.cos(),
            pose.y_m + v * dt_s * mid.sin(),
            wrap_angle(pose.yaw_rad + w * dt_s),
        );
        travelled += v * dt_s;
        out.push((pose, v, w));
    }
    out
}

/// Odometry and IMU errors of the scenarios (the brief's numbers).
#[derive(Debug, Clone, Copy)]
pub struct Drift {
    pub speed_scale: f64,
    pub speed_sigma_mps: f64,
    pub gyro_bias_rps: f64,
    pub gyro_sigma_rps: f64,
}

pub const REALISTIC_DRIFT: Drift = Drift {
    speed_scale: 1.02,
    speed_sigma_mps: 0.02,
    gyro_bias_rps: 0.01,
    gyro_sigma_rps: 0.005,
};

#[derive(Debug, Clone, Default)]
pub struct RunStats {
    pub position_rms_m: f64,
    pub heading_rms_rad: f64,
    pub max_error_m: f64,
    /// Largest change of the position error between two ticks.
    pub max_error_jump_m: f64,
    pub ever_lost: bool,
    pub min_quality: f64,
    pub mean_quality: f64,
    pub ticks: usize,
    pub final_pose: Pose2,
    /// Position error per tick, m.
    pub errors_m: Vec<f64>,
}

pub struct Scenario<'a> {
    pub grid: &'a Grid,
    pub field: &'a LikelihoodField,
    pub truth: &'a [(Pose2, f64, f64)],
    pub start: Pose2,
    pub drift: Drift,
    pub max_range_m: f64,
    /// GNSS σ (m) when the truth is in the open sky area, per tick.
    pub gnss: &'a dyn Fn(Pose2) -> Option<f64>,
    pub seed: u64,
    /// Error of the initial estimate (a wrong start POI), added to `start`.
    pub initial_error: Pose2,
}

pub fn run(s: &Scenario<'_>) -> RunStats {
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let n01 = Normal::new(0.0, 1.0).expect("unit normal");
    let e = s.initial_error;
    let initial = Pose2::new(
        s.start.x_m + e.x_m,
        s.start.y_m + e.y_m,
        s.start.yaw_rad + e.yaw_rad,
    );
    let mut loc = Localizer::new(LocalizationParams::default(), initial);
    let (mut se_pos, mut se_yaw, mut st) = (
        0.0,
        0.0,
        RunStats {
            min_quality: 1.0,
            ..Default::default()
        },
    );
    let mut last_err: Option<Vec2> = None;
    let mut q_sum = 0.0;
    for &(truth, v, w) in s.truth {
        let scan = s.grid.scan(truth, 360, s.max_range_m, 0.02, &mut rng);
        let gnss = (s.gnss)(truth).map(|sigma| Fix {
            x_m: truth.x_m + sigma * n01.sample(&mut rng),
            y_m: truth.y_m + sigma * n01.sample(&mut rng),
            hdop: sigma / 0.3,
            quality: FixQuality::Gps,
        });
        let input = LocalizationInput {
            dt_s: 0.1,
            odom_v_mps: v * s.drift.speed_scale + s.drift.speed_sigma_mps * n01.sample(&mut rng),
            odom_yaw_rate_rps: w * s.drift.speed_scale + 0.02 * n01.sample(&mut rng),
            imu_yaw_rate_rps: w
                + s.drift.gyro_bias_rps
                + s.drift.gyro_sigma_rps * n01.sample(&mut rng),
            scan_points: &scan,
            gnss,
        };
        let out = loc.step(&input, s.field);
        let err = out.pose.position() - truth.position();
        let yaw_err = wrap_angle(out.pose.yaw_rad - truth.yaw_rad);
        se_pos += err.norm_squared();
        se_yaw += yaw_err * yaw_err;
        st.max_error_m = st.max_error_m.max(err.norm());
        st.errors_m.push(err.norm());
        if let Some(prev) = last_err {
            st.max_error_jump_m = st.max_error_jump_m.max((err - prev).norm());
        }
        last_err = Some(err);
        st.ever_lost |= out.is_lost;
        st.min_quality = st.min_quality.min(out.quality);
        q_sum += out.quality;
        st.ticks += 1;
        st.final_pose = out.pose;
    }
    let n = st.ticks.max(1) as f64;
    st.position_rms_m = (se_pos / n).sqrt();
    st.heading_rms_rad = (se_yaw / n).sqrt();
    st.mean_quality = q_sum / n;
    st
}

/// The Nav2 sample files kept in the repository (`tests/interop/nav2/`).
pub fn nav2_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("tests")
        .join("interop")
        .join("nav2")
}

/// Tiny binary-PGM (P5, maxval ≤ 255) reader: (width, height, pixels with row 0 at the top).
pub fn read_pgm(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), String> {
    let mut fields = Vec::new();
    let mut i = 0;
    while fields.len() < 4 {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < bytes.len() && bytes[i] == b'#' {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        let start = i;
        while i < bytes.len() && !bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if start == i {
            return Err("truncated header".into());
        }
        fields.push(String::from_utf8_lossy(&bytes[start..i]).into_owned());
    }
    if fields[0] != "P5" {
        return Err(format!("not a binary PGM: {}", fields[0]));
    }
    let num = |s: &str| s.parse::<u32>().map_err(|e| format!("{s}: {e}"));
    let (w, h, maxval) = (num(&fields[1])?, num(&fields[2])?, num(&fields[3])?);
    if maxval > 255 {
        return Err("16-bit PGM not supported".into());
    }
    let data = bytes
        .get(i + 1..i + 1 + (w * h) as usize)
        .ok_or("truncated pixels")?;
    Ok((w, h, data.to_vec()))
}

/// The Nav2 depot map (0.05 m, origin [0, 0, 0]); pixel < 100 = occupied.
pub fn depot_map() -> Grid {
    let path = nav2_dir().join("depot.pgm");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (w, h, px) = read_pgm(&bytes).expect("valid depot.pgm");
    let mut occupied = vec![false; (w * h) as usize];
    for row in 0..h {
        for col in 0..w {
            // Image row 0 is the top; grid row 0 is the bottom.
            occupied[((h - 1 - row) * w + col) as usize] = px[(row * w + col) as usize] < 100;
        }
    }
    Grid {
        width: w,
        height: h,
        resolution_m: 0.05,
        origin: Pose2::default(),
        occupied,
    }
}

impl RunStats {
    /// One line for test output (without the per-tick errors).
    pub fn summary(&self) -> String {
        format!(
            "ticks {} | position RMS {:.3} m, max {:.3} m, max jump {:.3} m | heading RMS {:.2} deg | quality min {:.2} mean {:.2} | lost {}",
            self.ticks,
            self.position_rms_m,
            self.max_error_m,
            self.max_error_jump_m,
            self.heading_rms_rad.to_degrees(),
            self.min_quality,
            self.mean_quality,
            self.ever_lost
        )
    }
}
