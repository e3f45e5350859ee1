//! A guided recording (docs/site-setup.md, "Recording routes"): the built-in
//! pilot drives the simulated robot from one POI to another through the
//! technician's waypoints, as a technician's hand on the joystick would,
//! closed loop on the *localized* pose (what the technician's screen shows),
//! never on the truth. What it records is what the localizer saw, and the
//! recording ends on its node because the pilot stops there.
//!
//! Before driving, the straight legs between the waypoints are checked
//! against the site's map with the robot's footprint: a leg through a wall
//! is refused with its place, so the technician adds a waypoint instead of
//! finding out from a collision.

use budde_core::config::validate::check_pose;
use budde_core::geom::{Pose2, Vec2, wrap_angle};
use budde_core::map::OccupancyGrid;
use budde_core::planning::routes::{Environment, RouteGraph};
use serde_json::Value;

use super::script_gen::Path;
use super::sim_drive::{DRIVE_DT_S, DrivenPose, SimSite, SimTeleop};
use super::{EndPoint, RecordedRoute, RecorderError, RecorderParams, RecordingSession, StartPoint};

/// How the pilot drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PilotParams {
    /// Look-ahead along the waypoint polyline, m: short, so the pilot keeps
    /// to the legs through doors instead of cutting the corners before them.
    pub lookahead_m: f64,
    /// Speed on straight stretches, m/s.
    pub cruise_mps: f64,
    /// Speed at most this × the distance left, 1/s (a gentle stop on the node).
    pub stop_gain_per_s: f64,
    /// Slowest forward speed while driving, m/s.
    pub creep_mps: f64,
    /// Above this heading error the pilot turns on the spot, rad.
    pub turn_in_place_rad: f64,
    /// Largest yaw rate, rad/s.
    pub max_yaw_rate_rps: f64,
    /// The drive ends this close to the last waypoint, m.
    pub end_tolerance_m: f64,
    /// Spacing of the footprint checks along each leg, m.
    pub check_step_m: f64,
}

impl Default for PilotParams {
    fn default() -> Self {
        Self {
            lookahead_m: 0.5,
            cruise_mps: 0.5,
            stop_gain_per_s: 0.8,
            creep_mps: 0.08,
            turn_in_place_rad: 0.7,
            max_yaw_rate_rps: 0.8,
            end_tolerance_m: 0.08,
            check_step_m: 0.05,
        }
    }
}

/// What to record: from a POI, through waypoints, to a POI.
#[derive(Debug, Clone, PartialEq)]
pub struct GuidedRoute {
    pub from: String,
    pub to: String,
    /// Waypoints in the map frame, m, in driving order.
    pub via: Vec<Vec2>,
    pub two_way: bool,
    pub environment: Environment,
}

/// Waypoints written `"X,Y;X,Y"` in metres (`--via`, and the TUI's guided
/// recording); empty parts are skipped, so `""` is no waypoint.
pub fn parse_via(text: &str) -> Result<Vec<Vec2>, String> {
    text.split(';')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .map(|p| {
            let n: Option<Vec<f64>> = p.split(',').map(|x| x.trim().parse().ok()).collect();
            match n.as_deref() {
                Some([x, y]) if x.is_finite() && y.is_finite() => Ok(Vec2::new(*x, *y)),
                _ => Err(format!("`{p}` in the waypoints is not X,Y")),
            }
        })
        .collect()
}

/// The POI's position and its `yaw_deg`, if the technician gave one.
fn poi(graph: &RouteGraph, name: &str) -> Result<(u64, Vec2, Option<f64>), RecorderError> {
    let node = graph
        .node_by_name(name)
        .ok_or_else(|| RecorderError::UnknownPoi {
            name: name.to_string(),
        })?;
    let yaw = node
        .properties
        .get("metadata")
        .and_then(|m| m.get("yaw_deg"))
        .and_then(Value::as_f64)
        .filter(|y| y.is_finite())
        .map(f64::to_radians);
    Ok((node.id, node.position, yaw))
}

