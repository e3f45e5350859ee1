//! MCAP run logs read back with the `mcap` crate (docs/design.md §6): topics, schema
//! names and encodings, message counts, log times, decoded contents, and bad
//! input (paths, times, maps) giving typed errors.

mod log_fixtures;

use std::collections::BTreeMap;
use std::path::Path;

use budde_core::stack::{TickRecord, TickSink};
use budde_recorder::log::{LogContext, LogError, McapLog, topics};
use foxglove::Decode;
use foxglove::messages::log::Level;
use foxglove::messages::{Grid, Log, PointCloud, PoseInFrame};
use log_fixtures as fx;

fn context<'a>(
    plan: Option<&'a budde_core::planning::plan::MissionPlan>,
    map: Option<&'a budde_core::map::OccupancyGrid>,
) -> LogContext<'a> {
    LogContext {
        mission: "entrance-cardiology".to_string(),
        profile: "blind-default".to_string(),
        plan,
        map,
    }
}

/// Writes the fixture's ticks; returns the stats and the file's bytes.
fn write_fixture_log(path: &Path) -> (BTreeMap<String, u64>, Vec<u8>) {
    let (plan, map) = (fx::plan(), fx::grid());
    let mut log = McapLog::create(path, context(Some(&plan), Some(&map))).expect("create");
    for i in 0..fx::TICKS {
        let (inputs, outputs, truth) = (fx::inputs(i), fx::outputs(i), fx::truth(i));
        log.record(&TickRecord {
            tick: i as u64,
            inputs: &inputs,
            outputs: &outputs,
            truth: Some(&truth),
        });
    }
    let stats = log.finish().expect("finish");
    (
        stats.messages_per_channel,
        std::fs::read(path).expect("read back"),
    )
}

struct Read {
    topic: String,
    schema_name: String,
    schema_encoding: String,
    message_encoding: String,
    log_time: u64,
    data: Vec<u8>,
}

fn read_messages(bytes: &[u8]) -> Vec<Read> {
    mcap::MessageStream::new(bytes)
        .expect("mcap stream")
        .map(|m| {
            let m = m.expect("message");
            let schema = m
                .channel
                .schema
                .as_ref()
                .expect("every channel has a schema");
            Read {
                topic: m.channel.topic.clone(),
                schema_name: schema.name.clone(),
                schema_encoding: schema.encoding.clone(),
                message_encoding: m.channel.message_encoding.clone(),
                log_time: m.log_time,
                data: m.data.into_owned(),
            }
        })
        .collect()
}

fn ns(t_s: f64) -> u64 {
    (t_s * 1e9).round() as u64
}

