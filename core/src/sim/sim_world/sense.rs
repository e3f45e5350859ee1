//! What the simulated world shows (docs/design.md §5): the stack's [`Inputs`] from the
//! sensors after each step, the people the LiDAR sees, the contacts and the
//! ground truth used only for scoring.

use super::SimWorld;
use crate::sim::PersonShape;
use crate::sim::people::PERSON_HEIGHT_M;
use crate::sim::scenario::FaultKind;
use crate::sim::sensors;
use crate::sim::truth::{GroundTruth, PersonTruth};
use crate::stack::Inputs;

impl SimWorld {
    /// The sensors' view of the last step (at t = 0: the robot at rest).
    pub fn sense(&mut self) -> Inputs {
        // Faults are judged at the middle of the last step.
        let (distance, yaw_change, dt) = self.robot.last_motion();
        let t_mid = self.t_s - 0.5 * dt;
        let slip = self
            .scenario
            .faults
            .iter()
            .filter(|f| f.active_at(t_mid))
            .find_map(|f| match f.kind {
                FaultKind::WheelSlip { scale } if scale.is_finite() => Some(scale),
                _ => None,
            })
            .unwrap_or(1.0);
        let odometry = sensors::odometry(
            &self.noise,
            distance,
            yaw_change,
            dt,
            slip,
            &mut self.streams.sensors,
        );
        let imu = sensors::imu(
            &self.noise,
            self.robot.yaw_rate_rps(),
            self.robot.pitch_rad(),
            self.robot.accel_mps2(),
            &mut self.streams.sensors,
        );
        let gnss_ok = !self.fault(t_mid, |k| matches!(k, FaultKind::GnssLoss));
        let samples = self.robot.samples();
        let nmea = match &mut self.gnss {
            Some(g) => g.sentences(
                self.t_s,
                |t| sensors::sample_at(samples, t).0.position(),
                gnss_ok,
                &self.noise,
                &mut self.streams.gnss,
            ),
            None => Vec::new(),
        };
        let dropout = self.fault(t_mid, |k| matches!(k, FaultKind::LidarDropout));
        let scan = (self.lidar_enabled && !dropout).then(|| {
            let shapes = self.people_shapes();
            sensors::lidar_scan(
                &self.lidar,
                &self.world,
                &shapes,
                self.robot.samples(),
                &mut self.streams.lidar,
            )
        });
        let buttons = std::mem::take(&mut self.buttons);
        Inputs {
            t_s: self.t_s,
            scan,
            odometry,
            imu,
            nmea,
            tether: self.tether.report(),
            buttons,
        }
    }

    /// Everybody the LiDAR can see: the user first, then the pedestrians by id.
    pub fn people_shapes(&self) -> Vec<PersonShape> {
        std::iter::once(PersonShape {
            position: self.user.position,
            radius_m: self.user.radius_m,
            height_m: PERSON_HEIGHT_M,
        })
        .chain(self.crowd.people.iter().map(|p| PersonShape {
            position: p.position,
            radius_m: p.radius_m,
            height_m: p.height_m,
        }))
        .collect()
    }

    pub(super) fn update_contacts(&mut self) {
        let pose = self.robot.pose();
        // Clearance to solids and passers-by: the guided user walks up to a
        // stopped robot by design and is scored by `user_collision`.
        let mut clearance = self.robot.world_clearance_m(&self.world);
        let mut person_contact = false;
        for (i, p) in self.people_shapes().into_iter().enumerate() {
            let c = self.robot.distance_to_footprint(pose, p.position) - p.radius_m;
            if i > 0 {
                clearance = clearance.min(c);
            }
            person_contact |= c < 0.0;
        }
        self.robot_clearance_m = clearance;
        self.robot_collision = self.robot.collided() || person_contact;
        let u = self.user.position;
        let r = self.user.radius_m;
        self.user_collision = self.world.min_clearance(u, r) < -0.01
            || self.robot.distance_to_footprint(pose, u) < r
            || self
                .crowd
                .people
                .iter()
                .any(|p| (p.position - u).norm() < p.radius_m + r - 0.01);
    }

    /// Ground truth at the end of the last step.
    pub fn truth(&self) -> GroundTruth {
        let pose = self.robot.pose();
        GroundTruth {
            t_s: self.t_s,
            robot: pose,
            robot_speed_mps: self.robot.speed_mps(),
            robot_pitch_rad: self.robot.pitch_rad(),
            user: PersonTruth {
                id: 0,
                position: self.user.position,
                velocity: self.user.velocity,
                radius_m: self.user.radius_m,
                height_m: PERSON_HEIGHT_M,
            },
            pedestrians: self
                .crowd
                .people
                .iter()
                .map(|p| PersonTruth {
                    id: p.id,
                    position: p.position,
                    velocity: p.velocity,
                    radius_m: p.radius_m,
                    height_m: p.height_m,
                })
                .collect(),
            handle_force_n: self.tether.handle_force_n(),
            user_holds_handle: self.user.holding,
            robot_clearance_m: self.robot_clearance_m,
            robot_collision: self.robot_collision,
            user_collision: self.user_collision,
            robot_surface: self.world.surface_at(pose.position()),
            doors_open: self.world.doors().iter().map(|d| d.open_fraction).collect(),
        }
    }
}
