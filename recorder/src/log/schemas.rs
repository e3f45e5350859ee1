//! Our types as Foxglove's well-known messages (docs/design.md §6): poses, transforms,
//! point clouds, the navigability grid and log lines. Pure conversions, no I/O;
//! the scene entities (tracks, plans, people) are in [`super::scene`].
//!
//! Frames: `map` (the map frame of the localized pose and of the grid) and
//! `base_link` (the robot, x forward, y left, z up from the floor; planar, so
//! the scan is levelled with each column's pitch and roll before it is drawn).

use budde_core::geom::{Pose2, Vec2};
use budde_core::map::OccupancyGrid;
use budde_core::perception::ground::level_from_sensor;
use budde_core::perception::range_image::is_return;
use budde_core::perception::{RangeImage, RangeImageError};
use budde_core::supervisor::{CueEvent, TransitionRecord};
use foxglove::bytes::Bytes;
use foxglove::messages::log::Level;
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{
    FrameTransform, FrameTransforms, Grid, Log, PackedElementField, PointCloud, Pose, PoseInFrame,
    Quaternion, Timestamp, Vector2, Vector3,
};

use super::LogError;

/// The map frame (the localized pose, the grid, tracks and plans).
pub const MAP_FRAME: &str = "map";
/// The robot's planar body frame.
pub const ROBOT_FRAME: &str = "base_link";

/// Simulation (or robot) time in seconds as MCAP nanoseconds; `None` when the
/// time is NaN, negative or past what Foxglove's `Timestamp` holds (year 2106).
pub fn time_ns(t_s: f64) -> Option<u64> {
    let max_s = f64::from(u32::MAX);
    (t_s.is_finite() && (0.0..max_s).contains(&t_s)).then(|| (t_s * 1e9).round() as u64)
}

/// A message timestamp from MCAP nanoseconds.
pub fn timestamp(t_ns: u64) -> Timestamp {
    // Both parts fit: `time_ns` caps seconds below u32::MAX and nsec < 1e9.
    let sec = u32::try_from(t_ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (t_ns % 1_000_000_000) as u32)
}

/// A yaw about z as a unit quaternion (x, y, z, w).
pub fn quaternion_from_yaw(yaw_rad: f64) -> Quaternion {
    let (s, c) = (0.5 * yaw_rad).sin_cos();
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: s,
        w: c,
    }
}

/// A planar point at height `z_m` with identity orientation, or with `yaw_rad`.
pub fn pose_at(x_m: f64, y_m: f64, z_m: f64, yaw_rad: f64) -> Pose {
    Pose {
        position: Some(Vector3 {
            x: x_m,
            y: y_m,
            z: z_m,
        }),
        orientation: Some(quaternion_from_yaw(yaw_rad)),
    }
}

/// A planar pose on the floor.
pub fn pose_from_pose2(pose: &Pose2) -> Pose {
    pose_at(pose.x_m, pose.y_m, 0.0, pose.yaw_rad)
}

/// `/robot/pose`, `/truth/robot`, `/truth/user`.
pub fn pose_in_frame(pose: &Pose2, frame_id: &str, t_ns: u64) -> PoseInFrame {
    PoseInFrame {
        timestamp: Some(timestamp(t_ns)),
        frame_id: frame_id.to_string(),
        pose: Some(pose_from_pose2(pose)),
    }
}

/// `/transforms`: map → base_link from the localized pose.
pub fn map_to_base_link(pose: &Pose2, t_ns: u64) -> FrameTransforms {
    FrameTransforms {
        transforms: vec![FrameTransform {
            timestamp: Some(timestamp(t_ns)),
            parent_frame_id: MAP_FRAME.to_string(),
            child_frame_id: ROBOT_FRAME.to_string(),
            translation: Some(Vector3 {
                x: pose.x_m,
                y: pose.y_m,
                z: 0.0,
            }),
            rotation: Some(quaternion_from_yaw(pose.yaw_rad)),
        }],
    }
}

/// Bytes per point of our clouds: x, y, z as little-endian float32.
pub const POINT_STRIDE_BYTES: u32 = 12;

/// A cloud of `[x, y, z]` points in `frame_id` (non-finite points are dropped:
/// they would poison Foxglove's bounds).
pub fn point_cloud(points: &[[f32; 3]], frame_id: &str, t_ns: u64) -> PointCloud {
    let field = |name: &str, offset: u32| PackedElementField {
        name: name.to_string(),
        offset,
        r#type: NumericType::Float32 as i32,
    };
    let mut data = Vec::with_capacity(points.len() * POINT_STRIDE_BYTES as usize);
    for p in points.iter().filter(|p| p.iter().all(|v| v.is_finite())) {
        for v in p {
            data.extend_from_slice(&v.to_le_bytes());
        }
    }
    PointCloud {
        timestamp: Some(timestamp(t_ns)),
        frame_id: frame_id.to_string(),
        pose: Some(pose_at(0.0, 0.0, 0.0, 0.0)),
        point_stride: POINT_STRIDE_BYTES,
        fields: vec![field("x", 0), field("y", 4), field("z", 8)],
        data: Bytes::from(data),
    }
}

