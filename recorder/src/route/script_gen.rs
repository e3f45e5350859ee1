//! Teleop scripts from drawn edges (for re-recording the demo routes):
//! a technician's hands as a pure pursuit. The simulated robot is driven
//! along a drawn polyline by a pure-pursuit controller steering on what the
//! technician sees (the true pose; the localizer is not involved), and the
//! 10 Hz (v, ω) commands it sends, quantized as a joystick's, become the
//! script. The same seed replays the same drive bit for bit, so
//! `budde record --script` of the script records what the pursuit drove.

use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::routes::{CueAnnotation, Environment, RouteEdge, RouteGraph};

use super::RecorderError;
use super::polyline::closest_on_segment;
use super::sim_drive::{DRIVE_DT_S, SimSite, SimTeleop};
use super::teleop::{
    ScriptCue, ScriptCueKind, ScriptEnd, ScriptEnvironment, ScriptStart, TeleopCommand,
    TeleopScript,
};
use budde_core::planning::routes::CueKind;

/// How the pursuit drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PursuitParams {
    /// Look-ahead distance along the polyline, m.
    pub lookahead_m: f64,
    /// Cruise speed on straight stretches, m/s.
    pub cruise_mps: f64,
    /// Speed is at most this × the distance left (a gentle stop), 1/s.
    pub stop_gain_per_s: f64,
    /// The drive ends this close to the polyline's end, m.
    pub end_tolerance_m: f64,
    /// Joystick resolution of v and ω (m/s, rad/s).
    pub quantum: f64,
    /// A drive longer than this many ticks is abandoned (the robot is stuck).
    pub max_ticks: usize,
}

impl Default for PursuitParams {
    fn default() -> Self {
        Self {
            lookahead_m: 1.0,
            cruise_mps: 0.8,
            stop_gain_per_s: 0.8,
            end_tolerance_m: 0.1,
            quantum: 0.01,
            max_ticks: 6000,
        }
    }
}

/// A polyline with its stations (also the guided pilot's, `pilot.rs`).
#[derive(Debug, Clone)]
pub(crate) struct Path {
    points: Vec<Vec2>,
    stations_m: Vec<f64>,
}

impl Path {
    pub(crate) fn new(points: &[Vec2]) -> Self {
        let mut stations_m = vec![0.0];
        for w in points.windows(2) {
            let last = stations_m.last().copied().unwrap_or(0.0);
            stations_m.push(last + (w[1] - w[0]).norm());
        }
        Self {
            points: points.to_vec(),
            stations_m,
        }
    }

    pub(crate) fn length_m(&self) -> f64 {
        self.stations_m.last().copied().unwrap_or(0.0)
    }

    pub(crate) fn point_at(&self, station_m: f64) -> Vec2 {
        let s = station_m.clamp(0.0, self.length_m());
        for (i, w) in self.points.windows(2).enumerate() {
            let (s0, s1) = (self.stations_m[i], self.stations_m[i + 1]);
            if s <= s1 && s1 > s0 {
                return w[0] + (w[1] - w[0]) * ((s - s0) / (s1 - s0));
            }
        }
        self.points.last().copied().unwrap_or_else(Vec2::zeros)
    }

    /// Station of the closest point within [from − 1, from + 3] m (the drive
    /// only moves on, and a corridor's far side must not capture it).
    pub(crate) fn project(&self, p: Vec2, from_m: f64) -> f64 {
        let mut best = (f64::INFINITY, from_m);
        for (i, w) in self.points.windows(2).enumerate() {
            let (s0, s1) = (self.stations_m[i], self.stations_m[i + 1]);
            if s1 < from_m - 1.0 || s0 > from_m + 3.0 {
                continue;
            }
            let (q, _) = closest_on_segment(p, w[0], w[1]);
            let d = (q - p).norm();
            if d < best.0 {
                best = (d, s0 + (q - w[0]).norm());
            }
        }
        best.1.max(from_m)
    }
}

fn quantize(x: f64, q: f64) -> f64 {
    // Rounded to the joystick's resolution; printed and parsed back exactly
    // (Rust prints the shortest representation that round-trips).
    let r = ((x / q).round() * q * 1e6).round() / 1e6;
    // No "-0.0" in the scripts.
    if r == 0.0 { 0.0 } else { r }
}

fn script_cue(c: &CueAnnotation) -> ScriptCue {
    ScriptCue {
        kind: match c.kind {
            CueKind::Door => ScriptCueKind::Door,
            CueKind::Stairs => ScriptCueKind::Stairs,
            CueKind::Crossing => ScriptCueKind::Crossing,
        },
        text: c.text.clone(),
    }
}

