//! RS16 LiDAR simulation (SPEC §4.5, §5): 16 lasers at −15°…+15° in 2° steps,
//! 1800 columns (0.2° azimuth steps) a revolution at 10 Hz, range noise ~2 cm,
//! 5 mm quantization, a maximum range. Each column is cast from the sensor pose
//! at that column's instant (a closure), so the self-balancing robot's pitch,
//! which follows its acceleration, tilts each column as it does on the robot.
//!
//! Frames: robot frame x forward, y left, z up, origin on the ground under the
//! wheel axle; pitch is positive nose down (a rotation about +y), roll positive
//! right side down (about +x). Simplification: the robot pitches about its
//! ground contact point rather than the wheel axle (the difference is a few
//! millimetres of sensor height at the pitches the robot reaches).

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::geom::{Vec2, wrap_angle};

use super::primitives::Ray;
use super::raycast::{Hit, HitKind, PersonShape, PreparedPerson};
use super::world::{DoorPanel, World};
use rayon::prelude::*;

/// Where the LiDAR sits on the robot.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LidarMount {
    /// Forward offset from the robot origin, metres.
    pub x_m: f64,
    /// Leftward offset, metres.
    pub y_m: f64,
    /// Height above the ground, metres (SPEC §4.14: 1.0 m).
    pub z_m: f64,
    /// Mount pitch, radians, positive nose down.
    pub pitch_rad: f64,
    /// Mount yaw relative to the robot's forward axis, radians.
    pub yaw_rad: f64,
}

/// RS16 parameters.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rs16Params {
    /// Elevation of each laser, degrees, in firing order (any order; rows are
    /// sorted top first in the scan).
    pub lasers_elevation_deg: [f64; 16],
    /// Columns a revolution (RS16 at 10 Hz: 1800, 0.2°).
    pub columns: usize,
    /// Revolutions per second.
    pub rate_hz: f64,
    /// Standard deviation of the range noise, metres (RS16: ±2 cm).
    pub range_noise_sigma_m: f64,
    /// Range resolution, metres (MSOP distance unit: 5 mm).
    pub quantization_m: f64,
    /// Returns beyond this range are dropped, metres (RS16 datasheet: 150 m;
    /// configure less indoors).
    pub max_range_m: f64,
    /// Returns nearer than this are dropped, metres (the sensor's blind zone).
    pub min_range_m: f64,
    pub mount: LidarMount,
}

impl Default for Rs16Params {
    fn default() -> Self {
        let mut lasers_elevation_deg = [0.0; 16];
        for (i, e) in lasers_elevation_deg.iter_mut().enumerate() {
            *e = -15.0 + 2.0 * i as f64;
        }
        Rs16Params {
            lasers_elevation_deg,
            columns: 1800,
            rate_hz: 10.0,
            range_noise_sigma_m: 0.02,
            quantization_m: 0.005,
            max_range_m: 150.0,
            min_range_m: 0.4,
            mount: LidarMount {
                x_m: 0.0,
                y_m: 0.0,
                z_m: 1.0,
                pitch_rad: 0.0,
                yaw_rad: 0.0,
            },
        }
    }
}

/// The robot's pose at one column's instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorPose {
    pub x_m: f64,
    pub y_m: f64,
    pub yaw_rad: f64,
    /// Positive nose down.
    pub pitch_rad: f64,
    /// Positive right side down.
    pub roll_rad: f64,
    /// Ground level under the robot, metres.
    pub ground_z_m: f64,
}

/// One simulated revolution as a range image.
#[derive(Debug, Clone, PartialEq)]
pub struct SimScan {
    pub rows: usize,
    pub cols: usize,
    /// Row-major, row 0 = the top laser (+15°); 0.0 = no return.
    pub ranges_m: Vec<f32>,
    /// Elevation of each row in the sensor frame, radians (top first).
    pub row_elevation_rad: Vec<f64>,
    /// Azimuth of each column in the sensor frame, `atan2(y, x)`, x forward, y left.
    /// The head spins clockwise seen from above, as the RS16: column 0 looks
    /// forward and the azimuth decreases with the column.
    pub col_azimuth_rad: Vec<f64>,
    /// The robot's pitch at each column (what the IMU reports; the mount
    /// pitch is in [`Rs16Params`]).
    pub col_pitch_rad: Vec<f64>,
    /// The robot's roll at each column.
    pub col_roll_rad: Vec<f64>,
    /// Ground truth per pixel (row-major): what the ray hit, before noise and
    /// range gating.
    pub truth: Vec<Option<HitKind>>,
}

