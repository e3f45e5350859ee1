//! Closed-form intersections of a ray with the world's primitives (docs/design.md §5,
//! 2.5-D world): vertical prisms over polygons, vertical cylinders over
//! circles, and 2-D point/segment helpers shared by the queries.
//!
//! A solid is `{ (x, y) inside its outline, z ≤ top_z }`: it extends downwards
//! without bound (the ground hides what is below), so a ray enters it either
//! through a side face (its plan crosses the outline while z ≤ top) or through
//! the top cap (z crosses top while the plan is inside). The first entry is the
//! minimum over both, which works for non-convex polygons without sorting.

use crate::geom::Vec2;

/// A ray with a unit direction; `t` is the 3-D distance along it, metres.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ray {
    pub o: [f64; 3],
    pub d: [f64; 3],
}

impl Ray {
    #[inline]
    pub fn o2(&self) -> Vec2 {
        Vec2::new(self.o[0], self.o[1])
    }
    #[inline]
    pub fn d2(&self) -> Vec2 {
        Vec2::new(self.d[0], self.d[1])
    }
    #[inline]
    pub fn z_at(&self, t: f64) -> f64 {
        self.o[2] + self.d[2] * t
    }
    #[inline]
    pub fn xy_at(&self, t: f64) -> Vec2 {
        Vec2::new(self.o[0] + self.d[0] * t, self.o[1] + self.d[1] * t)
    }
}

/// An axis-aligned box in the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Aabb2 {
    pub min: Vec2,
    pub max: Vec2,
}

impl Aabb2 {
    pub fn of_points(pts: &[Vec2]) -> Aabb2 {
        let mut b = Aabb2 {
            min: Vec2::new(f64::INFINITY, f64::INFINITY),
            max: Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        };
        for p in pts {
            b.min = b.min.inf(p);
            b.max = b.max.sup(p);
        }
        b
    }

    pub fn of_circle(c: Vec2, r: f64) -> Aabb2 {
        Aabb2 {
            min: Vec2::new(c.x - r, c.y - r),
            max: Vec2::new(c.x + r, c.y + r),
        }
    }

    pub fn union(&self, o: &Aabb2) -> Aabb2 {
        Aabb2 {
            min: self.min.inf(&o.min),
            max: self.max.sup(&o.max),
        }
    }

