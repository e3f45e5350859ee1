//! RS16 LiDAR simulation (docs/design.md §4.5, §5): 16 lasers at −15°…+15° in 2° steps,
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
use rand_distr::Normal;

use crate::geom::{Vec2, wrap_angle};

use super::column::ColumnCandidates;
use super::lidar_noise::{NoiseDraws, ReturnsHint};
use super::primitives::Ray;
use super::raycast::{Hit, HitKind, PersonShape, PreparedPerson};
use super::wedge::{Wedge, bounding_circle};
use super::world::{DoorPanel, World};
use rayon::prelude::*;

thread_local! {
    /// The column-major hits of the last scan cast on this thread (half a
    /// megabyte at 16 × 1800: reused rather than allocated and zeroed).
    static HITS: std::cell::RefCell<Vec<Option<Hit>>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Where the LiDAR sits on the robot.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LidarMount {
    /// Forward offset from the robot origin, metres.
    pub x_m: f64,
    /// Leftward offset, metres.
    pub y_m: f64,
    /// Height above the ground, metres (docs/design.md §4.14: 1.0 m).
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
    /// range gating. Empty from [`Rs16Sim::scan_ranges`].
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
    /// How much noise to draw ahead (see `lidar_noise`); no effect on results.
    returns_hint: ReturnsHint,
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
            returns_hint: ReturnsHint::new(params.lasers_elevation_deg.len() * cols),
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
    /// in parallel (rayon), the noise drawn ahead meanwhile; the result does
    /// not depend on the thread count.
    pub fn scan(
        &self,
        world: &World,
        people: &[PersonShape],
        pose_at_column: impl Fn(usize) -> SensorPose + Sync,
        rng: &mut ChaCha8Rng,
    ) -> SimScan {
        self.scan_into(world, people, pose_at_column, rng, true)
    }

    /// As [`Rs16Sim::scan`] with no ground truth (`truth` is left empty):
    /// what the stack's sensor boundary needs, and the same ranges.
    pub fn scan_ranges(
        &self,
        world: &World,
        people: &[PersonShape],
        pose_at_column: impl Fn(usize) -> SensorPose + Sync,
        rng: &mut ChaCha8Rng,
    ) -> SimScan {
        self.scan_into(world, people, pose_at_column, rng, false)
    }

    fn scan_into(
        &self,
        world: &World,
        people: &[PersonShape],
        pose_at_column: impl Fn(usize) -> SensorPose + Sync,
        rng: &mut ChaCha8Rng,
        with_truth: bool,
    ) -> SimScan {
        let rows = self.row_sin_cos.len();
        let cols = self.params.columns;
        let mount = &self.params.mount;
        let mount_rot = rotation(mount.yaw_rad, mount.pitch_rad, 0.0);
        let prepared = world.prepare_people(people);
        let max_range = self.params.max_range_m;
        let mut ranges_m = vec![0.0f32; rows * cols];
        // Door panels culled per column as the people are, by bounding circle.
        let panels = &world.door_panels;
        let panel_circles: Vec<(Vec2, f64)> = panels.iter().map(bounding_circle).collect();
        // Columns are independent: cast them in parallel into a column-major
        // buffer; the noise goes to the returns in one fixed order (column by
        // column, laser by laser), so the scan does not depend on the thread count.
        // Every column writes all its rows below, so the buffer of the last
        // scan on this thread is reused as it is (taken out, so a scan run
        // inside this one's parallel stages gets a fresh one).
        let mut hits = HITS.with_borrow_mut(std::mem::take);
        hits.resize(rows * cols, None);
        let cast_column = |c: usize,
                           (column_people, column_doors, candidates): &mut (
            Vec<PreparedPerson>,
            Vec<DoorPanel>,
            ColumnCandidates,
        ),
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
                column_hits.fill(None);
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
            let wedge = Wedge::new(o2, plan(first), plan(last));
            match &wedge {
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
                    candidates.gather(world, wedge, o[2], max_range);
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
                let ray = Ray { o, d };
                *hit = if wedge.is_some() {
                    // The column's candidates: the same hits as cast_among.
                    world.cast_with(
                        &ray,
                        max_range,
                        (column_people, column_doors, top_z_m),
                        |t_max| {
                            world
                                .ground
                                .first_hit_among(&ray, t_max, candidates.ground())
                        },
                        |reach| candidates.first_solid(world, &ray, reach),
                    )
                } else {
                    world.cast_among(&ray, max_range, column_people, column_doors, top_z_m)
                };
            }
            (pose.pitch_rad, pose.roll_rad)
        };
        // Cast the columns while a copy of the generator draws the noise ahead
        // (for the last scan's returns and an eighth more; see `lidar_noise`).
        let cast_all = |hits: &mut Vec<Option<Hit>>| -> Vec<((f64, f64), usize)> {
            if rows == 0 {
                return (0..cols)
                    .map(|c| (cast_column(c, &mut Default::default(), &mut []), 0))
                    .collect();
            }
            hits.par_chunks_mut(rows)
                .enumerate()
                .map_init(
                    || {
                        (
                            Vec::with_capacity(prepared.len()),
                            Vec::with_capacity(panels.len()),
                            ColumnCandidates::default(),
                        )
                    },
                    |state, (c, column_hits)| {
                        let angles = cast_column(c, state, column_hits);
                        (angles, column_hits.iter().filter(|h| h.is_some()).count())
                    },
                )
                .collect()
        };
        let rng_now: &ChaCha8Rng = rng;
        let ahead = self.returns_hint.ahead(rows * cols);
        let (cast, mut draws) = rayon::join(
            || cast_all(&mut hits),
            || {
                self.noise
                    .as_ref()
                    .map(|n| NoiseDraws::ahead(n, rng_now, ahead))
            },
        );
        // The k-th return in column order takes the k-th draw: each column's
        // first rank is the returns before it.
        let mut first_rank = Vec::with_capacity(cols);
        let mut returns = 0;
        for &(_, count) in &cast {
            first_rank.push(returns);
            returns += count;
        }
        self.returns_hint.record(returns);
        if let Some(d) = &mut draws {
            d.extend_to(returns);
            d.consume(rng, returns);
        }
        // Row-major output in bands of rows, one per thread; each band reads
        // its rows of every column's hits.
        let band_rows = rows.div_ceil(rayon::current_num_threads().max(1)).max(1);
        let hits_ref = &hits;
        ranges_m
            .par_chunks_mut(band_rows * cols.max(1))
            .enumerate()
            .for_each(|(band, band_ranges)| {
                let hits = hits_ref;
                let r0 = band * band_rows;
                let r1 = (r0 + band_rows).min(rows);
                for (c, &rank0) in first_rank.iter().enumerate() {
                    let column = &hits[c * rows..(c + 1) * rows];
                    let mut rank = rank0 + column[..r0].iter().filter(|h| h.is_some()).count();
                    for (r, hit) in column.iter().enumerate().take(r1).skip(r0) {
                        if let Some(h) = hit {
                            let k = (r - r0) * cols + c;
                            band_ranges[k] = self.measure(h.range_m, draws.as_ref(), rank);
                            rank += 1;
                        }
                    }
                }
            });
        let mut truth = Vec::new();
        if with_truth {
            truth.resize(rows * cols, None);
            truth
                .par_chunks_mut(cols.max(1))
                .enumerate()
                .for_each(|(r, row)| {
                    for (c, t) in row.iter_mut().enumerate() {
                        *t = hits[c * rows + r].map(|h| h.kind);
                    }
                });
        }
        HITS.with_borrow_mut(|h| *h = hits);
        let (col_pitch_rad, col_roll_rad): (Vec<f64>, Vec<f64>) =
            cast.into_iter().map(|(angles, _)| angles).unzip();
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

    /// True range → reported range: noise (the `rank`-th draw), quantization,
    /// range gates.
    fn measure(&self, range_m: f64, draws: Option<&NoiseDraws>, rank: usize) -> f32 {
        let noisy = match draws.and_then(|d| d.get(rank)) {
            Some(e) => range_m + e,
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
