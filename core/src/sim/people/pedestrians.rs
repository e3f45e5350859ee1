//! Pedestrians (docs/design.md §5): Poisson flows from the world's `crowd.flows` (spawn in
//! the `from` box, walk to a random point of the `to` box, vanish), wanderers
//! between random visible goals inside their `area`, and the scenario's scripted
//! actors: side-by-side walkers, crossers, blockers and touchers. All avoid each
//! other, the robot, the user and the walls by the social force. Ids start at 1
//! and are never reused (the guided user is 0).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp};

use crate::geom::{Pose2, Vec2};
use crate::sim::scenario::{Blocker, Crosser, SideBySide, SimScenario, Toucher};
use crate::sim::sensors::uniform;
use crate::sim::{CrowdConfig, World};

use super::social::{SocialParams, acceleration, integrate, separate};
use super::{Body, PERSON_HEIGHT_M, PERSON_RADIUS_M};

/// What a pedestrian is doing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PedestrianKind {
    /// From a flow: walks to `goal`, then leaves.
    Flow { goal: Vec2 },
    /// Wanders inside `area` (min, max corners).
    Wanderer {
        area: [Vec2; 2],
        goal: Vec2,
        since_goal_s: f64,
    },
    /// Walks beside the user at `offset_m` to the user's left.
    SideBySide { offset_m: f64 },
    /// Crosses the robot's path: walks to `goal`, then leaves.
    Crosser { goal: Vec2 },
    /// Stands at `at` until `until_s`, then walks to `away` and leaves.
    Blocker { at: Vec2, until_s: f64, away: Vec2 },
    /// Walks to the robot, touches it for `duration_s` (until `until_s`, set on
    /// arrival), then walks to `away` and leaves.
    Toucher {
        duration_s: f64,
        until_s: Option<f64>,
        away: Option<Vec2>,
    },
}

/// One pedestrian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pedestrian {
    pub id: u64,
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius_m: f64,
    pub height_m: f64,
    pub speed_mps: f64,
    pub kind: PedestrianKind,
    pub age_s: f64,
    /// Time spent standing (slower than [`STALLED_BELOW_MPS`]) so far, s.
    pub stalled_s: f64,
}

#[derive(Debug, Clone)]
struct Flow {
    from: [Vec2; 2],
    to: [Vec2; 2],
    rate_per_s: f64,
    speed: [f64; 2],
    next_s: f64,
}

/// Everybody but the guided user.
/// Room pedestrians leave around the robot beyond its body, m (model ours).
const ROBOT_PERSONAL_SPACE_M: f64 = 0.4;
/// Wanderers are not placed within this distance of the robot's or the user's start, m.
const START_CLEARANCE_M: f64 = 1.5;

#[derive(Debug, Clone)]
pub struct Crowd {
    pub people: Vec<Pedestrian>,
    flows: Vec<Flow>,
    pending_crossers: Vec<Crosser>,
    pending_blockers: Vec<Blocker>,
    pending_touchers: Vec<Toucher>,
    next_id: u64,
    social: SocialParams,
}

fn corners(b: [[f64; 2]; 2]) -> [Vec2; 2] {
    let (a, c) = (Vec2::new(b[0][0], b[0][1]), Vec2::new(b[1][0], b[1][1]));
    [
        Vec2::new(a.x.min(c.x), a.y.min(c.y)),
        Vec2::new(a.x.max(c.x), a.y.max(c.y)),
    ]
}

fn point_in_box(rng: &mut ChaCha8Rng, b: [Vec2; 2]) -> Vec2 {
    Vec2::new(uniform(rng, b[0].x, b[1].x), uniform(rng, b[0].y, b[1].y))
}

/// Time from a Poisson process of rate `rate_per_s` to its next arrival.
fn next_arrival(rng: &mut ChaCha8Rng, rate_per_s: f64) -> f64 {
    match Exp::new(rate_per_s) {
        Ok(e) if rate_per_s > 0.0 => e.sample(rng),
        _ => f64::INFINITY,
    }
}

