//! The simulated robot's dynamics (docs/design.md §5, §4.1, §4.14): longitudinal speed by
//! the switching plant of the robot file driven by v_ref, yaw rate as a
//! first-order lag on ω_ref with the yaw-rate and yaw-acceleration limits,
//! planar pose integration, the pitch of a self-balancing body that leans into
//! its acceleration, and footprint collisions against the world and people.
//!
//! Pitch sign: positive nose DOWN (as `Imu::pitch_rad`). A self-balancing robot
//! must lean forward (nose down) to accelerate forward, so the pitch follows
//! `atan(a/g)·gain` through a damped second-order response (ours, docs/design.md §5 gives no model).

use crate::config::Robot;
use crate::geom::{Pose2, Vec2, wrap_angle};
use crate::model::{ModelError, SwitchingPlant};
use crate::sim::{PersonShape, World};

/// Standard gravity, m/s².
pub const GRAVITY_MPS2: f64 = 9.806_65;
/// Sub-step of the pose, yaw and pitch integration (the plant runs 1 ms RK4 inside).
pub const ROBOT_SUBSTEP_S: f64 = 0.01;
/// Spacing of the footprint outline's samples for contact and clearance, m.
pub const OUTLINE_SPACING_M: f64 = 0.01;

/// Constants of the yaw and pitch models (ours: the paper identifies only the speed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotDynamicsParams {
    /// Time constant of the yaw-rate lag, s.
    pub yaw_tau_s: f64,
    /// Static gain from atan(a/g) to the body pitch.
    pub pitch_gain: f64,
    /// Natural frequency of the body pitch oscillation, rad/s.
    pub pitch_omega_n_radps: f64,
    /// Damping ratio of the body pitch oscillation.
    pub pitch_zeta: f64,
    /// Most negative speed reference accepted (a short reverse), m/s.
    pub reverse_max_mps: f64,
}

impl Default for RobotDynamicsParams {
    fn default() -> Self {
        Self {
            yaw_tau_s: 0.15,
            pitch_gain: 1.0,
            pitch_omega_n_radps: 2.0 * std::f64::consts::PI * 1.5,
            pitch_zeta: 0.5,
            reverse_max_mps: 0.3,
        }
    }
}

/// The robot's state at one sub-step, kept for the LiDAR's per-column pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotSample {
    pub t_s: f64,
    pub pose: Pose2,
    pub pitch_rad: f64,
}

/// Simulated robot body.
#[derive(Debug, Clone)]
pub struct RobotSim {
    plant: SwitchingPlant,
    params: RobotDynamicsParams,
    speed_max_mps: f64,
    yaw_rate_max_rps: f64,
    yaw_accel_max_rps2: f64,
    half_length_m: f64,
    half_width_m: f64,
    pose: Pose2,
    yaw_rate_rps: f64,
    pitch_rad: f64,
    pitch_rate_radps: f64,
    /// Distance travelled and yaw turned during the last step (odometry truth).
    last_distance_m: f64,
    last_yaw_change_rad: f64,
    last_dt_s: f64,
    collided: bool,
    samples: Vec<RobotSample>,
}

impl RobotSim {
    /// A robot at rest at `start`.
    pub fn new(
        robot: &Robot,
        start: Pose2,
        params: RobotDynamicsParams,
    ) -> Result<Self, ModelError> {
        let plant = SwitchingPlant::new(&robot.longitudinal_model())?;
        let l = &robot.limits;
        Ok(Self {
            plant,
            params,
            speed_max_mps: l.speed_max_mps,
            yaw_rate_max_rps: l.yaw_rate_max_rps,
            yaw_accel_max_rps2: l.yaw_accel_max_rps2,
            half_length_m: 0.5 * robot.footprint.length_m,
            half_width_m: 0.5 * robot.footprint.width_m,
            pose: start,
            yaw_rate_rps: 0.0,
            pitch_rad: 0.0,
            pitch_rate_radps: 0.0,
            last_distance_m: 0.0,
            last_yaw_change_rad: 0.0,
            last_dt_s: 0.0,
            collided: false,
            samples: vec![RobotSample {
                t_s: 0.0,
                pose: start,
                pitch_rad: 0.0,
            }],
        })
    }

