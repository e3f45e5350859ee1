//! Shared fixtures of the SimWorld tests: the shipped robot, profiles and demo world.
#![allow(dead_code, clippy::unwrap_used)] // each test file uses a subset; tests panic on bad fixtures

use std::path::PathBuf;

use budde_core::config::{Profile, Robot};
use budde_core::control::TetherMode;
use budde_core::geom::Pose2;
use budde_core::localization::Datum;
use budde_core::sim::{SimScenario, SimWorld, World, WorldConfig};
use budde_core::stack::TetherSetpoint;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn robot() -> Robot {
    let text = std::fs::read_to_string(root().join("missions/robots/yape.toml")).unwrap();
    toml::from_str(&text).unwrap()
}

pub fn profile(name: &str) -> Profile {
    let text =
        std::fs::read_to_string(root().join(format!("missions/profiles/{name}.toml"))).unwrap();
    toml::from_str(&text).unwrap()
}

pub fn niguarda() -> WorldConfig {
    WorldConfig::load(&root().join("maps/niguarda/world.toml")).unwrap()
}

/// An empty plane with one long wall far away (y = 50).
pub fn open_world() -> World {
    let cfg = WorldConfig::from_toml_str(
        r#"
name = "open"
[ground]
height_m = 0.0
[[walls]]
polyline = [[-100.0, 50.0], [400.0, 50.0]]
height_m = 2.5
thickness_m = 0.2
"#,
    )
    .unwrap();
    World::from_config(&cfg).unwrap()
}

pub fn datum() -> Datum {
    Datum {
        lat0_deg: 45.5125,
        lon0_deg: 9.1880,
        height0_m: 150.0,
        map_from_enu_x_m: 0.0,
        map_from_enu_y_m: 0.0,
        map_from_enu_yaw_rad: 0.0,
    }
}

pub fn normal(force_ref_n: f64) -> TetherSetpoint {
    TetherSetpoint {
        mode: TetherMode::Normal,
        force_ref_n,
    }
}

pub fn stop(force_ref_n: f64) -> TetherSetpoint {
    TetherSetpoint {
        mode: TetherMode::Stop,
        force_ref_n,
    }
}

/// A quiet simulation on the open plane, robot at the origin heading +x.
pub fn open_sim(profile_name: &str, scenario: &SimScenario) -> SimWorld {
    let mut sim = SimWorld::new(
        open_world(),
        &robot(),
        &profile(profile_name),
        Pose2::new(0.0, 0.0, 0.0),
        scenario,
        Some(datum()),
    )
    .unwrap();
    sim.set_lidar_enabled(false);
    sim
}