    /// Parameter interval of `o + d t` inside the box (slab method), if any.
    pub fn ray_interval(&self, o: Vec2, d: Vec2) -> Option<(f64, f64)> {
        let mut t0 = f64::NEG_INFINITY;
        let mut t1 = f64::INFINITY;
        for k in 0..2 {
            if d[k].abs() < 1e-15 {
                if o[k] < self.min[k] || o[k] > self.max[k] {
                    return None;
                }
            } else {
                let inv = 1.0 / d[k];
                let (a, b) = ((self.min[k] - o[k]) * inv, (self.max[k] - o[k]) * inv);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        (t0 <= t1).then_some((t0, t1))
    }

    #[inline]
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Squared distance from a point to the box (0 inside).
    pub fn distance_sq(&self, p: Vec2) -> f64 {
        let dx = (self.min.x - p.x).max(0.0).max(p.x - self.max.x);
        let dy = (self.min.y - p.y).max(0.0).max(p.y - self.max.y);
        dx * dx + dy * dy
    }
}

#[inline]
fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

pub(crate) use crate::geom::point_in_polygon;

/// Parameter `t` where `o + d t` crosses segment `a`–`b`, if `t` is in `(0, t_max)`.
/// Rejects without dividing (the hot path of every prism test).
#[inline]
pub(crate) fn ray_segment_t(o: Vec2, d: Vec2, a: Vec2, b: Vec2, t_max: f64) -> Option<f64> {
    let e = b - a;
    let denom = cross(d, e);
    if denom == 0.0 {
        return None; // parallel: a grazing ray touches the face edge-on, no return
    }
    let w = a - o;
    // t = cross(w, e) / denom, s = cross(w, d) / denom: compare numerators
    // against 0 and denom·limits with the sign of denom folded in.
    let (tn, sn, den) = if denom > 0.0 {
        (cross(w, e), cross(w, d), denom)
    } else {
        (-cross(w, e), -cross(w, d), -denom)
    };
    if tn <= 0.0 || sn < 0.0 || sn > den || tn >= t_max * den {
        return None;
    }
    let t = tn / den;
    (t < t_max).then_some(t)
}

pub(crate) use crate::geom::point_segment_distance;

/// Distance from a point to a polygonal region (0 inside).
pub(crate) fn point_polygon_distance(p: Vec2, verts: &[Vec2]) -> f64 {
    if point_in_polygon(p, verts) {
        return 0.0;
    }
    let n = verts.len();
    (0..n)
        .map(|i| point_segment_distance(p, verts[i], verts[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// An oriented box in plan (wall segments, extruded grid cells): centre, unit
/// axis `u`, half extents along `u` and along its left normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OrientedBox {
    pub center: Vec2,
    pub u: Vec2,
    pub half_u_m: f64,
    pub half_n_m: f64,
}

impl OrientedBox {
    #[inline]
    fn normal(&self) -> Vec2 {
        Vec2::new(-self.u.y, self.u.x)
    }

    pub fn corners(&self) -> [Vec2; 4] {
        let (a, b) = (self.u * self.half_u_m, self.normal() * self.half_n_m);
        let c = self.center;
        [c - a - b, c + a - b, c + a + b, c - a + b]
    }

    /// Plan distance from a point to the box (0 inside).
    pub fn distance(&self, p: Vec2) -> f64 {
        let w = p - self.center;
        let dx = (w.dot(&self.u).abs() - self.half_u_m).max(0.0);
        let dy = (w.dot(&self.normal()).abs() - self.half_n_m).max(0.0);
        dx.hypot(dy)
    }
}

/// First entry of the ray into `{ xy ∈ box, z ≤ top_z }` before `t_max`, by
/// slabs in the box's frame (cheaper than four edge tests).
#[inline]
pub(crate) fn box_first_hit(b: &OrientedBox, top_z: f64, ray: &Ray, t_max: f64) -> Option<f64> {
    let n = b.normal();
    let w = ray.o2() - b.center;
    let d = ray.d2();
    let mut t0 = f64::NEG_INFINITY;
    let mut t1 = f64::INFINITY;
    for (axis, half) in [(b.u, b.half_u_m), (n, b.half_n_m)] {
        let (o_a, d_a) = (w.dot(&axis), d.dot(&axis));
        if d_a == 0.0 {
            if o_a.abs() > half {
                return None;
            }
        } else {
            let inv = 1.0 / d_a;
            let (ta, tb) = ((-half - o_a) * inv, (half - o_a) * inv);
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
        }
    }
    if t0 > t1 || t1 <= 0.0 || t0 >= t_max {
        return None;
    }
    let cap = || {
        if ray.d[2] < 0.0 && ray.o[2] > top_z {
            let t_cap = (top_z - ray.o[2]) / ray.d[2];
            (t_cap >= t0.max(0.0) && t_cap <= t1 && t_cap < t_max).then_some(t_cap)
        } else {
            None
        }
    };
    if t0 <= 0.0 {
        // Plan starts inside the box.
        return if ray.o[2] <= top_z { Some(0.0) } else { cap() };
    }
    if ray.z_at(t0) <= top_z {
        return Some(t0);
    }
    cap()
}

/// First entry of the ray into the prism `{ xy ∈ polygon, z ≤ top_z }` before `t_max`.
/// A ray starting inside returns `t = 0`. `bbox` is the polygon's bounding box.
pub(crate) fn prism_first_hit(
    verts: &[Vec2],
    bbox: &Aabb2,
    top_z: f64,
    ray: &Ray,
    t_max: f64,
) -> Option<f64> {
    let (o, d) = (ray.o2(), ray.d2());
    if ray.o[2] <= top_z && bbox.contains(o) && point_in_polygon(o, verts) {
        return Some(0.0);
    }
    let mut best = t_max;
    let n = verts.len();
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        if let Some(t) = ray_segment_t(o, d, verts[j], verts[i], best)
            && ray.z_at(t) <= top_z
        {
            best = t;
        }
        j = i;
    }
    if ray.d[2] < 0.0 && ray.o[2] > top_z {
        let t_cap = (top_z - ray.o[2]) / ray.d[2];
        if t_cap < best && point_in_polygon(ray.xy_at(t_cap), verts) {
            best = t_cap;
        }
    }
    (best < t_max).then_some(best)
}

/// First entry of the ray into the cylinder `{ |xy − c| ≤ r, z ≤ top_z }` before `t_max`.
#[inline]
pub(crate) fn cylinder_first_hit(
    center: Vec2,
    radius_m: f64,
    top_z: f64,
    ray: &Ray,
    t_max: f64,
) -> Option<f64> {
    let w = ray.o2() - center;
    let d = ray.d2();
    let c = w.norm_squared() - radius_m * radius_m;
    if c <= 0.0 {
        // Plan starts inside the circle: inside the solid, or above its cap.
        if ray.o[2] <= top_z {
            return Some(0.0);
        }
        if ray.d[2] < 0.0 {
            let t_cap = (top_z - ray.o[2]) / ray.d[2];
            let inside = (ray.xy_at(t_cap) - center).norm_squared() <= radius_m * radius_m;
            return (inside && t_cap < t_max).then_some(t_cap);
        }
        return None;
    }
    let a = d.norm_squared();
    let b = w.dot(&d);
    if b >= 0.0 || a < 1e-300 {
        return None; // moving away from the axis (or vertical ray outside)
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    // Numerically stable smaller root: t1 = c / (−b + √disc) (b < 0 here).
    let t_in = c / (-b + disc.sqrt());
    if t_in >= t_max {
        return None;
    }
    if ray.z_at(t_in) <= top_z {
        return Some(t_in);
    }
    if ray.d[2] < 0.0 {
        let t_cap = (top_z - ray.o[2]) / ray.d[2];
        let t_out = (-b + disc.sqrt()) / a;
        if t_cap >= t_in && t_cap <= t_out && t_cap < t_max {
            return Some(t_cap);
        }
    }
    None
}

/// Separating-axis test of a convex polygon against a box (the bbox axes were
/// already tested by the caller's cell range).
pub(crate) fn convex_overlaps_box(verts: &[Vec2], cell: &Aabb2) -> bool {
    let corners = [
        cell.min,
        Vec2::new(cell.max.x, cell.min.y),
        cell.max,
        Vec2::new(cell.min.x, cell.max.y),
    ];
    let n = verts.len();
    for i in 0..n {
        let e = verts[(i + 1) % n] - verts[i];
        let axis = Vec2::new(-e.y, e.x);
        let proj = |p: &Vec2| axis.dot(p);
        let (pmin, pmax) = verts
            .iter()
            .map(proj)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        let (cmin, cmax) = corners
            .iter()
            .map(proj)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        if pmax < cmin || cmax < pmin {
            return false;
        }
    }
    true
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn ray(o: [f64; 3], d: [f64; 3]) -> Ray {
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        Ray {
            o,
            d: [d[0] / n, d[1] / n, d[2] / n],
        }
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Vec2> {
        vec![
            Vec2::new(x0, y0),
            Vec2::new(x1, y0),
            Vec2::new(x1, y1),
            Vec2::new(x0, y1),
        ]
    }

    // Tolerance 1e-9 m against closed forms throughout.
    #[test]
    fn prism_side_face_closed_form() {
        let sq = square(5.0, -1.0, 6.0, 1.0);
        // Ray from (0,0,1) rising 10° towards +x: hits the face x = 5 at t = 5 / cos(10°).
        let e = 10f64.to_radians();
        let r = ray([0.0, 0.0, 1.0], [e.cos(), 0.0, e.sin()]);
        let t = prism_first_hit(&sq, &Aabb2::of_points(&sq), 2.5, &r, 100.0).unwrap();
        assert!((t - 5.0 / e.cos()).abs() < 1e-9, "t = {t}");
        // Too low a prism: the ray passes over it (z at x = 6 is 1 + 6 tan 10° > 1.5).
        assert!(prism_first_hit(&sq, &Aabb2::of_points(&sq), 1.5, &r, 100.0).is_none());
    }

    #[test]
    fn prism_top_cap_closed_form() {
        let sq = square(2.0, -1.0, 4.0, 1.0);
        // Ray from (0,0,1) descending at 15°: reaches z = 0.9 at t = 0.1 / sin 15°,
        // x = 0.1 / tan 15° ≈ 0.373 < 2: that is before the box, so it meets the
        // side face x = 2 at z = 1 − 2 tan 15° ≈ 0.464 ≤ 0.9.
        let e = (-15f64).to_radians();
        let r = ray([0.0, 0.0, 1.0], [e.cos(), 0.0, e.sin()]);
        let t = prism_first_hit(&sq, &Aabb2::of_points(&sq), 0.9, &r, 100.0).unwrap();
        assert!((t - 2.0 / e.cos()).abs() < 1e-9);
        // Starting above the box, straight-ish down: cap at z = 0.9.
        let r2 = ray([3.0, 0.0, 1.5], [0.1, 0.0, -1.0]);
        let t2 = prism_first_hit(&sq, &Aabb2::of_points(&sq), 0.9, &r2, 100.0).unwrap();
        let expected = 0.6 / r2.d[2].abs();
        assert!((t2 - expected).abs() < 1e-9);
    }

    #[test]
    fn non_convex_prism_reenters() {
        // A U shape open towards +y; a ray along y = 0.5 from x = -1 enters the left arm.
        let u = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(3.0, 0.0),
            Vec2::new(3.0, 2.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(0.0, 2.0),
        ];
        let r = ray([-1.0, 1.5, 0.5], [1.0, 0.0, 0.0]);
        assert!(
            (prism_first_hit(&u, &Aabb2::of_points(&u), 1.0, &r, 50.0).unwrap() - 1.0).abs() < 1e-9
        );
        // Starting in the notch, it hits the right arm at x = 2.
        let r2 = ray([1.5, 1.5, 0.5], [1.0, 0.0, 0.0]);
        assert!(
            (prism_first_hit(&u, &Aabb2::of_points(&u), 1.0, &r2, 50.0).unwrap() - 0.5).abs()
                < 1e-9
        );
    }

    #[test]
    fn cylinder_side_closed_form() {
        // Offset chord: centre (10, 0.3), r = 0.5, horizontal ray along y = 0:
        // entry x = 10 − √(0.25 − 0.09) = 9.6.
        let r = ray([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        let t = cylinder_first_hit(Vec2::new(10.0, 0.3), 0.5, 1.8, &r, 100.0).unwrap();
        assert!((t - 9.6).abs() < 1e-9, "t = {t}");
        // Too short a cylinder: no hit (the ray is at z = 1).
        assert!(cylinder_first_hit(Vec2::new(10.0, 0.3), 0.5, 0.9, &r, 100.0).is_none());
        // Beyond max range: no hit.
        assert!(cylinder_first_hit(Vec2::new(10.0, 0.3), 0.5, 1.8, &r, 9.0).is_none());
    }

    #[test]
    fn cylinder_cap_closed_form() {
        // Descending ray over a short cylinder: its side at z = 1 − 9.6·tan(a) is
        // above top 0.2 for a small slope, so it lands on the cap z = 0.2.
        let slope = 0.08_f64; // dz/dx
        let r = ray([0.0, 0.0, 1.0], [1.0, 0.0, -slope]);
        let t = cylinder_first_hit(Vec2::new(10.0, 0.0), 0.5, 0.2, &r, 100.0).unwrap();
        // z = 0.2 at x = 0.8 / 0.08 = 10.0, inside the circle.
        let expected = 10.0 * (1.0 + slope * slope).sqrt();
        assert!((t - expected).abs() < 1e-9, "t = {t}");
    }

    #[test]
    fn box_matches_prism_of_its_corners() {
        // Second method: the slab test against the general prism test on the
        // same box, over a fan of rays (tolerance 1e-9 m).
        let b = OrientedBox {
            center: Vec2::new(4.0, 1.0),
            u: Vec2::new(0.6, 0.8),
            half_u_m: 2.0,
            half_n_m: 0.1,
        };
        let corners = b.corners();
        let bbox = Aabb2::of_points(&corners);
        let mut hits = 0;
        for i in 0..720 {
            let az = f64::from(i) * 0.5f64.to_radians();
            for el in [-0.4, -0.05, 0.0, 0.2] {
                for oz in [0.5, 1.0, 3.0] {
                    let r = ray([0.0, 0.0, oz], [az.cos(), az.sin(), el]);
                    let a = box_first_hit(&b, 2.0, &r, 50.0);
                    let p = prism_first_hit(&corners, &bbox, 2.0, &r, 50.0);
                    match (a, p) {
                        (Some(x), Some(y)) => {
                            assert!((x - y).abs() < 1e-9, "{az} {el} {oz}: {x} vs {y}");
                            hits += 1;
                        }
                        (None, None) => {}
                        _ => panic!("{az} {el} {oz}: {a:?} vs {p:?}"),
                    }
                }
            }
        }
        assert!(hits > 100, "{hits}");
        // Distance: a point 1 m beyond the end along u, 0.5 m out along n.
        let p = b.center + b.u * 3.0 + Vec2::new(-b.u.y, b.u.x) * 0.6;
        assert!((b.distance(p) - (1.0f64.powi(2) + 0.5f64.powi(2)).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn point_polygon_distance_matches_closed_form() {
        let sq = square(0.0, 0.0, 2.0, 2.0);
        assert!((point_polygon_distance(Vec2::new(5.0, 6.0), &sq) - 5.0).abs() < 1e-12);
        assert_eq!(point_polygon_distance(Vec2::new(1.0, 1.0), &sq), 0.0);
    }
}
