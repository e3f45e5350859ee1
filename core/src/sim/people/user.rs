//! The guided user (docs/design.md §5): held by the tether, with per-user variability
//! drawn from the seed. Blind (model ours): walks towards the handle at their
//! own preferred pace while it pulls (v_pref·clamp(F/F_ref, 0, 1.3), felt a
//! reaction delay ago), but never closes in on the robot faster than it draws
//! away: at most the robot's delayed speed + 0.8/s × (distance − 1.3 m),
//! standing for the arm feeling the handle come back. When the robot waits
//! (handle held, not drawn) the user walks up to d0 and stands. So the robot's
//! distance controller, not the user, sets the gap, and neither waits for the
//! other. Simplified: proprioception as a speed and a distance.
//! Low-vision: sees the robot,
//! keeps a preferred distance a little shorter than d0 and matches or
//! slightly overtakes the robot's speed, not using the force; seeing the robot
//! stand, walks up to 0.9 m of it, so the cable (held in STOP) goes slack. In
//! motion the winch holds F_ref for both users; including the stops the
//! low-vision user's mean force and distance are lower (the paper's finding:
//! normal-state forces did not differ, forces with stops and distances did).
//! Both hesitate
//! (random stops), stop when scripted, may let go, and avoid walls and people.
//! Both walk round a standing robot whose handle has come round to its far
//! side (it turned round at a stop, `docs/stops.md`): beside it, then to d0
//! behind it, at a slow pace.

use std::collections::VecDeque;

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::config::Vision;
use crate::geom::{Pose2, Vec2};
use crate::sim::World;
use crate::sim::sensors::uniform;
use crate::sim::tether_sim::attachment_point;

use super::social::{SocialParams, acceleration, integrate};
use super::{Body, PERSON_RADIUS_M};

/// One user's traits, drawn from the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UserTraits {
    pub vision: Vision,
    /// Preferred walking speed, m/s (1.0–1.3).
    pub preferred_speed_mps: f64,
    /// Reaction delay to the handle's motion (blind) or the robot's (low-vision), s (0.3–0.6).
    pub reaction_delay_s: f64,
    /// Random hesitation stops per minute (0.2–1.0).
    pub hesitations_per_min: f64,
    /// Low-vision: preferred distance as a fraction of d0 (0.8–1.0).
    pub distance_factor: f64,
}

impl UserTraits {
    pub fn draw(vision: Vision, rng: &mut ChaCha8Rng) -> Self {
        Self {
            vision,
            preferred_speed_mps: uniform(rng, 1.0, 1.3),
            reaction_delay_s: uniform(rng, 0.3, 0.6),
            hesitations_per_min: uniform(rng, 0.2, 1.0),
            distance_factor: uniform(rng, 0.8, 1.0),
        }
    }
}

/// Speed gain of the low-vision user's distance keeping, 1/s.
const DISTANCE_GAIN_PER_S: f64 = 0.8;
/// Robot speed under which a low-vision user sees it as stopped, m/s.
const LOW_VISION_STOPPED_MPS: f64 = 0.05;
/// Centre distance a low-vision user keeps to a stopped robot, m (a 0.35 m gap).
const LOW_VISION_STOP_DISTANCE_M: f64 = 0.9;
/// The blind user's speed over the preferred speed at most (ours; docs/design.md §5 describes the guided user: 1.3).
const FORCE_SPEED_CAP: f64 = 1.3;
/// A blind user does not close in on the robot nearer than this while it
/// moves, m: nearer, the elastic cable (0.5 m rest length, attached 0.3 m
/// behind the robot's centre) goes slack and the handle gives no guidance.
const BLIND_MIN_DISTANCE_M: f64 = 1.3;
/// Within this distance a blind user stops whatever they feel, m (the
/// robot's half length plus the user's radius plus a step).
const BLIND_CONTACT_DISTANCE_M: f64 = 1.0;
const BLIND_CONTACT_GAIN_PER_S: f64 = 1.5;
/// Below this robot speed the blind user feels the handle held, not drawn, m/s.
const BLIND_ROBOT_STOPPED_MPS: f64 = 0.05;
/// A user holding the handle of a standing robot and beside or ahead of its
/// rear (this far behind its centre at most, m) walks round to the handle:
/// the robot turned round at a stop (`docs/stops.md`).
const WALK_ROUND_FROM_M: f64 = 0.3;
/// They walk round until this far behind the robot's centre, m.
const WALK_ROUND_UNTIL_M: f64 = 1.0;
/// Passing beside the robot, they keep this far from its centre line, m.
const WALK_ROUND_SIDE_M: f64 = 1.0;
/// Walking round, they turn in behind the robot once this far round from
/// its front (its bearing in the robot's frame), rad.
const WALK_ROUND_BEHIND_RAD: f64 = 2.6;
/// Their pace walking round, m/s (feeling the way along the cable).
const WALK_ROUND_MPS: f64 = 0.5;

