//! Indoor scenario (docs/design.md §4.7): 50 m through the ring corridor of a
//! synthetic building with realistic odometry drift (2 % scale, 0.01 rad/s gyro
//! bias, noise), 360-beam scans with 2 cm noise. Targets: position RMS ≤ 0.10 m,
//! heading RMS ≤ 2°, never LOST.

mod localization_support;

use budde_core::geom::{Pose2, Vec2};
use localization_support::*;

fn corridor_loop() -> Vec<Vec2> {
    vec![
        Vec2::new(28.8, 3.2),
        Vec2::new(28.8, 18.8),
        Vec2::new(3.2, 18.8),
        Vec2::new(3.2, 3.2),
    ]
}

fn indoor_run(seed: u64, drift: Drift) -> RunStats {
    let grid = indoor_map();
    let field = grid.field();
    let start = Pose2::new(3.2, 3.2, 0.0);
    let truth = drive(start, &corridor_loop(), 1.0, 0.1, 50.0);
    let no_gnss = |_: Pose2| None;
    run(&Scenario {
        grid: &grid,
        field: &field,
        truth: &truth,
        start,
        drift,
        max_range_m: 12.0,
        gnss: &no_gnss,
        seed,
        initial_error: Pose2::default(),
    })
}

#[test]
fn indoor_50m_with_drift_meets_accuracy_and_never_lost() {
    let st = indoor_run(1, REALISTIC_DRIFT);
    println!("indoor: {}", st.summary());
    assert!(st.ticks >= 500, "drove {} ticks", st.ticks);
    assert!(
        st.position_rms_m <= 0.10,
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
fn dead_reckoning_alone_would_fail_the_target() {
    // The same drift without a map: the test above is not passing trivially.
    let grid = Grid::new(32.0, 22.0, false);
    let field = grid.field();
    let start = Pose2::new(3.2, 3.2, 0.0);
    let truth = drive(start, &corridor_loop(), 1.0, 0.1, 50.0);
    let no_gnss = |_: Pose2| None;
    let st = run(&Scenario {
        grid: &grid,
        field: &field,
        truth: &truth,
        start,
        drift: REALISTIC_DRIFT,
        max_range_m: 12.0,
        gnss: &no_gnss,
        seed: 1,
        initial_error: Pose2::default(),
    });
    println!("dead reckoning: {}", st.summary());
    assert!(
        st.position_rms_m > 0.3,
        "odometry RMS {:.3} m",
        st.position_rms_m
    );
    assert!(st.ever_lost, "an empty map must lower the quality to LOST");
}

#[test]
fn same_seed_gives_bit_identical_results() {
    let a = indoor_run(5, REALISTIC_DRIFT);
    let b = indoor_run(5, REALISTIC_DRIFT);
    assert_eq!(a.position_rms_m.to_bits(), b.position_rms_m.to_bits());
    assert_eq!(a.final_pose, b.final_pose);
}

#[test]
fn wheel_slip_of_30_percent_is_absorbed_by_the_map() {
    // Odometry over-reads speed by 30 % for the whole drive (slipping wheels).
    let slip = Drift {
        speed_scale: 1.3,
        ..REALISTIC_DRIFT
    };
    let st = indoor_run(3, slip);
    println!("slip: {}", st.summary());
    assert!(
        st.position_rms_m <= 0.10,
        "position RMS {:.3} m",
        st.position_rms_m
    );
    assert!(!st.ever_lost, "lost (min quality {:.2})", st.min_quality);
}

#[test]
fn indoor_accuracy_holds_across_seeds() {
    for seed in 10..14 {
        let st = indoor_run(seed, REALISTIC_DRIFT);
        assert!(
            st.position_rms_m <= 0.10,
            "seed {seed}: position RMS {:.3} m",
            st.position_rms_m
        );
        assert!(
            st.heading_rms_rad.to_degrees() <= 2.0,
            "seed {seed}: heading RMS {:.2} deg",
            st.heading_rms_rad.to_degrees()
        );
        assert!(!st.ever_lost, "seed {seed}: lost");
    }
}
