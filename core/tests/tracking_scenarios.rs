//! Tracking scenarios of docs/design.md §4.6 with synthetic detections (seeded noise
//! σ = 0.05 m, 5 % missed detections): the paper's side-by-side walk, a
//! standing user from the first scan, a 20-person crowd (MOTA), determinism.

#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

mod tracking_common;

use budde_core::geom::{Pose2, Vec2};
use budde_core::tracking::{
    ScoreParams, Tracker, TrackerParams, TrackingScorer, TrackingScores, TruthPerson, UserSelector,
    UserSelectorParams, confirmed_hypotheses,
};
use std::f64::consts::TAU;
use tracking_common::{Crowd, Detector};

const DT_S: f64 = 0.1;

/// The robot walks at 1.0–1.3 m/s along a straight corridor at 0.4 rad; the
/// user follows 1.3–1.7 m behind; two others walk level with the user at the
/// given lateral offsets (each ±0.15 m of sway, ±0.3 m along-track drift).
fn side_by_side(seed: u64, lateral_offsets_m: [f64; 2]) -> TrackingScores {
    let yaw_rad: f64 = 0.4;
    let heading = Vec2::new(yaw_rad.cos(), yaw_rad.sin());
    let left = Vec2::new(-heading.y, heading.x);
    let mut tracker = Tracker::new(TrackerParams::default());
    let mut selector = UserSelector::new(UserSelectorParams::default());
    let mut scorer = TrackingScorer::new(ScoreParams::default());
    let mut detector = Detector::new(seed, 0.05, 0.05);
    let mut s_m = 0.0;
    for k in 0..600 {
        let t = DT_S * k as f64;
        s_m += (1.15 + 0.15 * (TAU * t / 20.0).sin()) * DT_S;
        let robot = Pose2::new(s_m * heading.x, s_m * heading.y, yaw_rad);
        let user_s = s_m - (1.5 + 0.2 * (TAU * t / 7.0).sin());
        let user = robot.position() + heading * (user_s - s_m);
        let mut people = vec![user];
        for (i, off) in lateral_offsets_m.iter().enumerate() {
            let phase = i as f64 * 1.7;
            let along = 0.3 * (TAU * t / 11.0 + phase).sin();
            let sway = off + off.signum() * 0.15 * (TAU * t / 5.0 + phase).sin();
            people.push(user + heading * along + left * sway);
        }
        let detections = detector.detect(&people);
        let tracks = tracker.update(&detections, DT_S);
        let est = selector.select(tracks, &robot, DT_S);
        let truth: Vec<TruthPerson> = people
            .iter()
            .enumerate()
            .map(|(i, p)| TruthPerson {
                truth_id: i as u64,
                position: *p,
            })
            .collect();
        scorer.add_frame(
            &robot,
            &truth,
            Some(0),
            &confirmed_hypotheses(tracks),
            est.map(|e| (e.track_id, e.position)),
        );
    }
    *scorer.scores()
}

fn check_side_by_side(name: &str, offsets: [f64; 2]) {
    for seed in [1, 2, 3] {
        let sc = side_by_side(seed, offsets);
        let share = sc.user_selected_share().unwrap();
        eprintln!(
            "{name} seed {seed}: user selected {share:.4}, user-ID switches {}, MOTA {:.4}, MOTP {:.4} m",
            sc.user_id_switches,
            sc.mota().unwrap(),
            sc.motp_m().unwrap()
        );
        assert!(share >= 0.99, "{name} seed {seed}: share {share}");
        assert!(sc.user_id_switches <= 1, "{name} seed {seed}: {sc:?}");
    }
}

#[test]
fn side_by_side_one_each_side() {
    check_side_by_side("one each side", [0.8, -0.8]);
}

#[test]
fn side_by_side_both_on_one_side() {
    check_side_by_side("both on one side", [0.8, 1.6]);
}

/// A user standing 1.5 m behind a stationary robot is selected from the first
/// scan and every scan after (distance within 0.2 m = 4σ of the noise).
#[test]
fn standing_user_selected_from_first_scan() {
    let robot = Pose2::new(2.0, 3.0, 1.0);
    let user = robot.transform_point(Vec2::new(-1.5, 0.0));
    let bystander = robot.transform_point(Vec2::new(2.0, 1.0));
    let mut tracker = Tracker::new(TrackerParams::default());
    let mut selector = UserSelector::new(UserSelectorParams::default());
    // No missed detections here: the claim is about the very first scan.
    let mut detector = Detector::new(9, 0.05, 0.0);
    let mut user_id = None;
    for k in 0..100 {
        let tracks = tracker.update(&detector.detect(&[user, bystander]), DT_S);
        let est = selector
            .select(tracks, &robot, DT_S)
            .unwrap_or_else(|| panic!("no user at tick {k}"));
        assert!((est.distance_m - 1.5).abs() < 0.2, "tick {k}: {est:?}");
        assert!(est.speed_along_mps.abs() < 0.3, "tick {k}: {est:?}");
        assert_eq!(*user_id.get_or_insert(est.track_id), est.track_id);
    }
}