impl SimScan {
    /// Range of pixel `(row, col)`, 0.0 = no return or out of bounds.
    pub fn range_m(&self, row: usize, col: usize) -> f32 {
        self.ranges_m
            .get(row * self.cols + col)
            .copied()
            .unwrap_or(0.0)
    }
}

/// The RS16 simulator with its per-laser and per-column trigonometry precomputed.
#[derive(Debug, Clone)]
pub struct Rs16Sim {
    params: Rs16Params,
    /// (sin, cos) of each row's elevation, top row first.
    row_sin_cos: Vec<(f64, f64)>,
    row_elevation_rad: Vec<f64>,
    col_sin_cos: Vec<(f64, f64)>,
    col_azimuth_rad: Vec<f64>,
    noise: Option<Normal<f64>>,
}

pub(super) type Mat3 = [[f64; 3]; 3];

pub(super) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

#[inline]
pub(super) fn mat_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// `Rz(yaw) · Ry(pitch) · Rx(roll)`; pitch positive nose down, roll right side down.
pub(super) fn rotation(yaw_rad: f64, pitch_rad: f64, roll_rad: f64) -> Mat3 {
    let (sy, cy) = yaw_rad.sin_cos();
    let (sp, cp) = pitch_rad.sin_cos();
    let (sr, cr) = roll_rad.sin_cos();
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    mat_mul(&rz, &mat_mul(&ry, &rx))
}

impl Rs16Sim {
    pub fn new(params: Rs16Params) -> Rs16Sim {
        let mut elev: Vec<f64> = params
            .lasers_elevation_deg
            .iter()
            .map(|d| d.to_radians())
            .collect();
        elev.sort_by(|a, b| b.total_cmp(a)); // top first
        let cols = params.columns;
        let col_azimuth_rad: Vec<f64> = (0..cols)
            .map(|c| wrap_angle(-(c as f64) * std::f64::consts::TAU / cols as f64))
            .collect();
        let noise = (params.range_noise_sigma_m.is_finite() && params.range_noise_sigma_m > 0.0)
            .then(|| Normal::new(0.0, params.range_noise_sigma_m).ok())
            .flatten();
        Rs16Sim {
            row_sin_cos: elev.iter().map(|e| e.sin_cos()).collect(),
            row_elevation_rad: elev,
            col_sin_cos: col_azimuth_rad.iter().map(|a| a.sin_cos()).collect(),
            col_azimuth_rad,
            noise,
            params,
        }
    }

    pub fn params(&self) -> &Rs16Params {
        &self.params
    }

    /// Time of column `c` after the start of the revolution, seconds.
    pub fn column_time_s(&self, c: usize) -> f64 {
        c as f64 / (self.params.columns.max(1) as f64 * self.params.rate_hz)
    }

