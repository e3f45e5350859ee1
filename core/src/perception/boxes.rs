//! Oriented boxes of clusters on the ground-plane footprint (docs/design.md §4.5): the
//! minimum-area rectangle over the footprint's convex hull (one of the hull's
//! edges is always flush with the optimal rectangle, so trying every edge
//! direction is exact), plus the cluster's height (max z − min z).

use crate::geom::Vec2;

/// A rectangle on the floor: `half_extents_m.x` along `yaw_rad`, the longer side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    pub center: Vec2,
    pub half_extents_m: Vec2,
    /// Direction of the long side, in (−π/2, π/2].
    pub yaw_rad: f64,
}

impl OrientedBox {
    pub fn area_m2(&self) -> f64 {
        4.0 * self.half_extents_m.x * self.half_extents_m.y
    }
}

/// The hull is the geometry kernel's (Akl–Toussaint filter, then Andrew's chain).
pub use crate::geom::hull::convex_hull;
#[cfg(test)]
use crate::geom::hull::{cross, keep_outside_octagon};

#[cfg(test)]
/// Andrew's monotone chain as first written, on the `Vec` (the reference).
fn convex_hull_reference(points: &mut [Vec2], hull: &mut Vec<Vec2>) {
    hull.clear();
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    if points.len() < 3 {
        hull.extend_from_slice(points);
        hull.dedup();
        return;
    }
    for &p in points.iter() {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    let lower_len = hull.len() + 1;
    for &p in points.iter().rev().skip(1) {
        while hull.len() >= lower_len && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
        {
            hull.pop();
        }
        hull.push(p);
    }
    hull.pop();
}

/// The rectangle of `hull` extremes along direction `yaw_rad`.
fn box_along(hull: &[Vec2], yaw_rad: f64) -> OrientedBox {
    let (s, c) = yaw_rad.sin_cos();
    let (mut u_min, mut u_max, mut v_min, mut v_max) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in hull {
        let u = c * p.x + s * p.y;
        let v = -s * p.x + c * p.y;
        u_min = u_min.min(u);
        u_max = u_max.max(u);
        v_min = v_min.min(v);
        v_max = v_max.max(v);
    }
    let (uc, vc) = (0.5 * (u_min + u_max), 0.5 * (v_min + v_max));
    let center = Vec2::new(c * uc - s * vc, s * uc + c * vc);
    let (hu, hv) = (0.5 * (u_max - u_min), 0.5 * (v_max - v_min));
    // Put the long side on x; yaw is a direction only modulo π.
    let (half, yaw) = if hu >= hv {
        (Vec2::new(hu, hv), yaw_rad)
    } else {
        (Vec2::new(hv, hu), yaw_rad + std::f64::consts::FRAC_PI_2)
    };
    let mut yaw = crate::geom::wrap_angle(yaw);
    if yaw <= -std::f64::consts::FRAC_PI_2 {
        yaw += std::f64::consts::PI;
    } else if yaw > std::f64::consts::FRAC_PI_2 {
        yaw -= std::f64::consts::PI;
    }
    OrientedBox {
        center,
        half_extents_m: half,
        yaw_rad: yaw,
    }
}

/// Minimum-area enclosing rectangle of a convex hull (counter-clockwise).
/// Returns `None` for an empty hull; a single point gives a zero-size box.
pub fn min_area_rectangle(hull: &[Vec2]) -> Option<OrientedBox> {
    let first = *hull.first()?;
    if hull.len() == 1 {
        return Some(OrientedBox {
            center: first,
            half_extents_m: Vec2::zeros(),
            yaw_rad: 0.0,
        });
    }
    let mut best: Option<OrientedBox> = None;
    for (i, &a) in hull.iter().enumerate() {
        let b = hull[(i + 1) % hull.len()];
        let e = b - a;
        if e.norm_squared() == 0.0 {
            continue;
        }
        let candidate = box_along(hull, e.y.atan2(e.x));
        // Strictly smaller only: ties keep the first edge, deterministically.
        if best.is_none_or(|bb| candidate.area_m2() < bb.area_m2() - 1e-15) {
            best = Some(candidate);
        }
    }
    best.or_else(|| Some(box_along(hull, 0.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn hull_of_square_with_inner_points() {
        let mut pts = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(0.5, 0.5),
            Vec2::new(0.5, 0.0),
        ];
        let mut hull = Vec::new();
        convex_hull(&mut pts, &mut hull);
        assert_eq!(hull.len(), 4);
    }

    #[test]
    fn recovers_a_rotated_rectangle() {
        // Points on and inside a 0.8 × 0.3 rectangle rotated by 0.6 rad: the
        // minimum-area box is that rectangle. Tolerance 1e-9 m / rad.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (yaw, c) = (0.6_f64, Vec2::new(2.0, -1.0));
        let rot = |u: f64, v: f64| {
            c + Vec2::new(yaw.cos() * u - yaw.sin() * v, yaw.sin() * u + yaw.cos() * v)
        };
        let mut pts: Vec<Vec2> = [(-0.4, -0.15), (0.4, -0.15), (0.4, 0.15), (-0.4, 0.15)]
            .iter()
            .map(|&(u, v)| rot(u, v))
            .collect();
        for _ in 0..200 {
            pts.push(rot(
                rng.random_range(-0.4..0.4),
                rng.random_range(-0.15..0.15),
            ));
        }
        let mut hull = Vec::new();
        convex_hull(&mut pts, &mut hull);
        let b = min_area_rectangle(&hull).expect("non-empty");
        assert!((b.center - c).norm() < 1e-9);
        assert!((b.half_extents_m - Vec2::new(0.4, 0.15)).norm() < 1e-9);
        assert!((b.yaw_rad - yaw).abs() < 1e-9);
    }

    #[test]
    fn matches_brute_force_over_angles() {
        // Second method: scan orientations in 0.01° steps over [0, 90°). The
        // calipers result must be no larger, and within the scan's resolution
        // (relative 1e-3) of the best scanned area.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..20 {
            let mut pts: Vec<Vec2> = (0..30)
                .map(|_| Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-0.4..0.4)))
                .collect();
            let mut hull = Vec::new();
            convex_hull(&mut pts, &mut hull);
            let exact = min_area_rectangle(&hull).expect("non-empty").area_m2();
            let brute = (0..9000)
                .map(|k| box_along(&hull, (k as f64 * 0.01).to_radians()).area_m2())
                .fold(f64::MAX, f64::min);
            assert!(exact <= brute + 1e-12, "{exact} > {brute}");
            assert!(brute - exact < 1e-3 * brute, "{exact} vs {brute}");
        }
    }

    #[test]
    fn the_hull_equals_the_reference_chain() {
        // Exact equality with the stable-sorted chain on the Vec, on clouds with
        // duplicates, collinear runs and near-collinear noise (as on a wall).
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        for case in 0..400 {
            let n = rng.random_range(0..300);
            let mut pts: Vec<Vec2> = (0..n)
                .map(|_| match case % 3 {
                    0 => Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)),
                    // A wall: points on a line with 1e-9 m of noise.
                    1 => {
                        let t: f64 = rng.random_range(0.0..4.0);
                        Vec2::new(
                            2.0 + 0.7 * t,
                            -1.0 + 0.3 * t + rng.random_range(-1e-9..1e-9),
                        )
                    }
                    // A coarse lattice: many duplicates and collinear points.
                    _ => Vec2::new(
                        f64::from(rng.random_range(0..4)) * 0.1,
                        f64::from(rng.random_range(0..4)) * 0.1,
                    ),
                })
                .collect();
            let mut copy = pts.clone();
            let (mut fast, mut reference) = (Vec::new(), Vec::new());
            convex_hull(&mut pts, &mut fast);
            convex_hull_reference(&mut copy, &mut reference);
            assert_eq!(fast, reference, "case {case}");
        }
    }

    #[test]
    fn the_octagon_filter_drops_interior_points_and_keeps_the_hull() {
        // Clouds like the LiDAR's (2 cm noise on walls, arcs of people, blobs)
        // anywhere within 30 m: the hull after the filter equals the
        // reference chain over every point, bit for bit, and most points go
        // (about 28 % are kept over these clouds).
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(29);
        let (mut total, mut kept_total) = (0usize, 0usize);
        for case in 0..600 {
            let n = rng.random_range(32..3000);
            let centre = Vec2::new(rng.random_range(-30.0..30.0), rng.random_range(-30.0..30.0));
            let yaw: f64 = rng.random_range(-3.2..3.2);
            let (s, c) = yaw.sin_cos();
            let pts: Vec<Vec2> = (0..n)
                .map(|_| {
                    let local = match case % 3 {
                        0 => Vec2::new(rng.random_range(0.0..6.0), rng.random_range(-0.02..0.02)),
                        1 => {
                            let a: f64 = rng.random_range(-1.2..1.2);
                            let r = 0.25 + rng.random_range(-0.01..0.01);
                            Vec2::new(r * a.cos(), r * a.sin())
                        }
                        _ => Vec2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.3..0.3)),
                    };
                    centre + Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y)
                })
                .collect();
            let mut filtered = pts.clone();
            let kept = keep_outside_octagon(&mut filtered);
            assert!(kept >= 3 && kept <= n, "case {case}: {kept} of {n}");
            total += n;
            kept_total += kept;
            let (mut fast, mut reference) = (Vec::new(), Vec::new());
            convex_hull(&mut pts.clone(), &mut fast);
            convex_hull_reference(&mut pts.clone(), &mut reference);
            assert_eq!(fast, reference, "case {case}");
        }
        assert!(kept_total * 3 < total, "kept {kept_total} of {total}");
    }

    #[test]
    fn degenerate_hulls() {
        assert!(min_area_rectangle(&[]).is_none());
        let mut pts = vec![
            Vec2::new(1.0, 1.0),
            Vec2::new(3.0, 1.0),
            Vec2::new(2.0, 1.0),
        ];
        let mut hull = Vec::new();
        convex_hull(&mut pts, &mut hull);
        let b = min_area_rectangle(&hull).expect("segment");
        assert!((b.half_extents_m.x - 1.0).abs() < 1e-12 && b.half_extents_m.y.abs() < 1e-12);
    }
}