/// Checks each straight leg of `points` with the footprint (no margin: the
/// validator applies the site's margin to what was recorded).
pub fn check_legs(
    map: &OccupancyGrid,
    points: &[Vec2],
    length_m: f64,
    width_m: f64,
    step_m: f64,
) -> Result<(), RecorderError> {
    for (i, w) in points.windows(2).enumerate() {
        let d = w[1] - w[0];
        let len = d.norm();
        if len <= f64::EPSILON {
            continue;
        }
        let heading = d.y.atan2(d.x);
        let n = (len / step_m.max(0.01)).ceil().min(1e6) as usize;
        for k in 0..=n {
            let at = w[0] + d * (k as f64 / n.max(1) as f64);
            if let Some((cell_at, cell)) = check_pose(map, at, heading, length_m, width_m, 0.0) {
                return Err(RecorderError::Simulation(format!(
                    "leg {} of the way, ({:.2}, {:.2}) → ({:.2}, {:.2}) m: the robot's footprint at ({:.2}, {:.2}) m covers {cell} at ({:.2}, {:.2}) m; add a --via waypoint to go around it",
                    i + 1,
                    w[0].x,
                    w[0].y,
                    w[1].x,
                    w[1].y,
                    at.x,
                    at.y,
                    cell_at.x,
                    cell_at.y
                )));
            }
        }
    }
    Ok(())
}

/// One tick's joystick command towards the polyline, from the localized pose.
fn steer(path: &Path, pose: Pose2, station_m: f64, p: &PilotParams) -> (f64, f64) {
    let left_m = path.length_m() - station_m;
    let target = path.point_at(station_m + p.lookahead_m);
    let local = pose.inverse_transform_point(target);
    let alpha = local.y.atan2(local.x);
    if alpha.abs() > p.turn_in_place_rad {
        let omega = (1.2 * alpha).clamp(-p.max_yaw_rate_rps, p.max_yaw_rate_rps);
        return (0.0, omega);
    }
    let v = (p.cruise_mps * alpha.cos())
        .min(p.stop_gain_per_s * left_m)
        .max(p.creep_mps);
    let ld = local.norm().max(0.2);
    let omega = (2.0 * v * alpha.sin() / ld).clamp(-p.max_yaw_rate_rps, p.max_yaw_rate_rps);
    (v, omega)
}

/// Drives `route` in the simulator and records the localized poses into a
/// session on `routes` (journaled); returns the finished route, ready to
/// commit, and the drive's ticks. A drive that fails removes its journal:
/// there is nothing in it worth recovering.
pub fn record_guided(
    site: &SimSite,
    routes: &std::path::Path,
    route: &GuidedRoute,
    seed: u64,
    recorded_at: String,
    map_sha256: String,
    params: &PilotParams,
) -> Result<(RecordedRoute, Vec<DrivenPose>), RecorderError> {
    let mut drive = GuidedDrive::start(site, routes, route, seed, params)?;
    while drive.step()? == GuidedStep::Driving {}
    drive.finish(recorded_at, map_sha256)
}

/// What one [`GuidedDrive::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuidedStep {
    /// One more tick driven.
    Driving,
    /// The robot stands on the last POI: [`GuidedDrive::finish`] it.
    Arrived,
}

/// A guided recording in progress, one tick at a time: [`record_guided`]
/// runs it to the end, the TUI steps it a few ticks per frame to show the
/// drive. Every error (a collision, the end not reached, the journal) removes
/// the journal, as [`record_guided`] does.
#[derive(Debug)]
pub struct GuidedDrive {
    teleop: SimTeleop,
    session: RecordingSession,
    path: Path,
    route: GuidedRoute,
    params: PilotParams,
    ticks: Vec<DrivenPose>,
    /// Long enough for a slow drive with every turn made on the spot.
    max_ticks: usize,
    steps: usize,
    station_m: f64,
    pose: Pose2,
    end: Vec2,
    arrived: bool,
}

