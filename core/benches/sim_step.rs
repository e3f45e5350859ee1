//! One SimWorld tick (sense + step) on the demo world `maps/niguarda/world.toml`
//! with the nominal crowd, with and without the LiDAR (docs/design.md §5 "faster than
//! real time"; target ≈ 3 ms with the LiDAR, ≪ 1 ms without).

use std::path::PathBuf;

use budde_core::config::{Profile, Robot};
use budde_core::control::TetherMode;
use budde_core::geom::Pose2;
use budde_core::sim::{SimScenario, SimWorld, WorldConfig};
use budde_core::stack::TetherSetpoint;
use criterion::{Criterion, criterion_group, criterion_main};

fn load() -> Option<(WorldConfig, Robot, Profile)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let world = WorldConfig::load(&root.join("maps/niguarda/world.toml")).ok()?;
    let robot =
        toml::from_str(&std::fs::read_to_string(root.join("missions/robots/yape.toml")).ok()?)
            .ok()?;
    let profile =
        toml::from_str(&std::fs::read_to_string(root.join("missions/profiles/blind.toml")).ok()?)
            .ok()?;
    Some((world, robot, profile))
}

fn sim(lidar: bool) -> Option<SimWorld> {
    let (world, robot, profile) = load()?;
    let scenario = SimScenario {
        seed: 1,
        ..SimScenario::default()
    };
    let mut s = SimWorld::from_config(
        &world,
        &robot,
        &profile,
        Pose2::new(45.0, 37.75, 0.0),
        &scenario,
        None,
    )
    .ok()?;
    s.set_lidar_enabled(lidar);
    // Warm up: the crowd spreads and the robot moves.
    for _ in 0..50 {
        let _ = s.sense();
        s.command(
            0.8,
            0.0,
            TetherSetpoint {
                mode: TetherMode::Normal,
                force_ref_n: 5.0,
            },
        );
        s.step(0.1);
    }
    Some(s)
}

fn bench_tick(c: &mut Criterion) {
    for (name, lidar) in [
        ("sim_tick_niguarda_nominal_lidar", true),
        ("sim_tick_niguarda_nominal_no_lidar", false),
    ] {
        let Some(mut s) = sim(lidar) else {
            eprintln!("demo world not found: skipping {name}");
            return;
        };
        c.bench_function(name, |b| {
            b.iter(|| {
                let inputs = s.sense();
                s.command(
                    0.8,
                    0.0,
                    TetherSetpoint {
                        mode: TetherMode::Normal,
                        force_ref_n: 5.0,
                    },
                );
                s.step(0.1);
                inputs.t_s
            })
        });
    }
}

criterion_group!(benches, bench_tick);
criterion_main!(benches);
