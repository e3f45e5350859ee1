//! Kinematic people and a noisy, lossy detector for the tracking scenario
//! tests (seeded ChaCha8; σ = 0.05 m per axis, 5 % missed detections).

use budde_core::geom::Vec2;
use budde_core::tracking::Detection;
use rand::{Rng, SeedableRng, seq::SliceRandom};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

pub struct Detector {
    rng: ChaCha8Rng,
    noise: Normal<f64>,
    miss_prob: f64,
}

impl Detector {
    pub fn new(seed: u64, sigma_m: f64, miss_prob: f64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            noise: Normal::new(0.0, sigma_m).unwrap(),
            miss_prob,
        }
    }

    /// Detections of `people`, noisy, some missing, in shuffled order (the
    /// tracker must not depend on perception's cluster order).
    pub fn detect(&mut self, people: &[Vec2]) -> Vec<Detection> {
        let mut out: Vec<Detection> = Vec::with_capacity(people.len());
        for p in people {
            if self.rng.random::<f64>() < self.miss_prob {
                continue;
            }
            let n = Vec2::new(
                self.noise.sample(&mut self.rng),
                self.noise.sample(&mut self.rng),
            );
            out.push(Detection::person_at(p + n));
        }
        out.shuffle(&mut self.rng);
        out
    }
}

/// Pedestrians walking between random waypoints in a box, sometimes pausing.
pub struct Crowd {
    rng: ChaCha8Rng,
    pub positions: Vec<Vec2>,
    goals: Vec<Vec2>,
    speeds_mps: Vec<f64>,
    pause_s: Vec<f64>,
    min: Vec2,
    max: Vec2,
}

impl Crowd {
    pub fn new(seed: u64, n: usize, min: Vec2, max: Vec2) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let pick = |rng: &mut ChaCha8Rng| {
            Vec2::new(
                rng.random_range(min.x..max.x),
                rng.random_range(min.y..max.y),
            )
        };
        let positions: Vec<Vec2> = (0..n).map(|_| pick(&mut rng)).collect();
        let goals: Vec<Vec2> = (0..n).map(|_| pick(&mut rng)).collect();
        let speeds_mps = (0..n).map(|_| rng.random_range(0.5..1.5)).collect();
        Self {
            rng,
            positions,
            goals,
            speeds_mps,
            pause_s: vec![0.0; n],
            min,
            max,
        }
    }

    pub fn step(&mut self, dt_s: f64) {
        for i in 0..self.positions.len() {
            if self.pause_s[i] > 0.0 {
                self.pause_s[i] -= dt_s;
                continue;
            }
            let to_goal = self.goals[i] - self.positions[i];
            let step_m = self.speeds_mps[i] * dt_s;
            if to_goal.norm() <= step_m {
                self.positions[i] = self.goals[i];
                self.goals[i] = Vec2::new(
                    self.rng.random_range(self.min.x..self.max.x),
                    self.rng.random_range(self.min.y..self.max.y),
                );
                self.speeds_mps[i] = self.rng.random_range(0.5..1.5);
                // A third of the time, stand still for up to 3 s.
                if self.rng.random::<f64>() < 0.33 {
                    self.pause_s[i] = self.rng.random_range(0.0..3.0);
                }
            } else {
                self.positions[i] += to_goal / to_goal.norm() * step_m;
            }
        }
    }
}
