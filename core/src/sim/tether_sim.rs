//! The smart tether in the simulator (docs/design.md §4.4, §4.14): the winch MCU runs the
//! real [`TetherController`] at its inner period against a [`TetherPlant`]
//! whose handle path is the planar distance from the robot's rear attachment
//! point to the user's hand, interpolated across the 0.1 s tick. Load-cell
//! faults (stuck, NaN) are injected between the plant and the controller.

use crate::config::Robot;
use crate::control::{TetherController, TetherGains, TetherIo, TetherMode};
use crate::geom::{Pose2, Vec2};
use crate::model::{TetherParams, TetherPlant, TetherReading};
use crate::stack::{TetherReport, TetherSetpoint};

/// The cable leaves the robot this far behind its centre, m (at ~0.9 m height;
/// the planar distance is used).
pub const ATTACH_BEHIND_M: f64 = 0.3;
/// The user's hand is this far from the user's centre towards the robot, m.
pub const HAND_REACH_M: f64 = 0.25;

/// How the load cell misbehaves right now.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LoadCellFault {
    #[default]
    None,
    /// The ADC is frozen at the last good value.
    Stuck,
    /// The reading is NaN.
    Nan,
}

/// Where the cable attaches on the robot.
pub fn attachment_point(robot: Pose2) -> Vec2 {
    robot.transform_point(Vec2::new(-ATTACH_BEHIND_M, 0.0))
}

/// The user's hand on the handle: the user's centre moved towards the attachment.
pub fn hand_point(user: Vec2, attach: Vec2) -> Vec2 {
    let d = attach - user;
    let n = d.norm();
    if n > 1e-9 {
        user + d * (HAND_REACH_M.min(n) / n)
    } else {
        user
    }
}

struct Io<'a> {
    plant: &'a mut TetherPlant,
    fault: LoadCellFault,
    frozen: &'a mut Option<TetherReading>,
    path_start_m: f64,
    path_end_m: f64,
    inner_index: u32,
    inner_count: u32,
    peak_force_n: f64,
    sum_force_n: f64,
}

impl TetherIo for Io<'_> {
    fn read(&mut self) -> TetherReading {
        let r = self.plant.read();
        match self.fault {
            LoadCellFault::None => {
                *self.frozen = Some(r);
                r
            }
            LoadCellFault::Stuck => {
                let f = self.frozen.get_or_insert(r).force_n;
                TetherReading {
                    force_n: f,
                    cable_length_m: r.cable_length_m,
                }
            }
            LoadCellFault::Nan => TetherReading {
                force_n: f64::NAN,
                cable_length_m: r.cable_length_m,
            },
        }
    }
    fn command(&mut self, omega_ref_radps: f64, dt_s: f64) {
        self.inner_index += 1;
        let frac = f64::from(self.inner_index) / f64::from(self.inner_count.max(1));
        let path = self.path_start_m + (self.path_end_m - self.path_start_m) * frac.min(1.0);
        self.plant.step(omega_ref_radps, path, dt_s);
        let f = self.plant.handle_force_n();
        self.peak_force_n = self.peak_force_n.max(f);
        self.sum_force_n += f;
    }
}

/// The winch with its MCU.
#[derive(Debug, Clone)]
pub struct TetherSim {
    plant: TetherPlant,
    controller: TetherController,
    params: TetherParams,
    last_mode: TetherMode,
    frozen: Option<TetherReading>,
    path_m: f64,
    report: TetherReport,
    mean_force_n: f64,
    peak_force_n: f64,
}

/// Tether constants from the robot file; the rest are the model's defaults.
pub fn tether_params(robot: &Robot) -> TetherParams {
    let t = &robot.tether;
    TetherParams {
        cable_stiffness_npm: t.stiffness_n_per_m,
        cable_rest_length_m: t.rest_length_m,
        cable_max_m: t.travel_m,
        load_cell_max_n: t.load_cell_max_n,
        inner_period_s: t.inner_period_s,
        ..TetherParams::default()
    }
}

impl TetherSim {
    /// A winch whose cable is paid out so that the handle, `path_m` away, feels `force_n`.
    pub fn new(params: TetherParams, path_m: f64, force_n: f64, seed: u64) -> Self {
        let k = params.cable_stiffness_npm.max(1e-6);
        let cable = path_m - params.cable_rest_length_m - force_n.max(0.0) / k;
        let mut plant = TetherPlant::new(params, cable, seed);
        // Two settling steps so the plant's path and stretch rate are consistent.
        plant.step(0.0, path_m, params.inner_period_s);
        plant.step(0.0, path_m, params.inner_period_s);
        let reading = plant.read();
        Self {
            controller: TetherController::new(params, TetherGains::default()),
            params,
            last_mode: TetherMode::Stop,
            frozen: None,
            path_m,
            report: TetherReport {
                force_n: reading.force_n,
                cable_length_m: reading.cable_length_m,
                at_full_travel: false,
                fault: None,
            },
            mean_force_n: plant.handle_force_n(),
            peak_force_n: plant.handle_force_n(),
            plant,
        }
    }

    /// One outer tick of `dt_s`: the handle path moves linearly to `path_end_m`.
    /// `None` path = the user let go (the handle hangs free: slack).
    pub fn step(
        &mut self,
        setpoint: TetherSetpoint,
        path_end_m: Option<f64>,
        dt_s: f64,
        fault: LoadCellFault,
    ) {
        // Simplified: the MCU clears its latched fault when the stack restarts
        // guidance (STOP → NORMAL), the technician's reset of docs/design.md §4.4.
        if self.last_mode == TetherMode::Stop && setpoint.mode == TetherMode::Normal {
            self.controller.reset();
        }
        self.last_mode = setpoint.mode;
        let end = path_end_m.unwrap_or(0.0);
        let start = if path_end_m.is_some() {
            self.path_m
        } else {
            0.0
        };
        let inner_count = (dt_s / self.params.inner_period_s).round().max(1.0) as u32;
        let mut io = Io {
            plant: &mut self.plant,
            fault,
            frozen: &mut self.frozen,
            path_start_m: start,
            path_end_m: end,
            inner_index: 0,
            inner_count,
            peak_force_n: 0.0,
            sum_force_n: 0.0,
        };
        let status = self
            .controller
            .step(setpoint.mode, setpoint.force_ref_n, dt_s, &mut io);
        self.peak_force_n = io.peak_force_n;
        self.mean_force_n = io.sum_force_n / f64::from(io.inner_index.max(1));
        self.path_m = end;
        self.report = TetherReport {
            force_n: status.force_n,
            cable_length_m: status.cable_length_m,
            at_full_travel: status.at_full_travel,
            fault: status.fault,
        };
    }

    /// What the winch reports to the stack after the last tick.
    pub fn report(&self) -> TetherReport {
        self.report
    }
    /// True handle force now, N.
    pub fn handle_force_n(&self) -> f64 {
        self.plant.handle_force_n()
    }
    /// Mean and peak true force over the last tick's inner steps, N.
    pub fn tick_force_stats_n(&self) -> (f64, f64) {
        (self.mean_force_n, self.peak_force_n)
    }
    pub fn cable_length_m(&self) -> f64 {
        self.plant.cable_length_m()
    }
}
