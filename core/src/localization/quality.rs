//! Localization quality in [0, 1] and the LOST decision (docs/design.md §4.7, §4.14 T1/T2).
//!
//! quality = covariance term × evidence, where the covariance term falls from 1
//! to 0 as the filter's position σ grows from `sigma_good_m` to `sigma_bad_m`,
//! and the evidence is a low-pass (time constant `evidence_tau_s`) of what each
//! tick brought: an accepted map match scores by its match score, an accepted
//! GNSS fix by its σ (a match is discounted by up to half as its innovation
//! approaches the χ² gate), a gated or missing measurement scores 0, and bad input
//! (NaN points, invalid odometry) scales the tick down.

/// Thresholds of the quality figure and of LOST.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields)]
pub struct QualityParams {
    /// Position σ giving a full covariance term, m. Example: 0.10
    pub sigma_good_m: f64,
    /// Position σ giving a zero covariance term, m. Example: 0.60
    pub sigma_bad_m: f64,
    /// Match score giving full evidence. Example: 0.8
    pub score_good: f64,
    /// Match score giving no evidence (and below which a match is not fused). Example: 0.55
    pub score_bad: f64,
    /// GNSS σ giving full evidence, m. Example: 0.5
    pub gnss_sigma_good_m: f64,
    /// GNSS σ giving no evidence, m. Example: 2.0
    pub gnss_sigma_bad_m: f64,
    /// A GNSS fix keeps counting as evidence this long (receivers send 1–10 Hz), s. Example: 0.6
    pub gnss_hold_s: f64,
    /// Time constant of the evidence low-pass, s. Example: 0.3
    pub evidence_tau_s: f64,
    /// Quality below this is "poor" (T1). Example: 0.3
    pub lost_below: f64,
    /// Poor for this long → LOST, s (docs/design.md §4.14: 0.3). Example: 0.3
    pub lost_after_s: f64,
    /// Quality above this is "good" (T2). Example: 0.5
    pub good_above: f64,
    /// Good for this long → no longer LOST, s (docs/design.md §4.14: 1.0). Example: 1.0
    pub good_after_s: f64,
}

impl Default for QualityParams {
    fn default() -> Self {
        Self {
            sigma_good_m: 0.10,
            sigma_bad_m: 0.60,
            score_good: 0.8,
            score_bad: 0.55,
            gnss_sigma_good_m: 0.5,
            gnss_sigma_bad_m: 2.0,
            gnss_hold_s: 0.6,
            evidence_tau_s: 0.3,
            lost_below: 0.3,
            lost_after_s: 0.3,
            good_above: 0.5,
            good_after_s: 1.0,
        }
    }
}

/// What one tick contributed, as seen by the quality monitor.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickEvidence {
    /// Score of a fused (accepted) map match.
    pub accepted_match_score: Option<f64>,
    /// Its innovation d² as a fraction of the gate (0: on the prediction, 1: at the gate).
    pub match_gate_fraction: f64,
    /// σ of a fused (accepted) GNSS fix, m.
    pub accepted_gnss_sigma_m: Option<f64>,
    /// Fraction of scan points that were finite (1 for an empty scan: nothing was bad).
    pub finite_point_fraction: f64,
    /// Odometry speed and yaw rates were finite.
    pub is_odometry_valid: bool,
}

fn ramp(x: f64, zero_at: f64, one_at: f64) -> f64 {
    if !x.is_finite() {
        return 0.0;
    }
    ((x - zero_at) / (one_at - zero_at)).clamp(0.0, 1.0)
}

#[derive(Debug, Clone, PartialEq)]
pub struct QualityMonitor {
    pub params: QualityParams,
    evidence: f64,
    /// Evidence of the last accepted GNSS fix and its age, s.
    gnss_term: f64,
    gnss_age_s: f64,
}

impl QualityMonitor {
    /// Starts fully confident: initialisation is from a known start POI.
    pub fn new(params: QualityParams) -> Self {
        Self {
            params,
            evidence: 1.0,
            gnss_term: 0.0,
            gnss_age_s: f64::INFINITY,
        }
    }

    /// Sets the evidence level (after a re-initialisation).
    pub fn reset_evidence(&mut self, evidence: f64) {
        self.evidence = evidence.clamp(0.0, 1.0);
    }

