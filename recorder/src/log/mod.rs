//! Run logs (docs/design.md §6, §8): every tick as MCAP with Foxglove's
//! well-known schemas, so a run opens in Foxglove (the paper's viewer), and,
//! behind the `live` feature, the same channels over Foxglove's WebSocket
//! protocol on 127.0.0.1.
//!
//! | topic              | schema                    | what, when                                              |
//! |--------------------|---------------------------|---------------------------------------------------------|
//! | `/robot/pose`      | `foxglove.PoseInFrame`    | localized pose (`map`), every tick                      |
//! | `/transforms`      | `foxglove.FrameTransforms`| map → base_link from the localized pose, every tick     |
//! | `/lidar/points`    | `foxglove.PointCloud`     | the scan, levelled, every 8th column (`base_link`), ticks with a scan |
//! | `/lidar/obstacles` | `foxglove.PointCloud`     | the stack's non-ground points (`map`, z = 0), every tick |
//! | `/scene/tracks`    | `foxglove.SceneUpdate`    | a cylinder + id label per track (green user, blue confirmed, grey tentative), every tick |
//! | `/scene/plan`      | `foxglove.SceneUpdate`    | the mission polyline once at start; the DWA trajectory every tick |
//! | `/map`             | `foxglove.Grid`           | the navigability map (INT8 `occupancy` field), once at start |
//! | `/fsm`             | `foxglove.Log`            | one line per transition: states, T-number, reason       |
//! | `/fsm/state`       | `fsmstate.FsmState`       | {state, t_s} every tick (protobuf, foxglove's derive)   |
//! | `/cues`            | `foxglove.Log`            | one INFO line per spoken cue                             |
//! | `/telemetry`       | `budde.Telemetry` (JSON)  | references, force, user distance, quality, station, every tick |
//! | `/truth/robot`     | `foxglove.PoseInFrame`    | simulation only: the true robot pose                    |
//! | `/truth/user`      | `foxglove.PoseInFrame`    | simulation only: the true user, facing along their velocity |
//! | `/scene/people`    | `foxglove.SceneUpdate`    | simulation only: the user and pedestrians as cylinders  |
//!
//! `Grid` rather than `RawImage` for the map: `Grid` is the well-known schema the
//! 3D panel places in a frame (origin pose, cell size), like ROS's OccupancyGrid.
//! Log times are the tick's `t_s` (sim time) in ns; the static messages carry
//! the first tick's time. Mission and profile go into an MCAP metadata record `run`.

mod channels;
pub mod custom;
#[cfg(feature = "live")]
pub mod live;
pub mod mcap_writer;
pub mod scene;
pub mod schemas;

use std::collections::BTreeMap;
use std::path::PathBuf;

use budde_core::map::OccupancyGrid;
use budde_core::planning::plan::MissionPlan;
use thiserror::Error;

pub use channels::SCAN_COLUMN_STRIDE;
pub use custom::{FsmState, TelemetryMessage};
#[cfg(feature = "live")]
pub use live::{DEFAULT_LIVE_BIND, LiveView};
pub use mcap_writer::McapLog;

/// The topics of a run log.
pub mod topics {
    pub const ROBOT_POSE: &str = "/robot/pose";
    pub const TRUTH_ROBOT: &str = "/truth/robot";
    pub const TRUTH_USER: &str = "/truth/user";
    pub const LIDAR_POINTS: &str = "/lidar/points";
    pub const LIDAR_OBSTACLES: &str = "/lidar/obstacles";
    pub const SCENE_TRACKS: &str = "/scene/tracks";
    pub const SCENE_PLAN: &str = "/scene/plan";
    pub const SCENE_PEOPLE: &str = "/scene/people";
    pub const MAP: &str = "/map";
    pub const TRANSFORMS: &str = "/transforms";
    pub const FSM: &str = "/fsm";
    pub const FSM_STATE: &str = "/fsm/state";
    pub const CUES: &str = "/cues";
    pub const TELEMETRY: &str = "/telemetry";
}

/// What a log knows about its run besides the ticks.
#[derive(Debug, Clone)]
pub struct LogContext<'a> {
    /// Mission name, e.g. "entrance-cardiology".
    pub mission: String,
    /// User profile name, e.g. "blind-default".
    pub profile: String,
    /// Published once on `/scene/plan`.
    pub plan: Option<&'a MissionPlan>,
    /// Published once on `/map`.
    pub map: Option<&'a OccupancyGrid>,
}

/// What a finished log holds.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct LogStats {
    /// Messages written per topic (topics without messages are absent).
    pub messages_per_channel: BTreeMap<String, u64>,
}

/// Why a log could not be written (or a tick not logged).
#[derive(Debug, Error)]
pub enum LogError {
    #[error(
        "the log {path} already exists (a run's log is kept, never overwritten): name another file, or remove this one"
    )]
    Exists { path: PathBuf },
    #[error(
        "{path} is not a regular file (a device, a folder or a pipe): a run's log is a new .mcap file, written whole and then kept; name a file that does not exist yet"
    )]
    NotAFile { path: PathBuf },
    #[error("cannot create the log {path}: {source}")]
    Create {
        path: PathBuf,
        #[source]
        source: foxglove::FoxgloveError,
    },
    #[error("cannot finish the log {path}: {source}")]
    Finish {
        path: PathBuf,
        #[source]
        source: foxglove::FoxgloveError,
    },
    #[error("map has {cells} cells for {width} x {height}")]
    MapShape {
        width: u32,
        height: u32,
        cells: usize,
    },
    #[error("map resolution {0} m is not a positive number")]
    MapResolution(f64),
    #[error("tick {tick}: time {t_s} s is not a finite, non-negative time")]
    BadTime { tick: u64, t_s: f64 },
    #[error("tick {tick}: time went backwards to {t_s} s after {last_t_s} s")]
    TimeWentBackwards { tick: u64, t_s: f64, last_t_s: f64 },
    #[error("{count} tick(s) were not logged; the first: {first}")]
    RejectedTicks { count: u64, first: Box<LogError> },
    #[cfg(feature = "live")]
    #[error("cannot start the live view on {bind}: {source}")]
    Live {
        bind: std::net::SocketAddr,
        #[source]
        source: foxglove::FoxgloveError,
    },
}
