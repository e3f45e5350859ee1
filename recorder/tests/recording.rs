//! A scripted drive through the recorder: accuracy and
//! sparsity of the edge, snapping, new POIs, two-way edges, metadata, hostile poses.

mod common;

use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::routes::{CueKind, Environment};
use budde_recorder::route::polyline::{distance_to_polyline_m, length_m};
use budde_recorder::route::{
    EndPoint, PROVENANCE, PoseVerdict, RecordedRoute, RecorderError, RecorderParams,
    RecordingSession, StartPoint,
};
use common::*;

fn record(
    graph: budde_core::planning::routes::RouteGraph,
    poses: &[(f64, Pose2)],
    end: EndPoint,
    two_way: bool,
) -> Result<RecordedRoute, RecorderError> {
    let mut s = RecordingSession::start_in_memory(
        graph,
        RecorderParams::default(),
        StartPoint::ExistingPoi("bar".into()),
    )?;
    for (i, (t, p)) in poses.iter().enumerate() {
        s.push_pose(*t, *p, quality_at(i))?;
        if (*t - 10.0).abs() < 1e-6 {
            s.annotate(CueKind::Door, Some("automatic door".into()))?;
        }
    }
    s.finish(end, two_way, RECORDED_AT.into(), MAP_SHA.into())
}

#[test]
fn scripted_l_drive_gives_an_accurate_sparse_edge() {
    let truth = l_drive_truth();
    let noisy = l_drive_noisy(7);
    let route = record(
        hospital(None),
        &noisy,
        EndPoint::NewPoi("pharmacy".into()),
        false,
    )
    .expect("route");
    let edge = &route.edges[0];
    // Every driven pose (true and as localized) within 0.1 m of the edge
    // (the edge also joins the bar POI, 0.22 m before the first pose).
    let mut worst_truth_m: f64 = 0.0;
    let mut worst_noisy_m: f64 = 0.0;
    for ((_, t), (_, n)) in truth.iter().zip(&noisy) {
        worst_truth_m = worst_truth_m.max(distance_to_polyline_m(t.position(), &edge.polyline));
        worst_noisy_m = worst_noisy_m.max(distance_to_polyline_m(n.position(), &edge.polyline));
    }
    println!(
        "worst distance truth {worst_truth_m:.4} m, noisy {worst_noisy_m:.4} m; {} polyline points, {} decimated, {} accepted",
        edge.polyline.len(),
        route.stats.decimated_points,
        route.stats.accepted_poses
    );
    assert!(worst_truth_m <= 0.1, "truth {worst_truth_m}");
    assert!(worst_noisy_m <= 0.1, "noisy {worst_noisy_m}");
    // Sparsity: at most one vertex per metre on each straight stretch (their
    // interiors: x in [1, 19] on the first, y in [2, 10] on the second).
    let first = edge
        .polyline
        .iter()
        .filter(|p| p.x >= 1.0 && p.x <= 19.0 && p.y.abs() < 0.5)
        .count();
    let second = edge
        .polyline
        .iter()
        .filter(|p| p.y >= 2.0 && p.y <= 10.0 && (p.x - 21.0).abs() < 0.5)
        .count();
    println!("vertices inside the straights: {first} on 18 m, {second} on 8 m");
    assert!(first <= 18 && second <= 8, "{first} {second}");
    // The driven geometry's length (closed form 20 + π/2 + 10) minus the
    // start's rounding by the POI, within 0.3 m.
    let closed_form_m = 30.0 + std::f64::consts::FRAC_PI_2;
    assert!(
        (edge.length_m() - closed_form_m).abs() < 0.3,
        "{}",
        edge.length_m()
    );
}

