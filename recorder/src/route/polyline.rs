//! Planar polyline helpers shared by simplification, cue stations and diffs.

use budde_core::geom::Vec2;
/// The segment helpers are the geometry kernel's (`budde_core::geom`).
pub use budde_core::geom::{
    closest_on_segment, point_segment_distance as point_segment_distance_m,
};

/// Distance from `p` to the nearest point of `line` (infinite for an empty line).
pub fn distance_to_polyline_m(p: Vec2, line: &[Vec2]) -> f64 {
    match line {
        [] => f64::INFINITY,
        [only] => (p - only).norm(),
        _ => line
            .windows(2)
            .map(|w| point_segment_distance_m(p, w[0], w[1]))
            .fold(f64::INFINITY, f64::min),
    }
}

/// Arc length of `line`.
pub fn length_m(line: &[Vec2]) -> f64 {
    line.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Directed Hausdorff distance sup over `from` of the distance to `to`,
/// sampling `from`'s segments every `step_m` as well as at its vertices.
/// Simplification: sampling, so the result can be low by at most `step_m`/2
/// where the nearest part of `to` switches mid-segment.
pub fn directed_hausdorff_m(from: &[Vec2], to: &[Vec2], step_m: f64) -> f64 {
    let mut worst = from
        .iter()
        .map(|&p| distance_to_polyline_m(p, to))
        .fold(0.0, f64::max);
    for w in from.windows(2) {
        let span_m = (w[1] - w[0]).norm();
        // Cap the count so a hostile step cannot make this loop unbounded.
        let samples = ((span_m / step_m).ceil() as usize).clamp(1, 100_000);
        for i in 1..samples {
            let p = w[0] + (w[1] - w[0]) * (i as f64 / samples as f64);
            worst = worst.max(distance_to_polyline_m(p, to));
        }
    }
    worst
}

/// Symmetric Hausdorff distance between two polylines (see [`directed_hausdorff_m`]).
pub fn hausdorff_m(a: &[Vec2], b: &[Vec2], step_m: f64) -> f64 {
    directed_hausdorff_m(a, b, step_m).max(directed_hausdorff_m(b, a, step_m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_matches_closed_forms() {
        let a = Vec2::new(0.0, 0.0);
        let b = Vec2::new(4.0, 0.0);
        // Perpendicular foot inside the segment: |y|.
        assert!((point_segment_distance_m(Vec2::new(1.5, -2.0), a, b) - 2.0).abs() < 1e-12);
        // Beyond the end: Euclidean distance to b, a 3-4-5 triangle.
        assert!((point_segment_distance_m(Vec2::new(7.0, 4.0), a, b) - 5.0).abs() < 1e-12);
        // Degenerate segment.
        assert!((point_segment_distance_m(Vec2::new(3.0, 4.0), a, a) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn hausdorff_of_a_parallel_offset_is_the_offset() {
        let a = [Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)];
        let b = [
            Vec2::new(0.0, 0.3),
            Vec2::new(5.0, 0.3),
            Vec2::new(10.0, 0.3),
        ];
        assert!((hausdorff_m(&a, &b, 0.1) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn hausdorff_sees_a_bump_between_vertices_of_the_other_line() {
        // `a`'s vertices are all on `b`, but b's apex (5, 2) is 2 m from `a`.
        let a = [Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)];
        let b = [
            Vec2::new(0.0, 0.0),
            Vec2::new(5.0, 2.0),
            Vec2::new(10.0, 0.0),
        ];
        assert!((hausdorff_m(&a, &b, 0.05) - 2.0).abs() < 1e-12);
    }
}