/// `/lidar/obstacles`: the stack's non-ground points (map frame, on the floor).
pub fn obstacle_cloud(points_m: &[Vec2], t_ns: u64) -> PointCloud {
    let points: Vec<[f32; 3]> = points_m
        .iter()
        .map(|p| [p.x as f32, p.y as f32, 0.0])
        .collect();
    point_cloud(&points, MAP_FRAME, t_ns)
}

/// The scan's returns in the levelled robot frame (z up from the floor), every
/// `column_stride`-th column (decimated for display: a full RS16 scan is 28 800
/// pixels a tick). Invalid images are an error; pixels without a return are skipped.
pub fn scan_points(
    image: &RangeImage,
    column_stride: usize,
) -> Result<Vec<[f32; 3]>, RangeImageError> {
    image.validate()?;
    let row_trig: Vec<(f64, f64)> = image
        .row_elevation_rad
        .iter()
        .map(|e| e.sin_cos())
        .collect();
    let mut points = Vec::new();
    for c in (0..image.cols).step_by(column_stride.max(1)) {
        let m = level_from_sensor(image.col_pitch_rad[c], image.col_roll_rad[c]);
        let (sa, ca) = image.col_azimuth_rad[c].sin_cos();
        for (r, &(se, ce)) in row_trig.iter().enumerate() {
            let d_m = image.range_at(r, c);
            if !is_return(d_m) {
                continue;
            }
            let d_m = f64::from(d_m);
            let v = [d_m * ce * ca, d_m * ce * sa, d_m * se];
            let row = |k: usize| m[k][0] * v[0] + m[k][1] * v[1] + m[k][2] * v[2];
            points.push([
                row(0) as f32,
                row(1) as f32,
                (row(2) + image.sensor_height_m) as f32,
            ]);
        }
    }
    Ok(points)
}

/// `/map`: the navigability grid. Our cells already have Foxglove's layout
/// (row-major, row 0 at the origin corner), so each cell is one INT8 byte
/// (100 occupied, 0 free, −1 unknown).
pub fn occupancy_grid(grid: &OccupancyGrid, t_ns: u64) -> Result<Grid, LogError> {
    let expected = grid.width as usize * grid.height as usize;
    if expected == 0 || grid.cells.len() != expected {
        return Err(LogError::MapShape {
            width: grid.width,
            height: grid.height,
            cells: grid.cells.len(),
        });
    }
    if !(grid.resolution_m.is_finite() && grid.resolution_m > 0.0) {
        return Err(LogError::MapResolution(grid.resolution_m));
    }
    let data: Vec<u8> = grid.cells.iter().map(|&v| v.to_le_bytes()[0]).collect();
    Ok(Grid {
        timestamp: Some(timestamp(t_ns)),
        frame_id: MAP_FRAME.to_string(),
        pose: Some(pose_from_pose2(&grid.origin)),
        column_count: grid.width,
        cell_size: Some(Vector2 {
            x: grid.resolution_m,
            y: grid.resolution_m,
        }),
        row_stride: grid.width,
        cell_stride: 1,
        fields: vec![PackedElementField {
            name: "occupancy".to_string(),
            offset: 0,
            r#type: NumericType::Int8 as i32,
        }],
        data: Bytes::from(data),
    })
}

/// `/fsm`: one line per transition, e.g. `CRUISE → STOPPED HUMAN (T5): user lost`.
/// Entering a stop or LOST is a warning; resuming is information.
pub fn transition_log(record: &TransitionRecord, t_ns: u64) -> Log {
    let level = if record.to.is_moving() {
        Level::Info
    } else {
        Level::Warning
    };
    Log {
        timestamp: Some(timestamp(time_ns(record.t_s).unwrap_or(t_ns))),
        level: level as i32,
        message: format!(
            "{} → {} (T{} {:?}): {}",
            record.from,
            record.to,
            record.transition.number(),
            record.transition,
            record.reason
        ),
        name: "supervisor".to_string(),
        file: String::new(),
        line: 0,
    }
}

/// `/cues`: the spoken text, level INFO, the cue kind as the logger name.
pub fn cue_log(cue: &CueEvent, t_ns: u64) -> Log {
    Log {
        timestamp: Some(timestamp(time_ns(cue.t_s).unwrap_or(t_ns))),
        level: Level::Info as i32,
        message: cue.text.clone(),
        name: format!("cues/{:?}", cue.kind),
        file: String::new(),
        line: 0,
    }
}
