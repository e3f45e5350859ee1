//! Douglas–Peucker invariants (proptest) and decimation against a closed form.

use budde_core::geom::Vec2;
use budde_recorder::route::polyline::{distance_to_polyline_m, point_segment_distance_m};
use budde_recorder::route::simplify::douglas_peucker;
use proptest::prelude::*;

fn points() -> impl Strategy<Value = Vec<Vec2>> {
    prop::collection::vec((-50.0f64..50.0, -50.0f64..50.0), 0..80)
        .prop_map(|v| v.into_iter().map(|(x, y)| Vec2::new(x, y)).collect())
}

proptest! {
    /// Every original point is within the tolerance of the simplified line;
    /// more strongly, of the kept segment that spans it. Tolerance + 1e-9 for rounding.
    #[test]
    fn every_point_is_within_tolerance_of_the_simplified_line(pts in points(), tolerance_m in 0.001f64..5.0) {
        let kept = douglas_peucker(&pts, tolerance_m);
        if pts.is_empty() {
            prop_assert!(kept.is_empty());
            return Ok(());
        }
        prop_assert_eq!(kept.first().copied(), Some(0));
        prop_assert_eq!(kept.last().copied(), Some(pts.len() - 1));
        prop_assert!(kept.windows(2).all(|w| w[0] < w[1]));
        let line: Vec<Vec2> = kept.iter().map(|&i| pts[i]).collect();
        for w in kept.windows(2) {
            for p in &pts[w[0]..=w[1]] {
                prop_assert!(point_segment_distance_m(*p, pts[w[0]], pts[w[1]]) <= tolerance_m + 1e-9);
            }
        }
        for p in &pts {
            prop_assert!(distance_to_polyline_m(*p, &line) <= tolerance_m + 1e-9);
        }
    }

    /// A zero tolerance never drops a point that is off the line.
    #[test]
    fn zero_tolerance_keeps_every_corner(pts in points()) {
        let kept = douglas_peucker(&pts, 0.0);
        for w in kept.windows(2) {
            for p in &pts[w[0]..=w[1]] {
                prop_assert!(point_segment_distance_m(*p, pts[w[0]], pts[w[1]]) <= 1e-12);
            }
        }
    }
}

#[test]
fn a_sampled_circle_keeps_the_closed_form_number_of_vertices() {
    // A chord of a circle of radius r spanning angle θ deviates r(1 − cos(θ/2))
    // from the arc. With r = 10 m and tolerance 0.05 m, DP on a densely
    // sampled half circle needs segments of at most θ = 2 acos(1 − 0.005) =
    // 0.2003 rad, so at least π / 0.2003 = 15.7 → 16 segments; bisection
    // lands on 16 (powers of two splits of the 3600-sample arc) or a few more.
    let r = 10.0;
    let pts: Vec<Vec2> = (0..=3600)
        .map(|i| std::f64::consts::PI * i as f64 / 3600.0)
        .map(|a| Vec2::new(r * a.cos(), r * a.sin()))
        .collect();
    let kept = douglas_peucker(&pts, 0.05);
    let segments = kept.len() - 1;
    assert!((16..=32).contains(&segments), "{segments} segments");
}
