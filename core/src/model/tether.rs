//! Smart-tether plant (docs/design.md §4.4, defaults §4.14; the model is ours): a winch whose
//! reel speed follows its reference through a rate-limited first-order lag, a cable
//! paid out at dL/dt = −r·ω, an elastic cable whose handle force is
//! F = k_e·max(0, L_path − L_cable − L_rest) plus damping on the stretch rate, and a
//! noisy load cell saturating at its 5 kg range.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Physical constants of the tether. Defaults from docs/design.md §4.14 where given; the
/// reel radius, speed and acceleration limits and damping are our assumptions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TetherParams {
    /// Reel radius r, metres (dL/dt = −r ω; ω > 0 reels cable in).
    pub reel_radius_m: f64,
    /// Time constant of the reel speed loop, seconds.
    pub reel_tau_s: f64,
    /// Rate limit on the reel speed, rad/s².
    pub reel_accel_max_radps2: f64,
    /// Largest reel speed magnitude, rad/s.
    pub reel_speed_max_radps: f64,
    /// Cable stiffness k_e, N/m.
    pub cable_stiffness_npm: f64,
    /// Unstretched elastic length L_rest, metres.
    pub cable_rest_length_m: f64,
    /// Damping on the stretch rate, N·s/m.
    pub cable_damping_nspm: f64,
    /// Load-cell full scale, newtons (5 kg).
    pub load_cell_max_n: f64,
    /// Load-cell noise standard deviation, newtons.
    pub load_cell_noise_n: f64,
    /// Winch travel: paid-out cable length limits, metres.
    pub cable_min_m: f64,
    pub cable_max_m: f64,
    /// Inner (force) loop period, seconds.
    pub inner_period_s: f64,
}

impl Default for TetherParams {
    fn default() -> Self {
        Self {
            reel_radius_m: 0.02,
            reel_tau_s: 0.05,
            reel_accel_max_radps2: 2000.0,
            reel_speed_max_radps: 100.0,
            cable_stiffness_npm: 150.0,
            cable_rest_length_m: 0.5,
            cable_damping_nspm: 5.0,
            load_cell_max_n: 49.0,
            load_cell_noise_n: 0.1,
            cable_min_m: 0.0,
            cable_max_m: 2.5,
            inner_period_s: 0.01,
        }
    }
}

/// What the controller can read: load cell force and encoder cable length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherReading {
    pub force_n: f64,
    pub cable_length_m: f64,
}

/// The winch, cable and load cell.
#[derive(Debug, Clone)]
pub struct TetherPlant {
    params: TetherParams,
    reel_speed_radps: f64,
    cable_length_m: f64,
    path_length_m: f64,
    stretch_rate_mps: f64,
    rng: ChaCha8Rng,
    noise_sigma_n: f64,
}

impl TetherPlant {
    /// A plant with the given paid-out cable length; `seed` drives the load-cell noise.
    pub fn new(params: TetherParams, cable_length_m: f64, seed: u64) -> Self {
        // A negative or NaN σ is a configuration slip: fall back to a noiseless cell.
        let sigma = params.load_cell_noise_n;
        let noise_sigma_n = if sigma.is_finite() && sigma > 0.0 {
            sigma
        } else {
            0.0
        };
        Self {
            params,
            reel_speed_radps: 0.0,
            cable_length_m: cable_length_m.clamp(params.cable_min_m, params.cable_max_m),
            path_length_m: 0.0,
            stretch_rate_mps: 0.0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            noise_sigma_n,
        }
    }

    pub fn params(&self) -> &TetherParams {
        &self.params
    }
    pub fn cable_length_m(&self) -> f64 {
        self.cable_length_m
    }
    pub fn reel_speed_radps(&self) -> f64 {
        self.reel_speed_radps
    }

    /// Cable stretch beyond its rest length (negative means slack).
    fn stretch_m(&self) -> f64 {
        self.path_length_m - self.cable_length_m - self.params.cable_rest_length_m
    }

    /// True handle force: elastic plus damping while taut, never negative.
    pub fn handle_force_n(&self) -> f64 {
        let stretch = self.stretch_m();
        if stretch <= 0.0 {
            return 0.0;
        }
        let p = &self.params;
        (p.cable_stiffness_npm * stretch + p.cable_damping_nspm * self.stretch_rate_mps).max(0.0)
    }