impl GuidedDrive {
    /// Checks the route (both POIs known and distinct, every leg clear of
    /// the walls), puts the simulated robot on the first POI and starts the
    /// journaled session on `routes`. Nothing is written if this fails.
    pub fn start(
        site: &SimSite,
        routes: &std::path::Path,
        route: &GuidedRoute,
        seed: u64,
        params: &PilotParams,
    ) -> Result<Self, RecorderError> {
        let graph = RouteGraph::load(routes)?;
        let (_, from_at, from_yaw) = poi(&graph, &route.from)?;
        let (_, to_at, _) = poi(&graph, &route.to)?;
        if route.from == route.to {
            return Err(RecorderError::Simulation(format!(
                "--from and --to are both `{}`: a route joins two POIs",
                route.from
            )));
        }
        let mut points = vec![from_at];
        points.extend(route.via.iter().copied());
        points.push(to_at);
        let footprint = &site.robot.footprint;
        check_legs(
            &site.maps.navigability,
            &points,
            footprint.length_m,
            footprint.width_m,
            params.check_step_m,
        )?;
        let path = Path::new(&points);
        let first = points[1] - points[0];
        let start_yaw = from_yaw.unwrap_or_else(|| first.y.atan2(first.x));
        let start = Pose2::new(from_at.x, from_at.y, wrap_angle(start_yaw));
        let teleop = SimTeleop::new(site, start, seed, 0.0)?;
        let session = RecordingSession::start(
            routes,
            RecorderParams::default(),
            StartPoint::ExistingPoi(route.from.clone()),
        )?;
        let max_ticks =
            ((path.length_m() / params.creep_mps.max(0.01)) / DRIVE_DT_S) as usize + 3000;
        let mut drive = Self {
            ticks: vec![teleop.last()],
            teleop,
            session,
            end: path.point_at(path.length_m()),
            path,
            route: route.clone(),
            params: *params,
            max_ticks,
            steps: 0,
            station_m: 0.0,
            pose: start,
            arrived: false,
        };
        let begun = drive
            .session
            .set_environment(route.environment)
            .and_then(|()| drive.session.push_pose(0.0, start, 1.0));
        if let Err(e) = begun {
            drive.abandon();
            return Err(e);
        }
        Ok(drive)
    }

    /// Drives one tick towards the last POI, or tells that it is there.
    pub fn step(&mut self) -> Result<GuidedStep, RecorderError> {
        let stepped = self.step_inner();
        if stepped.is_err() {
            self.remove_journal();
        }
        stepped
    }

    fn step_inner(&mut self) -> Result<GuidedStep, RecorderError> {
        if self.arrived {
            return Ok(GuidedStep::Arrived);
        }
        if self.steps >= self.max_ticks {
            return Err(RecorderError::Simulation(format!(
                "the pilot did not reach `{}` in {} ticks (it stopped {:.2} m short)",
                self.route.to,
                self.max_ticks,
                (self.pose.position() - self.end).norm()
            )));
        }
        self.steps += 1;
        let (path, p) = (&self.path, &self.params);
        self.station_m = path.project(self.pose.position(), self.station_m);
        if path.length_m() - self.station_m <= p.end_tolerance_m
            || (self.pose.position() - self.end).norm() <= p.end_tolerance_m
        {
            self.arrived = true;
            return Ok(GuidedStep::Arrived);
        }
        let (v, omega) = steer(path, self.pose, self.station_m, p);
        let d = self.teleop.drive(v, omega, DRIVE_DT_S);
        if d.collided {
            return Err(RecorderError::Simulation(format!(
                "the pilot hit something at ({:.2}, {:.2}) m, t = {:.1} s; add --via waypoints to keep it off the walls",
                d.truth.x_m, d.truth.y_m, d.t_s
            )));
        }
        self.session.push_pose(d.t_s, d.pose, d.quality)?;
        self.pose = d.pose;
        self.ticks.push(d);
        Ok(GuidedStep::Driving)
    }

