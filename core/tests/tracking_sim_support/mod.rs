//! Harness of the tracking scenarios through the simulated LiDAR (docs/design.md §4.5,
//! §4.6, §5): a `SimWorld` in the demo world steps the robot along a straight
//! stretch (or keeps it standing) with the user on the tether; every scan goes
//! through the real `Stack::tick` (perception → localization → tracking → user
//! selection, exactly the stack's chain), and the tracks it reports are scored
//! against the ground truth with `run::RunTrackingScorer` (CLEAR MOT within
//! 10 m, 0.5 m gate).
//!
//! The stack's own commands are not applied: a scripted driver (the
//! technician's hands) sets the speed and holds the line on the true pose, so
//! a scenario's speed profile is what the issue names. The stack gets only
//! `SimWorld::sense()`; the truth is taken at the scan and used only to score.
#![allow(dead_code, clippy::unwrap_used)] // each test file uses a subset; tests panic on bad fixtures

use std::path::PathBuf;
use std::sync::Arc;

use budde_core::config::validate::Validator;
use budde_core::config::{Mission, Profile, Robot};
use budde_core::control::TetherMode;
use budde_core::geom::{Pose2, Vec2};
use budde_core::localization::Datum;
use budde_core::planning::routes::RouteGraph;
use budde_core::run::RunTrackingScorer;
use budde_core::run::track_score::{
    USER_TRUTH_ID, reported_hypotheses, selected_track, truth_people,
};
use budde_core::sim::{CrowdConfig, SimScenario, SimWorld, WorldConfig};
use budde_core::stack::{SiteMaps, Stack, TetherSetpoint, TrackView};
use budde_core::tracking::{ScoreParams, TrackingScorer, TrackingScores};

mod diag;
mod visibility;

use diag::{Diag, diagnose};
pub use visibility::hidden_people;

pub const DT_S: f64 = 0.1;
/// The driver's speed reduction per metre the user lags beyond d0, 1/s.
const DRIVER_DISTANCE_GAIN: f64 = 1.0;

/// The demo site, loaded once per test.
pub struct Site {
    pub robot: Robot,
    pub profile: Profile,
    pub maps: SiteMaps,
    pub world: WorldConfig,
    pub datum: Option<Datum>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The robot, the blind profile, the maps and the world of `niguarda`.
pub fn niguarda() -> Site {
    let mut v = Validator::default();
    let b = v
        .load_mission(&root().join("missions/sites/niguarda/entrance-to-cardiology.toml"))
        .expect("the bundled mission is valid");
    let world = WorldConfig::load(b.site.world_path.as_ref().expect("world")).expect("world");
    let maps = SiteMaps::new(b.site.map.clone(), b.site.localization_map.as_ref()).expect("maps");
    Site {
        robot: Arc::unwrap_or_clone(b.robot),
        profile: Arc::unwrap_or_clone(b.profile),
        maps,
        world,
        datum: b.site.site.gnss_datum,
    }
}

/// How the scripted driver moves the robot.
#[derive(Debug, Clone, Copy)]
pub enum Drive {
    /// Standing, tether reel held.
    Standing,
    /// Along the start heading: ramp to the profile's speed over `ramp_s`, then
    /// `mean ± amplitude` with period `period_s`.
    Straight {
        mean_mps: f64,
        amplitude_mps: f64,
        period_s: f64,
        ramp_s: f64,
    },
}

impl Drive {
    /// The robot's profile for the paper's walk: 1.1–1.5 m/s, which with the
    /// driver's slowing for the lagging user gives the user 1.0–1.3 m/s.
    pub fn paper_walk() -> Drive {
        Drive::Straight {
            mean_mps: 1.3,
            amplitude_mps: 0.2,
            period_s: 20.0,
            ramp_s: 3.0,
        }
    }

