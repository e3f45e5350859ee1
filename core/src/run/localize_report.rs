//! The localization dry run's per-tick record and report (docs/design.md §4.7, §6):
//! error against the ground truth indoors and outdoors, heading error, LOST,
//! quality, and the estimate's jumps near doors. Ground truth is used here,
//! for scoring only.

use crate::geom::{Pose2, Vec2, wrap_angle};
use serde::Serialize;

/// What one tick of the localization dry run measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LocalizationTick {
    pub t_s: f64,
    pub truth: Pose2,
    pub estimate: Pose2,
    pub position_error_m: f64,
    /// Estimate minus truth, wrapped to (−π, π], rad.
    pub heading_error_rad: f64,
    /// The robot's centre is inside a building (the world's indoor polygons).
    pub is_indoor: bool,
    pub quality: f64,
    /// Quality below the supervisor's LOST threshold (T1), this tick.
    pub is_lost: bool,
    /// How far the estimate moved this tick beyond what the robot moved:
    /// |Δestimate − Δtruth|, m.
    pub jump_m: f64,
    /// The robot is within the door radius of a door's centre.
    pub is_near_door: bool,
    /// Score of this tick's scan match, if one was made (diagnosis).
    pub match_score: Option<f64>,
    /// The match was fused (not below the score floor, not gated).
    pub is_match_accepted: bool,
}

impl LocalizationTick {
    /// Scores `estimate` against `truth`; `previous` is the last tick's pair.
    pub fn score(
        t_s: f64,
        truth: Pose2,
        estimate: Pose2,
        previous: Option<(Pose2, Pose2)>,
        context: TickContext,
    ) -> Self {
        let jump_m = previous.map_or(0.0, |(truth_before, estimate_before)| {
            let moved_truth = truth.position() - truth_before.position();
            let moved_estimate = estimate.position() - estimate_before.position();
            (moved_estimate - moved_truth).norm()
        });
        Self {
            t_s,
            truth,
            estimate,
            position_error_m: (estimate.position() - truth.position()).norm(),
            heading_error_rad: wrap_angle(estimate.yaw_rad - truth.yaw_rad),
            is_indoor: context.is_indoor,
            quality: context.quality,
            is_lost: context.is_lost,
            jump_m,
            is_near_door: context.is_near_door,
            match_score: context.match_score,
            is_match_accepted: context.is_match_accepted,
        }
    }
}

/// Where the tick happened and what the localizer said of itself.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickContext {
    pub is_indoor: bool,
    pub is_near_door: bool,
    pub quality: f64,
    pub is_lost: bool,
    pub match_score: Option<f64>,
    pub is_match_accepted: bool,
}

/// Position error statistics over a set of ticks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct PositionErrorStats {
    pub rms_m: f64,
    pub max_m: f64,
    pub ticks: usize,
}

impl PositionErrorStats {
    fn of(errors: impl Iterator<Item = f64>) -> Self {
        let (mut sum_sq, mut max, mut n) = (0.0, 0.0_f64, 0usize);
        for e in errors.filter(|e| e.is_finite()) {
            sum_sq += e * e;
            max = max.max(e);
            n += 1;
        }
        Self {
            rms_m: if n > 0 {
                (sum_sq / n as f64).sqrt()
            } else {
                0.0
            },
            max_m: max,
            ticks: n,
        }
    }
}

/// The bar a localization dry run must meet (docs/design.md §4.7; our numbers).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LocalizationBar {
    pub indoor_rms_max_m: f64,
    pub outdoor_rms_max_m: f64,
    pub heading_rms_max_deg: f64,
    pub lost_ticks_max: usize,
    pub door_jump_max_m: f64,
}

impl Default for LocalizationBar {
    fn default() -> Self {
        Self {
            indoor_rms_max_m: 0.10,
            outdoor_rms_max_m: 0.30,
            heading_rms_max_deg: 2.0,
            lost_ticks_max: 0,
            door_jump_max_m: 0.2,
        }
    }
}

