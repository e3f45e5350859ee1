//! The routes store: atomic commits under an injected crash,
//! journal recovery, re-recording diffs with confirmation, undo.

mod common;

use std::path::PathBuf;

use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::routes::RouteGraph;
use budde_recorder::route::{
    CommitOutcome, EndPoint, FailPoint, RecordedRoute, RecorderError, RecorderParams,
    RecordingSession, RouteStore, StartPoint, journal_path_for, undo_path_for,
};
use common::*;

fn site(graph: &RouteGraph) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("routes.geojson");
    graph.save(&path).expect("save");
    (dir, path)
}

fn record_in_memory(
    graph: &RouteGraph,
    start: StartPoint,
    poses: &[(f64, Pose2)],
    end: EndPoint,
    two_way: bool,
) -> RecordedRoute {
    let mut s = RecordingSession::start_in_memory(graph.clone(), RecorderParams::default(), start)
        .expect("start");
    for (i, (t, p)) in poses.iter().enumerate() {
        s.push_pose(*t, *p, quality_at(i)).expect("push");
    }
    s.finish(end, two_way, RECORDED_AT.into(), MAP_SHA.into())
        .expect("finish")
}

/// A noiseless straight drive from (x0, y) to (x1, y) at 1 m/s, 10 Hz.
fn straight(x0: f64, x1: f64, y: f64) -> Vec<(f64, Pose2)> {
    let n = ((x1 - x0).abs() * 10.0).round() as usize;
    (0..=n)
        .map(|i| {
            (
                i as f64 * 0.1,
                Pose2::new(x0 + (x1 - x0) * i as f64 / n as f64, y, 0.0),
            )
        })
        .collect()
}

fn committed(outcome: CommitOutcome) -> Vec<u64> {
    match outcome {
        CommitOutcome::Committed {
            added_edge_ids,
            undo_persisted,
            ..
        } => {
            assert!(undo_persisted);
            added_edge_ids
        }
        CommitOutcome::NeedsConfirmation(d) => panic!("unexpected confirmation request: {d:?}"),
    }
}

#[test]
fn a_failure_before_the_rename_leaves_the_old_file_intact() {
    let (_dir, path) = site(&hospital(None));
    let before = std::fs::read(&path).expect("read");
    let mut store = RouteStore::open(&path).expect("open");
    let route = record_in_memory(
        store.graph(),
        StartPoint::ExistingPoi("bar".into()),
        &l_drive_noisy(2),
        EndPoint::NewPoi("pharmacy".into()),
        true,
    );
    store.set_fail_point(FailPoint::BeforeRename);
    let err = store.commit_edge(&route, false).expect_err("injected");
    assert!(
        matches!(err, RecorderError::InjectedFailure(FailPoint::BeforeRename)),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&path).expect("read"),
        before,
        "routes.geojson changed"
    );
    let reloaded = RouteGraph::load(&path).expect("old file still loads");
    assert_eq!((reloaded.node_count(), reloaded.edge_count()), (2, 0));
    assert_eq!(
        store.graph().edge_count(),
        0,
        "in-memory graph must not run ahead of the file"
    );
    assert_eq!(store.undo_depth(), 0);
    // The crash left the (complete) temporary file; the next commit overwrites it.
    store.set_fail_point(FailPoint::Never);
    committed(store.commit_edge(&route, false).expect("commit"));
    assert_eq!(RouteGraph::load(&path).expect("load").edge_count(), 2);
}

