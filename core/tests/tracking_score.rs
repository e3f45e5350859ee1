//! CLEAR MOT and user-selection scores against hand-computed small sequences
//! (docs/design.md §4.6 "Metrics"). All tolerances 1e-12 (exact arithmetic up to rounding).

#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

use budde_core::geom::{Pose2, Vec2};
use budde_core::tracking::{Hypothesis, ScoreParams, TrackingScorer, TruthPerson};

fn o(id: u64, x: f64, y: f64) -> TruthPerson {
    TruthPerson {
        truth_id: id,
        position: Vec2::new(x, y),
    }
}

fn h(id: u64, x: f64, y: f64) -> Hypothesis {
    Hypothesis {
        track_id: id,
        position: Vec2::new(x, y),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

/// An ID switch, then a carry-over that keeps the old match although a nearer
/// hypothesis appears (which is then a false positive).
#[test]
fn id_switch_and_carry_over() {
    let robot = Pose2::default();
    let mut s = TrackingScorer::new(ScoreParams::default());
    let truth = [o(1, 0.0, 0.0), o(2, 3.0, 0.0)];
    // F1: both matched, d = 0.1 and 0.2.
    s.add_frame(
        &robot,
        &truth,
        None,
        &[h(10, 0.1, 0.0), h(20, 3.2, 0.0)],
        None,
    );
    // F2: track 10 replaced by 11 on person 1 → one ID switch; d = 0.3, 0.2.
    s.add_frame(
        &robot,
        &truth,
        None,
        &[h(11, 0.0, 0.3), h(20, 3.2, 0.0)],
        None,
    );
    // F3: unchanged, no new switch.
    s.add_frame(
        &robot,
        &truth,
        None,
        &[h(11, 0.0, 0.3), h(20, 3.2, 0.0)],
        None,
    );
    // F4: 11 drifts to 0.4 m (still in the gate) and 12 appears at 0.05 m:
    // carry-over keeps 11, 12 is a false positive.
    s.add_frame(
        &robot,
        &truth,
        None,
        &[h(11, 0.0, 0.4), h(12, 0.0, 0.05), h(20, 3.2, 0.0)],
        None,
    );
    let sc = s.scores();
    assert_eq!((sc.gt, sc.matches, sc.false_negatives), (8, 8, 0));
    assert_eq!((sc.false_positives, sc.id_switches), (1, 1));
    // MOTA = 1 − (0 + 1 + 1)/8; MOTP = (0.1+0.2 + 0.3+0.2 + 0.3+0.2 + 0.4+0.2)/8.
    assert!(close(sc.mota().unwrap(), 0.75));
    assert!(close(sc.motp_m().unwrap(), 1.9 / 8.0));
}

/// Misses and false positives, including a hypothesis just outside the gate
/// (a miss and a false positive at once) and a re-appearing track (no switch).
#[test]
fn misses_and_false_positives() {
    let robot = Pose2::default();
    let mut s = TrackingScorer::new(ScoreParams::default());
    let truth = [o(1, 0.0, 0.0)];
    s.add_frame(&robot, &truth, None, &[h(1, 0.2, 0.0)], None); // match 0.2
    s.add_frame(&robot, &truth, None, &[], None); // FN
    s.add_frame(
        &robot,
        &truth,
        None,
        &[h(1, 0.0, 0.1), h(9, 5.0, 5.0)],
        None,
    ); // match 0.1, FP
    s.add_frame(&robot, &truth, None, &[h(1, 0.6, 0.0)], None); // FN + FP
    let sc = s.scores();
    assert_eq!((sc.gt, sc.matches), (4, 2));
    assert_eq!(
        (sc.false_negatives, sc.false_positives, sc.id_switches),
        (2, 2, 0)
    );
    assert!(close(sc.mota().unwrap(), 0.0));
    assert!(close(sc.motp_m().unwrap(), 0.15));
}

/// Optimal matching finds two matches where greedy nearest-first finds one.
#[test]
fn optimal_not_greedy_matching() {
    let mut s = TrackingScorer::new(ScoreParams::default());
    let truth = [o(1, 0.0, 0.0), o(2, 0.7, 0.0)];
    s.add_frame(
        &Pose2::default(),
        &truth,
        None,
        &[h(1, 0.25, 0.0), h(2, -0.45, 0.0)],
        None,
    );
    let sc = s.scores();
    assert_eq!(
        (sc.matches, sc.false_negatives, sc.false_positives),
        (2, 0, 0)
    );
    assert!(close(sc.motp_m().unwrap(), 0.45));
}

/// Range rule: truths beyond 10 m are ignored; a hypothesis just beyond 10 m
/// may match a truth inside; an unmatched one beyond 10 m is not a FP. An ID
/// switch is counted against the last match even across a gap.
#[test]
fn range_edge_and_switch_across_gap() {
    let robot = Pose2::new(1.0, 0.0, 0.3);
    let mut s = TrackingScorer::new(ScoreParams::default());
    let truth = [o(1, 10.9, 0.0), o(2, 13.5, 0.0), o(3, 1.0, 2.0)];
    let hyps = [h(1, 11.3, 0.0), h(2, 11.2, 1.0), h(3, 1.0, 2.0)];
    s.add_frame(&robot, &truth, None, &hyps, None);
    let sc = *s.scores();
    assert_eq!((sc.gt, sc.matches, sc.false_positives), (2, 2, 0));
    s.add_frame(&robot, &truth, None, &[], None); // 2 FN
    s.add_frame(
        &robot,
        &truth,
        None,
        &[h(1, 11.3, 0.0), h(4, 1.0, 2.1)],
        None,
    );
    let sc = s.scores();
    assert_eq!((sc.gt, sc.false_negatives, sc.id_switches), (6, 2, 1));
    assert!(close(sc.mota().unwrap(), 1.0 - 3.0 / 6.0));
}

#[test]
fn user_selection_share_and_switches() {
    let robot = Pose2::default();
    let mut s = TrackingScorer::new(ScoreParams::default());
    let truth = [o(1, -1.5, 0.0), o(2, -1.5, 0.8)];
    let user = Some(1);
    let frames = [
        Some((7, Vec2::new(-1.45, 0.05))), // correct
        Some((7, Vec2::new(-1.5, 0.1))),   // correct
        Some((8, Vec2::new(-1.55, 0.0))),  // correct, switch 7 → 8
        Some((9, Vec2::new(-1.5, 0.75))),  // the neighbour
        None,                              // nothing selected
        Some((8, Vec2::new(-1.5, 0.3))),   // correct (0.3 < 0.5), no switch
        Some((8, Vec2::new(-1.5, 0.45))),  // within the gate but nearer the neighbour
    ];
    for sel in frames {
        s.add_frame(&robot, &truth, user, &[], sel);
    }
    // A tick without the user in the truth is not counted.
    s.add_frame(&robot, &truth[1..], user, &[], None);
    let sc = s.scores();
    assert_eq!(
        (sc.user_ticks, sc.user_selected_ticks, sc.user_id_switches),
        (7, 4, 1)
    );
    assert!(close(sc.user_selected_share().unwrap(), 4.0 / 7.0));
}

#[test]
fn empty_run_has_no_ratios() {
    let s = TrackingScorer::new(ScoreParams::default());
    assert!(s.scores().mota().is_none());
    assert!(s.scores().motp_m().is_none());
    assert!(s.scores().user_selected_share().is_none());
}