    fn speed_mps(&self, t_s: f64) -> f64 {
        match *self {
            Drive::Standing => 0.0,
            Drive::Straight {
                mean_mps,
                amplitude_mps,
                period_s,
                ramp_s,
            } => {
                let v = mean_mps + amplitude_mps * (std::f64::consts::TAU * t_s / period_s).sin();
                v * (t_s / ramp_s.max(1e-6)).min(1.0)
            }
        }
    }
}

/// One scenario.
pub struct Scenario {
    pub start: Pose2,
    pub drive: Drive,
    pub duration_s: f64,
    pub sim: SimScenario,
    /// Replaces the world's crowd (`None`: the world file's, scaled by the level).
    pub crowd: Option<CrowdConfig>,
}

/// What the stack reported on one tick (for the determinism check).
#[derive(Debug, Clone, PartialEq)]
pub struct TickTracks {
    pub t_s: f64,
    pub tracks: Vec<TrackView>,
}

/// What a scenario measured.
pub struct Outcome {
    /// CLEAR MOT over everybody within 10 m (what the run summary reports).
    pub scores: TrackingScores,
    /// CLEAR MOT over the people the RS16 can see: those hidden behind others
    /// or walls (see [`hidden_people`]) are "don't care" objects.
    pub visible_scores: TrackingScores,
    /// Person-ticks within 10 m hidden from the sensor.
    pub hidden_person_ticks: u64,
    pub log: Vec<TickTracks>,
    /// Per tick: whether the selected track was within 0.5 m of the true user.
    pub user_selected: Vec<bool>,
    /// Largest distance between the stack's localized pose and the truth, m.
    pub max_pose_error_m: f64,
    /// Pedestrians alive at the end of the run.
    pub pedestrians_at_end: usize,
    /// Person-ticks within 10 m of the robot per tick, mean.
    pub mean_people_in_range: f64,
    /// The user's true speed, mean over the run after the first 5 s, m/s.
    pub user_mean_speed_mps: f64,
    /// Slowest and fastest 1 s average of the user's true speed after 5 s, m/s.
    pub user_speed_range_mps: (f64, f64),
}

/// A one-edge route graph from `start` along its heading, and a mission on it,
/// so that the stack's localizer starts where the robot stands.
fn stretch_stack(site: &Site, start: Pose2, length_m: f64) -> Stack {
    let heading = Vec2::new(start.yaw_rad.cos(), start.yaw_rad.sin());
    let (a, b) = (start.position(), start.position() + heading * length_m);
    let mut graph = RouteGraph::new("stretch");
    graph.add_node(1, a, Some("stretch-start")).unwrap();
    graph.add_node(2, b, Some("stretch-end")).unwrap();
    graph
        .add_edge(10, 1, 2, vec![a, b], serde_json::Map::new())
        .unwrap();
    let mission: Mission = toml::from_str(
        r#"
name = "tracking-stretch"
site = "site.toml"
robot = "yape.toml"
profile = "blind.toml"
start = "stretch-start"
[[stops]]
poi = "stretch-end"
"#,
    )
    .unwrap();
    Stack::new(
        &mission,
        &graph,
        &site.maps,
        &site.robot,
        &site.profile,
        site.datum,
    )
    .unwrap()
}

/// Runs a scenario and scores it.
pub fn run(site: &Site, sc: &Scenario) -> Outcome {
    let mut stack = stretch_stack(site, sc.start, 120.0);
    let mut sim = SimWorld::from_config(
        &site.world,
        &site.robot,
        &site.profile,
        sc.start,
        &sc.sim,
        site.datum,
    )
    .unwrap();
    if let Some(crowd) = &sc.crowd {
        sim.set_crowd(crowd);
    }
    let mut scorer = RunTrackingScorer::default();
    let mut visible_scorer = TrackingScorer::new(ScoreParams::default());
    let mut hidden_person_ticks = 0u64;
    let mut diag = Diag::default();
    let mut log = Vec::new();
    let mut user_selected = Vec::new();
    let mut max_pose_error_m: f64 = 0.0;
    let mut in_range_sum = 0usize;
    let mut user_positions = Vec::with_capacity(1024);
    let ticks = (sc.duration_s / DT_S).round() as usize;
    let line_origin = sc.start.position();
    let heading = Vec2::new(sc.start.yaw_rad.cos(), sc.start.yaw_rad.sin());
    let left = Vec2::new(-heading.y, heading.x);
    for _ in 0..ticks {
        let inputs = sim.sense();
        let truth = sim.truth();
        user_positions.push(truth.user.position);
        let out = stack.tick(&inputs, DT_S);
        scorer.add_tick(&out.telemetry.tracks, &truth);
        let hidden = hidden_people(sim.world(), &truth, site.robot.lidar.x_m);
        hidden_person_ticks += hidden
            .iter()
            .filter(|id| {
                truth_people(&truth).iter().any(|p| {
                    p.truth_id == **id && (p.position - truth.robot.position()).norm() <= 10.0
                })
            })
            .count() as u64;
        if std::env::var_os("TRACKING_SIM_DIAG").is_some() {
            diagnose(&inputs, &truth, &hidden, &out.telemetry.tracks, &mut diag);
        }
        visible_scorer.add_frame_ignoring(
            &truth.robot,
            &truth_people(&truth),
            Some(USER_TRUTH_ID),
            &reported_hypotheses(&out.telemetry.tracks),
            selected_track(&out.telemetry.tracks),
            &hidden,
        );
        let sel = out.telemetry.tracks.iter().find(|t| t.is_user);
        let ok = sel.is_some_and(|t| (t.position - truth.user.position).norm() <= 0.5);
        user_selected.push(ok);
        if !ok && std::env::var_os("TRACKING_SIM_DEBUG").is_some() {
            let local = |p: Vec2| truth.robot.inverse_transform_point(p);
            eprintln!(
                "t {:.1}: selected {:?}, user at {:?} (robot frame), others {:?}, tracks {:?}",
                inputs.t_s,
                sel.map(|t| (t.id, local(t.position))),
                local(truth.user.position),
                truth
                    .pedestrians
                    .iter()
                    .map(|p| local(p.position))
                    .collect::<Vec<_>>(),
                out.telemetry
                    .tracks
                    .iter()
                    .map(|t| (t.id, t.confirmed, local(t.position)))
                    .collect::<Vec<_>>()
            );
        }
        max_pose_error_m =
            max_pose_error_m.max((out.telemetry.pose.position() - truth.robot.position()).norm());
        in_range_sum += std::iter::once(&truth.user)
            .chain(&truth.pedestrians)
            .filter(|p| (p.position - truth.robot.position()).norm() <= 10.0)
            .count();
        log.push(TickTracks {
            t_s: out.t_s,
            tracks: out.telemetry.tracks.clone(),
        });

        // The scripted driver: the speed profile, slowed when the user lags
        // beyond d0 (the distance controller's job, done here on the true
        // distance so the scenario's speeds do not depend on what is scored),
        // and a line-keeping yaw rate on the true pose.
        let behind_m = (truth.robot.position() - truth.user.position).dot(&heading);
        let v = (sc.drive.speed_mps(inputs.t_s)
            - DRIVER_DISTANCE_GAIN * (behind_m - site.profile.d0_m).max(0.0))
        .max(0.0);
        let offset_m = (truth.robot.position() - line_origin).dot(&left);
        let yaw_err = budde_core::geom::wrap_angle(truth.robot.yaw_rad - sc.start.yaw_rad);
        let omega = if v > 0.05 {
            (-0.5 * offset_m - 1.5 * yaw_err).clamp(-0.3, 0.3)
        } else {
            0.0
        };
        let mode = if v > 0.05 || truth.robot_speed_mps.abs() > 0.05 {
            TetherMode::Normal
        } else {
            TetherMode::Stop
        };
        sim.command(
            v,
            omega,
            TetherSetpoint {
                mode,
                force_ref_n: site.profile.force_ref_n,
            },
        );
        sim.step(DT_S);
    }
    if std::env::var_os("TRACKING_SIM_DIAG").is_some() {
        eprintln!("{diag:?}");
    }
    // 1 s averages of the user's speed from 5 s on (10 ticks a second).
    let after = user_positions.get(50..).unwrap_or(&[]);
    let window: Vec<f64> = after.windows(11).map(|w| (w[10] - w[0]).norm()).collect();
    let user_speed_range_mps = window
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    let user_mean_speed_mps = if after.len() > 1 {
        after.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>()
            / (DT_S * (after.len() - 1) as f64)
    } else {
        0.0
    };
    Outcome {
        user_mean_speed_mps,
        user_speed_range_mps,
        scores: *scorer.scores(),
        visible_scores: *visible_scorer.scores(),
        hidden_person_ticks,
        log,
        user_selected,
        max_pose_error_m,
        pedestrians_at_end: sim.crowd().people.len(),
        mean_people_in_range: in_range_sum as f64 / ticks.max(1) as f64,
    }
}

/// One line of the measured numbers (printed with `--nocapture`).
pub fn report(name: &str, seed: u64, o: &Outcome) {
    let s = &o.scores;
    let v = &o.visible_scores;
    eprintln!(
        "{name} seed {seed}: visible people only: MOTA {:.4}, MOTP {:.3} m, GT {} FN {} FP {} IDSW {} \
         (hidden person-ticks in 10 m: {})",
        v.mota().unwrap_or(f64::NAN),
        v.motp_m().unwrap_or(f64::NAN),
        v.gt,
        v.false_negatives,
        v.false_positives,
        v.id_switches,
        o.hidden_person_ticks,
    );
    eprintln!(
        "{name} seed {seed}: user selected {:.4} ({} / {} ticks), user-ID switches {}, \
         MOTA {:.4}, MOTP {:.3} m, GT {} FN {} FP {} IDSW {}, people in 10 m {:.1}, \
         max pose error {:.3} m, user speed mean {:.2} m/s (1 s averages {:.2}–{:.2})",
        s.user_selected_share().unwrap_or(f64::NAN),
        s.user_selected_ticks,
        s.user_ticks,
        s.user_id_switches,
        s.mota().unwrap_or(f64::NAN),
        s.motp_m().unwrap_or(f64::NAN),
        s.gt,
        s.false_negatives,
        s.false_positives,
        s.id_switches,
        o.mean_people_in_range,
        o.max_pose_error_m,
        o.user_mean_speed_mps,
        o.user_speed_range_mps.0,
        o.user_speed_range_mps.1,
    );
}
