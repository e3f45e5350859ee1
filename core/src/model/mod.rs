//! Plant models (docs/design.md §4.1, §4.4): the switching longitudinal model of the robot,
//! its zero-order-hold discretization, a fine-step switching simulator, and the
//! smart-tether winch/cable/load-cell model.

pub mod discretize;
pub mod longitudinal;
pub mod switching;
pub mod tether;

pub use discretize::{DiscreteModel, DiscreteModels, discretize_zoh, expm};
pub use longitudinal::{LongitudinalModel, ModelError, TransferFunction, continuous};
pub use switching::{PlantMode, SwitchingPlant};
pub use tether::{TetherParams, TetherPlant, TetherReading};
