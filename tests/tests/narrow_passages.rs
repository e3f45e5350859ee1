//! Narrow passages under the clearance rule (`docs/clearance.md`): a test
//! world built here, in memory (a 3.5 m corridor with the route 0.40 m from
//! its wall, a 90° turn through a 0.90 m doorway into a room, a 1.2 m
//! corridor out of it), driven end to end through the real stack and the
//! simulator (the map extruded into walls) with both bundled user profiles,
//! and measured by the route validator.

use budde_core::config::validate::{GAP_STEP_M, Validator, check_edge, narrowest_gap};
use budde_core::config::{Mission, Profile, Robot, Stop};
use budde_core::geom::{Pose2, Vec2};
use budde_core::map::OccupancyGrid;
use budde_core::planning::routes::{RouteEdge, RouteGraph};
use budde_core::run::{DryRun, Outcome, RunConfig};
use budde_core::sim::{CrowdLevel, SimScenario};
use budde_core::stack::SiteMaps;
use budde_tests::project_root;
use std::sync::Arc;

const RES_M: f64 = 0.05;
/// The doorway's clear width, between the jambs' faces.
const DOOR_M: f64 = 0.90;
const DOOR_X_M: f64 = 14.0;
/// The narrow corridor's clear width.
const NARROW_M: f64 = 1.2;
const NARROW_Y_M: f64 = 7.0;

/// Whether a point is free: the corridor (0 < y < 3.5), the doorway in the
/// 0.2 m wall above it, the room (3.7 < y < 9) and the 1.2 m corridor
/// leaving the room eastwards.
fn is_free(p: Vec2) -> bool {
    let corridor = p.x > 0.0 && p.x < 16.0 && p.y > 0.0 && p.y < 3.5;
    let door = (p.x - DOOR_X_M).abs() < 0.5 * DOOR_M && p.y > 3.4 && p.y < 3.8;
    let room = p.x > 10.0 && p.x < 18.0 && p.y > 3.7 && p.y < 9.0;
    let narrow = p.x > 17.0 && p.x < 28.0 && (p.y - NARROW_Y_M).abs() < 0.5 * NARROW_M;
    corridor || door || room || narrow
}

/// The map: 30 × 11 m of 0.05 m cells, occupied but where [`is_free`] holds
/// at the cell's centre (the openings' edges fall on cell edges).
fn map() -> OccupancyGrid {
    let (w, h) = (600, 220);
    let mut map = OccupancyGrid::filled(w, h, RES_M, Pose2::new(-1.0, -1.0, 0.0), 100);
    for y in 0..h {
        for x in 0..w {
            if is_free(map.cell_center(x, y)) {
                map.set(x, y, 0);
            }
        }
    }
    map
}

/// The route graph, Nav2 Route Server GeoJSON: start → room (along the
/// corridor 0.40 m from its south wall, easing off it, a 90° turn and
/// north through the doorway), room → ward (a 90° turn and east down the
/// 1.2 m corridor).
fn routes() -> String {
    let node = |id: u64, name: Option<&str>, p: (f64, f64)| {
        let meta = name.map_or(String::new(), |n| {
            format!(r#", "metadata": {{"name": "{n}"}}"#)
        });
        format!(
            r#"{{"type": "Feature", "properties": {{"id": {id}{meta}}}, "geometry": {{"type": "Point", "coordinates": [{}, {}]}}}}"#,
            p.0, p.1
        )
    };
    let edge = |id: u64, from: u64, to: u64, pts: &[(f64, f64)]| {
        let coords: Vec<String> = pts.iter().map(|p| format!("[{}, {}]", p.0, p.1)).collect();
        format!(
            r#"{{"type": "Feature", "properties": {{"id": {id}, "startid": {from}, "endid": {to}}}, "geometry": {{"type": "LineString", "coordinates": [{}]}}}}"#,
            coords.join(", ")
        )
    };
    let features = [
        node(0, Some("start"), (2.0, 0.40)),
        node(1, Some("room"), (DOOR_X_M, 6.0)),
        node(2, Some("ward"), (27.0, NARROW_Y_M)),
        edge(
            10,
            0,
            1,
            &[
                (2.0, 0.40),
                (8.0, 0.40),
                (11.0, 0.82),
                (DOOR_X_M, 0.82),
                (DOOR_X_M, 6.0),
            ],
        ),
        edge(
            11,
            1,
            2,
            &[(DOOR_X_M, 6.0), (DOOR_X_M, NARROW_Y_M), (27.0, NARROW_Y_M)],
        ),
        // Back out of the room the way edge 10 came, to the corridor's end.
        edge(
            12,
            1,
            3,
            &[(DOOR_X_M, 6.0), (DOOR_X_M, 0.82), (11.0, 0.82), (4.0, 0.82)],
        ),
        node(3, Some("corridor"), (4.0, 0.82)),
    ];
    format!(
        r#"{{"type": "FeatureCollection", "features": [
{}
]}}"#,
        features.join(",\n")
    )
}

