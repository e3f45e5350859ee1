//! Analytic test scenes for perception (tests and benchmarks, not the simulator):
//! RS16 rays cast against a flat floor, an optional run of descending steps, and
//! vertical cylinders standing in for people, with per-column pitch, Gaussian
//! range noise and 5 mm quantization (seeded ChaCha8).
//!
//! Simplifications: the sensor pitches about its own origin (its height does not
//! change with pitch); cylinders stand on z = 0 and have no top cap; the steps
//! span all y.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::ground::level_from_sensor;
use super::range_image::{
    RS16_COLS, RS16_SCAN_PERIOD_S, RangeImage, clockwise_col_azimuths_rad, rs16_row_elevations_rad,
};
use crate::geom::Vec2;

/// A vertical cylinder on the floor (a person: radius 0.25 m, height 1.7 m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// Centre in the level robot frame (x forward, y left).
    pub center: Vec2,
    pub radius_m: f64,
    pub height_m: f64,
}

impl Cylinder {
    pub fn person(x_m: f64, y_m: f64) -> Self {
        Self {
            center: Vec2::new(x_m, y_m),
            radius_m: 0.25,
            height_m: 1.7,
        }
    }
}

/// Descending steps beyond the line x = `start_x_m`: step k (from 1) has its
/// tread `k · rise_m` below the floor; the last tread continues to infinity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepDown {
    pub start_x_m: f64,
    pub tread_m: f64,
    pub rise_m: f64,
    pub steps: usize,
}

/// Sensor pitch over time: `offset + amplitude · sin(2π f t + phase)`, positive nose down.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PitchMotion {
    pub offset_rad: f64,
    pub amplitude_rad: f64,
    pub frequency_hz: f64,
    pub phase_rad: f64,
}

impl PitchMotion {
    pub fn pitch_at(&self, t_s: f64) -> f64 {
        self.offset_rad
            + self.amplitude_rad
                * (std::f64::consts::TAU * self.frequency_hz * t_s + self.phase_rad).sin()
    }
}

/// The world of one scan.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub sensor_height_m: f64,
    pub step_down: Option<StepDown>,
    pub cylinders: Vec<Cylinder>,
    pub pitch: PitchMotion,
    pub roll_rad: f64,
    /// Time of column 0's firing, for the pitch motion.
    pub scan_start_s: f64,
    pub max_range_m: f64,
    pub noise_sigma_m: f64,
    pub quantization_m: f64,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            sensor_height_m: 1.0,
            step_down: None,
            cylinders: Vec::new(),
            pitch: PitchMotion::default(),
            roll_rad: 0.0,
            scan_start_s: 0.0,
            max_range_m: 100.0,
            noise_sigma_m: 0.02,
            quantization_m: 0.005,
        }
    }
}

/// Which surface a ray hit (the ground truth of a pixel).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceHit {
    NoReturn,
    /// Floor at tread `level` (0 = the floor under the robot).
    Floor {
        level: usize,
    },
    Cylinder {
        index: usize,
    },
}

/// A rendered scan with its per-pixel truth (row-major like the image).
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedScan {
    pub image: RangeImage,
    pub truth: Vec<SurfaceHit>,
}

impl Scene {
    /// A crowded flat floor: `people` cylinders placed at random (seeded) between
    /// 1.5 m and 10 m around the sensor, centres at least 0.9 m apart, gently
    /// pitching (±3° at 1 Hz).
    pub fn crowd(people: usize, seed: u64) -> Self {
        use rand::Rng;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut cylinders: Vec<Cylinder> = Vec::with_capacity(people);
        // Bounded attempts: a dense request yields fewer people, never a hang.
        for _ in 0..people * 200 {
            if cylinders.len() == people {
                break;
            }
            let r = rng.random_range(1.5..10.0_f64);
            let a = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let p = Vec2::new(r * a.cos(), r * a.sin());
            if cylinders.iter().all(|c| (c.center - p).norm() >= 0.9) {
                cylinders.push(Cylinder::person(p.x, p.y));
            }
        }
        Self {
            cylinders,
            pitch: PitchMotion {
                amplitude_rad: 3f64.to_radians(),
                frequency_hz: 1.0,
                ..PitchMotion::default()
            },
            ..Self::default()
        }
    }