#[test]
fn a_journal_left_by_a_killed_recording_is_recovered_into_the_same_edge() {
    let (_dir, path) = site(&hospital(None));
    let journal = journal_path_for(&path);
    let poses = l_drive_noisy(11);
    let half = poses.len() / 2;
    {
        let mut s = RecordingSession::start(
            &path,
            RecorderParams::default(),
            StartPoint::ExistingPoi("bar".into()),
        )
        .expect("start");
        assert_eq!(s.journal_path(), Some(journal.as_path()));
        for (i, (t, p)) in poses[..half].iter().enumerate() {
            s.push_pose(*t, *p, quality_at(i)).expect("push");
            if i == 100 {
                s.annotate(
                    budde_core::planning::routes::CueKind::Door,
                    Some("door".into()),
                )
                .expect("cue");
            }
        }
        // Killed here: the session is dropped without finish.
    }
    // A kill mid-write leaves a partial last line.
    let mut text = std::fs::read_to_string(&journal).expect("journal");
    text.push_str(r#"{"pose":{"t_s":"99.0","x_m":"1"#);
    std::fs::write(&journal, text).expect("write");
    // A new recording must not clobber the journal.
    assert!(RecordingSession::start(&path, RecorderParams::default(), StartPoint::Auto).is_err());

    let mut s = RecordingSession::recover(&journal)
        .expect("recover")
        .expect("a journal");
    assert_eq!(s.accepted_poses().len(), half);
    for (i, (t, p)) in poses.iter().enumerate().skip(half) {
        s.push_pose(*t, *p, quality_at(i)).expect("push");
    }
    let recovered = s
        .finish(
            EndPoint::NewPoi("pharmacy".into()),
            false,
            RECORDED_AT.into(),
            MAP_SHA.into(),
        )
        .expect("finish");

    let mut reference = RecordingSession::start_in_memory(
        hospital(None),
        RecorderParams::default(),
        StartPoint::ExistingPoi("bar".into()),
    )
    .expect("start");
    for (i, (t, p)) in poses.iter().enumerate() {
        reference.push_pose(*t, *p, quality_at(i)).expect("push");
        if i == 100 {
            reference
                .annotate(
                    budde_core::planning::routes::CueKind::Door,
                    Some("door".into()),
                )
                .expect("cue");
        }
    }
    let reference = reference
        .finish(
            EndPoint::NewPoi("pharmacy".into()),
            false,
            RECORDED_AT.into(),
            MAP_SHA.into(),
        )
        .expect("finish");
    assert_eq!(recovered.edges, reference.edges);
    assert_eq!(recovered.new_nodes, reference.new_nodes);

    let mut store = RouteStore::open(&path).expect("open");
    committed(store.commit_edge(&recovered, false).expect("commit"));
    assert!(!journal.exists(), "journal removed after the commit");
    assert!(
        RecordingSession::recover(&journal)
            .expect("no journal")
            .is_none()
    );
}

#[test]
fn re_recording_shows_the_diff_and_replaces_only_on_confirm() {
    let mut g = RouteGraph::new("corridor");
    g.add_node(0, Vec2::new(0.0, 0.0), Some("a")).expect("a");
    g.add_node(1, Vec2::new(20.0, 0.0), Some("b")).expect("b");
    let (_dir, path) = site(&g);
    let mut store = RouteStore::open(&path).expect("open");
    let first = record_in_memory(
        store.graph(),
        StartPoint::ExistingPoi("a".into()),
        &straight(0.0, 20.0, 0.0),
        EndPoint::Snap,
        false,
    );
    let old_id = committed(store.commit_edge(&first, false).expect("commit"))[0];
    let before = std::fs::read(&path).expect("read");

    // The same corridor driven 0.3 m to the left.
    let second = record_in_memory(
        store.graph(),
        StartPoint::ExistingPoi("a".into()),
        &straight(0.0, 20.0, 0.3),
        EndPoint::Snap,
        false,
    );
    let CommitOutcome::NeedsConfirmation(diffs) = store.commit_edge(&second, false).expect("diff")
    else {
        panic!("expected a confirmation request");
    };
    assert_eq!(
        std::fs::read(&path).expect("read"),
        before,
        "nothing written before confirm"
    );
    assert_eq!(diffs.len(), 1);
    let d = diffs[0];
    assert_eq!(d.old_edge_id, old_id);
    // Closed forms: old 20 m; new 0.3 + 20 + 0.3 m (joins the nodes); Hausdorff = the 0.3 m offset.
    assert!((d.old_length_m - 20.0).abs() < 1e-9, "{d:?}");
    assert!((d.new_length_m - 20.6).abs() < 1e-9, "{d:?}");
    assert!((d.max_deviation_m - 0.3).abs() < 1e-9, "{d:?}");

    let CommitOutcome::Committed { replaced, .. } =
        store.commit_edge(&second, true).expect("commit")
    else {
        panic!("expected a commit");
    };
    assert_eq!(replaced, diffs);
    let g = RouteGraph::load(&path).expect("load");
    assert_eq!(g.edge_count(), 1);
    let edge = g.edges().next().expect("edge");
    assert_eq!((edge.start_id, edge.end_id), (0, 1));
    assert!(
        edge.polyline
            .iter()
            .skip(1)
            .take(edge.polyline.len() - 2)
            .all(|p| (p.y - 0.3).abs() < 1e-12)
    );
}

#[test]
fn undo_restores_the_previous_graph_exactly_even_after_a_restart() {
    let (_dir, path) = site(&hospital(None));
    let b0 = std::fs::read(&path).expect("read");
    let mut store = RouteStore::open(&path).expect("open");
    // 1: bar → new pharmacy, two-way.
    let r1 = record_in_memory(
        store.graph(),
        StartPoint::ExistingPoi("bar".into()),
        &l_drive_noisy(1),
        EndPoint::NewPoi("pharmacy".into()),
        true,
    );
    committed(store.commit_edge(&r1, false).expect("commit 1"));
    let b1 = std::fs::read(&path).expect("read");
    // 2: re-record the same corridor (replaces both edges).
    let r2 = record_in_memory(
        store.graph(),
        StartPoint::ExistingPoi("bar".into()),
        &l_drive_noisy(2),
        EndPoint::NewPoi("pharmacy".into()),
        true,
    );
    assert!(
        matches!(store.commit_edge(&r2, false).expect("diff"), CommitOutcome::NeedsConfirmation(ref d) if d.len() == 2)
    );
    committed(store.commit_edge(&r2, true).expect("commit 2"));
    let b2 = std::fs::read(&path).expect("read");
    // 3: pharmacy → a new junction 10 m further.
    let pharmacy = store
        .graph()
        .node_by_name("pharmacy")
        .expect("pharmacy")
        .position;
    let spur: Vec<(f64, Pose2)> = straight(0.0, 10.0, 0.0)
        .into_iter()
        .map(|(t, p)| (t, Pose2::new(pharmacy.x + p.x_m, pharmacy.y, 0.0)))
        .collect();
    let r3 = record_in_memory(
        store.graph(),
        StartPoint::ExistingPoi("pharmacy".into()),
        &spur,
        EndPoint::Junction,
        false,
    );
    committed(store.commit_edge(&r3, false).expect("commit 3"));
    assert_ne!(std::fs::read(&path).expect("read"), b2);
    assert_eq!(store.undo_depth(), 3);

    store.undo().expect("undo 3");
    assert_eq!(std::fs::read(&path).expect("read"), b2);
    // Restart: the stack comes back from routes.geojson.undo.
    drop(store);
    let mut store = RouteStore::open(&path).expect("reopen");
    assert_eq!(store.undo_depth(), 2);
    store.undo().expect("undo 2");
    assert_eq!(
        std::fs::read(&path).expect("read"),
        b1,
        "replaced edges restored in place"
    );
    store.undo().expect("undo 1");
    assert_eq!(std::fs::read(&path).expect("read"), b0);
    assert_eq!(
        RouteGraph::load(&path).expect("load").to_string(),
        hospital(None).to_string()
    );
    assert!(matches!(store.undo(), Err(RecorderError::NothingToUndo)));
    assert!(
        !undo_path_for(&path).exists(),
        "an empty stack leaves no file"
    );
}

#[test]
fn undo_refuses_when_the_file_changed_behind_its_back() {
    let (_dir, path) = site(&hospital(None));
    let mut store = RouteStore::open(&path).expect("open");
    let r = record_in_memory(
        store.graph(),
        StartPoint::ExistingPoi("bar".into()),
        &l_drive_noisy(4),
        EndPoint::NewPoi("pharmacy".into()),
        false,
    );
    committed(store.commit_edge(&r, false).expect("commit"));
    let mut edited = std::fs::read_to_string(&path).expect("read");
    edited.push('\n');
    std::fs::write(&path, &edited).expect("write");
    assert!(matches!(store.undo(), Err(RecorderError::UndoStale { .. })));
    assert_eq!(std::fs::read_to_string(&path).expect("read"), edited);
}

#[test]
fn a_damaged_journal_is_an_error_not_a_guess() {
    let (_dir, path) = site(&hospital(None));
    let journal = journal_path_for(&path);
    {
        let mut s = RecordingSession::start(&path, RecorderParams::default(), StartPoint::Auto)
            .expect("start");
        for (t, p) in straight(0.0, 2.0, 0.0) {
            s.push_pose(t, p, 0.9).expect("push");
        }
    }
    let text = std::fs::read_to_string(&journal).expect("journal");
    let mut lines: Vec<&str> = text.lines().collect();
    lines[3] = "{\"pose\": garbage}";
    std::fs::write(&journal, lines.join("\n") + "\n").expect("write");
    match RecordingSession::recover(&journal) {
        Err(RecorderError::BadFile { line, .. }) => assert_eq!(line, 4),
        other => panic!("expected a damaged-journal error, got {other:?}"),
    }
    // A journal whose name does not follow `<routes>.journal` cannot find its graph.
    let odd = path.with_file_name("recording.log");
    std::fs::copy(&journal, &odd).expect("copy");
    assert!(RecordingSession::recover(&odd).is_err());
}

/// The shipped Niguarda route graph (written by our generator, with Nav2's extra properties).
fn niguarda_routes() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../maps/niguarda/routes.geojson")
}