fn graph() -> RouteGraph {
    RouteGraph::from_str(&routes(), "narrow.geojson").expect("the test routes parse")
}

/// The bundled robot and a bundled profile (files inside the repository).
fn robot_and_profile(profile: &str) -> (Arc<Robot>, Arc<Profile>) {
    let root = project_root();
    let mut v = Validator::default();
    let robot = v
        .robot(&root.join("missions/robots/yape.toml"))
        .expect("the bundled robot");
    let (profile, _) = v
        .profile(&root.join("missions/profiles").join(profile))
        .expect("the bundled profile");
    (robot, profile)
}

fn mission(stops: &[&str]) -> Mission {
    Mission {
        name: "corridor-door-ward".into(),
        site: "narrow".into(),
        robot: "yape".into(),
        profile: "blind".into(),
        start: "start".into(),
        stops: stops
            .iter()
            .map(|s| Stop {
                poi: (*s).into(),
                optional: false,
                cues: vec![],
            })
            .collect(),
    }
}

/// The narrowest gap of `edge`, metres (the test's edges keep the rule).
fn gap(map: &OccupancyGrid, edge: &RouteEdge) -> (f64, Vec2) {
    let g = narrowest_gap(map, edge, 0.6, 0.6, 1.0);
    (
        g.gap_m.expect("the footprint itself clears"),
        g.robot_at.expect("a wall within 1 m"),
    )
}

/// The bisection finds the gap from below, to [`GAP_STEP_M`].
fn close_to(got: f64, want: f64) -> bool {
    got <= want + 1e-9 && got > want - GAP_STEP_M - 1e-9
}

#[test]
fn the_validator_measures_the_doorway_and_the_corridors() {
    let (map, graph) = (map(), graph());
    let (robot, _) = robot_and_profile("blind.toml");
    let (l, w) = (robot.footprint.length_m, robot.footprint.width_m);
    assert_eq!((l, w), (0.6, 0.6), "the test's closed forms are for yape");
    let edge = |id: u64| graph.edges().find(|e| e.id == id).expect("edge").clone();
    // Edge 11: the 1.2 m corridor leaves (1.2 − 0.6) / 2 = 0.30 m a side.
    let (g11, _) = gap(&map, &edge(11));
    assert!(close_to(g11, 0.30), "{g11}");
    // Edge 10's first leg runs 0.40 m from the wall's face: 0.10 m.
    let mut along_wall = edge(10);
    along_wall.polyline.truncate(2);
    let (g, at) = gap(&map, &along_wall);
    assert!(close_to(g, 0.10), "{g}");
    assert!(at.y == 0.40, "{at:?}");
    // Where it eases off the wall (8° at (8, 0.4)) the turning square's
    // corner comes to 0.40 − 0.3 · (cos 8° + sin 8°) ≈ 0.061 m of the face;
    // the grown rectangle of a turned pose is up to half a cell's diagonal
    // less exact than along the axes.
    let turn = (0.42_f64 / 3.0).atan();
    let corner = 0.40 - 0.3 * (turn.cos() + turn.sin());
    let (g10, at) = gap(&map, &edge(10));
    assert!(
        g10 <= corner + 0.011 && g10 > corner - 0.025,
        "{g10} against {corner}"
    );
    assert!((at - Vec2::new(8.0, 0.40)).norm() < 0.2, "{at:?}");
    // The doorway alone (the edge from its 90° turn on) leaves 0.15 m a
    // side; 0.1 m off the doorway's axis, 0.05 m.
    let mut off = edge(10);
    off.polyline.drain(..3);
    let (g, at) = gap(&map, &off);
    assert!(close_to(g, 0.15), "{g}");
    assert!(at.y > 3.0 && at.y < 4.2, "at the doorway: {at:?}");
    for p in off.polyline.iter_mut() {
        p.x += 0.1;
    }
    let (g, at) = gap(&map, &off);
    assert!(close_to(g, 0.05), "{g}");
    assert!(at.y > 3.0 && at.y < 4.2, "at the doorway: {at:?}");
    // 0.35 m from the jamb: the footprint crosses it, an error of the rule.
    for p in off.polyline.iter_mut() {
        p.x += 0.15;
    }
    assert_eq!(narrowest_gap(&map, &off, l, w, 1.0).gap_m, None);
    let v = check_edge(&map, &off, l, w, 0.0).expect("the jamb is swept");
    assert!(v.cell_at.y > 3.4 && v.cell_at.y < 3.8, "{v:?}");
}