    /// Folds one tick in and returns the quality.
    pub fn update(&mut self, dt_s: f64, tick: &TickEvidence, position_sigma_m: f64) -> f64 {
        let p = &self.params;
        let dt = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s.min(1.0)
        } else {
            0.1
        };
        // Gating history: a match accepted just inside the gate is weak evidence.
        let consistency = 1.0 - 0.5 * tick.match_gate_fraction.clamp(0.0, 1.0);
        let match_term = tick
            .accepted_match_score
            .map_or(0.0, |s| ramp(s, p.score_bad, p.score_good) * consistency);
        match tick.accepted_gnss_sigma_m {
            Some(s) => {
                (self.gnss_term, self.gnss_age_s) =
                    (ramp(s, p.gnss_sigma_bad_m, p.gnss_sigma_good_m), 0.0)
            }
            None => self.gnss_age_s += dt,
        }
        let gnss_term = if self.gnss_age_s <= p.gnss_hold_s + 1e-9 {
            self.gnss_term
        } else {
            0.0
        };
        let mut e = match_term.max(gnss_term);
        e *= tick.finite_point_fraction.clamp(0.0, 1.0);
        if !tick.is_odometry_valid {
            e *= 0.5;
        }
        let alpha = 1.0 - (-dt / p.evidence_tau_s.max(1e-3)).exp();
        self.evidence += alpha * (e - self.evidence);
        let cov_term = ramp(position_sigma_m, p.sigma_bad_m, p.sigma_good_m);
        (cov_term * self.evidence).clamp(0.0, 1.0)
    }
}

/// LOST with hysteresis in time: poor for `lost_after_s` → lost; good for `good_after_s` → found.
#[derive(Debug, Clone, PartialEq)]
pub struct LostDetector {
    poor_for_s: f64,
    good_for_s: f64,
    is_lost: bool,
}

impl Default for LostDetector {
    fn default() -> Self {
        Self::new()
    }
}

impl LostDetector {
    pub fn new() -> Self {
        Self {
            poor_for_s: 0.0,
            good_for_s: 0.0,
            is_lost: false,
        }
    }

    pub fn is_lost(&self) -> bool {
        self.is_lost
    }

    pub fn update(&mut self, dt_s: f64, quality: f64, p: &QualityParams) -> bool {
        let dt = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s
        } else {
            0.0
        };
        self.poor_for_s = if quality < p.lost_below {
            self.poor_for_s + dt
        } else {
            0.0
        };
        self.good_for_s = if quality > p.good_above {
            self.good_for_s + dt
        } else {
            0.0
        };
        // Small epsilon: 3 ticks of 0.1 s must count as 0.3 s despite rounding.
        if !self.is_lost && self.poor_for_s >= p.lost_after_s - 1e-9 {
            self.is_lost = true;
        } else if self.is_lost && self.good_for_s >= p.good_after_s - 1e-9 {
            self.is_lost = false;
        }
        self.is_lost
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn good_tick() -> TickEvidence {
        TickEvidence {
            accepted_match_score: Some(0.9),
            match_gate_fraction: 0.0,
            accepted_gnss_sigma_m: None,
            finite_point_fraction: 1.0,
            is_odometry_valid: true,
        }
    }

    #[test]
    fn evidence_decays_with_the_stated_time_constant() {
        // No evidence for 0.3 s (= τ): evidence falls to e^-1 of its start, 1e-12.
        let mut q = QualityMonitor::new(QualityParams::default());
        let mut last = 0.0;
        for _ in 0..3 {
            last = q.update(
                0.1,
                &TickEvidence {
                    finite_point_fraction: 1.0,
                    is_odometry_valid: true,
                    ..Default::default()
                },
                0.05,
            );
        }
        assert!((last - (-1.0f64).exp()).abs() < 1e-12, "{last}");
    }

    #[test]
    fn quality_orders_by_evidence_and_covariance() {
        let p = QualityParams::default();
        let mut good = QualityMonitor::new(p);
        let mut nan_points = QualityMonitor::new(p);
        let mut wide = QualityMonitor::new(p);
        let (mut qg, mut qn, mut qw) = (0.0, 0.0, 0.0);
        for _ in 0..20 {
            qg = good.update(0.1, &good_tick(), 0.05);
            qn = nan_points.update(
                0.1,
                &TickEvidence {
                    finite_point_fraction: 0.5,
                    ..good_tick()
                },
                0.05,
            );
            qw = wide.update(0.1, &good_tick(), 0.35);
        }
        assert!(qg > 0.95 && qn < qg && qw < qg, "{qg} {qn} {qw}");
        // Covariance term at σ = 0.35: halfway between 0.10 and 0.60.
        assert!((qw - 0.5 * qg).abs() < 1e-9);
    }

    #[test]
    fn lost_detector_timing() {
        let p = QualityParams::default();
        let mut d = LostDetector::new();
        assert!(!d.update(0.1, 0.1, &p));
        assert!(!d.update(0.1, 0.1, &p));
        assert!(d.update(0.1, 0.1, &p), "lost after 0.3 s poor");
        for i in 0..9 {
            assert!(d.update(0.1, 0.9, &p), "still lost at tick {i}");
        }
        assert!(!d.update(0.1, 0.9, &p), "found after 1.0 s good");
    }
}