#[test]
fn recording_on_the_shipped_site_commits_plans_and_undoes() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("routes.geojson");
    std::fs::copy(niguarda_routes(), &path).expect("copy");
    let original = RouteGraph::load(&path).expect("load");
    let bar = original.node_by_name("bar").expect("bar").position;
    let mut store = RouteStore::open(&path).expect("open");
    // 6 m from the bar heading −y, to a new POI.
    let drive: Vec<(f64, Pose2)> = (0..=60)
        .map(|i| {
            (
                i as f64 * 0.1,
                Pose2::new(bar.x, bar.y - i as f64 * 0.1, -std::f64::consts::FRAC_PI_2),
            )
        })
        .collect();
    let route = record_in_memory(
        store.graph(),
        StartPoint::ExistingPoi("bar".into()),
        &drive,
        EndPoint::NewPoi("pharmacy".into()),
        true,
    );
    committed(store.commit_edge(&route, false).expect("commit"));
    let g = RouteGraph::load(&path).expect("reload");
    assert!(g.warnings().is_empty(), "{:?}", g.warnings());
    let pharmacy = g.node_by_name("pharmacy").expect("pharmacy").id;
    let plan = g
        .shortest_path(g.node_by_name("bar").expect("bar").id, pharmacy)
        .expect("path");
    // A straight 6 m edge, within 1e-9.
    assert!((plan.length_m - 6.0).abs() < 1e-9, "{}", plan.length_m);
    assert_eq!(g.edge_count(), original.edge_count() + 2);
    store.undo().expect("undo");
    // Undo restores the graph exactly, as our writer formats it.
    assert_eq!(
        std::fs::read_to_string(&path).expect("read"),
        original.to_string()
    );
}