/// A track as (id, x, y, vx, vy bit patterns, confirmed).
type TrackBits = (u64, u64, u64, u64, u64, bool);

struct CrowdRun {
    scores: TrackingScores,
    /// Every tick's tracks as bit patterns, for the determinism check.
    trace: Vec<Vec<TrackBits>>,
}

fn crowd_run(seed: u64, ticks: usize) -> CrowdRun {
    let robot = Pose2::default();
    let mut crowd = Crowd::new(seed, 20, Vec2::new(-7.5, -5.0), Vec2::new(7.5, 5.0));
    let mut detector = Detector::new(seed + 1000, 0.05, 0.05);
    let mut tracker = Tracker::new(TrackerParams::default());
    let mut scorer = TrackingScorer::new(ScoreParams::default());
    let mut trace = Vec::with_capacity(ticks);
    for _ in 0..ticks {
        crowd.step(DT_S);
        let tracks = tracker.update(&detector.detect(&crowd.positions), DT_S);
        let truth: Vec<TruthPerson> = crowd
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| TruthPerson {
                truth_id: i as u64,
                position: *p,
            })
            .collect();
        scorer.add_frame(&robot, &truth, None, &confirmed_hypotheses(tracks), None);
        trace.push(
            tracks
                .iter()
                .map(|t| {
                    (
                        t.id,
                        t.position.x.to_bits(),
                        t.position.y.to_bits(),
                        t.velocity.x.to_bits(),
                        t.velocity.y.to_bits(),
                        t.confirmed,
                    )
                })
                .collect(),
        );
    }
    CrowdRun {
        scores: *scorer.scores(),
        trace,
    }
}

/// 20 pedestrians wandering in a 15 × 10 m area around the robot for 60 s.
#[test]
fn crowd_mota_within_10_m() {
    for seed in [1, 2, 3] {
        let sc = crowd_run(seed, 600).scores;
        let mota = sc.mota().unwrap();
        eprintln!(
            "crowd seed {seed}: MOTA {mota:.4}, MOTP {:.4} m, GT {}, FN {}, FP {}, IDSW {}",
            sc.motp_m().unwrap(),
            sc.gt,
            sc.false_negatives,
            sc.false_positives,
            sc.id_switches
        );
        assert!(mota >= 0.9, "seed {seed}: {sc:?}");
    }
}

/// Same seed → bit-identical tracks every tick; another seed differs.
#[test]
fn same_seed_identical_tracks() {
    let a = crowd_run(5, 200);
    let b = crowd_run(5, 200);
    assert_eq!(a.trace, b.trace);
    assert_eq!(a.scores, b.scores);
    assert_ne!(a.trace, crowd_run(6, 200).trace);
}

/// The user is occluded for 1.5 s (15 scans): the track coasts, dies after
/// `max_misses`, `ticks_since_seen` counts the gap, and the user is
/// re-acquired on the first scan after it; a bystander 0.9 m to the side
/// (just outside the switch margin) is not taken during the coast.
#[test]
fn reacquires_user_after_occlusion() {
    let robot = Pose2::new(0.0, 0.0, 0.0);
    let user = Vec2::new(-1.5, 0.0);
    let bystander = Vec2::new(-1.5, 0.9);
    let mut tracker = Tracker::new(TrackerParams::default());
    let mut selector = UserSelector::new(UserSelectorParams::default());
    let mut detector = Detector::new(4, 0.05, 0.0);
    let mut first_id = None;
    for k in 0..60 {
        let occluded = (20..35).contains(&k);
        let people: Vec<Vec2> = if occluded {
            vec![bystander]
        } else {
            vec![user, bystander]
        };
        let tracks = tracker.update(&detector.detect(&people), DT_S);
        let est = selector.select(tracks, &robot, DT_S);
        if k < 20 {
            first_id.get_or_insert(est.unwrap().track_id);
        }
        if (20..25).contains(&k) {
            // Coasting on the user's own (predicted) track.
            assert_eq!(est.map(|e| e.track_id), first_id, "tick {k}");
            assert_eq!(selector.ticks_since_seen(), k - 19, "tick {k}");
        }
        if k == 34 {
            assert_eq!(selector.ticks_since_seen(), 15);
        }
        if k >= 35 {
            let est = est.unwrap();
            assert!((est.position - user).norm() < 0.2, "tick {k}: {est:?}");
            assert_eq!(selector.ticks_since_seen(), 0);
        }
    }
}