    /// Ray-casts a 16 × 1800 RS16 scan.
    pub fn render(&self, seed: u64) -> RenderedScan {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, self.noise_sigma_m.max(0.0)).ok();
        let mut image = RangeImage::empty_rs16(self.sensor_height_m);
        image.row_elevation_rad = rs16_row_elevations_rad();
        image.col_azimuth_rad = clockwise_col_azimuths_rad(RS16_COLS);
        let cols = RS16_COLS;
        for c in 0..cols {
            let t = self.scan_start_s + RS16_SCAN_PERIOD_S * c as f64 / cols as f64;
            image.col_pitch_rad[c] = self.pitch.pitch_at(t);
            image.col_roll_rad[c] = self.roll_rad;
        }
        let mut truth = vec![SurfaceHit::NoReturn; image.rows * cols];
        for r in 0..image.rows {
            let (se, ce) = image.row_elevation_rad[r].sin_cos();
            for c in 0..cols {
                let m = level_from_sensor(image.col_pitch_rad[c], image.col_roll_rad[c]);
                let (sa, ca) = image.col_azimuth_rad[c].sin_cos();
                let v = [ce * ca, ce * sa, se];
                let dir: [f64; 3] =
                    std::array::from_fn(|k| m[k][0] * v[0] + m[k][1] * v[1] + m[k][2] * v[2]);
                let (t, hit) = self.cast(dir);
                let i = r * cols + c;
                if hit == SurfaceHit::NoReturn || t > self.max_range_m {
                    continue;
                }
                let noisy = t + noise.map_or(0.0, |n| n.sample(&mut rng));
                let q = if self.quantization_m > 0.0 {
                    (noisy / self.quantization_m).round() * self.quantization_m
                } else {
                    noisy
                };
                if q > 0.0 {
                    image.ranges_m[i] = q as f32;
                    truth[i] = hit;
                }
            }
        }
        RenderedScan { image, truth }
    }

    /// Nearest hit along a unit ray from (0, 0, h): distance and surface.
    fn cast(&self, dir: [f64; 3]) -> (f64, SurfaceHit) {
        let h = self.sensor_height_m;
        let mut best = (f64::INFINITY, SurfaceHit::NoReturn);
        for (index, cyl) in self.cylinders.iter().enumerate() {
            if let Some(t) = ray_cylinder(h, dir, cyl)
                && t < best.0
            {
                best = (t, SurfaceHit::Cylinder { index });
            }
        }
        if let Some((t, level)) = self.ray_floor(h, dir)
            && t < best.0
        {
            best = (t, SurfaceHit::Floor { level });
        }
        best
    }

    /// Floor hit; the step risers face away from the sensor and are never hit.
    fn ray_floor(&self, h: f64, dir: [f64; 3]) -> Option<(f64, usize)> {
        if dir[2] >= 0.0 {
            return None;
        }
        let t0 = h / -dir[2];
        let Some(s) = self.step_down.filter(|s| s.steps > 0) else {
            return Some((t0, 0));
        };
        if dir[0] <= 0.0 || t0 * dir[0] < s.start_x_m {
            return Some((t0, 0));
        }
        // The floor only descends along +x, so the first tread whose plane the ray
        // crosses inside that tread's x-interval is the hit.
        for level in 1..=s.steps {
            let z = -(level as f64) * s.rise_m;
            let t = (h - z) / -dir[2];
            let x = t * dir[0];
            let x_end = s.start_x_m + level as f64 * s.tread_m;
            if x < x_end || level == s.steps {
                return Some((t, level));
            }
        }
        None
    }
}

/// Side-wall hit of a ray from (0, 0, h) with a vertical cylinder standing on z = 0.
fn ray_cylinder(h: f64, dir: [f64; 3], cyl: &Cylinder) -> Option<f64> {
    let (dx, dy) = (dir[0], dir[1]);
    let a = dx * dx + dy * dy;
    if a < 1e-12 {
        return None;
    }
    let (ox, oy) = (-cyl.center.x, -cyl.center.y);
    let b = 2.0 * (ox * dx + oy * dy);
    let c = ox * ox + oy * oy - cyl.radius_m * cyl.radius_m;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 || c <= 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / (2.0 * a);
    let z = h + t * dir[2];
    (t > 0.0 && (0.0..=cyl.height_m).contains(&z)).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noiseless_floor_ranges_match_closed_form() {
        // Level sensor at 1 m: the −15° laser hits the floor at 1 / sin 15° m.
        let scene = Scene {
            noise_sigma_m: 0.0,
            quantization_m: 0.0,
            ..Scene::default()
        };
        let scan = scene.render(1);
        let d = f64::from(scan.image.range_at(15, 123));
        assert!((d - 1.0 / 15f64.to_radians().sin()).abs() < 1e-5);
        assert_eq!(scan.truth[15 * 1800 + 123], SurfaceHit::Floor { level: 0 });
        assert_eq!(
            scan.truth[0],
            SurfaceHit::NoReturn,
            "upward laser sees nothing"
        );
    }

    #[test]
    fn person_and_step_hits() {
        let scene = Scene {
            noise_sigma_m: 0.0,
            quantization_m: 0.0,
            step_down: Some(StepDown {
                start_x_m: 2.0,
                tread_m: 0.3,
                rise_m: 0.17,
                steps: 3,
            }),
            cylinders: vec![Cylinder::person(-2.0, 0.0)],
            ..Scene::default()
        };
        let scan = scene.render(1);
        // Column 900 looks backwards (azimuth 180°): the level laser meets the
        // person's front at 2 − 0.25 m.
        let d = f64::from(scan.image.range_at(7, 900));
        assert!((scan.image.row_elevation_rad[7].to_degrees() - 1.0).abs() < 1e-9);
        assert!((d - 1.75 / 1f64.to_radians().cos()).abs() < 1e-5, "{d}");
        // Forward, the −15° laser passes the edge at 2 m (its floor hit would be at
        // 3.73 m) and lands on the last tread, 0.51 m down.
        assert_eq!(scan.truth[15 * 1800], SurfaceHit::Floor { level: 3 });
        let d = f64::from(scan.image.range_at(15, 0));
        assert!((d - 1.51 / 15f64.to_radians().sin()).abs() < 1e-5);
    }
}