#[test]
fn counts_schemas_and_times_match_the_ticks() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (stats, bytes) = write_fixture_log(&dir.path().join("run.mcap"));
    let messages = read_messages(&bytes);

    // Expected counts from the fixture: 5 ticks, scans on ticks 0/2/4, the
    // mission plan once plus a local plan (or its deletion) per tick, one map,
    // transitions on ticks 1 and 3, cues 1 + 2.
    let expected: BTreeMap<String, u64> = [
        (topics::ROBOT_POSE, 5),
        (topics::TRANSFORMS, 5),
        (topics::LIDAR_POINTS, 3),
        (topics::LIDAR_OBSTACLES, 5),
        (topics::SCENE_TRACKS, 5),
        (topics::SCENE_PLAN, 6),
        (topics::MAP, 1),
        (topics::FSM, 2),
        (topics::FSM_STATE, 5),
        (topics::CUES, 3),
        (topics::TELEMETRY, 5),
        (topics::TRUTH_ROBOT, 5),
        (topics::TRUTH_USER, 5),
        (topics::SCENE_PEOPLE, 5),
    ]
    .into_iter()
    .map(|(t, n)| (t.to_string(), n))
    .collect();
    let mut read_counts = BTreeMap::new();
    for m in &messages {
        *read_counts.entry(m.topic.clone()).or_insert(0_u64) += 1;
    }
    assert_eq!(read_counts, expected, "messages in the file");
    assert_eq!(stats, expected, "the writer's own stats");

    let schemas: BTreeMap<&str, (&str, &str, &str)> = messages
        .iter()
        .map(|m| {
            let triple = (
                m.schema_name.as_str(),
                m.schema_encoding.as_str(),
                m.message_encoding.as_str(),
            );
            (m.topic.as_str(), triple)
        })
        .collect();
    let protobuf = |name| (name, "protobuf", "protobuf");
    assert_eq!(
        schemas[topics::ROBOT_POSE],
        protobuf("foxglove.PoseInFrame")
    );
    assert_eq!(
        schemas[topics::TRUTH_USER],
        protobuf("foxglove.PoseInFrame")
    );
    assert_eq!(
        schemas[topics::TRANSFORMS],
        protobuf("foxglove.FrameTransforms")
    );
    assert_eq!(
        schemas[topics::LIDAR_POINTS],
        protobuf("foxglove.PointCloud")
    );
    assert_eq!(
        schemas[topics::SCENE_TRACKS],
        protobuf("foxglove.SceneUpdate")
    );
    assert_eq!(
        schemas[topics::SCENE_PLAN],
        protobuf("foxglove.SceneUpdate")
    );
    assert_eq!(schemas[topics::MAP], protobuf("foxglove.Grid"));
    assert_eq!(schemas[topics::FSM], protobuf("foxglove.Log"));
    assert_eq!(schemas[topics::CUES], protobuf("foxglove.Log"));
    assert_eq!(schemas[topics::FSM_STATE], protobuf("fsmstate.FsmState"));
    assert_eq!(
        schemas[topics::TELEMETRY],
        ("budde.Telemetry", "jsonschema", "json")
    );

    // Log times: non-decreasing in file order, the first at the first tick
    // (static messages included), and each pose at its tick's t_s · 1e9.
    assert!(messages.windows(2).all(|w| w[0].log_time <= w[1].log_time));
    assert_eq!(messages[0].log_time, ns(fx::T0_S));
    let pose_times: Vec<u64> = messages
        .iter()
        .filter(|m| m.topic == topics::ROBOT_POSE)
        .map(|m| m.log_time)
        .collect();
    let tick_times: Vec<u64> = (0..fx::TICKS).map(|i| ns(fx::t_s(i))).collect();
    assert_eq!(pose_times, tick_times);
}