#[test]
fn metadata_comes_from_the_recording() {
    let mut s = RecordingSession::start_in_memory(
        hospital(None),
        RecorderParams::default(),
        StartPoint::ExistingPoi("bar".into()),
    )
    .expect("start");
    s.set_environment(Environment::Outdoor).expect("env");
    let noisy = l_drive_noisy(3);
    let mut qualities = Vec::new();
    for (i, (t, p)) in noisy.iter().enumerate() {
        s.push_pose(*t, *p, quality_at(i)).expect("push");
        // A cue applies at the last accepted pose: here the one at x = 10.
        if (*t - 10.0).abs() < 1e-6 {
            s.annotate(CueKind::Door, Some("automatic door".into()))
                .expect("cue");
        }
        qualities.push(quality_at(i));
    }
    let route = s
        .finish(
            EndPoint::NewPoi("pharmacy".into()),
            false,
            RECORDED_AT.into(),
            MAP_SHA.into(),
        )
        .expect("route");
    let edge = &route.edges[0];
    let m = &edge.metadata;
    assert_eq!(m["provenance"], PROVENANCE);
    assert_eq!(m["recorded_at"], RECORDED_AT);
    assert_eq!(m["map_sha256"], MAP_SHA);
    assert_eq!(m["environment"], "outdoor");
    let q_min = qualities.iter().copied().fold(f64::INFINITY, f64::min);
    let q_mean = qualities.iter().sum::<f64>() / qualities.len() as f64;
    assert!((m["localization_quality"]["min"].as_f64().expect("min") - q_min).abs() < 1e-12);
    assert!((m["localization_quality"]["mean"].as_f64().expect("mean") - q_mean).abs() < 1e-12);
    // The door was annotated at x = 10 on the first straight: the station is
    // bar→(0,0) (√(0.2² + 0.1²) = 0.2236 m) plus 10 m, within 5 cm (noise, 3σ).
    let station_m = m["cues"]["station_m"][0].as_f64().expect("station");
    assert!(
        (station_m - (0.05f64.sqrt() + 10.0)).abs() < 0.05,
        "{station_m}"
    );
    assert_eq!(m["cues"]["kind"][0], "door");
    assert_eq!(m["cues"]["text"][0], "automatic door");
}

#[test]
fn end_snaps_to_an_existing_poi_within_the_radius() {
    // Pharmacy 0.5 m from the drive's end (21, 11).
    let pharmacy = Vec2::new(21.3, 11.4);
    for end in [
        EndPoint::Snap,
        EndPoint::NewPoi("pharmacy".into()),
        EndPoint::Junction,
    ] {
        let route = record(
            hospital(Some(pharmacy)),
            &l_drive_noisy(1),
            end.clone(),
            false,
        )
        .expect("route");
        assert!(route.new_nodes.is_empty(), "{end:?}: {:?}", route.new_nodes);
        let edge = &route.edges[0];
        assert_eq!((edge.start_id, edge.end_id), (0, 2), "{end:?}");
        assert_eq!(edge.polyline.first().copied(), Some(Vec2::new(0.2, -0.1)));
        assert_eq!(edge.polyline.last().copied(), Some(pharmacy));
    }
}

#[test]
fn end_creates_a_new_poi_outside_the_radius() {
    let route = record(
        hospital(None),
        &l_drive_noisy(1),
        EndPoint::NewPoi("pharmacy".into()),
        false,
    )
    .expect("route");
    assert_eq!(route.new_nodes.len(), 1);
    let node = &route.new_nodes[0];
    assert_eq!(node.name.as_deref(), Some("pharmacy"));
    // At the last localized pose, i.e. within 5 cm of the true end (21, 11).
    assert!(
        (node.position - Vec2::new(21.0, 11.0)).norm() < 0.05,
        "{:?}",
        node.position
    );
    assert_eq!(node.id, 2, "next free id after nodes 0 and 1");
    assert_eq!(route.edges[0].end_id, node.id);
    // Snap with nothing near is an error, not a silent new node.
    let err = record(hospital(None), &l_drive_noisy(1), EndPoint::Snap, false)
        .expect_err("nothing to snap");
    assert!(matches!(err, RecorderError::NothingToSnap { .. }), "{err}");
    // Junction with nothing near: a new unnamed node.
    let route =
        record(hospital(None), &l_drive_noisy(1), EndPoint::Junction, false).expect("route");
    assert_eq!(route.new_nodes[0].name, None);
    // The name exists 3 m away: refused, names are unique.
    let err = record(
        hospital(Some(Vec2::new(24.0, 11.0))),
        &l_drive_noisy(1),
        EndPoint::NewPoi("pharmacy".into()),
        false,
    )
    .expect_err("dup");
    assert!(
        matches!(err, RecorderError::DuplicatePoi { id: 2, .. }),
        "{err}"
    );
}

