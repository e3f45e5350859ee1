//! The dynamic window (docs/design.md §4.10): the (v, ω) reachable within one control
//! period from the current (v, ω) under the acceleration limits, intersected
//! with the admissible box [0, v_max] × [−ω_max, ω_max].

/// A rectangle of reachable (v, ω).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicWindow {
    pub v_min_mps: f64,
    pub v_max_mps: f64,
    pub omega_min_rps: f64,
    pub omega_max_rps: f64,
}

/// Reachable interval `[x − down, x + up]` intersected with `[lo, hi]`. A state
/// already outside `[lo, hi]` (sensor noise, a limit lowered at run time) gives
/// the single bound nearest to it: the limits win over the acceleration.
fn reachable(x: f64, down: f64, up: f64, lo: f64, hi: f64) -> (f64, f64) {
    let a = (x - down).max(lo);
    let b = (x + up).min(hi);
    if a <= b {
        (a, b)
    } else if x > hi {
        (hi, hi)
    } else {
        (lo, lo)
    }
}

impl DynamicWindow {
    /// Window around (`v_mps`, `omega_rps`) for one period `period_s`.
    pub fn new(v_mps: f64, omega_rps: f64, period_s: f64, limits: &super::DwaParams) -> Self {
        let (v_min_mps, v_max_mps) = reachable(
            v_mps,
            limits.decel_max_mps2 * period_s,
            limits.accel_max_mps2 * period_s,
            0.0,
            limits.v_max_mps,
        );
        let dw = limits.yaw_accel_max_rps2 * period_s;
        let (omega_min_rps, omega_max_rps) = reachable(
            omega_rps,
            dw,
            dw,
            -limits.omega_max_rps,
            limits.omega_max_rps,
        );
        DynamicWindow {
            v_min_mps,
            v_max_mps,
            omega_min_rps,
            omega_max_rps,
        }
    }

    /// The window with v capped at `cap_mps` (but never below its lowest v,
    /// which is the hardest braking the limits allow).
    pub fn with_v_cap(self, cap_mps: f64) -> Self {
        DynamicWindow {
            v_max_mps: self.v_max_mps.min(cap_mps.max(self.v_min_mps)),
            ..self
        }
    }

    /// The `i`-th of `n` evenly spaced speeds, both ends included (n = 1: the top).
    pub fn v_sample(&self, i: usize, n: usize) -> f64 {
        sample(self.v_min_mps, self.v_max_mps, i, n, 1.0)
    }

    /// The `i`-th of `n` evenly spaced yaw rates, both ends included (n = 1: the middle).
    pub fn omega_sample(&self, i: usize, n: usize) -> f64 {
        sample(self.omega_min_rps, self.omega_max_rps, i, n, 0.5)
    }
}

fn sample(lo: f64, hi: f64, i: usize, n: usize, single_at: f64) -> f64 {
    let t = if n > 1 {
        i as f64 / (n - 1) as f64
    } else {
        single_at
    };
    // Convex combination: stays inside [lo, hi] despite rounding.
    (lo + (hi - lo) * t).clamp(lo, hi)
}