    /// The finished route, ready to commit, and the drive's ticks; only once
    /// [`step`](Self::step) said [`GuidedStep::Arrived`].
    pub fn finish(
        mut self,
        recorded_at: String,
        map_sha256: String,
    ) -> Result<(RecordedRoute, Vec<DrivenPose>), RecorderError> {
        if !self.arrived {
            self.abandon();
            return Err(RecorderError::Simulation(format!(
                "the pilot has not reached `{}` yet",
                self.route.to
            )));
        }
        let finished = self.session.finish(
            EndPoint::NewPoi(self.route.to.clone()),
            self.route.two_way,
            recorded_at,
            map_sha256,
        );
        match finished {
            Ok(r) => Ok((r, std::mem::take(&mut self.ticks))),
            Err(e) => {
                self.remove_journal();
                Err(e)
            }
        }
    }

    /// Stops the drive and removes its journal (nothing is recorded).
    pub fn abandon(&mut self) {
        self.arrived = false;
        self.remove_journal();
    }

    fn remove_journal(&self) {
        if let Some(journal) = self.session.journal_path() {
            let _ = std::fs::remove_file(journal);
        }
    }

    /// What is being driven.
    pub fn route(&self) -> &GuidedRoute {
        &self.route
    }

    /// How far along the waypoint polyline the robot is, and its length, m.
    pub fn progress_m(&self) -> (f64, f64) {
        (self.station_m, self.path.length_m())
    }

    /// The drive so far, one entry per tick (the localized pose, its quality
    /// and the truth).
    pub fn ticks(&self) -> &[DrivenPose] {
        &self.ticks
    }

    /// The session the poses go into (what will become the edge).
    pub fn session(&self) -> &RecordingSession {
        &self.session
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;

    #[test]
    fn a_leg_through_a_wall_is_refused_at_the_wall() {
        // A 10 × 4 m free map with a wall across x = 5.0 .. 5.1.
        let mut g = OccupancyGrid::filled(200, 80, 0.05, Pose2::new(0.0, 0.0, 0.0), 0);
        for y in 0..80 {
            g.set(100, y, 100);
            g.set(101, y, 100);
        }
        let err = check_legs(
            &g,
            &[Vec2::new(1.0, 2.0), Vec2::new(9.0, 2.0)],
            0.6,
            0.6,
            0.05,
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("(5.03, "), "{err}");
        assert!(
            check_legs(
                &g,
                &[Vec2::new(1.0, 2.0), Vec2::new(4.6, 2.0)],
                0.6,
                0.6,
                0.05
            )
            .is_ok()
        );
    }

    #[test]
    fn waypoints_are_parsed_and_bad_ones_named() {
        assert_eq!(
            parse_via(" 12.5,1.5 ; 3,-4;").unwrap(),
            vec![Vec2::new(12.5, 1.5), Vec2::new(3.0, -4.0)]
        );
        assert!(parse_via("").unwrap().is_empty());
        let e = parse_via("1,2;3").unwrap_err();
        assert!(e.contains("`3`"), "{e}");
        assert!(parse_via("1,nan").is_err());
    }

    #[test]
    fn the_pilot_turns_on_the_spot_when_the_way_is_behind_it() {
        let path = Path::new(&[Vec2::new(0.0, 0.0), Vec2::new(5.0, 0.0)]);
        let p = PilotParams::default();
        let (v, omega) = steer(&path, Pose2::new(0.0, 0.0, std::f64::consts::PI), 0.0, &p);
        assert_eq!(v, 0.0);
        assert!(omega.abs() > 0.5);
        let (v, omega) = steer(&path, Pose2::new(0.0, 0.0, 0.0), 0.0, &p);
        assert!((v - p.cruise_mps).abs() < 1e-12 && omega.abs() < 1e-12);
    }
}
