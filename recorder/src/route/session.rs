//! A recording session (docs/design.md §4.8): the technician drives the
//! robot along a corridor while localized poses stream in; the session gates
//! them (NaN, time going backwards, localization jumps), journals the accepted
//! ones, takes cue annotations and builds the edge(s) on [`finish`].
//!
//! Pure logic: times come with the poses, there is no clock.
//!
//! [`finish`]: RecordingSession::finish

use std::path::{Path, PathBuf};

use budde_core::geom::Pose2;
use budde_core::planning::routes::{CueKind, Environment, RouteGraph};

use super::build::{RecordedRoute, build_route};
use super::journal::{
    JOURNAL_VERSION, JournalRecord, JournalWriter, graph_path_for, journal_path_for, read_journal,
};
use super::snap::check_start;
use super::{EndPoint, RecorderError, RecorderParams, StartPoint};

/// A pose the gate let through.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcceptedPose {
    pub t_s: f64,
    pub pose: Pose2,
    pub quality: f64,
}

/// A cue annotated while recording, at the pose then current.
#[derive(Debug, Clone, PartialEq)]
pub struct PendingCue {
    /// Index into the accepted poses (0 if annotated before the first pose).
    pub pose_index: usize,
    pub kind: CueKind,
    pub text: Option<String>,
}

/// What the gate did with a pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseVerdict {
    Accepted,
    /// A NaN or infinite time, coordinate or heading.
    RejectedNonFinite,
    /// Quality NaN or outside [0, 1].
    RejectedBadQuality,
    /// Not later than the last accepted pose.
    RejectedTimeNotIncreasing,
    /// Farther from the last accepted pose than the robot can drive in the elapsed time.
    RejectedJump,
}

/// Counts of rejected poses, for the technician's display.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RejectCounts {
    pub non_finite: usize,
    pub bad_quality: usize,
    pub time_not_increasing: usize,
    pub jump: usize,
}

impl RejectCounts {
    pub fn total(&self) -> usize {
        self.non_finite + self.bad_quality + self.time_not_increasing + self.jump
    }
}

/// One recording in progress.
#[derive(Debug)]
pub struct RecordingSession {
    pub(crate) graph: RouteGraph,
    pub(crate) params: RecorderParams,
    pub(crate) start: StartPoint,
    pub(crate) poses: Vec<AcceptedPose>,
    pub(crate) cues: Vec<PendingCue>,
    pub(crate) environment: Environment,
    rejected: RejectCounts,
    journal: Option<JournalWriter>,
    finished: bool,
}

impl RecordingSession {
    /// Starts recording against the graph at `graph_path` (an empty graph if
    /// the file does not exist yet), journaling to `<graph_path>.journal`.
    /// Refuses to start over an existing journal: it holds a cut-off recording
    /// to [`recover`](Self::recover) or delete first.
    pub fn start(
        graph_path: &Path,
        params: RecorderParams,
        start: StartPoint,
    ) -> Result<Self, RecorderError> {
        let graph = load_or_empty(graph_path)?;
        let mut session = Self::start_in_memory(graph, params, start)?;
        let header = JournalRecord::Header {
            version: JOURNAL_VERSION,
            params,
            start: session.start.clone(),
        };
        session.journal = Some(JournalWriter::create(
            &journal_path_for(graph_path),
            &header,
        )?);
        Ok(session)
    }

    /// Starts recording against `graph` without a journal (tests, simulation).
    pub fn start_in_memory(
        graph: RouteGraph,
        params: RecorderParams,
        start: StartPoint,
    ) -> Result<Self, RecorderError> {
        params.validate()?;
        check_start(&graph, &start)?;
        Ok(Self {
            graph,
            params,
            start,
            poses: Vec::new(),
            cues: Vec::new(),
            environment: Environment::Indoor,
            rejected: RejectCounts::default(),
            journal: None,
            finished: false,
        })
    }

    /// Replays a journal left by a cut-off recording (`None` if there is no
    /// journal) and keeps journaling to it. The graph is re-read from the
    /// file the journal belongs to. Rejected-pose counts are not journaled and
    /// restart at zero.
    pub fn recover(journal_path: &Path) -> Result<Option<Self>, RecorderError> {
        let Some(read) = read_journal(journal_path)? else {
            return Ok(None);
        };
        let graph_path: PathBuf =
            graph_path_for(journal_path).ok_or_else(|| RecorderError::BadFile {
                path: journal_path.display().to_string(),
                line: 0,
                message: "a journal's name must end in `.journal` after the routes file's name"
                    .into(),
            })?;
        let graph = load_or_empty(&graph_path)?;
        let mut session = Self::start_in_memory(graph, read.params, read.start)?;
        for record in read.records {
            match record {
                JournalRecord::Pose {
                    t_s,
                    x_m,
                    y_m,
                    yaw_rad,
                    quality,
                } => {
                    session.push_pose(t_s, Pose2::new(x_m, y_m, yaw_rad), quality)?;
                }
                JournalRecord::Cue { kind, text } => session.annotate(kind, text)?,
                JournalRecord::Environment(env) => session.set_environment(env)?,
                JournalRecord::Header { .. } => {}
            }
        }
        session.journal = Some(read.writer);
        Ok(Some(session))
    }

