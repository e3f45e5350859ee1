//! Douglas–Peucker polyline simplification (Douglas & Peucker 1973), used on
//! the decimated recording so a straight corridor becomes one segment.

use budde_core::geom::Vec2;

use super::polyline::point_segment_distance_m;

/// Indices of the points Douglas–Peucker keeps with `tolerance_m`: every
/// dropped point is within `tolerance_m` of the segment between the kept
/// points around it. Iterative (explicit stack) so a long recording cannot
/// overflow the call stack. Distances are to the segment, not the infinite
/// line, so back-and-forth motion is not folded away.
pub fn douglas_peucker(points: &[Vec2], tolerance_m: f64) -> Vec<usize> {
    let n = points.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0, n - 1)];
    while let Some((first, last)) = stack.pop() {
        let (a, b) = (points[first], points[last]);
        let mut worst = (0.0, first);
        for (i, p) in points.iter().enumerate().take(last).skip(first + 1) {
            let d = point_segment_distance_m(*p, a, b);
            if d > worst.0 {
                worst = (d, i);
            }
        }
        if worst.0 > tolerance_m {
            keep[worst.1] = true;
            stack.push((first, worst.1));
            stack.push((worst.1, last));
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_case() {
        // Points: (0,0) (1,0.1) (2,-0.1) (3,5) (4,6) (5,7) (6,8.1) (7,9).
        // Pass 1, chord (0,0)-(7,9): distance of (3,5) = |9*3 - 7*5| / sqrt(130) = 8/11.40 = 0.702,
        //   of (2,-0.1) = |18 + 0.7| / 11.40 = 1.640 (largest) -> keep index 2.
        // Left (0..2), chord (0,0)-(2,-0.1): (1,0.1) is |2*0.1 - (-0.1)*1| / 2.0025 = 0.150 > 0.1 -> keep 1.
        // Right (2..7), chord (2,-0.1)-(7,9): direction (5, 9.1), norm 10.383;
        //   (3,5): |5*5.1 - 9.1*1| / 10.383 = 16.4/10.383 = 1.580 (largest) -> keep 3.
        // (3..7), chord (3,5)-(7,9) is y = x + 2: (4,6), (5,7) on it; (6,8.1) is 0.1/sqrt2 = 0.0707 < 0.1.
        let pts: Vec<Vec2> = [
            (0.0, 0.0),
            (1.0, 0.1),
            (2.0, -0.1),
            (3.0, 5.0),
            (4.0, 6.0),
            (5.0, 7.0),
            (6.0, 8.1),
            (7.0, 9.0),
        ]
        .iter()
        .map(|&(x, y)| Vec2::new(x, y))
        .collect();
        assert_eq!(douglas_peucker(&pts, 0.1), vec![0, 1, 2, 3, 7]);
        // With tolerance 0.2 the 0.150 bump at index 1 goes too.
        assert_eq!(douglas_peucker(&pts, 0.2), vec![0, 2, 3, 7]);
    }

    #[test]
    fn collinear_points_reduce_to_the_ends() {
        let pts: Vec<Vec2> = (0..50)
            .map(|i| Vec2::new(i as f64, 2.0 * i as f64))
            .collect();
        assert_eq!(douglas_peucker(&pts, 1e-9), vec![0, 49]);
    }
}