/// The guided user.
#[derive(Debug, Clone)]
pub struct GuidedUser {
    pub traits: UserTraits,
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius_m: f64,
    pub holding: bool,
    d0_m: f64,
    force_ref_n: f64,
    /// (time, felt force, robot speed) samples for the reaction delay.
    history: VecDeque<(f64, f64, f64)>,
    hesitating_until_s: f64,
    /// Whether the robot has moved since the start (a low-vision user walks up
    /// to a robot that stopped during the trip, not to one waiting to start).
    robot_has_moved: bool,
    /// Walking round a standing robot to its handle (see [`WALK_ROUND_FROM_M`]).
    walking_round: bool,
    social: SocialParams,
}

impl GuidedUser {
    pub fn new(traits: UserTraits, position: Vec2, d0_m: f64, force_ref_n: f64) -> Self {
        Self {
            traits,
            position,
            velocity: Vec2::zeros(),
            radius_m: PERSON_RADIUS_M,
            holding: true,
            d0_m,
            force_ref_n: force_ref_n.max(0.1),
            history: VecDeque::new(),
            hesitating_until_s: f64::NEG_INFINITY,
            robot_has_moved: false,
            walking_round: false,
            // A guided user reacts to the handle within a step: a short relaxation.
            social: SocialParams {
                tau_s: 0.3,
                ..SocialParams::default()
            },
        }
    }

    pub fn body(&self) -> Body {
        Body {
            position: self.position,
            velocity: self.velocity,
            radius_m: self.radius_m,
        }
    }

    /// What the user perceived `reaction_delay_s` ago: (felt force, robot speed).
    fn delayed(&self, t_s: f64) -> (f64, f64) {
        let t = t_s - self.traits.reaction_delay_s;
        let mut out = self.history.front().map_or((0.0, 0.0), |h| (h.1, h.2));
        for h in &self.history {
            if h.0 <= t + 1e-9 {
                out = (h.1, h.2);
            } else {
                break;
            }
        }
        out
    }

