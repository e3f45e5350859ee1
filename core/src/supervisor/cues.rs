//! Spoken-cue engine (docs/design.md §4.13): turns the robot's progress along the mission
//! plan and the supervisor's transitions into cue events, at the profile's
//! verbosity.
//!
//! - **Start** on the first T3 of each leg (the mission's first start, and the
//!   restart after an intermediate stop): the stop's `on_start` text if the
//!   mission gives one, otherwise the phrasebook's "Let's go to …" (never both).
//! - **Arrival** when the station comes within `arrival_radius_m` of the next
//!   stop, or on T5 "destination reached", whichever comes first; a T5 belongs
//!   to the stop nearest the station where it fires, so an intermediate stop
//!   never speaks a later stop's arrival.
//! - **Approach** (a stop's `on_approach`), **Door / Stairs / Crossing** a
//!   configurable distance ahead, and **Remaining** distance each time it crosses
//!   a multiple of `remaining_every_m`: Normal and Verbose only, while moving.
//! - **StopReason** from the stopping transitions (T1, T2, T5, T6), every verbosity.
//!   T6 says what blocks the robot: "person ahead" only when the stack saw a
//!   tracked person in the way ([`Obstruction::Person`]), otherwise that the
//!   way is blocked.
//! - **Resume** ("going on") on T7 and on a T3 that is not a leg start: Verbose only.
//!
//! Each planned event is spoken at most once. A stop reason is not repeated
//! with the same text until the robot has moved on for `resume_clears_s`, or
//! as a reminder after `stop_reason_repeat_s`: a T6/T7 chattering at a
//! doorway would otherwise talk over the user. Simplified: remaining *time* and floor/surface
//! cues are not produced (no source for them yet in the plan).

use serde::{Deserialize, Serialize};

use crate::config::profile::CueVerbosity;
use crate::planning::routes::CueKind;

use super::cues_text::{Phrasebook, phrasebook_for};
use super::{SupervisorState, Transition, TransitionRecord};

/// What a cue is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum CueEventKind {
    Start,
    Arrival,
    Approach,
    Door,
    Stairs,
    Crossing,
    Remaining,
    StopReason,
    /// "Going on" after a stop (Verbose only); our addition to the listed kinds.
    Resume,
    /// The robot turns round at a stop to leave the way it came, every
    /// verbosity (the user must come round to the handle); ours too.
    TurnAround,
    /// The robot turns in place at a sharp corner beside a narrow place
    /// (a doorway off a corridor), every verbosity; ours.
    Turn,
}

/// One cue to speak or show.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CueEvent {
    pub t_s: f64,
    pub kind: CueEventKind,
    pub text: String,
}

/// How the engine talks.
#[derive(Debug, Clone, PartialEq)]
pub struct CueParams {
    pub verbosity: CueVerbosity,
    /// BCP 47 tag of the cue language, e.g. "en" (others fall back to English).
    pub language: String,
    /// Remaining-distance cue spacing (m): 50 at Normal, 20 at Verbose.
    pub remaining_every_m: f64,
    /// Doors, stairs and crossings are announced this far ahead (m). Example: 5.0
    pub landmark_ahead_m: f64,
    /// A stop counts as reached within this distance (m). Example: 1.0
    pub arrival_radius_m: f64,
    /// The same stop reason is repeated as a reminder after this time (s). Example: 30.0
    pub stop_reason_repeat_s: f64,
    /// Moving this long (s) ends a stop: the next stop speaks its reason again. Example: 3.0
    pub resume_clears_s: f64,
}

/// What keeps the robot from moving on when the local planner finds no way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Obstruction {
    /// A tracked person (not the user) stands or walks in the robot's way.
    Person,
    /// Anything else: a wall, a door jamb, an object, an untracked cluster.
    #[default]
    Static,
}