    /// Offers a localized pose. Errors only if the journal cannot be written.
    pub fn push_pose(
        &mut self,
        t_s: f64,
        pose: Pose2,
        quality: f64,
    ) -> Result<PoseVerdict, RecorderError> {
        let verdict = self.gate(t_s, pose, quality);
        match verdict {
            PoseVerdict::Accepted => {
                self.poses.push(AcceptedPose { t_s, pose, quality });
                self.journal_append(&JournalRecord::Pose {
                    t_s,
                    x_m: pose.x_m,
                    y_m: pose.y_m,
                    yaw_rad: pose.yaw_rad,
                    quality,
                })?;
            }
            PoseVerdict::RejectedNonFinite => self.rejected.non_finite += 1,
            PoseVerdict::RejectedBadQuality => self.rejected.bad_quality += 1,
            PoseVerdict::RejectedTimeNotIncreasing => self.rejected.time_not_increasing += 1,
            PoseVerdict::RejectedJump => self.rejected.jump += 1,
        }
        Ok(verdict)
    }

    /// Simplification: a genuine relocalization jump rejects every later pose
    /// too (they are all far from the last accepted one); the growing jump
    /// count tells the technician to restart the recording.
    fn gate(&self, t_s: f64, pose: Pose2, quality: f64) -> PoseVerdict {
        if ![t_s, pose.x_m, pose.y_m, pose.yaw_rad]
            .iter()
            .all(|v| v.is_finite())
        {
            return PoseVerdict::RejectedNonFinite;
        }
        if !(0.0..=1.0).contains(&quality) {
            return PoseVerdict::RejectedBadQuality;
        }
        let Some(last) = self.poses.last() else {
            return PoseVerdict::Accepted;
        };
        let dt_s = t_s - last.t_s;
        if dt_s <= 0.0 {
            return PoseVerdict::RejectedTimeNotIncreasing;
        }
        let moved_m = (pose.position() - last.pose.position()).norm();
        if moved_m > self.params.max_jump_speed_mps * dt_s + self.params.jump_slack_m {
            return PoseVerdict::RejectedJump;
        }
        PoseVerdict::Accepted
    }

    /// Annotates a cue (door, stairs, crossing) at the current position.
    pub fn annotate(&mut self, kind: CueKind, text: Option<String>) -> Result<(), RecorderError> {
        self.cues.push(PendingCue {
            pose_index: self.poses.len().saturating_sub(1),
            kind,
            text: text.clone(),
        });
        self.journal_append(&JournalRecord::Cue { kind, text })
    }

    /// Sets the environment written on the edge (indoor by default).
    pub fn set_environment(&mut self, environment: Environment) -> Result<(), RecorderError> {
        self.environment = environment;
        self.journal_append(&JournalRecord::Environment(environment))
    }

    fn journal_append(&mut self, record: &JournalRecord) -> Result<(), RecorderError> {
        match &mut self.journal {
            Some(writer) => writer.append(record),
            None => Ok(()),
        }
    }

    /// Builds the edge (two for `two_way`) from the accepted poses: decimation,
    /// Douglas–Peucker, snapping, cue stations, metadata. The journal stays
    /// until [`RouteStore::commit_edge`](super::RouteStore::commit_edge) removes it.
    /// On an error the session stays open (e.g. to choose another end point).
    pub fn finish(
        &mut self,
        end: EndPoint,
        two_way: bool,
        recorded_at: String,
        map_sha256: String,
    ) -> Result<RecordedRoute, RecorderError> {
        if self.finished {
            return Err(RecorderError::AlreadyFinished);
        }
        let route = build_route(self, &end, two_way, recorded_at, map_sha256)?;
        self.finished = true;
        self.journal = None;
        Ok(route)
    }

    pub fn accepted_poses(&self) -> &[AcceptedPose] {
        &self.poses
    }

    pub fn rejected(&self) -> RejectCounts {
        self.rejected
    }

    pub fn cues(&self) -> &[PendingCue] {
        &self.cues
    }

    pub fn environment(&self) -> Environment {
        self.environment
    }

    /// The journal being written, if any.
    pub fn journal_path(&self) -> Option<&Path> {
        self.journal.as_ref().map(JournalWriter::path)
    }
}

/// Loads the routes file, or an empty graph named after it if there is none yet.
pub(crate) fn load_or_empty(path: &Path) -> Result<RouteGraph, RecorderError> {
    if path.exists() {
        Ok(RouteGraph::load(path)?)
    } else {
        let name = path
            .file_stem()
            .map_or_else(|| "routes".into(), |s| s.to_string_lossy().into_owned());
        Ok(RouteGraph::new(&name))
    }
}