    pub fn pose(&self) -> Pose2 {
        self.pose
    }
    pub fn speed_mps(&self) -> f64 {
        self.plant.speed_mps()
    }
    pub fn accel_mps2(&self) -> f64 {
        self.plant.accel_mps2()
    }
    pub fn yaw_rate_rps(&self) -> f64 {
        self.yaw_rate_rps
    }
    pub fn pitch_rad(&self) -> f64 {
        self.pitch_rad
    }
    pub fn pitch_rate_radps(&self) -> f64 {
        self.pitch_rate_radps
    }
    /// Whether the last step ended in a contact (the robot was stopped).
    pub fn collided(&self) -> bool {
        self.collided
    }
    /// Sub-step samples of the last step, first = its start.
    pub fn samples(&self) -> &[RobotSample] {
        &self.samples
    }
    /// (distance travelled, yaw change, duration) of the last step.
    pub fn last_motion(&self) -> (f64, f64, f64) {
        (
            self.last_distance_m,
            self.last_yaw_change_rad,
            self.last_dt_s,
        )
    }
    /// Half length and half width of the footprint, m.
    pub fn half_extents_m(&self) -> (f64, f64) {
        (self.half_length_m, self.half_width_m)
    }

    /// Moves the robot instantly (the kidnap fault); keeps its speed state.
    pub fn teleport(&mut self, pose: Pose2) {
        self.pose = pose;
    }

    /// Advances by `dt_s` from time `t_s` with the references held over the tick.
    /// On contact with a solid or a person the robot stays where it was and stops.
    pub fn step(
        &mut self,
        t_s: f64,
        v_ref_mps: f64,
        omega_ref_rps: f64,
        dt_s: f64,
        world: &World,
        people: &[PersonShape],
    ) {
        self.samples.clear();
        self.samples.push(RobotSample {
            t_s,
            pose: self.pose,
            pitch_rad: self.pitch_rad,
        });
        self.last_distance_m = 0.0;
        self.last_yaw_change_rad = 0.0;
        self.last_dt_s = dt_s.max(0.0);
        self.collided = false;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        // Hostile references become a stop.
        let v_ref = if v_ref_mps.is_finite() {
            v_ref_mps.clamp(-self.params.reverse_max_mps, self.speed_max_mps)
        } else {
            0.0
        };
        let omega_ref = if omega_ref_rps.is_finite() {
            omega_ref_rps.clamp(-self.yaw_rate_max_rps, self.yaw_rate_max_rps)
        } else {
            0.0
        };
        // The ZOH of `SwitchingPlant::step_v_ref`: v_ref ramps over the tick (a_ref held).
        let a_ref = (v_ref - self.plant.v_ref_mps()) / dt_s;
        let n = (dt_s / ROBOT_SUBSTEP_S).ceil().max(1.0) as usize;
        let h = dt_s / n as f64;
        for k in 0..n {
            let v0 = self.plant.speed_mps();
            self.plant.step_a_ref(a_ref, h);
            let v1 = self.plant.speed_mps();
            self.step_yaw(omega_ref, h);
            self.step_pitch(h);
            // Midpoint integration of the pose with the sub-step's mean speed.
            let v = 0.5 * (v0 + v1);
            let yaw_mid = self.pose.yaw_rad + 0.5 * self.yaw_rate_rps * h;
            let next = Pose2::new(
                self.pose.x_m + v * h * yaw_mid.cos(),
                self.pose.y_m + v * h * yaw_mid.sin(),
                wrap_angle(self.pose.yaw_rad + self.yaw_rate_rps * h),
            );
            if self.footprint_hits(next, world, people) {
                self.collided = true;
                self.stop();
            } else {
                self.last_distance_m += v * h;
                self.last_yaw_change_rad += self.yaw_rate_rps * h;
                self.pose = next;
            }
            self.samples.push(RobotSample {
                t_s: t_s + (k + 1) as f64 * h,
                pose: self.pose,
                pitch_rad: self.pitch_rad,
            });
        }
        if !self.collided {
            // As `step_v_ref`: land exactly on the commanded reference.
            let mut s = self.plant.state();
            s[0] = v_ref;
            self.plant.set_state(s);
        }
    }

    fn step_yaw(&mut self, omega_ref: f64, h: f64) {
        let desired_accel = (omega_ref - self.yaw_rate_rps) / self.params.yaw_tau_s.max(h);
        let accel = desired_accel.clamp(-self.yaw_accel_max_rps2, self.yaw_accel_max_rps2);
        self.yaw_rate_rps =
            (self.yaw_rate_rps + accel * h).clamp(-self.yaw_rate_max_rps, self.yaw_rate_max_rps);
    }

