//! Phrase tables for the spoken cues (docs/design.md §4.13), one per language.
//!
//! Only English ("en", and any "en-*" tag) is provided. Another language is a
//! new [`Phrasebook`] impl plus a line in [`phrasebook_for`]; until then other
//! tags fall back to English and the engine reports the fallback
//! ([`super::CueEngine::language_fell_back`]) so the TUI can warn the technician.

use crate::planning::routes::CueKind;

use super::Transition;

/// The sentences one language needs.
pub(super) trait Phrasebook: std::fmt::Debug + Sync {
    fn start(&self, destination: &str) -> String;
    fn arrival(&self, name: &str) -> String;
    fn landmark_ahead(&self, kind: CueKind, text: Option<&str>, distance_m: f64) -> String;
    fn remaining(&self, distance_m: f64, destination: &str) -> String;
    /// The spoken reason for a stopping (or stop-related) transition, if any.
    fn stop_reason(&self, transition: Transition) -> Option<&'static str>;
    fn going_on(&self) -> &'static str;
    /// T6 with a tracked person in the robot's way.
    fn person_ahead(&self) -> &'static str;
    /// T6 with anything else in the way.
    fn way_blocked(&self) -> &'static str;
    /// The robot turns round at a stop; the user comes round to the handle.
    fn turn_around(&self) -> &'static str;
    /// The robot turns in place at a sharp corner (a doorway beside it).
    fn turn(&self, left: bool) -> &'static str;
}

#[derive(Debug)]
struct English;

impl Phrasebook for English {
    fn start(&self, destination: &str) -> String {
        format!("Let's go to {destination}.")
    }

    fn arrival(&self, name: &str) -> String {
        format!("We have arrived at {name}.")
    }

    fn landmark_ahead(&self, kind: CueKind, text: Option<&str>, distance_m: f64) -> String {
        let label = text.unwrap_or(match kind {
            CueKind::Door => "door",
            CueKind::Stairs => "stairs",
            CueKind::Crossing => "crossing",
        });
        format!("{label} ahead, {} metres.", metres(distance_m))
    }

    fn remaining(&self, distance_m: f64, destination: &str) -> String {
        format!("{} metres to {destination}.", metres(distance_m))
    }

    fn stop_reason(&self, transition: Transition) -> Option<&'static str> {
        match transition {
            Transition::T1LocalizationPoor => Some("I am lost, please wait."),
            Transition::T2LocalizationRecovered => {
                Some("I know where I am again. Press the button to go on.")
            }
            Transition::T5UserLost | Transition::T5UserTooFar => Some("Waiting for you."),
            Transition::T5ManualStop => Some("Stopping."),
            Transition::T5TetherFault => Some("Handle problem, stopping."),
            Transition::T6NoViableTrajectory => Some(self.way_blocked()),
            Transition::T3Acknowledged
            | Transition::T4PickedUpSpeed
            | Transition::T5DestinationReached
            | Transition::T7TrajectoryFound => None,
        }
    }

    fn going_on(&self) -> &'static str {
        "Going on."
    }

    fn person_ahead(&self) -> &'static str {
        "Person ahead, waiting."
    }

    fn way_blocked(&self) -> &'static str {
        "The way is blocked, waiting."
    }

    fn turn_around(&self) -> &'static str {
        "Turning round. Follow the handle round behind me."
    }

    fn turn(&self, left: bool) -> &'static str {
        if left {
            "Turning left."
        } else {
            "Turning right."
        }
    }
}

/// Whole metres, as said aloud (non-finite distances read as 0).
fn metres(distance_m: f64) -> i64 {
    if distance_m.is_finite() {
        // Distances on a route are far below i64's range: the cast cannot wrap.
        distance_m.round() as i64
    } else {
        0
    }
}

static ENGLISH: English = English;

/// The table for a BCP 47 tag and whether it is a fallback to English.
pub(super) fn phrasebook_for(language: &str) -> (&'static dyn Phrasebook, bool) {
    let primary = language.split(['-', '_']).next().unwrap_or("");
    let is_english = primary.eq_ignore_ascii_case("en");
    (&ENGLISH, !is_english)
}
