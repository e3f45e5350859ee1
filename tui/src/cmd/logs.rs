//! Tick sinks of the command line: spoken cues printed as they come, a per-tick
//! trace for engineers, and the MCAP run log for Foxglove.

use budde_core::planning::plan::MissionPlan;
use budde_core::stack::{TickRecord, TickSink};
use budde_recorder::log::{LogContext, LogError, LogStats, McapLog};
use std::path::Path;

/// Prints each cue with its time, as the robot would speak it.
#[derive(Debug)]
pub struct CuePrinter {
    pub enabled: bool,
}

impl TickSink for CuePrinter {
    fn record(&mut self, tick: &TickRecord<'_>) {
        if !self.enabled {
            return;
        }
        for c in &tick.outputs.cues {
            println!("  {:>7.1} s  «{}»", c.t_s, c.text);
        }
    }
}

/// One line per tick: state, commands, localization against the truth, the
/// user estimate against the truth, the handle force.
#[derive(Debug)]
pub struct TracePrinter;

impl TickSink for TracePrinter {
    fn record(&mut self, tick: &TickRecord<'_>) {
        let o = tick.outputs;
        let tel = &o.telemetry;
        let mut line = format!(
            "t={:7.1} {:<13} v_ref={:5.2} ω_ref={:5.2} est=({:7.2},{:7.2},{:5.2}) q={:.2} station={:6.1} user_d={} v_dist={:5.2} v_dwa={} F={:5.2}",
            o.t_s,
            o.state.to_string(),
            o.v_ref_mps,
            o.omega_ref_rps,
            tel.pose.x_m,
            tel.pose.y_m,
            tel.pose.yaw_rad,
            tel.localization_quality,
            tel.station_m,
            tel.user_distance_m
                .map_or_else(|| "  -  ".to_string(), |d| format!("{d:5.2}")),
            tel.v_dist_mps,
            tel.v_dwa_mps
                .map_or_else(|| "  -  ".to_string(), |v| format!("{v:5.2}")),
            tel.handle_force_n,
        );
        if let Some(t) = tick.truth {
            line.push_str(&format!(
                " | truth robot=({:7.2},{:7.2},{:5.2}) v={:5.2} user=({:7.2},{:7.2}) F={:5.2} clearance={:5.2}",
                t.robot.x_m, t.robot.y_m, t.robot.yaw_rad, t.robot_speed_mps, t.user.position.x, t.user.position.y, t.handle_force_n, t.robot_clearance_m
            ));
            if let Some(p) = t.pedestrians.iter().min_by(|a, b| {
                (a.position - t.robot.position())
                    .norm()
                    .total_cmp(&(b.position - t.robot.position()).norm())
            }) {
                line.push_str(&format!(
                    " nearest person #{} at ({:.2},{:.2}) v=({:.2},{:.2})",
                    p.id, p.position.x, p.position.y, p.velocity.x, p.velocity.y
                ));
            }
        }
        println!("{line}");
        if let Some(tr) = &o.transition {
            println!(
                "         {} → {} ({:?}: {})",
                tr.from, tr.to, tr.transition, tr.reason
            );
        }
    }
}

/// The MCAP run log.
#[derive(Debug)]
pub struct RunLog(McapLog);

impl RunLog {
    pub fn as_sink(&mut self) -> &mut dyn TickSink {
        &mut self.0
    }

    pub fn finish(self) -> Result<LogStats, LogError> {
        self.0.finish()
    }
}

/// The mission plan of `prepared`, for `/scene/plan` (none when it does not build).
/// A drive's log: the run log's views, every wire's bytes with their
/// receive times, and the tick records (docs/onboard.md, "The drive log").
impl budde_onboard::wirelog::DriveLog for RunLog {
    fn wire(&mut self, wire: budde_onboard::wirelog::Wire, t_ns: u64, bytes: &[u8]) {
        self.0.log_raw(wire.topic(), wire.encoding(), bytes, t_ns);
    }

    fn tick(
        &mut self,
        t_ns: u64,
        record: &TickRecord<'_>,
        tick: &budde_onboard::wirelog::DriveTick,
    ) {
        self.0.record(record);
        if let Ok(json) = serde_json::to_vec(tick) {
            self.0.log_raw(
                budde_onboard::wirelog::DRIVE_TICK_TOPIC,
                "json",
                &json,
                t_ns,
            );
        }
    }
}

pub fn plan_of(prepared: &super::run::Prepared) -> Option<MissionPlan> {
    let b = &prepared.bundle;
    let stops: Vec<&str> = b.mission.stops.iter().map(|s| s.poi.as_str()).collect();
    MissionPlan::build(&b.site.graph, &b.mission.start, &stops).ok()
}

/// What the run's channels publish once: names, the plan and the map. The
/// MCAP log and the live view share it, so they carry the same channels.
pub fn context<'a>(
    prepared: &'a super::run::Prepared,
    plan: Option<&'a MissionPlan>,
) -> LogContext<'a> {
    LogContext {
        mission: prepared.bundle.mission.name.clone(),
        profile: prepared.profile.name.clone(),
        plan,
        map: Some(&prepared.bundle.site.map),
    }
}

/// Opens an MCAP log of a run of `prepared`, with its plan and map.
pub fn open(path: &Path, prepared: &super::run::Prepared) -> Result<RunLog, LogError> {
    let plan = plan_of(prepared);
    McapLog::create(path, context(prepared, plan.as_ref())).map(RunLog)
}
