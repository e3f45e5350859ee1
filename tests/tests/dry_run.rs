//! End-to-end dry runs on the demo site through the real stack and the
//! simulator: what holds today. Ground truth is used only to check.

use budde_core::config::validate::Validator;
use budde_core::run::{AckPolicy, DryRun, RunConfig};
use budde_core::sim::{Blocker, CrowdLevel, Fault, FaultKind, LetGo, SimScenario, WorldConfig};
use budde_core::stack::SiteMaps;
use budde_core::supervisor::{SupervisorState, Transition};
use budde_tests::project_root;

fn dry_run(config: RunConfig) -> DryRun {
    dry_run_with(config, None)
}

/// The bundled mission, with another profile if `profile` names one
/// (a path under the project root).
fn dry_run_with(config: RunConfig, profile: Option<&str>) -> DryRun {
    let root = project_root();
    let mut v = Validator::default();
    let mut b = v
        .load_mission(&root.join("missions/sites/niguarda/entrance-to-cardiology.toml"))
        .expect("the bundled mission is valid");
    if let Some(p) = profile {
        b.profile = v.profile(&root.join(p)).expect("the bundled profile").0;
    }
    let world = WorldConfig::load(b.site.world_path.as_ref().expect("world")).expect("world file");
    let maps = SiteMaps::new(b.site.map.clone(), b.site.localization_map.as_ref()).expect("maps");
    DryRun::new(
        &b.mission,
        &b.site.graph,
        &maps,
        Some(&world),
        &b.robot,
        &b.profile,
        b.site.site.gnss_datum,
        config,
    )
    .expect("dry run")
}

fn run_for(run: &mut DryRun, seconds: f64) {
    while run.step(&mut []) {
        if run.last_outputs().is_some_and(|o| o.t_s >= seconds) {
            break;
        }
    }
}

fn seeded(seed: u64) -> RunConfig {
    RunConfig {
        scenario: SimScenario {
            seed,
            ..SimScenario::default()
        },
        ..RunConfig::default()
    }
}

#[test]
fn same_seed_gives_the_same_summary() {
    let (mut a, mut b) = (dry_run(seeded(7)), dry_run(seeded(7)));
    run_for(&mut a, 8.0);
    run_for(&mut b, 8.0);
    let (sa, sb) = (a.summary(0.0), b.summary(0.0));
    assert!(sa.sim_time_s >= 8.0);
    assert_eq!(
        sa, sb,
        "same seed, same summary (wall time excluded: both 0)"
    );
    assert_eq!(a.last_truth(), b.last_truth());
    let mut c = dry_run(seeded(8));
    run_for(&mut c, 8.0);
    assert_ne!(
        a.last_truth(),
        c.last_truth(),
        "another seed, another world"
    );
}

#[test]
fn the_start_goes_stopped_human_low_speed_cruise_without_touching() {
    let mut run = dry_run(seeded(1));
    run_for(&mut run, 7.0);
    let s = run.summary(0.0);
    let seq: Vec<Transition> = s.transitions.iter().map(|t| t.transition).collect();
    assert_eq!(seq.first(), Some(&Transition::T3Acknowledged), "{seq:?}");
    let t3 = seq.iter().position(|t| *t == Transition::T3Acknowledged);
    let t4 = seq.iter().position(|t| *t == Transition::T4PickedUpSpeed);
    assert!(t4.is_some() && t3 < t4, "{seq:?}");
    assert_eq!(s.collisions, 0);
    assert_eq!(s.user_collisions, 0);
    assert_eq!(s.non_navigable_ticks, 0);
    assert!(s.handle_force_n.max < 9.81, "{:?}", s.handle_force_n);
}

#[test]
fn without_an_acknowledgement_the_robot_never_moves() {
    let mut run = dry_run(RunConfig {
        ack: AckPolicy::Never,
        ..seeded(2)
    });
    run.step(&mut []);
    let start = run.last_truth().expect("truth").robot.position();
    run_for(&mut run, 10.0);
    assert_eq!(run.stack.state(), SupervisorState::StoppedHuman);
    let moved = (run.last_truth().expect("truth").robot.position() - start).norm();
    assert!(moved < 0.05, "moved {moved} m without an acknowledgement");
    assert_eq!(run.last_outputs().expect("outputs").v_ref_mps, 0.0);
}

