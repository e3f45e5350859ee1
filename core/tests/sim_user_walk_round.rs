//! The simulated user walks round a robot that turned at a stop
//! (`docs/stops.md`): round it, never through it, to d0 behind it, where the
//! tracker looks for the user (0.3–4.0 m behind, ±1.5 m to the sides).
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

mod sim_support;

use budde_core::config::Vision;
use budde_core::geom::{Pose2, Vec2};
use budde_core::sim::World;
use budde_core::sim::WorldConfig;
use budde_core::sim::people::Body;
use budde_core::sim::people::{GuidedUser, UserTraits};
use rand::SeedableRng;
use sim_support::open_world;

fn traits(vision: Vision) -> UserTraits {
    UserTraits {
        vision,
        preferred_speed_mps: 1.1,
        reaction_delay_s: 0.4,
        hesitations_per_min: 0.0,
        distance_factor: 0.9,
    }
}

/// Steps `user` for `seconds` beside a robot standing at `robot` and returns
/// the nearest the user's centre came to the robot's centre.
fn walk(user: &mut GuidedUser, robot: Pose2, world: &World, seconds: f64) -> f64 {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let body = Body {
        position: robot.position(),
        velocity: Vec2::zeros(),
        radius_m: 0.3_f64.hypot(0.3),
    };
    let mut nearest = f64::INFINITY;
    let steps = (seconds / 0.1).round() as usize;
    for k in 0..steps {
        user.step(
            k as f64 * 0.1,
            0.1,
            5.0,
            robot,
            0.0,
            false,
            &[body],
            world,
            &mut rng,
        );
        nearest = nearest.min((user.position - robot.position()).norm());
    }
    nearest
}

#[test]
fn a_user_beside_the_front_walks_round_to_d0_behind() {
    let world = open_world();
    // The robot turned to face +x; the user is beside its front, either side.
    for (side, vision) in [(1.0, Vision::Blind), (-1.0, Vision::LowVision)] {
        let robot = Pose2::new(0.0, 0.0, 0.0);
        let mut user = GuidedUser::new(traits(vision), Vec2::new(0.2, side * 0.7), 1.5, 5.0);
        let nearest = walk(&mut user, robot, &world, 30.0);
        // Never into the robot: its half diagonal (0.42 m) plus the user's radius.
        assert!(nearest > 0.42 + user.radius_m, "came within {nearest} m");
        let local = robot.inverse_transform_point(user.position);
        assert!(
            local.x < -0.3 && local.x > -4.0 && local.y.abs() < 1.5,
            "ended at {local:?}"
        );
        assert!((local.x + 1.5).abs() < 0.6, "near d0 behind: {local:?}");
    }
}

#[test]
fn with_a_wall_on_their_side_they_go_round_the_other() {
    // A wall 1 m to the robot's left: the user on the left goes round by the right.
    let cfg = WorldConfig::from_toml_str(
        r#"
name = "wall-left"
[ground]
height_m = 0.0
[[walls]]
polyline = [[-10.0, 1.0], [10.0, 1.0]]
height_m = 2.5
thickness_m = 0.1
"#,
    )
    .unwrap();
    let world = World::from_config(&cfg).unwrap();
    let robot = Pose2::new(0.0, 0.0, 0.0);
    let mut user = GuidedUser::new(traits(Vision::Blind), Vec2::new(0.3, 0.6), 1.5, 5.0);
    let nearest = walk(&mut user, robot, &world, 40.0);
    assert!(nearest > 0.42 + user.radius_m, "came within {nearest} m");
    let local = robot.inverse_transform_point(user.position);
    assert!(local.x < -0.3 && local.y.abs() < 1.5, "ended at {local:?}");
}