#[test]
fn decoded_messages_carry_the_ticks_values() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (_, bytes) = write_fixture_log(&dir.path().join("run.mcap"));
    let messages = read_messages(&bytes);
    let on = |topic: &str| -> Vec<&Read> { messages.iter().filter(|m| m.topic == topic).collect() };

    // Poses: x/y exact to 1e-9 m, yaw = 2·atan2(q.z, q.w) to 1e-12 rad.
    for (i, m) in on(topics::ROBOT_POSE).iter().enumerate() {
        let msg = PoseInFrame::decode(m.data.as_slice()).expect("decode pose");
        let pose = msg.pose.expect("pose");
        let (p, q) = (pose.position.expect("p"), pose.orientation.expect("q"));
        let want = fx::pose(i);
        assert_eq!(msg.frame_id, "map");
        assert!((p.x - want.x_m).abs() < 1e-9 && (p.y - want.y_m).abs() < 1e-9);
        assert!((2.0 * q.z.atan2(q.w) - want.yaw_rad).abs() < 1e-12);
        let stamp = msg.timestamp.expect("stamp");
        assert_eq!(stamp.total_nanos(), ns(fx::t_s(i)));
    }

    // Scan of tick 0: columns 0 and 8 only (stride 8), the NaN skipped: 3 points,
    // checked against the closed form (d cos e cos a, d cos e sin a, h + d sin e)
    // to 1e-5 m (float32).
    let cloud = PointCloud::decode(on(topics::LIDAR_POINTS)[0].data.as_slice()).expect("cloud");
    assert_eq!(cloud.frame_id, "base_link");
    assert_eq!(cloud.point_stride, 12);
    let points: Vec<[f32; 3]> = cloud
        .data
        .chunks_exact(12)
        .map(|c| {
            let f =
                |k: usize| f32::from_le_bytes([c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]]);
            [f(0), f(1), f(2)]
        })
        .collect();
    let closed = |d: f64, e_deg: f64, a_rad: f64| {
        let e = e_deg.to_radians();
        [
            d * e.cos() * a_rad.cos(),
            d * e.cos() * a_rad.sin(),
            fx::SENSOR_HEIGHT_M + d * e.sin(),
        ]
    };
    let want = [
        closed(2.0, 1.0, 0.0),
        closed(3.0, -1.0, 0.0),
        closed(5.0, 1.0, 0.8),
    ];
    assert_eq!(points.len(), want.len());
    for (p, w) in points.iter().zip(want) {
        for k in 0..3 {
            assert!((f64::from(p[k]) - w[k]).abs() < 1e-5, "{p:?} vs {w:?}");
        }
    }
    // Obstacles: the NaN point is dropped, the other one kept.
    let obstacles =
        PointCloud::decode(on(topics::LIDAR_OBSTACLES)[0].data.as_slice()).expect("obs");
    assert_eq!(obstacles.data.len(), 12);

    // The map: INT8 cells in our (= Foxglove's) row-major, bottom-row-first order.
    let grid = Grid::decode(on(topics::MAP)[0].data.as_slice()).expect("grid");
    let cells: Vec<i8> = grid.data.iter().map(|&b| b as i8).collect();
    assert_eq!(cells, fx::grid().cells);
    assert_eq!(
        (grid.column_count, grid.row_stride, grid.cell_stride),
        (3, 3, 1)
    );

    // Transitions and cues.
    let fsm: Vec<Log> = on(topics::FSM)
        .iter()
        .map(|m| Log::decode(m.data.as_slice()).expect("log"))
        .collect();
    assert_eq!(fsm[0].level, Level::Info as i32);
    assert!(fsm[0].message.starts_with("LOW SPEED → CRUISE (T4"));
    assert_eq!(fsm[1].level, Level::Warning as i32);
    assert!(
        fsm[1].message.contains("STOPPED HUMAN") && fsm[1].message.ends_with("user 2.7 m behind")
    );
    let cue_texts: Vec<String> = on(topics::CUES)
        .iter()
        .map(|m| {
            let log = Log::decode(m.data.as_slice()).expect("cue");
            assert_eq!(log.level, Level::Info as i32);
            log.message
        })
        .collect();
    let want_cues: Vec<String> = (0..fx::TICKS).flat_map(fx::cues).map(|c| c.text).collect();
    assert_eq!(cue_texts, want_cues);

    // Telemetry JSON: values by name; an absent user distance is null.
    let telemetry: Vec<serde_json::Value> = on(topics::TELEMETRY)
        .iter()
        .map(|m| serde_json::from_slice(&m.data).expect("json"))
        .collect();
    assert_eq!(
        telemetry[2]["v_ref_mps"],
        serde_json::json!(fx::outputs(2).v_ref_mps)
    );
    assert_eq!(telemetry[2]["state"], "CRUISE");
    assert_eq!(telemetry[1]["user_distance_m"], serde_json::json!(1.2));
    assert!(telemetry[4]["user_distance_m"].is_null());
    assert_eq!(telemetry[0]["track_count"], 3);
}

#[test]
fn run_metadata_names_mission_and_profile() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (_, bytes) = write_fixture_log(&dir.path().join("run.mcap"));
    let mut found = None;
    for record in mcap::read::LinearReader::new(&bytes).expect("reader") {
        if let mcap::records::Record::Metadata(m) = record.expect("record") {
            found = Some(m);
        }
    }
    let m = found.expect("a metadata record");
    assert_eq!(m.name, "run");
    assert_eq!(m.metadata["mission"], "entrance-cardiology");
    assert_eq!(m.metadata["profile"], "blind-default");
}