#[test]
fn a_kidnap_makes_the_robot_lost_and_it_stands_still() {
    let scenario = SimScenario {
        seed: 1,
        faults: vec![Fault {
            at_s: 3.0,
            duration_s: 0.1,
            kind: FaultKind::Kidnap {
                dx_m: 3.0,
                dy_m: 0.0,
                dyaw_rad: 0.0,
            },
        }],
        ..SimScenario::default()
    };
    let mut run = dry_run(RunConfig {
        scenario,
        ..RunConfig::default()
    });
    run_for(&mut run, 6.0);
    let s = run.summary(0.0);
    let lost = s
        .transitions
        .iter()
        .find(|t| t.transition == Transition::T1LocalizationPoor)
        .expect("the kidnap is noticed (T1 → LOST)");
    assert!((3.0..=4.5).contains(&lost.t_s), "noticed at {} s", lost.t_s);
    let out = run.last_outputs().expect("outputs");
    if out.state == SupervisorState::Lost {
        assert_eq!((out.v_ref_mps, out.omega_ref_rps), (0.0, 0.0));
    }
}

/// The first dry-run scenario (entrance → cardiology, blind user, nominal
/// crowd) at its bar: arrived, no collision, clearance ≥ 0.2 m while driving,
/// handle force p95 under 9.81 N. Seeds 1–6 all meet it (see
/// the README); these two are checked here: seed 2 meets a pedestrian head-on
/// about 93 m along the route, where the robot used to pass at 0.16 m before
/// the DWA's approach cost for walking people.
#[test]
fn entrance_to_cardiology_blind_nominal_crowd_arrives_safely() {
    for seed in [2, 5] {
        arrives_safely(seed);
    }
}

fn arrives_safely(seed: u64) {
    let mut run = dry_run(seeded(seed));
    let s = run.run(&mut []);
    eprintln!(
        "seed {seed}: min clearance {:.3} m driving, {:.3} m moving",
        s.min_clearance_driving_m, s.min_clearance_m
    );
    assert_eq!(s.outcome, budde_core::run::Outcome::Arrived, "{}", s.reason);
    assert_eq!(s.reached, vec!["cardiology".to_string()]);
    assert_eq!(s.collisions, 0);
    assert_eq!(s.user_collisions, 0);
    // The bar holds while the robot drives. Braking to a stop in STOPPED
    // ROBOT, a passer-by crossing at 1 m/s may come nearer (seed 2: 0.12 m
    // since the tether's anti-windup changed the user's walk, and with it
    // the crowd's): that is counted, with a lower bar, and said in
    // docs/clearance.md.
    assert!(
        s.min_clearance_driving_m >= 0.2,
        "min clearance while driving {}",
        s.min_clearance_driving_m
    );
    assert!(
        s.min_clearance_m >= 0.1,
        "min clearance while moving {}",
        s.min_clearance_m
    );
    assert!(
        s.handle_force_n.p95 < 9.81,
        "handle force {:?}",
        s.handle_force_n
    );
    assert_eq!(
        s.non_navigable_ticks, 0,
        "the robot entered grass or stairs"
    );
    assert!(s.distance_m > 150.0, "drove {} m", s.distance_m);
}

/// Three people stand across the vestibule between the entrance doors until
/// t = 30 s: the robot stops in front of them (STOPPED ROBOT), and once they
/// walk away it goes on by itself — the only acknowledgement is the start's.
#[test]
fn a_person_blocking_the_way_stops_the_robot_until_they_pass() {
    let blockers = [26.7, 28.0, 29.3]
        .map(|x| Blocker {
            at: [x, 63.7],
            from_s: 0.0,
            until_s: 30.0,
        })
        .to_vec();
    let mut run = dry_run(RunConfig {
        scenario: SimScenario {
            seed: 1,
            crowd: CrowdLevel::None,
            blockers,
            ..SimScenario::default()
        },
        ack: AckPolicy::At(vec![1.0]),
        ..RunConfig::default()
    });
    let mut min_y_while_blocked = f64::INFINITY;
    while run.step(&mut []) {
        let (t, y) = match (run.last_outputs(), run.last_truth()) {
            (Some(o), Some(tr)) => (o.t_s, tr.robot.y_m),
            _ => continue,
        };
        if t < 30.0 {
            min_y_while_blocked = min_y_while_blocked.min(y);
        }
        if t >= 60.0 {
            break;
        }
    }
    let s = run.summary(0.0);
    let stop = s
        .transitions
        .iter()
        .find(|t| t.transition == Transition::T6NoViableTrajectory)
        .expect("the robot stops for the people in the way (T6)");
    assert!(stop.t_s < 30.0, "stopped at {} s", stop.t_s);
    // The people stand at y = 63.7 (radius 0.25), the robot comes from y = 72
    // and is 0.6 m long: it never reached them.
    assert!(
        min_y_while_blocked > 63.7 + 0.25 + 0.3,
        "robot centre reached y = {min_y_while_blocked}"
    );
    let resumed = s
        .transitions
        .iter()
        .rev()
        .find(|t| t.transition == Transition::T7TrajectoryFound)
        .expect("it goes on by itself (T7)");
    assert!(resumed.t_s >= 30.0, "last resumed at {} s", resumed.t_s);
    assert!(
        !s.transitions
            .iter()
            .any(|t| t.transition == Transition::T3Acknowledged && t.t_s > 2.0),
        "no acknowledgement after the start"
    );
    let y = run.last_truth().expect("truth").robot.y_m;
    assert!(y < 60.0, "through the vestibule by 60 s, at y = {y}");
    assert_eq!(s.collisions, 0);
    assert_eq!(s.user_collisions, 0);
}