/// How close a walker must come to its goal, m.
const GOAL_REACHED_M: f64 = 0.4;
/// A wanderer stuck this long picks a new goal, s.
const WANDER_PATIENCE_S: f64 = 15.0;
/// A walker slower than this counts as standing, m/s.
pub const STALLED_BELOW_MPS: f64 = 0.1;
/// A flow walker or crosser standing this long within [`GOAL_AREA_M`] of its
/// goal has arrived: its goal spot is taken (by the robot waiting there, or
/// by others), and a person would stop a step short and go on their way,
/// not stand there for ever (docs/crowd.md), s.
const ARRIVED_STANDING_S: f64 = 5.0;
/// How near its goal a standing walker counts as arrived, m.
const GOAL_AREA_M: f64 = 1.5;

impl Crowd {
    /// The crowd of `config` scaled by the scenario's level, plus its scripted
    /// actors; `user` and `user_heading` place the side-by-side walkers.
    pub fn new(
        config: &CrowdConfig,
        scenario: &SimScenario,
        user: Vec2,
        user_heading_rad: f64,
        world: &World,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let factor = scenario.crowd.factor();
        // The robot starts d0 ahead of the user; nobody is placed on either.
        let robot_start = user + Vec2::new(user_heading_rad.cos(), user_heading_rad.sin()) * 1.5;
        let mut crowd = Crowd {
            people: Vec::new(),
            flows: Vec::new(),
            pending_crossers: scenario.crossers.clone(),
            pending_blockers: scenario.blockers.clone(),
            pending_touchers: scenario.touchers.clone(),
            next_id: 1,
            social: SocialParams::default(),
        };
        for f in &config.flows {
            let rate_per_s = f.rate_per_min * factor / 60.0;
            let next_s = next_arrival(rng, rate_per_s);
            crowd.flows.push(Flow {
                from: corners(f.from),
                to: corners(f.to),
                rate_per_s,
                speed: f.speed_mps,
                next_s,
            });
        }
        for w in &config.wanderers {
            let area = corners(w.area);
            let count = (f64::from(w.count) * factor).round() as usize;
            for _ in 0..count {
                // Rejection sampling of a free spot; give up after 50 tries.
                let Some(p) = (0..50).map(|_| point_in_box(rng, area)).find(|p| {
                    !world.is_blocked_2d(*p, PERSON_RADIUS_M + 0.05)
                        && (*p - user).norm() > START_CLEARANCE_M
                        && (*p - robot_start).norm() > START_CLEARANCE_M
                }) else {
                    continue;
                };
                let goal = wander_goal(world, p, area, rng, |_| false);
                let speed = uniform(rng, w.speed_mps[0], w.speed_mps[1]);
                crowd.spawn(
                    p,
                    speed,
                    PedestrianKind::Wanderer {
                        area,
                        goal,
                        since_goal_s: 0.0,
                    },
                );
            }
        }
        let (s, c) = user_heading_rad.sin_cos();
        let left = Vec2::new(-s, c);
        for SideBySide { offset_m } in &scenario.side_by_side {
            let p = user + left * *offset_m;
            crowd.spawn(
                p,
                1.2,
                PedestrianKind::SideBySide {
                    offset_m: *offset_m,
                },
            );
        }
        crowd
    }

    fn spawn(&mut self, position: Vec2, speed_mps: f64, kind: PedestrianKind) {
        self.people.push(Pedestrian {
            id: self.next_id,
            position,
            velocity: Vec2::zeros(),
            radius_m: PERSON_RADIUS_M,
            height_m: PERSON_HEIGHT_M,
            speed_mps,
            kind,
            age_s: 0.0,
            stalled_s: 0.0,
        });
        self.next_id += 1;
    }