impl CueParams {
    /// Defaults for a profile's verbosity and language.
    pub fn for_profile(verbosity: CueVerbosity, language: &str) -> Self {
        Self {
            verbosity,
            language: language.to_owned(),
            remaining_every_m: match verbosity {
                CueVerbosity::Verbose => 20.0,
                CueVerbosity::Minimal | CueVerbosity::Normal => 50.0,
            },
            landmark_ahead_m: 5.0,
            arrival_radius_m: 1.0,
            stop_reason_repeat_s: 30.0,
            resume_clears_s: 3.0,
        }
    }
}

/// A door, stairs or crossing on the plan (from `planning::plan::PlannedCue`).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedCueInput {
    pub kind: CueKind,
    pub station_m: f64,
    pub text: Option<String>,
}

/// A mission stop with its station on the plan and its authored cues.
#[derive(Debug, Clone, PartialEq)]
pub struct StopCue {
    pub station_m: f64,
    pub name: String,
    pub on_start: Option<String>,
    /// (distance before the stop in m, text).
    pub on_approach: Option<(f64, String)>,
    pub on_arrival: Option<String>,
}

#[derive(Debug, Clone)]
struct Landmark {
    cue: PlannedCueInput,
    done: bool,
}

#[derive(Debug, Clone)]
struct Leg {
    stop: StopCue,
    started: bool,
    approached: bool,
    arrived: bool,
    /// Last announced (or initial) ceil(remaining / every); None until moving.
    remaining_bucket: Option<i64>,
}

/// Produces the cue events of one mission.
#[derive(Debug, Clone)]
pub struct CueEngine {
    params: CueParams,
    phrases: &'static dyn Phrasebook,
    language_fell_back: bool,
    landmarks: Vec<Landmark>,
    legs: Vec<Leg>,
    total_length_m: f64,
    last_stop_reason: Option<(String, f64)>,
    /// How long the robot has been moving without a stop, s.
    moving_for_s: f64,
    last_step_t_s: Option<f64>,
}

impl CueEngine {
    /// Cue points and stops with a non-finite station are dropped (hostile
    /// plan data must not make the robot talk nonsense); both lists are
    /// sorted by station.
    pub fn new(
        params: CueParams,
        planned: Vec<PlannedCueInput>,
        stops: Vec<StopCue>,
        total_length_m: f64,
    ) -> Self {
        let (phrases, language_fell_back) = phrasebook_for(&params.language);
        let mut landmarks: Vec<Landmark> = planned
            .into_iter()
            .filter(|c| c.station_m.is_finite())
            .map(|cue| Landmark { cue, done: false })
            .collect();
        landmarks.sort_by(|a, b| a.cue.station_m.total_cmp(&b.cue.station_m));
        let mut legs: Vec<Leg> = stops
            .into_iter()
            .filter(|s| s.station_m.is_finite())
            .map(|stop| Leg {
                stop,
                started: false,
                approached: false,
                arrived: false,
                remaining_bucket: None,
            })
            .collect();
        legs.sort_by(|a, b| a.stop.station_m.total_cmp(&b.stop.station_m));
        Self {
            params,
            phrases,
            language_fell_back,
            landmarks,
            legs,
            total_length_m: if total_length_m.is_finite() {
                total_length_m
            } else {
                0.0
            },
            last_stop_reason: None,
            moving_for_s: 0.0,
            last_step_t_s: None,
        }
    }

    /// Whether the requested language has no table and English is used instead.
    pub fn language_fell_back(&self) -> bool {
        self.language_fell_back
    }

    pub fn total_length_m(&self) -> f64 {
        self.total_length_m
    }

    /// Whether every stop has been announced as reached.
    pub fn is_finished(&self) -> bool {
        self.legs.iter().all(|l| l.arrived)
    }

    /// The cue of a turn in place at a sharp corner (`stack/pivot.rs`).
    pub fn turn(&self, t_s: f64, left: bool) -> CueEvent {
        CueEvent {
            t_s,
            kind: CueEventKind::Turn,
            text: self.phrases.turn(left).to_owned(),
        }
    }

