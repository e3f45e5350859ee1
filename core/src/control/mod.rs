//! Controllers (docs/design.md §4.2–§4.4): discrete LQR (Riccati), the robust H2 design
//! (LMI, feature `lmi`), the two distance controllers, the smart-tether force
//! controller, and the writer that stores designed gains in the robot file.

pub mod closed_loop;
pub mod design_file;
pub mod distance;
pub mod h2;
#[cfg(feature = "lmi")]
pub mod lmi;
pub mod lqr;
pub mod psd;
pub mod tether;

pub use closed_loop::{DistanceScenario, StepMetrics, Trace, simulate, step_metrics};
pub use design_file::{DesignFileError, model_sha256, write_gains};
pub use distance::{
    ControlError, ControllerKind, DistanceController, DistanceGains, DistanceInput,
};
pub use h2::{DesignError, H2Design, Weights, design};
pub use lqr::{RiccatiError, dare, fallback_gains, riccati_gains};
pub use tether::{TetherController, TetherFault, TetherGains, TetherIo, TetherMode, TetherStatus};