/// The report of one localization dry run (JSON, stable field names).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocalizationReport {
    pub mission: String,
    pub seed: u64,
    pub crowd: String,
    /// Why the drive ended.
    pub end_reason: String,
    /// The drive reached the end of the path (or the distance asked for).
    pub is_complete: bool,
    pub ticks: usize,
    pub distance_m: f64,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    pub indoor: PositionErrorStats,
    pub outdoor: PositionErrorStats,
    pub heading_rms_deg: f64,
    pub heading_max_deg: f64,
    /// Ticks with quality below the supervisor's LOST threshold.
    pub ticks_lost: usize,
    pub lost_threshold: f64,
    pub min_quality: f64,
    /// Ticks spent within the door radius of a door.
    pub ticks_near_doors: usize,
    /// Largest per-tick jump of the estimate within the door radius of a door, m.
    pub door_jump_max_m: f64,
    /// Largest per-tick jump anywhere, m.
    pub jump_max_m: f64,
    pub bar: LocalizationBar,
    pub meets_bar: bool,
    /// What missed the bar, one line each.
    pub failures: Vec<String>,
}

/// The head of a report: what was run and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportHead {
    pub mission: String,
    pub seed: u64,
    pub crowd: String,
    pub end_reason: String,
    pub is_complete: bool,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    pub lost_threshold: f64,
}

impl LocalizationReport {
    /// The report of `ticks` against `bar`.
    pub fn of(head: ReportHead, ticks: &[LocalizationTick], bar: LocalizationBar) -> Self {
        let indoor = PositionErrorStats::of(
            ticks
                .iter()
                .filter(|t| t.is_indoor)
                .map(|t| t.position_error_m),
        );
        let outdoor = PositionErrorStats::of(
            ticks
                .iter()
                .filter(|t| !t.is_indoor)
                .map(|t| t.position_error_m),
        );
        let heading = PositionErrorStats::of(ticks.iter().map(|t| t.heading_error_rad.abs()));
        let distance_m = ticks
            .windows(2)
            .map(|w| (w[1].truth.position() - w[0].truth.position()).norm())
            .sum();
        let ticks_lost = ticks.iter().filter(|t| t.is_lost).count();
        let near: Vec<&LocalizationTick> = ticks.iter().filter(|t| t.is_near_door).collect();
        let door_jump_max_m = near.iter().map(|t| t.jump_m).fold(0.0, f64::max);
        let jump_max_m = ticks.iter().map(|t| t.jump_m).fold(0.0, f64::max);
        let min_quality = ticks
            .iter()
            .map(|t| t.quality)
            .fold(f64::INFINITY, f64::min);
        let heading_rms_deg = heading.rms_m.to_degrees();
        let mut failures = Vec::new();
        if indoor.ticks > 0 && indoor.rms_m > bar.indoor_rms_max_m {
            failures.push(format!(
                "indoor position RMS {:.3} m > {:.2} m",
                indoor.rms_m, bar.indoor_rms_max_m
            ));
        }
        if outdoor.ticks > 0 && outdoor.rms_m > bar.outdoor_rms_max_m {
            failures.push(format!(
                "outdoor position RMS {:.3} m > {:.2} m",
                outdoor.rms_m, bar.outdoor_rms_max_m
            ));
        }
        if heading_rms_deg > bar.heading_rms_max_deg {
            failures.push(format!(
                "heading RMS {heading_rms_deg:.2}° > {:.1}°",
                bar.heading_rms_max_deg
            ));
        }
        if ticks_lost > bar.lost_ticks_max {
            failures.push(format!("{ticks_lost} ticks LOST"));
        }
        if door_jump_max_m > bar.door_jump_max_m {
            failures.push(format!(
                "the estimate jumped {door_jump_max_m:.3} m near a door > {:.2} m",
                bar.door_jump_max_m
            ));
        }
        if !head.is_complete {
            failures.push(format!("the drive did not finish: {}", head.end_reason));
        }
        if ticks.is_empty() {
            failures.push("no ticks".to_string());
        }
        Self {
            mission: head.mission,
            seed: head.seed,
            crowd: head.crowd,
            end_reason: head.end_reason,
            is_complete: head.is_complete,
            ticks: ticks.len(),
            distance_m,
            sim_time_s: head.sim_time_s,
            wall_time_s: head.wall_time_s,
            indoor,
            outdoor,
            heading_rms_deg,
            heading_max_deg: heading.max_m.to_degrees(),
            ticks_lost,
            lost_threshold: head.lost_threshold,
            min_quality: if min_quality.is_finite() {
                min_quality
            } else {
                0.0
            },
            ticks_near_doors: near.len(),
            door_jump_max_m,
            jump_max_m,
            bar,
            meets_bar: failures.is_empty(),
            failures,
        }
    }
}

