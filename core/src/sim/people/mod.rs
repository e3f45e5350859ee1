//! The simulated people (docs/design.md §5): the guided user held by the tether
//! (`user.rs`), the crowd and the scripted actors (`pedestrians.rs`), and the
//! Helbing-style social force they all use to avoid walls and each other
//! (`social.rs`).

pub mod pedestrians;
pub mod social;
pub mod user;

pub use pedestrians::{Crowd, Pedestrian, PedestrianKind};
pub use social::{SocialParams, resolve_walls};
pub use user::{GuidedUser, UserTraits};

use crate::geom::Vec2;

/// Body radius of a simulated person, m.
pub const PERSON_RADIUS_M: f64 = 0.25;
/// Height of a simulated person, m.
pub const PERSON_HEIGHT_M: f64 = 1.7;

/// A disc that moves: what the social force sees of the others.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius_m: f64,
}