#[test]
fn a_missing_folder_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("no-such-folder").join("run.mcap");
    let err = McapLog::create(&path, context(None, None)).expect_err("must fail");
    assert!(matches!(err, LogError::Create { .. }), "{err}");
}

#[test]
fn an_existing_log_is_not_overwritten() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    std::fs::write(&path, b"previous run").expect("write");
    let err = McapLog::create(&path, context(None, None)).expect_err("must fail");
    assert!(matches!(err, LogError::Exists { .. }), "{err}");
    assert!(err.to_string().contains("already exists"), "{err}");
    assert_eq!(std::fs::read(&path).expect("read"), b"previous run");
    // A device or a folder at the path: said to be no file, not "File exists".
    #[cfg(unix)]
    {
        let err = McapLog::create(std::path::Path::new("/dev/full"), context(None, None))
            .expect_err("must fail");
        assert!(matches!(err, LogError::NotAFile { .. }), "{err}");
        assert!(err.to_string().contains("not a regular file"), "{err}");
    }
    let err = McapLog::create(dir.path(), context(None, None)).expect_err("must fail");
    assert!(matches!(err, LogError::NotAFile { .. }), "{err}");
}

#[test]
fn a_malformed_map_is_refused_before_the_file_is_made() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let mut map = fx::grid();
    map.cells.pop();
    let err = McapLog::create(&path, context(None, Some(&map))).expect_err("must fail");
    assert!(matches!(err, LogError::MapShape { cells: 5, .. }), "{err}");
    assert!(!path.exists());
}

#[test]
fn bad_tick_times_are_skipped_and_reported_at_finish() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let mut log = McapLog::create(&path, context(None, None)).expect("create");
    // 0.0 ok, NaN rejected, 0.2 ok, 0.1 backwards (rejected), 0.3 ok.
    for (i, t_s) in [0.0, f64::NAN, 0.2, 0.1, 0.3].into_iter().enumerate() {
        let (inputs, mut outputs) = (fx::inputs(i), fx::outputs(i));
        outputs.t_s = t_s;
        log.record(&TickRecord {
            tick: i as u64,
            inputs: &inputs,
            outputs: &outputs,
            truth: None,
        });
    }
    match log.finish() {
        Err(LogError::RejectedTicks { count, first }) => {
            assert_eq!(count, 2);
            assert!(
                matches!(*first, LogError::BadTime { tick: 1, .. }),
                "{first}"
            );
        }
        other => panic!("expected RejectedTicks, got {other:?}"),
    }
    // The file is still complete and holds the three good ticks, no truth.
    let bytes = std::fs::read(&path).expect("read");
    let messages = read_messages(&bytes);
    let poses: Vec<u64> = messages
        .iter()
        .filter(|m| m.topic == topics::ROBOT_POSE)
        .map(|m| m.log_time)
        .collect();
    assert_eq!(poses, vec![0, 200_000_000, 300_000_000]);
    assert!(!messages.iter().any(|m| m.topic.starts_with("/truth")));
}

#[test]
fn a_log_without_ticks_still_holds_the_map_and_plan() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let (plan, map) = (fx::plan(), fx::grid());
    let log = McapLog::create(&path, context(Some(&plan), Some(&map))).expect("create");
    let stats = log.finish().expect("finish");
    let want: BTreeMap<String, u64> = [
        (topics::MAP.to_string(), 1),
        (topics::SCENE_PLAN.to_string(), 1),
    ]
    .into();
    assert_eq!(stats.messages_per_channel, want);
    let messages = read_messages(&std::fs::read(&path).expect("read"));
    assert_eq!(messages.len(), 2);
}