    /// Spawns what is due in (t_s, t_s + dt_s].
    fn spawn_due(
        &mut self,
        t_s: f64,
        dt_s: f64,
        robot: Pose2,
        user: Vec2,
        world: &World,
        rng: &mut ChaCha8Rng,
    ) {
        let t1 = t_s + dt_s;
        for i in 0..self.flows.len() {
            while self.flows[i].next_s <= t1 {
                let f = self.flows[i].clone();
                let p = point_in_box(rng, f.from);
                let goal = point_in_box(rng, f.to);
                let speed = uniform(rng, f.speed[0], f.speed[1]);
                // Nobody appears out of thin air beside the robot or its user
                // (a source the robot walks past stays quiet meanwhile).
                let free = !world.is_blocked_2d(p, PERSON_RADIUS_M)
                    && (p - robot.position()).norm() > START_CLEARANCE_M
                    && (p - user).norm() > START_CLEARANCE_M
                    && self
                        .people
                        .iter()
                        .all(|o| (o.position - p).norm() > 2.0 * PERSON_RADIUS_M + 0.1);
                if free {
                    self.spawn(p, speed, PedestrianKind::Flow { goal });
                }
                self.flows[i].next_s += next_arrival(rng, f.rate_per_s);
            }
        }
        let (s, c) = robot.yaw_rad.sin_cos();
        let (fwd, left) = (Vec2::new(c, s), Vec2::new(-s, c));
        let half_cross_m = 4.0;
        let crossers: Vec<Crosser> = self
            .pending_crossers
            .iter()
            .copied()
            .filter(|x| x.at_s - half_cross_m / x.speed_mps.max(0.1) <= t1)
            .collect();
        self.pending_crossers
            .retain(|x| x.at_s - half_cross_m / x.speed_mps.max(0.1) > t1);
        for x in crossers {
            let side = if x.from_left { left } else { -left };
            let centre = robot.position() + fwd * x.ahead_m;
            self.spawn(
                centre + side * half_cross_m,
                x.speed_mps,
                PedestrianKind::Crosser {
                    goal: centre - side * half_cross_m,
                },
            );
        }
        let blockers: Vec<Blocker> = self
            .pending_blockers
            .iter()
            .copied()
            .filter(|b| b.from_s <= t1)
            .collect();
        self.pending_blockers.retain(|b| b.from_s > t1);
        for b in blockers {
            let at = Vec2::new(b.at[0], b.at[1]);
            let away = away_point(world, at, rng);
            self.spawn(
                at,
                1.0,
                PedestrianKind::Blocker {
                    at,
                    until_s: b.until_s,
                    away,
                },
            );
        }
        let touchers: Vec<Toucher> = self
            .pending_touchers
            .iter()
            .copied()
            .filter(|x| x.at_s <= t1)
            .collect();
        self.pending_touchers.retain(|x| x.at_s > t1);
        for x in touchers {
            let p = robot.position() + fwd * 3.0 + left * 1.0;
            let kind = PedestrianKind::Toucher {
                duration_s: x.duration_s,
                until_s: None,
                away: None,
            };
            self.spawn(p, 0.8, kind);
        }
    }

    /// Advances everybody by `dt_s` (social-force sub-steps of ≤ 0.05 s).
    #[allow(clippy::too_many_arguments)] // the crowd sees the whole scene
    pub fn step(
        &mut self,
        t_s: f64,
        dt_s: f64,
        robot: Pose2,
        robot_body: Body,
        user: Body,
        world: &World,
        rng: &mut ChaCha8Rng,
    ) {
        self.spawn_due(t_s, dt_s, robot, user.position, world, rng);
        let n = (dt_s / 0.05).ceil().max(1.0) as usize;
        let h = dt_s / n as f64;
        for k in 0..n {
            let t = t_s + k as f64 * h;
            let bodies: Vec<Body> = self
                .people
                .iter()
                .map(|p| Body {
                    position: p.position,
                    velocity: p.velocity,
                    radius_m: p.radius_m,
                })
                .collect();
            let mut next = Vec::with_capacity(self.people.len());
            for (i, p) in self.people.iter_mut().enumerate() {
                p.age_s += h;
                let desired = desired_velocity(p, t, h, robot, robot_body, user, world, rng);
                let mut others: Vec<Body> = bodies
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, b)| *b)
                    .collect();
                others.push(user);
                // A toucher means to reach the robot: no repulsion from it.
                // Others leave a moving machine some room beyond its footprint.
                if !matches!(p.kind, PedestrianKind::Toucher { .. }) {
                    others.push(Body {
                        radius_m: robot_body.radius_m + ROBOT_PERSONAL_SPACE_M,
                        ..robot_body
                    });
                }
                let me = Body {
                    position: p.position,
                    velocity: p.velocity,
                    radius_m: p.radius_m,
                };
                let a = acceleration(&me, desired, &others, world, &self.social);
                next.push(integrate(&me, a, h, world, &self.social));
            }
            for (p, (pos, vel)) in self.people.iter_mut().zip(next) {
                p.position = pos;
                p.velocity = vel;
                p.stalled_s = if vel.norm() < STALLED_BELOW_MPS {
                    p.stalled_s + h
                } else {
                    0.0
                };
            }
            // Hard constraint: no overlaps among pedestrians and with the user
            // (the user is pinned here: the crowd yields to the guided pair).
            let mut all: Vec<Body> = self
                .people
                .iter()
                .map(|p| Body {
                    position: p.position,
                    velocity: p.velocity,
                    radius_m: p.radius_m,
                })
                .collect();
            all.push(user);
            all.push(robot_body);
            // The user and the robot (the last two) are pinned: the crowd yields.
            let mut pinned = vec![false; all.len()];
            for p in pinned.iter_mut().rev().take(2) {
                *p = true;
            }
            separate(&mut all, &pinned, world);
            for (p, b) in self.people.iter_mut().zip(all) {
                p.position = b.position;
            }
        }
        self.people.retain(|p| !finished(p));
    }
}