    /// Simulates one revolution. `pose_at_column(c)` gives the robot's pose at
    /// column `c`'s instant ([`Rs16Sim::column_time_s`]); a non-finite pose
    /// yields no returns in that column. Deterministic for a given `rng` state:
    /// one noise draw per returning pixel, column by column. Columns are cast
    /// in parallel (rayon); the result does not depend on the thread count.
    pub fn scan(
        &self,
        world: &World,
        people: &[PersonShape],
        pose_at_column: impl Fn(usize) -> SensorPose + Sync,
        rng: &mut ChaCha8Rng,
    ) -> SimScan {
        let rows = self.row_sin_cos.len();
        let cols = self.params.columns;
        let mount = &self.params.mount;
        let mount_rot = rotation(mount.yaw_rad, mount.pitch_rad, 0.0);
        let prepared = world.prepare_people(people);
        let max_range = self.params.max_range_m;
        let mut ranges_m = vec![0.0f32; rows * cols];
        let mut truth = vec![None; rows * cols];
        // Door panels culled per column as the people are, by bounding circle.
        let panels = &world.door_panels;
        let panel_circles: Vec<(Vec2, f64)> = panels.iter().map(bounding_circle).collect();
        // Columns are independent: cast them in parallel into a column-major
        // buffer, then draw the noise in one fixed order (column by column,
        // laser by laser) so the scan does not depend on the thread count.
        let mut hits: Vec<Option<Hit>> = vec![None; rows * cols];
        let cast_column = |c: usize,
                           column_people: &mut Vec<PreparedPerson>,
                           column_doors: &mut Vec<DoorPanel>,
                           column_hits: &mut [Option<Hit>]|
         -> (f64, f64) {
            let pose = pose_at_column(c);
            let finite = [
                pose.x_m,
                pose.y_m,
                pose.yaw_rad,
                pose.pitch_rad,
                pose.roll_rad,
                pose.ground_z_m,
            ]
            .iter()
            .all(|x| x.is_finite());
            if !finite {
                return (pose.pitch_rad, pose.roll_rad);
            }
            let body = rotation(pose.yaw_rad, pose.pitch_rad, pose.roll_rad);
            let sensor_rot = mat_mul(&body, &mount_rot);
            let offset = mat_vec(&body, [mount.x_m, mount.y_m, mount.z_m]);
            let o = [
                pose.x_m + offset[0],
                pose.y_m + offset[1],
                pose.ground_z_m + offset[2],
            ];
            let (sa, ca) = self.col_sin_cos[c];
            // The column's rays lie in one plane of the sensor frame: rotate its
            // two basis vectors once, combine per laser.
            let horiz = mat_vec(&sensor_rot, [ca, sa, 0.0]);
            let up = [sensor_rot[0][2], sensor_rot[1][2], sensor_rot[2][2]];
            let plan = |(se, ce): (f64, f64)| {
                Vec2::new(horiz[0] * ce + up[0] * se, horiz[1] * ce + up[1] * se)
            };
            // People who can meet this column at all: the plans of its rays lie
            // in the wedge spanned by the first and last laser's plans.
            column_people.clear();
            let first = self.row_sin_cos.first().copied().unwrap_or((0.0, 1.0));
            let last = self.row_sin_cos.last().copied().unwrap_or((0.0, 1.0));
            let o2 = Vec2::new(o[0], o[1]);
            column_doors.clear();
            match Wedge::new(o2, plan(first), plan(last)) {
                Some(wedge) => {
                    column_people.extend(
                        prepared
                            .iter()
                            .filter(|p| wedge.may_touch(p.center, p.radius_m)),
                    );
                    column_doors.extend(
                        panels
                            .iter()
                            .zip(&panel_circles)
                            .filter(|(_, (c, r))| wedge.may_touch(*c, *r))
                            .map(|(p, _)| *p),
                    );
                }
                None => {
                    column_people.extend_from_slice(&prepared);
                    column_doors.extend_from_slice(panels);
                }
            }
            let top_z_m = world.top_z_m(column_doors, column_people);
            for (hit, &(se, ce)) in column_hits.iter_mut().zip(&self.row_sin_cos) {
                let d = [
                    horiz[0] * ce + up[0] * se,
                    horiz[1] * ce + up[1] * se,
                    horiz[2] * ce + up[2] * se,
                ];
                *hit = world.cast_among(
                    &Ray { o, d },
                    max_range,
                    column_people,
                    column_doors,
                    top_z_m,
                );
            }
            (pose.pitch_rad, pose.roll_rad)
        };
        let angles: Vec<(f64, f64)> = if rows == 0 {
            (0..cols)
                .map(|c| cast_column(c, &mut Vec::new(), &mut Vec::new(), &mut []))
                .collect()
        } else {
            hits.par_chunks_mut(rows)
                .enumerate()
                .map_init(
                    || {
                        (
                            Vec::with_capacity(prepared.len()),
                            Vec::with_capacity(panels.len()),
                        )
                    },
                    |(people, doors), (c, column_hits)| cast_column(c, people, doors, column_hits),
                )
                .collect()
        };
        let (col_pitch_rad, col_roll_rad): (Vec<f64>, Vec<f64>) = angles.into_iter().unzip();
        for c in 0..cols {
            for r in 0..rows {
                if let Some(h) = hits[c * rows + r].take() {
                    truth[r * cols + c] = Some(h.kind);
                    ranges_m[r * cols + c] = self.measure(h.range_m, rng);
                }
            }
        }
        SimScan {
            rows,
            cols,
            ranges_m,
            row_elevation_rad: self.row_elevation_rad.clone(),
            col_azimuth_rad: self.col_azimuth_rad.clone(),
            col_pitch_rad,
            col_roll_rad,
            truth,
        }
    }