/// Drives the simulated robot along `edge` of `graph` from its start node and
/// returns the joystick commands as a script that ends by snapping to the
/// edge's end node. `seed` must be the one the script is recorded with.
pub fn script_for_edge(
    site: &SimSite,
    graph: &RouteGraph,
    edge: &RouteEdge,
    seed: u64,
    params: &PursuitParams,
) -> Result<TeleopScript, RecorderError> {
    let start = graph
        .node_by_id(edge.start_id)
        .ok_or(RecorderError::UnknownNode { id: edge.start_id })?;
    let mut points = edge.polyline.clone();
    // The drive starts on the node exactly (the polyline may end within 5 cm).
    if let Some(first) = points.first_mut() {
        *first = start.position;
    }
    let path = Path::new(&points);
    if points.len() < 2 || path.length_m() <= params.end_tolerance_m {
        return Err(RecorderError::TooShort {
            accepted: points.len(),
            length_m: path.length_m(),
        });
    }
    let d0 = points[1] - points[0];
    let start_yaw_rad = quantize(d0.y.atan2(d0.x), 1e-4);
    let start_pose = Pose2::new(start.position.x, start.position.y, start_yaw_rad);
    let mut teleop = SimTeleop::new(site, start_pose, seed, 0.0)?;
    let mut cues: Vec<CueAnnotation> = edge.cues();
    cues.sort_by(|a, b| a.station_m.total_cmp(&b.station_m));
    let mut cues = cues.into_iter().peekable();
    let mut ticks: Vec<(f64, f64, Option<ScriptCue>)> = Vec::new();
    let mut station_m = 0.0;
    let mut pose = start_pose;
    for _ in 0..params.max_ticks {
        station_m = path.project(pose.position(), station_m);
        let left_m = path.length_m() - station_m;
        if left_m <= params.end_tolerance_m {
            break;
        }
        let target = path.point_at(station_m + params.lookahead_m);
        let local = pose.inverse_transform_point(target);
        let alpha = local.y.atan2(local.x);
        let v = (params.cruise_mps * alpha.cos().max(0.3))
            .min(params.stop_gain_per_s * left_m)
            .max(0.1);
        let ld = local.norm().max(0.3);
        let omega = (2.0 * v * alpha.sin() / ld).clamp(-1.0, 1.0);
        let (v, omega) = (quantize(v, params.quantum), quantize(omega, params.quantum));
        let cue = cues
            .next_if(|c| c.station_m <= station_m)
            .map(|c| script_cue(&c));
        ticks.push((v, omega, cue));
        let d = teleop.drive(v, omega, DRIVE_DT_S);
        if d.collided {
            return Err(RecorderError::Simulation(format!(
                "edge {}: the pursuit hit something at ({:.2}, {:.2}) m",
                edge.id, d.truth.x_m, d.truth.y_m
            )));
        }
        pose = d.truth;
    }
    if path.length_m() - station_m > params.end_tolerance_m {
        return Err(RecorderError::Simulation(format!(
            "edge {}: the pursuit did not reach the end in {} ticks",
            edge.id, params.max_ticks
        )));
    }
    // Cues past the last tick (at the very end) go on the last command.
    let late: Vec<ScriptCue> = cues.map(|c| script_cue(&c)).collect();
    let mut commands: Vec<TeleopCommand> = Vec::new();
    for (v, omega, cue) in ticks {
        match commands.last_mut() {
            Some(last) if cue.is_none() && last.v_mps == v && last.omega_rps == omega => {
                last.duration_s = quantize(last.duration_s + DRIVE_DT_S, DRIVE_DT_S);
            }
            _ => commands.push(TeleopCommand {
                duration_s: DRIVE_DT_S,
                v_mps: v,
                omega_rps: omega,
                cue,
            }),
        }
    }
    if let (Some(last), Some(cue)) = (commands.last_mut(), late.into_iter().next()) {
        last.cue.get_or_insert(cue);
    }
    let environment = match edge_environment(edge) {
        Environment::Outdoor => ScriptEnvironment::Outdoor,
        Environment::Indoor => ScriptEnvironment::Indoor,
    };
    Ok(TeleopScript {
        start: ScriptStart::NodeId(edge.start_id),
        start_yaw_rad,
        end: ScriptEnd::Snap,
        two_way: false,
        environment,
        commands,
    })
}

fn edge_environment(edge: &RouteEdge) -> Environment {
    edge.environment().unwrap_or(Environment::Indoor)
}
