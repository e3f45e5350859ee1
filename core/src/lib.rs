//! BUDD-e onboard stack (see docs/design.md §2): configuration, maps, route graph,
//! longitudinal model and controllers, perception, tracking, localization,
//! supervisor and the simulator. Pure library: no I/O in the tick, no clock.

pub mod atomic_write;
pub mod config;
pub mod control;
pub mod geom;
pub mod limits;
pub mod localization;
pub mod map;
pub mod model;
pub mod perception;
pub mod planning;
pub mod run;
pub mod sim;
pub mod stack;
pub mod supervisor;
pub mod tracking;