fn finished(p: &Pedestrian) -> bool {
    let near = |g: Vec2| (p.position - g).norm() < GOAL_REACHED_M;
    match p.kind {
        PedestrianKind::Flow { goal } | PedestrianKind::Crosser { goal } => {
            near(goal)
                || p.age_s > 600.0
                || (p.stalled_s >= ARRIVED_STANDING_S && (p.position - goal).norm() < GOAL_AREA_M)
        }
        PedestrianKind::Blocker { away, .. } => near(away),
        PedestrianKind::Toucher { away: Some(a), .. } => near(a),
        _ => false,
    }
}

fn towards(from: Vec2, to: Vec2, speed: f64) -> Vec2 {
    let d = to - from;
    let n = d.norm();
    if n < 1e-6 {
        Vec2::zeros()
    } else {
        d * (speed.min(n / 0.5) / n)
    }
}

#[allow(clippy::too_many_arguments)] // one walker's view of the scene
fn desired_velocity(
    p: &mut Pedestrian,
    t_s: f64,
    h_s: f64,
    robot: Pose2,
    robot_body: Body,
    user: Body,
    world: &World,
    rng: &mut ChaCha8Rng,
) -> Vec2 {
    match &mut p.kind {
        PedestrianKind::Flow { goal } | PedestrianKind::Crosser { goal } => {
            towards(p.position, *goal, p.speed_mps)
        }
        PedestrianKind::Wanderer {
            area,
            goal,
            since_goal_s,
        } => {
            *since_goal_s += h_s;
            // People make way for a robot that waits or creeps: no goal in
            // the lane ahead of it (a goal there is given up at once).
            let yielding = robot_body.velocity.norm() < YIELD_BELOW_MPS;
            let in_way = |q: Vec2| yielding && in_robot_lane(robot, q);
            if (p.position - *goal).norm() < GOAL_REACHED_M
                || *since_goal_s > WANDER_PATIENCE_S
                || in_way(*goal)
            {
                *goal = wander_goal(world, p.position, *area, rng, in_way);
                *since_goal_s = 0.0;
            }
            towards(p.position, *goal, p.speed_mps)
        }
        PedestrianKind::SideBySide { offset_m } => {
            // Keep the lateral offset in the user's walking frame (its heading
            // from the user's velocity, else towards the robot).
            let heading = if user.velocity.norm() > 0.2 {
                user.velocity.normalize()
            } else {
                let d = robot.position() - user.position;
                if d.norm() > 1e-6 {
                    d.normalize()
                } else {
                    Vec2::new(1.0, 0.0)
                }
            };
            let left = Vec2::new(-heading.y, heading.x);
            let target = user.position + left * *offset_m;
            user.velocity + (target - p.position) * 1.5
        }
        PedestrianKind::Blocker { at, until_s, away } => {
            if t_s < *until_s {
                towards(p.position, *at, 0.5)
            } else {
                towards(p.position, *away, p.speed_mps)
            }
        }
        PedestrianKind::Toucher {
            duration_s,
            until_s,
            away,
        } => {
            // The touching spot: just in front of the robot's front face (the
            // footprint is square: its half length is the body radius here).
            let (sy, cy) = robot.yaw_rad.sin_cos();
            let spot =
                robot.position() + Vec2::new(cy, sy) * (robot_body.radius_m + p.radius_m + 0.01);
            let gap = (robot_body.position - p.position).norm() - robot_body.radius_m - p.radius_m;
            if until_s.is_none() && gap < 0.03 {
                *until_s = Some(t_s + *duration_s); // arrived: the touching time starts
            }
            if until_s.is_none_or(|u| t_s < u) {
                towards(p.position, spot, p.speed_mps)
            } else {
                let from_robot = p.position - robot.position();
                let a = *away.get_or_insert_with(|| {
                    away_from(world, p.position, from_robot.y.atan2(from_robot.x))
                });
                towards(p.position, a, p.speed_mps)
            }
        }
    }
}

