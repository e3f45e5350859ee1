//! Outdoor and door transition (docs/design.md §4.7): a sidewalk with sparse
//! walls and bollards plus GNSS (σ 0.3 m, 5 Hz) → position RMS ≤ 0.30 m,
//! heading RMS ≤ 2°, never LOST; outdoor (GNSS) → indoor (no GNSS) through a
//! door without a jump of the estimate over 0.2 m.

mod localization_support;

use budde_core::geom::{Pose2, Vec2};
use localization_support::*;
use std::cell::Cell;

/// 60 × 20 m open area: a low wall along part of the sidewalk, bollards every 8 m.
fn sidewalk_map() -> Grid {
    let mut g = Grid::new(60.0, 20.0, false);
    g.rect(10.0, 4.0, 22.0, 4.2, true);
    g.rect(38.0, 15.0, 52.0, 15.3, true);
    for i in 0..7 {
        let x = 4.0 + 8.0 * f64::from(i);
        g.rect(x, 12.0, x + 0.2, 12.2, true);
    }
    g
}

/// Open sky for x < 30 m; a 20 × 14 m building for x ≥ 30 m with a 2 m door at y 9–11 m.
fn entrance_map() -> Grid {
    let mut g = Grid::new(52.0, 20.0, false);
    g.rect(30.0, 3.0, 50.0, 17.0, true);
    g.rect(30.3, 3.3, 49.7, 16.7, false);
    g.rect(29.9, 9.0, 30.4, 11.0, false);
    // Interior: a corridor wall with openings and a reception desk.
    g.rect(30.3, 7.0, 40.0, 7.2, true);
    g.rect(30.3, 12.8, 44.0, 13.0, true);
    g.rect(36.0, 9.2, 37.0, 9.6, true);
    for i in 0..4 {
        let x = 8.0 + 6.0 * f64::from(i);
        g.rect(x, 13.0, x + 0.2, 13.2, true);
        g.rect(x + 3.0, 6.8, x + 3.2, 7.0, true);
    }
    g
}

/// GNSS at 5 Hz (every other tick) with σ 0.3 m where `open_sky` holds.
fn gnss_5hz<'a>(
    open_sky: &'a dyn Fn(Pose2) -> bool,
    tick: &'a Cell<u32>,
) -> impl Fn(Pose2) -> Option<f64> + 'a {
    move |p: Pose2| {
        tick.set(tick.get() + 1);
        (tick.get().is_multiple_of(2) && open_sky(p)).then_some(0.3)
    }
}

#[test]
fn outdoor_sidewalk_with_gnss_meets_accuracy() {
    let grid = sidewalk_map();
    let field = grid.field();
    let start = Pose2::new(2.0, 8.0, 0.0);
    let truth = drive(
        start,
        &[Vec2::new(30.0, 9.0), Vec2::new(56.0, 8.0)],
        1.2,
        0.1,
        50.0,
    );
    let tick = Cell::new(0);
    let sky = |_: Pose2| true;
    let gnss = gnss_5hz(&sky, &tick);
    let st = run(&Scenario {
        grid: &grid,
        field: &field,
        truth: &truth,
        start,
        drift: REALISTIC_DRIFT,
        max_range_m: 15.0,
        gnss: &gnss,
        seed: 2,
        initial_error: Pose2::default(),
    });
    println!("outdoor: {}", st.summary());
    assert!(st.ticks >= 400);
    assert!(
        st.position_rms_m <= 0.30,
        "position RMS {:.3} m",
        st.position_rms_m
    );
    assert!(
        st.heading_rms_rad.to_degrees() <= 2.0,
        "heading RMS {:.2} deg",
        st.heading_rms_rad.to_degrees()
    );
    assert!(!st.ever_lost, "lost (min quality {:.2})", st.min_quality);
}

#[test]
fn open_field_gnss_only_stays_localized() {
    // No walls in range at all: GNSS alone must keep the quality up and the error bounded.
    let grid = Grid::new(60.0, 20.0, false);
    let field = grid.field();
    let start = Pose2::new(2.0, 8.0, 0.0);
    let truth = drive(start, &[Vec2::new(56.0, 10.0)], 1.2, 0.1, 40.0);
    let tick = Cell::new(0);
    let sky = |_: Pose2| true;
    let gnss = gnss_5hz(&sky, &tick);
    let st = run(&Scenario {
        grid: &grid,
        field: &field,
        truth: &truth,
        start,
        drift: REALISTIC_DRIFT,
        max_range_m: 15.0,
        gnss: &gnss,
        seed: 9,
        initial_error: Pose2::default(),
    });
    println!("gnss only: {}", st.summary());
    assert!(
        st.position_rms_m <= 0.30,
        "position RMS {:.3} m",
        st.position_rms_m
    );
    assert!(!st.ever_lost, "lost (min quality {:.2})", st.min_quality);
}

#[test]
fn entrance_transition_without_jump() {
    let grid = entrance_map();
    let field = grid.field();
    let start = Pose2::new(4.0, 10.0, 0.0);
    let truth = drive(start, &[Vec2::new(46.0, 10.0)], 1.0, 0.1, 42.0);
    let tick = Cell::new(0);
    let sky = |p: Pose2| p.x_m < 29.5;
    let gnss = gnss_5hz(&sky, &tick);
    let st = run(&Scenario {
        grid: &grid,
        field: &field,
        truth: &truth,
        start,
        drift: REALISTIC_DRIFT,
        max_range_m: 15.0,
        gnss: &gnss,
        seed: 6,
        initial_error: Pose2::default(),
    });
    println!("entrance: {}", st.summary());
    assert!(st.final_pose.x_m > 40.0, "drove inside");
    assert!(
        st.max_error_jump_m <= 0.2,
        "jump {:.3} m",
        st.max_error_jump_m
    );
    assert!(
        st.position_rms_m <= 0.30,
        "position RMS {:.3} m",
        st.position_rms_m
    );
    assert!(!st.ever_lost, "lost (min quality {:.2})", st.min_quality);
}

#[test]
fn wrong_start_outdoors_is_recovered_from_gnss() {
    // The start POI is 5 m off: GNSS is gated, quality collapses, LOST, and a run
    // of consistent fixes re-initialises the position within 3 s.
    let grid = sidewalk_map();
    let field = grid.field();
    let start = Pose2::new(2.0, 8.0, 0.0);
    let truth = drive(
        start,
        &[Vec2::new(30.0, 9.0), Vec2::new(56.0, 8.0)],
        1.2,
        0.1,
        30.0,
    );
    let tick = Cell::new(0);
    let sky = |_: Pose2| true;
    let gnss = gnss_5hz(&sky, &tick);
    let initial_error = Pose2::new(4.0, -3.0, 0.0);
    let st = run(&Scenario {
        grid: &grid,
        field: &field,
        truth: &truth,
        start,
        drift: REALISTIC_DRIFT,
        max_range_m: 15.0,
        gnss: &gnss,
        seed: 4,
        initial_error,
    });
    let recovered = st
        .errors_m
        .iter()
        .position(|&e| e < 0.5)
        .expect("never recovered");
    println!(
        "wrong start: recovered after {recovered} ticks, lost {}",
        st.ever_lost
    );
    assert!(st.ever_lost, "a 5 m start error must be noticed");
    assert!(recovered <= 30, "recovered after {recovered} ticks");
    let tail = &st.errors_m[recovered + 20..];
    let tail_rms = (tail.iter().map(|e| e * e).sum::<f64>() / tail.len() as f64).sqrt();
    assert!(tail_rms <= 0.30, "RMS after recovery {tail_rms:.3} m");
}