    /// The cue of a turn in place at a stop (the stack decides when).
    pub fn turn_around(&self, t_s: f64) -> CueEvent {
        CueEvent {
            t_s,
            kind: CueEventKind::TurnAround,
            text: self.phrases.turn_around().to_owned(),
        }
    }

    /// The cues of one tick, in speaking order. A non-finite `station_m` skips
    /// the station-driven cues this tick; transitions are still voiced.
    /// `obstruction` says what blocks the robot when the transition is a T6.
    pub fn step(
        &mut self,
        station_m: f64,
        state: SupervisorState,
        transition: Option<&TransitionRecord>,
        obstruction: Obstruction,
        t_s: f64,
    ) -> Vec<CueEvent> {
        let dt_s = self.last_step_t_s.map_or(0.0, |last| (t_s - last).max(0.0));
        self.last_step_t_s = Some(t_s);
        if state.is_moving() {
            self.moving_for_s += dt_s;
            if self.moving_for_s >= self.params.resume_clears_s {
                self.last_stop_reason = None;
            }
        } else {
            self.moving_for_s = 0.0;
        }
        let mut out = Vec::new();
        if let Some(record) = transition {
            self.on_transition(record, station_m, obstruction, t_s, &mut out);
        }
        if station_m.is_finite() {
            self.on_station(station_m, state, t_s, &mut out);
        }
        out
    }

    fn talkative(&self) -> bool {
        self.params.verbosity >= CueVerbosity::Normal
    }

    fn current_leg(&mut self) -> Option<&mut Leg> {
        self.legs.iter_mut().find(|l| !l.arrived)
    }

    fn on_transition(
        &mut self,
        record: &TransitionRecord,
        station_m: f64,
        obstruction: Obstruction,
        t_s: f64,
        out: &mut Vec<CueEvent>,
    ) {
        let phrases = self.phrases;
        let verbose = self.params.verbosity == CueVerbosity::Verbose;
        match record.transition {
            Transition::T3Acknowledged => {
                let start = self.current_leg().and_then(|leg| {
                    (!leg.started).then(|| {
                        leg.started = true;
                        leg.stop
                            .on_start
                            .clone()
                            .unwrap_or_else(|| phrases.start(&leg.stop.name))
                    })
                });
                match start {
                    Some(text) => push(out, t_s, CueEventKind::Start, text),
                    None if verbose => {
                        push(
                            out,
                            t_s,
                            CueEventKind::Resume,
                            phrases.going_on().to_owned(),
                        );
                    }
                    None => {}
                }
            }
            Transition::T7TrajectoryFound if verbose => {
                push(
                    out,
                    t_s,
                    CueEventKind::Resume,
                    phrases.going_on().to_owned(),
                );
            }
            Transition::T5DestinationReached => {
                if let Some(leg) = self.reached_leg(station_m)
                    && !leg.arrived
                {
                    leg.arrived = true;
                    let text = arrival_text(phrases, &leg.stop);
                    push(out, t_s, CueEventKind::Arrival, text);
                }
            }
            Transition::T6NoViableTrajectory => {
                let text = match obstruction {
                    Obstruction::Person => phrases.person_ahead(),
                    Obstruction::Static => phrases.way_blocked(),
                };
                self.push_stop_reason(text, t_s, out);
            }
            other => {
                if let Some(text) = phrases.stop_reason(other) {
                    self.push_stop_reason(text, t_s, out);
                }
            }
        }
    }

    /// The leg a "destination reached" at `station_m` completes: the stop
    /// nearest that station (already announced or not), or the first one not
    /// reached when the station is unknown.
    fn reached_leg(&mut self, station_m: f64) -> Option<&mut Leg> {
        if !station_m.is_finite() {
            return self.current_leg();
        }
        self.legs.iter_mut().min_by(|a, b| {
            let da = (a.stop.station_m - station_m).abs();
            let db = (b.stop.station_m - station_m).abs();
            da.total_cmp(&db)
        })
    }