#[test]
fn two_way_gives_two_edges_with_reversed_geometry_and_mirrored_cues() {
    let route = record(
        hospital(None),
        &l_drive_noisy(5),
        EndPoint::NewPoi("pharmacy".into()),
        true,
    )
    .expect("route");
    assert_eq!(route.edges.len(), 2);
    let (fwd, back) = (&route.edges[0], &route.edges[1]);
    assert_eq!((back.start_id, back.end_id), (fwd.end_id, fwd.start_id));
    assert_ne!(fwd.id, back.id);
    let reversed: Vec<Vec2> = fwd.polyline.iter().rev().copied().collect();
    assert_eq!(back.polyline, reversed);
    let l = fwd.length_m();
    let s_fwd = fwd.metadata["cues"]["station_m"][0].as_f64().expect("fwd");
    let s_back = back.metadata["cues"]["station_m"][0]
        .as_f64()
        .expect("back");
    assert!(
        (s_fwd + s_back - l).abs() < 1e-9,
        "{s_fwd} + {s_back} != {l}"
    );
}

#[test]
fn hostile_poses_are_counted_and_ignored() {
    let clean = l_drive_noisy(9);
    let mut s = RecordingSession::start_in_memory(
        hospital(None),
        RecorderParams::default(),
        StartPoint::ExistingPoi("bar".into()),
    )
    .expect("start");
    let mut verdicts = Vec::new();
    for (i, (t, p)) in clean.iter().enumerate() {
        if i == 50 {
            verdicts.push(
                s.push_pose(*t + 0.01, Pose2::new(f64::NAN, 0.0, 0.0), 0.9)
                    .expect("push"),
            );
            verdicts.push(
                s.push_pose(*t + 0.02, Pose2::new(p.x_m + 5.0, p.y_m, 0.0), 0.9)
                    .expect("push"),
            );
            verdicts.push(s.push_pose(*t - 1.0, *p, 0.9).expect("push"));
            verdicts.push(s.push_pose(*t + 0.03, *p, f64::NAN).expect("push"));
            verdicts.push(s.push_pose(f64::INFINITY, *p, 0.9).expect("push"));
        }
        assert_eq!(
            s.push_pose(*t, *p, quality_at(i)).expect("push"),
            PoseVerdict::Accepted
        );
    }
    assert_eq!(
        verdicts,
        [
            PoseVerdict::RejectedNonFinite,
            PoseVerdict::RejectedJump,
            PoseVerdict::RejectedTimeNotIncreasing,
            PoseVerdict::RejectedBadQuality,
            PoseVerdict::RejectedNonFinite
        ]
    );
    let r = s.rejected();
    assert_eq!(
        (r.non_finite, r.jump, r.time_not_increasing, r.bad_quality),
        (2, 1, 1, 1)
    );
    let hostile = s
        .finish(
            EndPoint::NewPoi("pharmacy".into()),
            false,
            RECORDED_AT.into(),
            MAP_SHA.into(),
        )
        .expect("route");
    let reference = record(
        hospital(None),
        &clean,
        EndPoint::NewPoi("pharmacy".into()),
        false,
    )
    .expect("route");
    assert_eq!(hostile.edges[0].polyline, reference.edges[0].polyline);
}

#[test]
fn degenerate_recordings_are_errors() {
    let mut s = RecordingSession::start_in_memory(
        hospital(None),
        RecorderParams::default(),
        StartPoint::ExistingPoi("bar".into()),
    )
    .expect("start");
    let err = s
        .finish(
            EndPoint::Junction,
            false,
            RECORDED_AT.into(),
            MAP_SHA.into(),
        )
        .expect_err("empty");
    assert!(
        matches!(err, RecorderError::TooShort { accepted: 0, .. }),
        "{err}"
    );
    s.push_pose(0.0, Pose2::new(0.0, 0.0, 0.0), 0.9)
        .expect("push");
    s.push_pose(0.1, Pose2::new(0.01, 0.0, 0.0), 0.9)
        .expect("push");
    let err = s
        .finish(
            EndPoint::Junction,
            false,
            RECORDED_AT.into(),
            MAP_SHA.into(),
        )
        .expect_err("short");
    assert!(
        matches!(err, RecorderError::TooShort { accepted: 2, .. }),
        "{err}"
    );
    // Unknown start POI, bad parameters, bad map hash.
    let err = RecordingSession::start_in_memory(
        hospital(None),
        RecorderParams::default(),
        StartPoint::ExistingPoi("nowhere".into()),
    )
    .expect_err("poi");
    assert!(matches!(err, RecorderError::UnknownPoi { .. }));
    let bad = RecorderParams {
        simplify_tolerance_m: f64::NAN,
        ..RecorderParams::default()
    };
    assert!(matches!(
        RecordingSession::start_in_memory(hospital(None), bad, StartPoint::Auto),
        Err(RecorderError::BadParams {
            field: "simplify_tolerance_m",
            ..
        })
    ));
    let mut s = RecordingSession::start_in_memory(
        hospital(None),
        RecorderParams::default(),
        StartPoint::Auto,
    )
    .expect("start");
    for (t, p) in l_drive_truth() {
        s.push_pose(t, p, 0.9).expect("push");
    }
    let err = s
        .finish(
            EndPoint::Junction,
            false,
            RECORDED_AT.into(),
            "not a hash".into(),
        )
        .expect_err("hash");
    assert!(matches!(err, RecorderError::Route(_)), "{err}");
    // Auto start snapped to bar (0.22 m away) and the session is still usable after the error.
    let route = s
        .finish(
            EndPoint::Junction,
            false,
            RECORDED_AT.into(),
            MAP_SHA.into(),
        )
        .expect("route");
    assert_eq!(route.edges[0].start_id, 0);
    assert_eq!(
        length_m(&route.edges[0].polyline),
        route.edges[0].length_m()
    );
}

