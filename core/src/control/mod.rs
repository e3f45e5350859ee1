//! Controllers (SPEC §4.2–§4.4): discrete LQR (Riccati), the robust H2 design
//! (LMI, feature `lmi`), the two distance controllers, the smart-tether force
//! controller, and the writer that stores designed gains in the robot file.

pub mod h2;
#[cfg(feature = "lmi")]
pub mod lmi;
pub mod lqr;
pub mod psd;

pub use h2::{DesignError, H2Design, Weights, design};