    /// True range → reported range: noise, quantization, range gates.
    fn measure(&self, range_m: f64, rng: &mut ChaCha8Rng) -> f32 {
        let noisy = match &self.noise {
            Some(n) => range_m + n.sample(rng),
            None => range_m,
        };
        let q = self.params.quantization_m;
        // Ranges are positive: truncating x + 0.5 rounds (and inlines, unlike round()).
        let quantized = if q > 0.0 {
            ((noisy / q + 0.5).max(0.0) as u64) as f64 * q
        } else {
            noisy
        };
        if quantized < self.params.min_range_m || quantized > self.params.max_range_m {
            0.0
        } else {
            quantized as f32
        }
    }
}

/// Centre and radius of a circle around a door panel's plan rectangle.
fn bounding_circle(panel: &DoorPanel) -> (Vec2, f64) {
    let center = panel.corners.iter().sum::<Vec2>() / panel.corners.len() as f64;
    let radius_m = panel
        .corners
        .iter()
        .map(|c| (c - center).norm())
        .fold(0.0, f64::max);
    // Slack for rounding: culling must never drop a true hit.
    (center, radius_m * (1.0 + 1e-9) + 1e-9)
}

/// The plan wedge swept by one column's rays: apex, unit bisector, tangent of
/// the half-angle. `None` when the wedge is not narrower than 180°.
#[derive(Debug, Clone, Copy)]
struct Wedge {
    apex: Vec2,
    bisector: Vec2,
    tan_half: f64,
}

impl Wedge {
    fn new(apex: Vec2, da: Vec2, db: Vec2) -> Option<Wedge> {
        let (na, nb) = (da.norm(), db.norm());
        if !(na > 0.0 && nb > 0.0) {
            return None;
        }
        let (ua, ub) = (da / na, db / nb);
        let sum = ua + ub;
        let len = sum.norm();
        if len < 1e-9 {
            return None;
        }
        let bisector = sum / len;
        let cos_half = ua.dot(&bisector);
        if cos_half <= 1e-9 {
            return None;
        }
        let sin_half = (ua.x * bisector.y - ua.y * bisector.x).abs();
        // A little slack for rounding: culling must never drop a true hit.
        Some(Wedge {
            apex,
            bisector,
            tan_half: sin_half / cos_half * (1.0 + 1e-9) + 1e-12,
        })
    }

    /// Conservative: true whenever the circle `(c, r)` meets the wedge. A point
    /// q of the wedge has |lateral(q)| ≤ τ·along(q); moving by at most r to
    /// the centre gives lateral ≤ r + τ·(along + r) and along ≥ −r.
    #[inline]
    fn may_touch(&self, c: Vec2, r: f64) -> bool {
        let w = c - self.apex;
        let along = w.dot(&self.bisector);
        let lateral = (self.bisector.x * w.y - self.bisector.y * w.x).abs();
        along >= -r && lateral <= r + self.tan_half * (along + r) + 1e-9
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn wedge_culling_is_conservative_and_selective() {
        // Second method: sample rays densely across the wedge; any circle one of
        // them meets must pass the cull.
        let o = Vec2::new(1.0, -2.0);
        let (da, db) = (Vec2::new(1.0, -0.05), Vec2::new(1.0, 0.08));
        let wedge = Wedge::new(o, da, db).unwrap();
        let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(5);
        let mut rejected = 0;
        for _ in 0..5000 {
            let c = o + Vec2::new(
                rand::Rng::random_range(&mut rng, -3.0..20.0),
                rand::Rng::random_range(&mut rng, -4.0..4.0),
            );
            let r = 0.25;
            let touched = (0..=200).any(|k| {
                let s = f64::from(k) / 200.0;
                let d = da * (1.0 - s) + db * s;
                let w = c - o;
                let t = (w.dot(&d) / d.norm_squared()).max(0.0);
                (w - d * t).norm() <= r
            });
            let kept = wedge.may_touch(c, r);
            assert!(kept || !touched, "dropped a touched circle at {c:?}");
            rejected += usize::from(!kept);
        }
        assert!(rejected > 3000, "culls most: {rejected}");
        assert!(Wedge::new(o, da, -da).is_none(), "reflex wedge: no culling");
    }
}