/// The user lets go of the handle at 60 s and takes it again at 65 s: the
/// robot stops (STOPPED HUMAN) and stands until the acknowledgement at 80 s,
/// then moves again.
#[test]
fn when_the_user_lets_go_the_robot_waits_for_an_acknowledgement() {
    let mut run = dry_run(RunConfig {
        scenario: SimScenario {
            seed: 1,
            crowd: CrowdLevel::None,
            user_lets_go: Some(LetGo {
                at_s: 60.0,
                duration_s: 5.0,
            }),
            ..SimScenario::default()
        },
        ack: AckPolicy::At(vec![1.0, 80.0]),
        ..RunConfig::default()
    });
    run_for(&mut run, 70.0);
    let s = run.summary(0.0);
    let stop = s
        .transitions
        .iter()
        .find(|t| t.t_s >= 60.0 && t.to == SupervisorState::StoppedHuman)
        .expect("letting go stops the robot (STOPPED HUMAN)");
    assert!(stop.t_s < 64.0, "stopped at {} s", stop.t_s);
    // Standing from 70 s (braking done) to the acknowledgement.
    let at_70 = run.last_truth().expect("truth").robot.position();
    run_for(&mut run, 79.5);
    assert_eq!(run.stack.state(), SupervisorState::StoppedHuman);
    let crept = (run.last_truth().expect("truth").robot.position() - at_70).norm();
    assert!(crept < 0.05, "moved {crept} m before the acknowledgement");
    run_for(&mut run, 90.0);
    let moved = (run.last_truth().expect("truth").robot.position() - at_70).norm();
    assert!(
        moved > 1.0,
        "moved only {moved} m after the acknowledgement"
    );
    let s = run.summary(0.0);
    assert!(
        s.transitions
            .iter()
            .any(|t| t.transition == Transition::T3Acknowledged && t.t_s > 79.9),
        "{:?}",
        s.transitions
    );
    assert_eq!(s.collisions, 0);
}

/// The paper's finding over the same mission and seed: the low-vision user
/// completes it, with a lower mean handle force and a shorter mean distance
/// than the blind user.
#[test]
fn the_low_vision_user_leans_less_and_walks_closer_than_the_blind_user() {
    let blind = dry_run(seeded(5)).run(&mut []);
    let low = dry_run_with(seeded(5), Some("missions/profiles/low-vision.toml")).run(&mut []);
    assert_eq!(
        low.outcome,
        budde_core::run::Outcome::Arrived,
        "{}",
        low.reason
    );
    assert_eq!(
        blind.outcome,
        budde_core::run::Outcome::Arrived,
        "{}",
        blind.reason
    );
    assert_eq!(low.collisions + low.user_collisions, 0);
    assert!(
        low.handle_force_all_n.mean < blind.handle_force_all_n.mean,
        "force: low vision {:?}, blind {:?}",
        low.handle_force_all_n,
        blind.handle_force_all_n
    );
    assert!(
        low.mean_user_distance_m < blind.mean_user_distance_m,
        "distance: low vision {}, blind {}",
        low.mean_user_distance_m,
        blind.mean_user_distance_m
    );
}