    /// Advances by `dt_s` at time `t_s`. `felt_force_n` is the handle force now
    /// (0 when not holding); `stopped` = a scripted stop is active.
    #[allow(clippy::too_many_arguments)] // the user's whole perception in one call
    pub fn step(
        &mut self,
        t_s: f64,
        dt_s: f64,
        felt_force_n: f64,
        robot: Pose2,
        robot_speed_mps: f64,
        stopped: bool,
        others: &[Body],
        world: &World,
        rng: &mut ChaCha8Rng,
    ) {
        let felt = if self.holding && felt_force_n.is_finite() {
            felt_force_n
        } else {
            0.0
        };
        self.history.push_back((t_s, felt, robot_speed_mps));
        while self.history.len() > 2
            && self
                .history
                .get(1)
                .is_some_and(|h| h.0 < t_s - self.traits.reaction_delay_s - 0.2)
        {
            self.history.pop_front();
        }
        // Random hesitation: Poisson with the user's rate, 1–3 s each.
        let p = self.traits.hesitations_per_min / 60.0 * dt_s;
        if t_s >= self.hesitating_until_s && rng.random::<f64>() < p {
            self.hesitating_until_s = t_s + uniform(rng, 1.0, 3.0);
        }
        let (f_delayed, v_robot_delayed) = self.delayed(t_s);
        self.robot_has_moved |= v_robot_delayed.abs() > 0.3;
        let attach = attachment_point(robot);
        let to_robot = attach - self.position;
        let dir = if to_robot.norm() > 1e-9 {
            to_robot.normalize()
        } else {
            Vec2::zeros()
        };
        // Round a standing robot to its handle: beside it first, then to d0
        // behind it (in the robot's frame, so a turning robot is followed).
        let local = robot.inverse_transform_point(self.position);
        let robot_standing = v_robot_delayed.abs() < BLIND_ROBOT_STOPPED_MPS
            && robot_speed_mps.abs() < BLIND_ROBOT_STOPPED_MPS;
        if !(self.holding && robot_standing) || local.x < -WALK_ROUND_UNTIL_M {
            self.walking_round = false;
        } else if local.x > -WALK_ROUND_FROM_M && local.norm() < self.d0_m + 1.5 {
            self.walking_round = true;
        }
        let (dir, walk_round_speed) = if self.walking_round && !stopped {
            // Round the robot on a circle of WALK_ROUND_SIDE_M (never through
            // it), on their own side or the other if a wall is there, until
            // past its rear; then in behind it to d0.
            let phi = local.y.atan2(local.x);
            let r = local.norm();
            let own = if local.y >= 0.0 { 1.0 } else { -1.0 };
            let free = |side: f64| {
                let beside = Vec2::new(-WALK_ROUND_FROM_M, side * WALK_ROUND_SIDE_M);
                !world.is_blocked_2d(robot.transform_point(beside), self.radius_m)
            };
            let side = if free(own) || !free(-own) { own } else { -own };
            let to = if phi.abs() > WALK_ROUND_BEHIND_RAD && local.x < -WALK_ROUND_FROM_M {
                robot.transform_point(Vec2::new(-self.d0_m, 0.0)) - self.position
            } else {
                let radial = Vec2::new(phi.cos(), phi.sin());
                let tangential = Vec2::new(-phi.sin(), phi.cos()) * side;
                let local_dir = tangential + radial * (2.0 * (WALK_ROUND_SIDE_M - r));
                let (sn, cs) = robot.yaw_rad.sin_cos();
                let world_dir = Vec2::new(
                    cs * local_dir.x - sn * local_dir.y,
                    sn * local_dir.x + cs * local_dir.y,
                );
                world_dir * (WALK_ROUND_MPS * dt_s / world_dir.norm().max(1e-9))
            };
            let dir = if to.norm() > 1e-9 {
                to.normalize()
            } else {
                Vec2::zeros()
            };
            (dir, Some(WALK_ROUND_MPS.min(to.norm() / dt_s.max(1e-3))))
        } else {
            (dir, None)
        };
        let speed = if let Some(v) = walk_round_speed {
            v
        } else if stopped || t_s < self.hesitating_until_s {
            0.0
        } else {
            match self.traits.vision {
                Vision::Blind => {
                    // Own pace while pulled; never closing in on the robot
                    // faster than it draws away (nearer than 1.3 m the cable
                    // goes slack); walking up to d0 when the robot waits.
                    let d = (robot.position() - self.position).norm();
                    let pulled = self.traits.preferred_speed_mps
                        * (f_delayed / self.force_ref_n).clamp(0.0, FORCE_SPEED_CAP);
                    let limit = if v_robot_delayed.abs() < BLIND_ROBOT_STOPPED_MPS {
                        DISTANCE_GAIN_PER_S * (d - self.d0_m)
                    } else {
                        v_robot_delayed + DISTANCE_GAIN_PER_S * (d - BLIND_MIN_DISTANCE_M)
                    };
                    // Near the robot the handle pushes back: no walking into it.
                    let contact = BLIND_CONTACT_GAIN_PER_S * (d - BLIND_CONTACT_DISTANCE_M);
                    pulled.min(limit).min(contact).max(0.0)
                }
                Vision::LowVision => {
                    let d = (robot.position() - self.position).norm();
                    // Seeing the robot stand, they walk right up to it.
                    let stopped_on_the_way =
                        self.robot_has_moved && v_robot_delayed.abs() < LOW_VISION_STOPPED_MPS;
                    let d_pref = if stopped_on_the_way {
                        LOW_VISION_STOP_DISTANCE_M.min(self.traits.distance_factor * self.d0_m)
                    } else {
                        self.traits.distance_factor * self.d0_m
                    };
                    (v_robot_delayed + DISTANCE_GAIN_PER_S * (d - d_pref))
                        .clamp(0.0, FORCE_SPEED_CAP * self.traits.preferred_speed_mps)
                }
            }
        };
        let me = self.body();
        let a = acceleration(&me, dir * speed, others, world, &self.social);
        let (p, v) = integrate(&me, a, dt_s, world, &self.social);
        self.position = p;
        self.velocity = v;
    }
}