    fn push_stop_reason(&mut self, text: &str, t_s: f64, out: &mut Vec<CueEvent>) {
        let repeated = self.last_stop_reason.as_ref().is_some_and(|(last, at_s)| {
            last == text && (t_s - at_s) < self.params.stop_reason_repeat_s
        });
        if !repeated {
            self.last_stop_reason = Some((text.to_owned(), t_s));
            push(out, t_s, CueEventKind::StopReason, text.to_owned());
        }
    }

    fn on_station(
        &mut self,
        station_m: f64,
        state: SupervisorState,
        t_s: f64,
        out: &mut Vec<CueEvent>,
    ) {
        let phrases = self.phrases;
        let radius_m = self.params.arrival_radius_m;
        // Arrivals first: a jump past several stops announces each, in order.
        for leg in self.legs.iter_mut().filter(|l| !l.arrived) {
            if station_m < leg.stop.station_m - radius_m {
                break;
            }
            leg.arrived = true;
            push(
                out,
                t_s,
                CueEventKind::Arrival,
                arrival_text(phrases, &leg.stop),
            );
        }
        if !(self.talkative() && state.is_moving()) {
            return;
        }
        self.landmark_cues(station_m, t_s, out);
        let every_m = self.params.remaining_every_m;
        let Some(leg) = self.current_leg() else {
            return;
        };
        let remaining_m = leg.stop.station_m - station_m;
        if let Some((ahead_m, text)) = &leg.stop.on_approach
            && !leg.approached
            && remaining_m <= *ahead_m
        {
            leg.approached = true;
            push(out, t_s, CueEventKind::Approach, text.clone());
        }
        if every_m.is_finite() && every_m > 0.0 {
            // Bucket k covers remaining in ((k-1)·every, k·every]; announce on entering a lower one.
            // Route lengths are far below i64's range: the cast cannot wrap.
            let bucket = (remaining_m / every_m).ceil() as i64;
            let crossed = leg.remaining_bucket.is_some_and(|last| bucket < last);
            leg.remaining_bucket = Some(bucket);
            // Inside the arrival radius the arrival cue says it all.
            if crossed && bucket > 0 && remaining_m > radius_m {
                let text = phrases.remaining(remaining_m, &leg.stop.name);
                push(out, t_s, CueEventKind::Remaining, text);
            }
        }
    }

    fn landmark_cues(&mut self, station_m: f64, t_s: f64, out: &mut Vec<CueEvent>) {
        let ahead_m = self.params.landmark_ahead_m;
        for landmark in self.landmarks.iter_mut().filter(|l| !l.done) {
            let distance_m = landmark.cue.station_m - station_m;
            if distance_m < 0.0 {
                // Passed without being announced (e.g. the run started beyond it).
                landmark.done = true;
            } else if distance_m <= ahead_m {
                landmark.done = true;
                let kind = match landmark.cue.kind {
                    CueKind::Door => CueEventKind::Door,
                    CueKind::Stairs => CueEventKind::Stairs,
                    CueKind::Crossing => CueEventKind::Crossing,
                };
                let text = self.phrases.landmark_ahead(
                    landmark.cue.kind,
                    landmark.cue.text.as_deref(),
                    distance_m,
                );
                push(out, t_s, kind, text);
            } else {
                break; // sorted by station: the rest are farther
            }
        }
    }
}

fn arrival_text(phrases: &dyn Phrasebook, stop: &StopCue) -> String {
    stop.on_arrival
        .clone()
        .unwrap_or_else(|| phrases.arrival(&stop.name))
}

fn push(out: &mut Vec<CueEvent>, t_s: f64, kind: CueEventKind, text: String) {
    out.push(CueEvent { t_s, kind, text });
}