/// Whether `p` is within `radius_m` of any of `doors` (their centres).
pub fn near_any(p: Vec2, doors: &[Vec2], radius_m: f64) -> bool {
    doors.iter().any(|d| (p - d).norm() <= radius_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn head() -> ReportHead {
        ReportHead {
            mission: "m".into(),
            seed: 1,
            crowd: "none".into(),
            end_reason: "done".into(),
            is_complete: true,
            sim_time_s: 1.0,
            wall_time_s: 0.0,
            lost_threshold: 0.3,
        }
    }

    #[test]
    fn report_statistics_match_hand_computed_values() {
        // Errors 0.3 and 0.4 outdoors: RMS √((0.09 + 0.16) / 2) = 0.353553…;
        // one indoor tick of 0.05. Exact to 1e-12.
        let ctx = |indoor| TickContext {
            is_indoor: indoor,
            is_near_door: indoor,
            quality: if indoor { 0.9 } else { 0.7 },
            ..Default::default()
        };
        let a = LocalizationTick::score(
            0.1,
            Pose2::new(0.0, 0.0, 0.0),
            Pose2::new(0.3, 0.0, 0.01),
            None,
            ctx(false),
        );
        let b = LocalizationTick::score(
            0.2,
            Pose2::new(1.0, 0.0, 0.0),
            Pose2::new(1.0, 0.4, -0.02),
            Some((a.truth, a.estimate)),
            ctx(false),
        );
        let c = LocalizationTick::score(
            0.3,
            Pose2::new(2.0, 0.0, 0.0),
            Pose2::new(2.05, 0.0, 0.0),
            Some((b.truth, b.estimate)),
            ctx(true),
        );
        // Jump of b: estimate moved (0.7, 0.4), truth (1, 0): |(−0.3, 0.4)| = 0.5.
        assert!((b.jump_m - 0.5).abs() < 1e-12, "{}", b.jump_m);
        let r = LocalizationReport::of(head(), &[a, b, c], LocalizationBar::default());
        assert!((r.outdoor.rms_m - 0.125_f64.sqrt()).abs() < 1e-12);
        assert_eq!((r.outdoor.ticks, r.indoor.ticks), (2, 1));
        assert!((r.indoor.rms_m - 0.05).abs() < 1e-12);
        assert!((r.distance_m - 2.0).abs() < 1e-12);
        let heading_rms = ((0.01_f64.powi(2) + 0.02_f64.powi(2)) / 3.0)
            .sqrt()
            .to_degrees();
        assert!((r.heading_rms_deg - heading_rms).abs() < 1e-9);
        // c: estimate moved (1.05, −0.4), truth (1, 0): |(0.05, −0.4)|.
        assert!((r.door_jump_max_m - 0.05_f64.hypot(0.4)).abs() < 1e-12);
        assert!((r.min_quality - 0.7).abs() < 1e-12);
        // Outdoor RMS 0.354 > 0.30 and the door jump 0.40 > 0.2 miss the bar.
        assert!(!r.meets_bar);
        assert_eq!(r.failures.len(), 2, "{:?}", r.failures);
    }

    #[test]
    fn a_perfect_drive_meets_the_bar() {
        let ticks: Vec<LocalizationTick> = (0..10)
            .map(|k| {
                let p = Pose2::new(f64::from(k) * 0.1, 0.0, 0.0);
                LocalizationTick::score(
                    f64::from(k) * 0.1,
                    p,
                    p,
                    None,
                    TickContext {
                        quality: 1.0,
                        ..Default::default()
                    },
                )
            })
            .collect();
        let r = LocalizationReport::of(head(), &ticks, LocalizationBar::default());
        assert!(r.meets_bar, "{:?}", r.failures);
        assert_eq!(r.outdoor.rms_m, 0.0);
    }
}