    /// Advances by `dt_s` with reel speed reference `omega_ref_radps`, while the
    /// handle sits `path_length_m` from the winch exit (set by the simulator).
    pub fn step(&mut self, omega_ref_radps: f64, path_length_m: f64, dt_s: f64) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        let p = self.params;
        let omega_ref = if omega_ref_radps.is_finite() {
            omega_ref_radps.clamp(-p.reel_speed_max_radps, p.reel_speed_max_radps)
        } else {
            0.0
        };
        // First-order lag, then the rate limit of the motor drive.
        let desired_rate = (omega_ref - self.reel_speed_radps) / p.reel_tau_s.max(dt_s);
        let rate = desired_rate.clamp(-p.reel_accel_max_radps2, p.reel_accel_max_radps2);
        self.reel_speed_radps += rate * dt_s;
        self.cable_length_m = (self.cable_length_m
            - p.reel_radius_m * self.reel_speed_radps * dt_s)
            .clamp(p.cable_min_m, p.cable_max_m);
        // At an end stop the reel is blocked.
        if self.cable_length_m == p.cable_min_m || self.cable_length_m == p.cable_max_m {
            self.reel_speed_radps = 0.0;
        }
        let old_stretch = self.stretch_m();
        let new_path = if path_length_m.is_finite() {
            path_length_m
        } else {
            self.path_length_m
        };
        let new_stretch = new_path - self.cable_length_m - p.cable_rest_length_m;
        self.stretch_rate_mps = (new_stretch - old_stretch) / dt_s;
        self.path_length_m = new_path;
    }

    /// Load-cell and encoder readings; the load cell adds noise and saturates to its range.
    pub fn read(&mut self) -> TetherReading {
        let noisy = self.handle_force_n()
            + self.noise_sigma_n * Distribution::<f64>::sample(&StandardNormal, &mut self.rng);
        TetherReading {
            force_n: noisy.clamp(0.0, self.params.load_cell_max_n),
            cable_length_m: self.cable_length_m,
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;

    #[test]
    fn force_is_hookes_law_and_slack_is_zero() {
        let params = TetherParams {
            load_cell_noise_n: 0.0,
            ..TetherParams::default()
        };
        let mut plant = TetherPlant::new(params, 1.0, 1);
        plant.step(0.0, 1.6, 0.01);
        plant.step(0.0, 1.6, 0.01); // stretch rate back to zero
        // Closed form: 150 N/m × (1.6 − 1.0 − 0.5) m = 15 N.
        assert!((plant.handle_force_n() - 15.0).abs() < 1e-9);
        plant.step(0.0, 1.2, 0.01);
        assert_eq!(plant.handle_force_n(), 0.0);
        assert_eq!(plant.read().force_n, 0.0);
        // Saturation at 49 N: stretch 1 m would be 150 N.
        plant.step(0.0, 2.5, 0.01);
        plant.step(0.0, 2.5, 0.01);
        assert_eq!(plant.read().force_n, 49.0);
    }

    #[test]
    fn reel_lag_and_cable_rate() {
        // First-order lag with τ = 0.05 s (rate limit not active at 10 rad/s):
        // after 0.05 s the speed reaches ≈ 1 − e⁻¹ of the reference (Euler at 1 ms, 1%).
        let params = TetherParams {
            load_cell_noise_n: 0.0,
            ..TetherParams::default()
        };
        let mut plant = TetherPlant::new(params, 1.0, 1);
        for _ in 0..50 {
            plant.step(10.0, 1.0, 0.001);
        }
        let expected = 10.0 * (1.0 - (-1.0_f64).exp());
        assert!((plant.reel_speed_radps() - expected).abs() < 0.1);
        // Cable length decreased by r ∫ω dt; ∫ω = 10 (t − τ(1 − e^{-t/τ})) over 0.05 s.
        let integral = 10.0 * (0.05 - 0.05 * (1.0 - (-1.0_f64).exp()));
        assert!((1.0 - plant.cable_length_m() - 0.02 * integral).abs() < 2e-4);
    }

    #[test]
    fn travel_limits_hold() {
        let mut plant = TetherPlant::new(TetherParams::default(), 2.4, 3);
        for _ in 0..1000 {
            plant.step(-100.0, 3.0, 0.01);
        }
        assert_eq!(plant.cable_length_m(), 2.5);
        plant.step(f64::NAN, f64::NAN, 0.01);
        assert!(plant.read().force_n.is_finite());
    }
}
