//! `budde record --script FILE [--routes maps/<site>/routes.geojson] [--replace]`
//! and `budde record --undo` (issue 7 item 1): drive along a teleop script and
//! record the driven path into the route graph, atomically.
//!
//! Simplified: the poses come from an exact unicycle integration of the
//! script's velocity commands (localization quality 1.0), not yet from the
//! simulated robot through the localizer. The drive starts on the script's
//! start node facing +x, as in the TUI's record mode.

use budde_core::geom::Pose2;
use budde_core::planning::routes::RouteGraph;
use budde_recorder::route::{
    CommitOutcome, RecorderParams, RecordingSession, RouteStore, StartPoint, TeleopScript,
    drive_unicycle,
};
use sha2::{Digest, Sha256};
use std::path::Path;
use std::process::ExitCode;

fn fail(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(1)
}

pub fn undo(routes: &Path) -> ExitCode {
    let mut store = match RouteStore::open(routes) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    match store.undo() {
        Ok(entry) => {
            println!(
                "undid the last recording in {}: {entry:?}",
                routes.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => fail(e),
    }
}

pub fn run(script_path: &Path, routes: &Path, replace: bool) -> ExitCode {
    let script = match TeleopScript::load(script_path) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let graph = match RouteGraph::load(routes) {
        Ok(g) => g,
        Err(e) => return fail(e),
    };
    let start = match script.start_point() {
        StartPoint::ExistingNode(id) => graph.node_by_id(id),
        StartPoint::ExistingPoi(name) => graph.node_by_name(&name),
        StartPoint::NewPoi(_) | StartPoint::Auto => {
            return fail(
                "a scripted drive starts from an existing POI or node: set `start = \"<poi>\"`",
            );
        }
    };
    let Some(start) = start else {
        return fail(format!(
            "the script's start is not a node of {}",
            routes.display()
        ));
    };
    let map_png = routes.with_file_name("navigability.png");
    let map_sha256 = match std::fs::read(&map_png) {
        Ok(bytes) => format!("{:x}", Sha256::digest(&bytes)),
        Err(e) => {
            return fail(format!(
                "cannot read the site's map {}: {e}",
                map_png.display()
            ));
        }
    };
    let poses = drive_unicycle(
        Pose2::new(start.position.x, start.position.y, 0.0),
        &script,
        0.1,
    );
    let mut session =
        match RecordingSession::start(routes, RecorderParams::default(), script.start_point()) {
            Ok(s) => s,
            Err(e) => return fail(e),
        };
    if let Err(e) = session.set_environment(script.environment()) {
        return fail(e);
    }
    let mut cues = script.cue_schedule().into_iter().peekable();
    for (t_s, pose) in &poses {
        while let Some(c) = cues.next_if(|c| c.t_s <= *t_s) {
            if let Err(e) = session.annotate(c.kind, c.text) {
                return fail(e);
            }
        }
        if let Err(e) = session.push_pose(*t_s, *pose, 1.0) {
            return fail(e);
        }
    }
    let unix_s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let route = match session.finish(
        script.end_point(),
        script.two_way,
        budde_tui::app::source::rfc3339_utc(unix_s),
        map_sha256,
    ) {
        Ok(r) => r,
        Err(e) => return fail(e),
    };
    let mut store = match RouteStore::open(routes) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    match store.commit_edge(&route, replace) {
        Ok(CommitOutcome::Committed {
            added_edge_ids,
            replaced,
            ..
        }) => {
            for n in &route.new_nodes {
                println!(
                    "new node {} at ({:.2}, {:.2}){}",
                    n.id,
                    n.position.x,
                    n.position.y,
                    n.name
                        .as_deref()
                        .map(|s| format!(" named {s}"))
                        .unwrap_or_default()
                );
            }
            println!(
                "recorded edges {added_edge_ids:?} into {}",
                routes.display()
            );
            for d in replaced {
                println!(
                    "  replaced edge {}: {:.2} m → {:.2} m, max deviation {:.2} m",
                    d.old_edge_id, d.old_length_m, d.new_length_m, d.max_deviation_m
                );
            }
            ExitCode::SUCCESS
        }
        Ok(CommitOutcome::NeedsConfirmation(diffs)) => {
            for d in diffs {
                println!(
                    "edge {} exists: {:.2} m → {:.2} m, max deviation {:.2} m",
                    d.old_edge_id, d.old_length_m, d.new_length_m, d.max_deviation_m
                );
            }
            eprintln!(
                "error: the recording would replace existing edges; run again with --replace to confirm"
            );
            ExitCode::from(3)
        }
        Err(e) => fail(e),
    }
}