/// One dry run of the test world with `profile` and `seed`, no crowd, to `stops`.
fn drive(profile: &str, seed: u64, stops: &[&str]) -> budde_core::run::RunSummary {
    let (robot, profile) = robot_and_profile(profile);
    let maps = SiteMaps::new(map(), None).expect("maps");
    let mut run = DryRun::new(
        &mission(stops),
        &graph(),
        &maps,
        None,
        &robot,
        &profile,
        None,
        RunConfig {
            scenario: SimScenario {
                seed,
                crowd: CrowdLevel::None,
                ..SimScenario::default()
            },
            max_time_s: 240.0,
            stuck_after_s: 30.0,
            ..RunConfig::default()
        },
    )
    .expect("dry run");
    run.run(&mut [])
}

fn arrives(profile: &str, seeds: &[u64]) {
    for &seed in seeds {
        let s = drive(profile, seed, &["ward"]);
        eprintln!(
            "{profile} seed {seed}: {:?} ({}) in {:.1} s, min clearance {:.3} m moving, force p95 {:.2} / max {:.2} N, user collisions {}",
            s.outcome,
            s.reason,
            s.sim_time_s,
            s.min_clearance_m,
            s.handle_force_n.p95,
            s.handle_force_n.max,
            s.user_collisions
        );
        assert_eq!(
            s.outcome,
            Outcome::Arrived,
            "{profile} seed {seed}: {}",
            s.reason
        );
        assert_eq!(s.reached, vec!["ward".to_string()]);
        assert_eq!(s.collisions, 0, "{profile} seed {seed}");
        assert_eq!(s.user_collisions, 0, "{profile} seed {seed}");
        assert_eq!(s.non_navigable_ticks, 0, "{profile} seed {seed}");
        // The route runs 0.40 m from a wall (0.10 m beside the footprint).
        assert!(
            s.min_clearance_m > 0.03,
            "{profile} seed {seed}: {}",
            s.min_clearance_m
        );
        assert!(
            s.handle_force_n.p95 < 9.81,
            "{profile} seed {seed}: {:?}",
            s.handle_force_n
        );
    }
}

#[test]
fn the_blind_profile_goes_through_the_doorway_and_the_narrow_corridor() {
    arrives("blind.toml", &[1, 2, 3]);
}

#[test]
fn the_low_vision_profile_goes_through_the_doorway_and_the_narrow_corridor() {
    arrives("low-vision.toml", &[1, 2, 3]);
}

/// The room as a stop, then back out through its doorway: the robot turns
/// round in the room (docs/stops.md), the user comes round to the handle,
/// and both leave through the 0.90 m doorway.
#[test]
fn both_profiles_turn_round_in_the_room_and_leave_through_the_doorway() {
    for (profile, seed) in [("blind.toml", 4), ("low-vision.toml", 5)] {
        let s = drive(profile, seed, &["room", "corridor"]);
        let said: Vec<&str> = s.cues.iter().map(|c| c.text.as_str()).collect();
        eprintln!(
            "{profile} seed {seed}: {:?} ({}) in {:.1} s, force max {:.2} N, cues {said:?}",
            s.outcome, s.reason, s.sim_time_s, s.handle_force_n.max
        );
        assert_eq!(s.outcome, Outcome::Arrived, "{profile}: {}", s.reason);
        assert_eq!(s.reached, ["room", "corridor"]);
        assert_eq!((s.collisions, s.user_collisions), (0, 0), "{profile}");
        let turn = said
            .iter()
            .position(|t| t.starts_with("Turning round"))
            .expect("the turn is announced");
        let arrived_room = said
            .iter()
            .position(|t| *t == "We have arrived at room.")
            .expect("the room's arrival");
        assert!(arrived_room < turn, "{said:?}");
    }
}
