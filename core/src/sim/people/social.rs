//! Helbing–Molnár social force (docs/design.md §5): relaxation towards a desired velocity
//! plus exponential repulsion from other bodies and from walls, and a hard
//! wall constraint so nobody is ever pushed through a solid.

use crate::geom::Vec2;
use crate::sim::World;

use super::Body;

/// Social-force constants (Helbing & Molnár 1995 orders of magnitude).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SocialParams {
    /// Relaxation time towards the desired velocity, s.
    pub tau_s: f64,
    /// Repulsion strength between people, m/s².
    pub a_people_mps2: f64,
    /// Repulsion range between people, m.
    pub b_people_m: f64,
    /// Repulsion strength from walls, m/s².
    pub a_wall_mps2: f64,
    /// Repulsion range from walls, m.
    pub b_wall_m: f64,
    /// Top speed, m/s.
    pub speed_max_mps: f64,
}

impl Default for SocialParams {
    fn default() -> Self {
        Self {
            tau_s: 0.5,
            a_people_mps2: 2.0,
            b_people_m: 0.3,
            a_wall_mps2: 3.0,
            b_wall_m: 0.15,
            speed_max_mps: 1.8,
        }
    }
}

/// Beyond this clearance walls exert no force (saves the gradient queries), m.
const WALL_RANGE_M: f64 = 0.8;

/// Acceleration of `me` towards `desired` under the repulsion of `others` and the walls.
pub fn acceleration(
    me: &Body,
    desired: Vec2,
    others: &[Body],
    world: &World,
    p: &SocialParams,
) -> Vec2 {
    let mut a = (desired - me.velocity) / p.tau_s;
    for o in others {
        let d = me.position - o.position;
        let dist = d.norm();
        if !(1e-9..=3.0).contains(&dist) {
            continue;
        }
        let n = d / dist;
        // Anisotropy: people ahead matter more than people behind (λ = 0.5).
        let heading = if me.velocity.norm() > 1e-6 {
            me.velocity.normalize()
        } else {
            -n
        };
        let cos_phi = -n.dot(&heading);
        let w = 0.5 + 0.5 * (1.0 + cos_phi) * 0.5;
        a += n * (p.a_people_mps2 * w * ((me.radius_m + o.radius_m - dist) / p.b_people_m).exp());
    }
    let c = world.min_clearance(me.position, me.radius_m);
    if c.is_finite() && c < WALL_RANGE_M {
        // Normal by central differences of the clearance field.
        let h = 0.02;
        let gx = world.min_clearance(me.position + Vec2::new(h, 0.0), me.radius_m)
            - world.min_clearance(me.position - Vec2::new(h, 0.0), me.radius_m);
        let gy = world.min_clearance(me.position + Vec2::new(0.0, h), me.radius_m)
            - world.min_clearance(me.position - Vec2::new(0.0, h), me.radius_m);
        let g = Vec2::new(gx, gy);
        if g.norm() > 1e-9 && g.iter().all(|x| x.is_finite()) {
            a += g.normalize() * (p.a_wall_mps2 * (-c.max(0.0) / p.b_wall_m).exp());
        }
    }
    a
}

/// Moves `from` → `to` unless the disc would overlap a solid: then slides along
/// one axis, else stays. Returns the position reached.
pub fn resolve_walls(world: &World, from: Vec2, to: Vec2, radius_m: f64) -> Vec2 {
    if !world.is_blocked_2d(to, radius_m) {
        return to;
    }
    for cand in [Vec2::new(to.x, from.y), Vec2::new(from.x, to.y)] {
        if !world.is_blocked_2d(cand, radius_m) && !world.segment_hits_solid(from, cand) {
            return cand;
        }
    }
    from
}

/// Integrates one body for `dt_s`: velocity by the acceleration (speed capped),
/// position with the wall constraint. Returns (position, velocity).
pub fn integrate(
    me: &Body,
    accel: Vec2,
    dt_s: f64,
    world: &World,
    p: &SocialParams,
) -> (Vec2, Vec2) {
    let mut v = me.velocity + accel * dt_s;
    let s = v.norm();
    if s > p.speed_max_mps {
        v *= p.speed_max_mps / s;
    }
    if !v.iter().all(|x| x.is_finite()) {
        v = Vec2::zeros();
    }
    let to = me.position + v * dt_s;
    let reached = resolve_walls(world, me.position, to, me.radius_m);
    let v_eff = if dt_s > 0.0 {
        (reached - me.position) / dt_s
    } else {
        v
    };
    (reached, v_eff)
}

/// Pushes overlapping discs apart symmetrically (never into a wall): the hard
/// constraint behind "nobody walks through anybody".
pub fn separate(bodies: &mut [Body], pinned: &[bool], world: &World) {
    let n = bodies.len();
    for _ in 0..3 {
        for i in 0..n {
            for j in (i + 1)..n {
                let d = bodies[i].position - bodies[j].position;
                let dist = d.norm();
                let min = bodies[i].radius_m + bodies[j].radius_m;
                if dist >= min || dist < 1e-12 {
                    continue;
                }
                let push = d / dist * (min - dist);
                let (pi, pj) = (
                    pinned.get(i).copied().unwrap_or(false),
                    pinned.get(j).copied().unwrap_or(false),
                );
                let (fi, fj) = match (pi, pj) {
                    (true, true) => continue,
                    (true, false) => (0.0, 1.0),
                    (false, true) => (1.0, 0.0),
                    (false, false) => (0.5, 0.5),
                };
                let ni = bodies[i].position + push * fi;
                let nj = bodies[j].position - push * fj;
                if !world.is_blocked_2d(ni, bodies[i].radius_m) {
                    bodies[i].position = ni;
                }
                if !world.is_blocked_2d(nj, bodies[j].radius_m) {
                    bodies[j].position = nj;
                }
            }
        }
    }
}
