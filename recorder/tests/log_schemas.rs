//! The conversions to Foxglove messages against independent references:
//! closed forms for the scan and the quaternion, Foxglove's documented Grid
//! indexing, and the JSON rules for telemetry.

mod log_fixtures;

use budde_core::geom::Pose2;
use budde_core::supervisor::{SupervisorState, Transition, TransitionRecord};
use budde_recorder::log::TelemetryMessage;
use budde_recorder::log::scene::{
    CONFIRMED_COLOR, LOCAL_PLAN_ID, TENTATIVE_COLOR, USER_COLOR, local_plan_scene, tracks_scene,
};
use budde_recorder::log::schemas::{
    occupancy_grid, quaternion_from_yaw, scan_points, time_ns, transition_log,
};
use foxglove::Encode;
use foxglove::messages::log::Level;
use foxglove::messages::scene_entity_deletion::Type as DeletionType;
use log_fixtures as fx;

#[test]
fn time_is_nanoseconds_and_hostile_times_are_refused() {
    assert_eq!(time_ns(0.1), Some(100_000_000));
    assert_eq!(time_ns(12.345_678_9), Some(12_345_678_900));
    assert_eq!(time_ns(f64::NAN), None);
    assert_eq!(time_ns(-0.1), None);
    assert_eq!(time_ns(f64::INFINITY), None);
    assert_eq!(time_ns(5e9), None, "past u32 seconds");
}

#[test]
fn yaw_quaternion_rotates_x_onto_the_heading() {
    // v' = v + 2w(q×v) + 2q×(q×v) for v = x̂, q = (0, 0, z): v' = (1 − 2z², 2wz, 0),
    // which must equal (cos yaw, sin yaw, 0) to 1e-12.
    for yaw in [-3.0, -0.5, 0.0, 0.7, 3.1] {
        let q = quaternion_from_yaw(yaw);
        assert!((q.x, q.y) == (0.0, 0.0));
        assert!((q.z * q.z + q.w * q.w - 1.0).abs() < 1e-12);
        assert!((1.0 - 2.0 * q.z * q.z - f64::cos(yaw)).abs() < 1e-12);
        assert!((2.0 * q.w * q.z - f64::sin(yaw)).abs() < 1e-12);
    }
}

#[test]
fn pitched_scan_is_levelled_with_the_closed_form() {
    // A forward beam (elevation 0, azimuth 0) of 2 m with the sensor 10° nose
    // down hits at x = 2 cos 10°, z = h − 2 sin 10° (to 1e-5 m, float32).
    let mut image = fx::tiny_scan();
    image.col_pitch_rad = vec![10f64.to_radians(); image.cols];
    image.row_elevation_rad = vec![0.0, 0.0];
    let points = scan_points(&image, 8).expect("valid image");
    let p = points[0];
    let (s, c) = 10f64.to_radians().sin_cos();
    assert!((f64::from(p[0]) - 2.0 * c).abs() < 1e-5);
    assert!(f64::from(p[1]).abs() < 1e-6);
    assert!((f64::from(p[2]) - (fx::SENSOR_HEIGHT_M - 2.0 * s)).abs() < 1e-5);
    // Stride 1 keeps column 5's return too: 4 returns in all.
    assert_eq!(scan_points(&image, 1).expect("valid").len(), 4);
}

#[test]
fn a_truncated_scan_is_an_error() {
    let mut image = fx::tiny_scan();
    image.ranges_m.truncate(10);
    assert!(scan_points(&image, 8).is_err());
    image = fx::tiny_scan();
    image.col_pitch_rad[3] = f64::NAN;
    assert!(scan_points(&image, 8).is_err());
}

