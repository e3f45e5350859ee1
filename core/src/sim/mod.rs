//! The simulator's world and sensors (docs/design.md §3 "World", §5): a 2.5-D world of
//! extruded walls, objects and automatic doors over a piecewise-flat ground
//! (floor, grass, step-down stairs), ray casting against it, and the RS16 LiDAR
//! simulation that turns the world into the range image the perception reads.
//!
//! Data flow: `WorldConfig` (parsed `world.toml`) or an occupancy grid →
//! [`World`] (static solids in a uniform grid, doors stepped in time) →
//! [`Rs16Sim::scan`] → [`SimScan`].
//!
//! [`SimWorld`] (docs/design.md §5, §4.4) runs the robot (`robot.rs`), its sensors
//! (`sensors.rs`, `geodetic.rs`), the tether MCU (`tether_sim.rs`), the guided
//! user and the crowd (`people/`) and the faults of a [`SimScenario`]
//! (`scenario.rs`) against the stack's `Inputs`/`Outputs` boundary.

mod column;
mod doors;
mod error;
mod extrude;
mod ground;
mod lidar;
mod lidar_noise;
mod primitives;
mod raycast;
pub mod truth;
mod wedge;
mod world;
mod world_config;

pub use doors::{DOOR_PANEL_THICKNESS_M, DoorState};
pub use error::{FieldIssue, WorldError};
pub use lidar::{LidarMount, Rs16Params, Rs16Sim, SensorPose, SimScan};
pub use raycast::{Hit, HitKind, PersonShape};
pub use world::{Surface, World};
pub use world_config::{
    CrowdConfig, CrowdFlowConfig, DoorConfig, GroundConfig, GroundKind, GroundRegionConfig,
    ObjectConfig, ObjectShape, WallConfig, WandererConfig, WorldConfig,
};

#[cfg(test)]
mod column_tests;
#[cfg(test)]
mod ground_tests;
#[cfg(test)]
mod lidar_tests;
#[cfg(test)]
mod raycast_tests;
pub use truth::{GroundTruth, PersonTruth};

pub mod floorgen;
pub mod geodetic;
pub mod people;
pub mod robot;
pub mod scenario;
pub mod sensors;
pub mod sim_world;
pub mod tether_sim;

pub use scenario::{
    Blocker, Crosser, CrowdLevel, Fault, FaultKind, LetGo, SideBySide, SimScenario, Toucher,
    UserStop,
};
pub use sim_world::{SimError, SimWorld};