#[test]
fn a_cue_on_the_way_back_along_the_same_corridor_gets_the_later_station() {
    // Out 10 m east, pivot 180° in place, back 8 m: the point x = 5 is passed
    // twice. A door annotated on the way back is at station 10 + 5 = 15 m
    // (the pivot adds no length), not 5 m. Noiseless, tolerance 1e-9.
    let script = budde_recorder::route::TeleopScript::parse(
        "start = \"auto\"\nend = \"junction\"\n[[commands]]\nduration_s = 10.0\nv_mps = 1.0\nomega_rps = 0.0\n[[commands]]\nduration_s = 3.141592653589793\nv_mps = 0.0\nomega_rps = 1.0\n[[commands]]\nduration_s = 8.0\nv_mps = 1.0\nomega_rps = 0.0\n",
        "u.toml",
    )
    .expect("script");
    let poses = budde_recorder::route::drive_unicycle(Pose2::default(), &script, 0.1);
    let mut s = RecordingSession::start_in_memory(
        budde_core::planning::routes::RouteGraph::new("u"),
        RecorderParams::default(),
        script.start_point(),
    )
    .expect("start");
    let mut annotated = false;
    for (t, p) in &poses {
        s.push_pose(*t, *p, 0.9).expect("push");
        if *t > 14.0 && !annotated && (p.x_m - 5.0).abs() < 1e-6 {
            s.annotate(CueKind::Door, None).expect("cue");
            annotated = true;
        }
    }
    assert!(annotated);
    let route = s
        .finish(
            script.end_point(),
            false,
            RECORDED_AT.into(),
            MAP_SHA.into(),
        )
        .expect("route");
    let edge = &route.edges[0];
    assert!((edge.length_m() - 18.0).abs() < 1e-9, "{}", edge.length_m());
    let station_m = edge.metadata["cues"]["station_m"][0]
        .as_f64()
        .expect("station");
    assert!((station_m - 15.0).abs() < 1e-9, "{station_m}");
    assert_eq!(route.new_nodes.len(), 2, "a new junction at each end");
}

#[test]
fn a_loop_back_to_the_start_is_refused() {
    // Out 5 m, pivot, back 5 m: both ends new and coincident.
    let poses: Vec<(f64, Pose2)> = (0..=50)
        .map(|i| (i as f64 * 0.1, Pose2::new(i as f64 * 0.1, 0.0, 0.0)))
        .chain((0..=50).map(|i| {
            (
                5.1 + i as f64 * 0.1,
                Pose2::new(5.0 - i as f64 * 0.1, 0.0, std::f64::consts::PI),
            )
        }))
        .collect();
    let mut s = RecordingSession::start_in_memory(
        budde_core::planning::routes::RouteGraph::new("loop"),
        RecorderParams::default(),
        StartPoint::Auto,
    )
    .expect("start");
    for (t, p) in &poses {
        s.push_pose(*t, *p, 0.9).expect("push");
    }
    let err = s
        .finish(
            EndPoint::Junction,
            false,
            RECORDED_AT.into(),
            MAP_SHA.into(),
        )
        .expect_err("loop");
    assert!(
        matches!(err, RecorderError::SameStartAndEnd { .. }),
        "{err}"
    );
}
