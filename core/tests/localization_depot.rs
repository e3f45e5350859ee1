//! The Nav2 depot map (`tests/interop/nav2/depot.pgm`), driven 50 m through its
//! aisles with the indoor localization bar: position RMS ≤ 0.10 m, heading
//! RMS ≤ 2°, never LOST.

mod localization_support;

use budde_core::geom::{Pose2, Vec2};
use localization_support::*;

#[test]
fn pgm_reader_handles_comments_and_rejects_truncation() {
    let img = b"P5\n# a comment\n3 2\n255\n\x00\x01\x02\x03\x04\x05";
    assert_eq!(read_pgm(img), Ok((3, 2, vec![0, 1, 2, 3, 4, 5])));
    assert!(read_pgm(b"P5\n3 2\n255\n\x00\x01").is_err());
    assert!(read_pgm(b"P2\n1 1\n255\n0").is_err());
}

#[test]
fn depot_aisles_meet_the_indoor_numbers() {
    let grid = depot_map();
    assert_eq!((grid.width, grid.height), (604, 307));
    let field = grid.field();
    let start = Pose2::new(2.0, 1.6, 0.0);
    let route = [
        Vec2::new(29.0, 1.6),
        Vec2::new(29.0, 7.2),
        Vec2::new(3.0, 7.2),
        Vec2::new(3.0, 9.5),
        Vec2::new(25.0, 9.5),
    ];
    let truth = drive(start, &route, 1.0, 0.1, 50.0);
    // The route must stay in the aisles (0.25 m of free space around the path).
    for (p, _, _) in &truth {
        let (ix, iy) = (
            (p.x_m / RES_M).floor() as i64,
            (p.y_m / RES_M).floor() as i64,
        );
        assert!(
            (-5..=5).all(|d| !grid.is_occupied(ix + d, iy) && !grid.is_occupied(ix, iy + d)),
            "route hits the map at {p:?}"
        );
    }
    let no_gnss = |_: Pose2| None;
    let st = run(&Scenario {
        grid: &grid,
        field: &field,
        truth: &truth,
        start,
        drift: REALISTIC_DRIFT,
        max_range_m: 12.0,
        gnss: &no_gnss,
        seed: 8,
        initial_error: Pose2::default(),
    });
    println!("depot: {}", st.summary());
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