/// A point 6 m away, leaving along `heading_rad` or the nearest of ±45°, ±90°
/// that is free and visible (the toucher walks away from the robot).
fn away_from(world: &World, from: Vec2, heading_rad: f64) -> Vec2 {
    let q = std::f64::consts::FRAC_PI_4;
    for da in [0.0, q, -q, 2.0 * q, -2.0 * q] {
        let a = heading_rad + da;
        let g = from + Vec2::new(a.cos(), a.sin()) * 6.0;
        if !world.segment_hits_solid(from, g) && !world.is_blocked_2d(g, PERSON_RADIUS_M) {
            return g;
        }
    }
    from + Vec2::new(heading_rad.cos(), heading_rad.sin()) * 6.0
}

/// Wanderers make way for a robot slower than this, m/s (model ours).
const YIELD_BELOW_MPS: f64 = 0.3;
/// The lane they keep clear: this far ahead of the robot's centre, m…
const LANE_AHEAD_M: f64 = 3.0;
/// …and this far either side of its centre line (its half width, 0.3 m, and
/// room to pass), m.
const LANE_HALF_WIDTH_M: f64 = 0.9;

/// Whether `q` lies in the lane ahead of the robot that people keep clear.
fn in_robot_lane(robot: Pose2, q: Vec2) -> bool {
    let local = robot.inverse_transform_point(q);
    local.x > 0.0 && local.x < LANE_AHEAD_M && local.y.abs() < LANE_HALF_WIDTH_M
}

/// A random goal in `area` visible from `from` and not `avoided` (20 tries,
/// else the last visible one, else a random point).
fn wander_goal(
    world: &World,
    from: Vec2,
    area: [Vec2; 2],
    rng: &mut ChaCha8Rng,
    avoided: impl Fn(Vec2) -> bool,
) -> Vec2 {
    let mut last = from;
    let mut visible = None;
    for _ in 0..20 {
        let g = point_in_box(rng, area);
        last = g;
        if !world.segment_hits_solid(from, g) && !world.is_blocked_2d(g, PERSON_RADIUS_M) {
            if !avoided(g) {
                return g;
            }
            visible = Some(g);
        }
    }
    visible.unwrap_or(last)
}

/// A point 6 m away in a free, visible direction (8 tried from a random start).
fn away_point(world: &World, from: Vec2, rng: &mut ChaCha8Rng) -> Vec2 {
    let start = rng.random::<f64>() * std::f64::consts::TAU;
    for k in 0..8 {
        let a = start + k as f64 * std::f64::consts::FRAC_PI_4;
        let g = from + Vec2::new(a.cos(), a.sin()) * 6.0;
        if !world.segment_hits_solid(from, g) && !world.is_blocked_2d(g, PERSON_RADIUS_M) {
            return g;
        }
    }
    from + Vec2::new(start.cos(), start.sin()) * 6.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walker(at: Vec2, goal: Vec2, stalled_s: f64) -> Pedestrian {
        Pedestrian {
            id: 1,
            position: at,
            velocity: Vec2::zeros(),
            radius_m: PERSON_RADIUS_M,
            height_m: PERSON_HEIGHT_M,
            speed_mps: 1.0,
            kind: PedestrianKind::Flow { goal },
            age_s: 30.0,
            stalled_s,
        }
    }

    /// A flow walker held a metre short of its goal (the robot waits on it)
    /// has arrived once it has stood for 5 s; one standing farther off, or
    /// for less, is still on its way.
    #[test]
    fn a_walker_standing_by_its_taken_goal_has_arrived() {
        let goal = Vec2::new(10.0, 0.0);
        assert!(finished(&walker(Vec2::new(9.0, 0.0), goal, 5.0)));
        assert!(!finished(&walker(Vec2::new(9.0, 0.0), goal, 4.9)));
        assert!(!finished(&walker(Vec2::new(8.0, 0.0), goal, 60.0)));
        assert!(finished(&walker(Vec2::new(9.7, 0.0), goal, 0.0)), "reached");
    }
}