#[test]
fn grid_cells_sit_where_foxglove_puts_them() {
    // Foxglove: the element at byte i has its corner at
    // x = (i % row_stride) / cell_stride · cell_size.x, y = i / row_stride · cell_size.y.
    let map = fx::grid();
    let grid = occupancy_grid(&map, 7).expect("grid");
    for y in 0..map.height {
        for x in 0..map.width {
            let i = (y * grid.row_stride + x * grid.cell_stride) as usize;
            let cell = grid.cell_size.expect("cell size");
            let corner_x = f64::from((i as u32 % grid.row_stride) / grid.cell_stride) * cell.x;
            let corner_y = f64::from(i as u32 / grid.row_stride) * cell.y;
            assert!((corner_x - f64::from(x) * map.resolution_m).abs() < 1e-12);
            assert!((corner_y - f64::from(y) * map.resolution_m).abs() < 1e-12);
            assert_eq!(grid.data[i] as i8, map.get(x, y).expect("cell"));
        }
    }
    let origin = grid.pose.expect("pose").position.expect("position");
    assert_eq!((origin.x, origin.y), (map.origin.x_m, map.origin.y_m));
    let mut bad = fx::grid();
    bad.resolution_m = f64::NAN;
    assert!(occupancy_grid(&bad, 0).is_err());
}

#[test]
fn tracks_are_coloured_and_labelled_and_replace_the_last_tick() {
    let scene = tracks_scene(&fx::tracks(), 0);
    assert_eq!(scene.deletions.len(), 1);
    assert_eq!(scene.deletions[0].r#type, DeletionType::All as i32);
    let colors: Vec<_> = scene
        .entities
        .iter()
        .map(|e| e.cylinders[0].color)
        .collect();
    assert_eq!(
        colors,
        vec![
            Some(USER_COLOR),
            Some(CONFIRMED_COLOR),
            Some(TENTATIVE_COLOR)
        ]
    );
    let labels: Vec<&str> = scene
        .entities
        .iter()
        .map(|e| e.texts[0].text.as_str())
        .collect();
    assert_eq!(labels, vec!["user 3", "7", "9?"]);
    let ids: Vec<&str> = scene.entities.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, vec!["track/3", "track/7", "track/9"]);
}

#[test]
fn an_empty_local_plan_deletes_the_old_one() {
    let empty = local_plan_scene(&[], 0);
    assert!(empty.entities.is_empty());
    assert_eq!(empty.deletions[0].id, LOCAL_PLAN_ID);
    assert_eq!(empty.deletions[0].r#type, DeletionType::MatchingId as i32);
    let pose = Pose2 {
        x_m: 1.0,
        y_m: 2.0,
        yaw_rad: 0.0,
    };
    let one = local_plan_scene(&[pose, pose], 0);
    assert_eq!(one.entities[0].lines[0].points.len(), 2);
}

#[test]
fn stops_are_warnings_and_resumes_information() {
    let record = |to| TransitionRecord {
        t_s: 1.0,
        from: SupervisorState::Cruise,
        to,
        transition: Transition::T6NoViableTrajectory,
        reason: "blocked".to_string(),
    };
    assert_eq!(
        transition_log(&record(SupervisorState::StoppedRobot), 0).level,
        Level::Warning as i32
    );
    assert_eq!(
        transition_log(&record(SupervisorState::Lost), 0).level,
        Level::Warning as i32
    );
    assert_eq!(
        transition_log(&record(SupervisorState::Cruise), 0).level,
        Level::Info as i32
    );
    let stamp = transition_log(&record(SupervisorState::Cruise), 0)
        .timestamp
        .expect("stamp");
    assert_eq!(
        stamp.total_nanos(),
        1_000_000_000,
        "the transition's own time"
    );
}

#[test]
fn telemetry_json_has_a_schema_and_writes_nan_as_null() {
    let mut outputs = fx::outputs(0);
    outputs.telemetry.handle_force_n = f64::NAN; // a failed load cell
    let msg = TelemetryMessage::from_outputs(&outputs);
    let mut buf = Vec::new();
    msg.encode(&mut buf).expect("encode");
    let json: serde_json::Value = serde_json::from_slice(&buf).expect("valid JSON");
    assert!(json["handle_force_n"].is_null());
    assert_eq!(json["tether_force_ref_n"], 5.0);
    let schema = TelemetryMessage::get_schema().expect("schema");
    assert_eq!(
        (schema.name.as_str(), schema.encoding.as_str()),
        ("budde.Telemetry", "jsonschema")
    );
    let schema: serde_json::Value = serde_json::from_slice(&schema.data).expect("schema JSON");
    let fields = json.as_object().expect("object").keys();
    for field in fields {
        assert!(
            schema["properties"].get(field).is_some(),
            "{field} missing from the schema"
        );
    }
}