    /// θ'' = ωn²(θ_eq − θ) − 2ζωn θ', θ_eq = gain·atan(a/g); semi-implicit Euler
    /// (stable for ωn·h ≪ 1: 9.4 rad/s × 0.01 s).
    fn step_pitch(&mut self, h: f64) {
        let p = &self.params;
        let target = p.pitch_gain * (self.plant.accel_mps2() / GRAVITY_MPS2).atan();
        let wn = p.pitch_omega_n_radps;
        let acc =
            wn * wn * (target - self.pitch_rad) - 2.0 * p.pitch_zeta * wn * self.pitch_rate_radps;
        self.pitch_rate_radps += acc * h;
        self.pitch_rad += self.pitch_rate_radps * h;
    }

    /// Contact: the plant, the yaw rate and the pitch motion stop at once.
    fn stop(&mut self) {
        let mut s = self.plant.state();
        s[0] = 0.0;
        s[2] = 0.0;
        s[3] = 0.0;
        self.plant.set_state(s);
        self.yaw_rate_rps = 0.0;
    }

    /// Points on the footprint's outline, spaced ≤ [`OUTLINE_SPACING_M`].
    pub fn outline(&self, pose: Pose2) -> Vec<Vec2> {
        let (hl, hw) = (self.half_length_m, self.half_width_m);
        let nx = ((2.0 * hl / OUTLINE_SPACING_M).ceil() as usize).max(1);
        let ny = ((2.0 * hw / OUTLINE_SPACING_M).ceil() as usize).max(1);
        let mut pts = Vec::with_capacity(2 * (nx + ny));
        for i in 0..nx {
            let x = -hl + 2.0 * hl * i as f64 / nx as f64;
            pts.push(Vec2::new(x, -hw));
            pts.push(Vec2::new(-x, hw));
        }
        for j in 0..ny {
            let y = -hw + 2.0 * hw * j as f64 / ny as f64;
            pts.push(Vec2::new(hl, y));
            pts.push(Vec2::new(-hl, -y));
        }
        pts.into_iter().map(|p| pose.transform_point(p)).collect()
    }

    /// Distance from a point to the footprint rectangle at `pose` (0 inside).
    pub fn distance_to_footprint(&self, pose: Pose2, p: Vec2) -> f64 {
        let q = pose.inverse_transform_point(p);
        let dx = (q.x.abs() - self.half_length_m).max(0.0);
        let dy = (q.y.abs() - self.half_width_m).max(0.0);
        dx.hypot(dy)
    }

    /// Whether the footprint at `pose` touches a solid or a person. The
    /// outline is sampled every ≤ [`OUTLINE_SPACING_M`] with discs of half
    /// that radius: every point of the outline lies in a disc, so a solid that
    /// reaches the outline is found, and the body is grown by at most 5 mm.
    /// (Until this was fixed the discs were 5 cm on a 7.5 cm spacing, which
    /// counted a pass 4 cm from a wall as a collision.)
    pub fn footprint_hits(&self, pose: Pose2, world: &World, people: &[PersonShape]) -> bool {
        if people
            .iter()
            .any(|p| self.distance_to_footprint(pose, p.position) < p.radius_m)
        {
            return true;
        }
        let circum = self.half_length_m.hypot(self.half_width_m);
        if world.min_clearance(pose.position(), circum) > 0.0 {
            return false; // fast path: the circumscribed disc is free
        }
        self.outline(pose)
            .into_iter()
            .any(|p| world.is_blocked_2d(p, 0.5 * OUTLINE_SPACING_M))
    }

    /// Clearance of the footprint to the world's solids, m (negative when overlapping).
    pub fn world_clearance_m(&self, world: &World) -> f64 {
        let circum = self.half_length_m.hypot(self.half_width_m);
        let centre = world.min_clearance(self.pose.position(), circum);
        if centre > 0.5 {
            // Far from everything: the circumscribed disc's clearance is within
            // circum − half_width (12 cm) of the footprint's, and only "far" matters.
            return centre;
        }
        self.outline(self.pose)
            .into_iter()
            .map(|p| world.min_clearance(p, 0.0))
            .fold(f64::INFINITY, f64::min)
    }
}
