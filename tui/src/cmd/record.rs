//! `budde record --script FILE [--routes maps/<site>/routes.geojson] [--replace]`
//! and `budde record --undo` (issue 7 item 1): drive along a teleop script and
//! record the driven path into the route graph, atomically.
//!
//! The script's velocity commands drive the simulated robot (`SimWorld`: the
//! robot file's dynamics, noisy sensors, the user on the tether, no crowd) from
//! the script's start node at `start_yaw_rad`; the recorder gets the
//! localizer's poses and quality (`budde_recorder::route::sim_drive`).

use budde_recorder::route::{CommitOutcome, RouteStore, SimSite, TeleopScript, record_script};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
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

/// What `budde record --script` was asked.
#[derive(Debug, Clone)]
pub struct RecordArgs {
    pub script: PathBuf,
    pub routes: PathBuf,
    pub site: PathBuf,
    pub robot: PathBuf,
    pub profile: PathBuf,
    pub replace: bool,
    pub seed: u64,
}

pub fn run(args: &RecordArgs) -> ExitCode {
    let routes = args.routes.as_path();
    let script = match TeleopScript::load(&args.script) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let site = match SimSite::load(&args.site, &args.robot, &args.profile) {
        Ok(s) => s,
        Err(e) => return fail(e),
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
    let unix_s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let recorded_at = budde_tui::app::source::rfc3339_utc(unix_s);
    let (route, ticks) =
        match record_script(&site, routes, &script, args.seed, recorded_at, map_sha256) {
            Ok(r) => r,
            Err(e) => return fail(e),
        };
    // How far the localizer was from the truth along the drive (scoring only).
    let max_error_m = ticks
        .iter()
        .map(|d| (d.pose.position() - d.truth.position()).norm())
        .fold(0.0, f64::max);
    let min_quality = ticks.iter().map(|d| d.quality).fold(1.0, f64::min);
    println!(
        "drove {:.1} s in the simulator: localization error ≤ {max_error_m:.3} m, quality ≥ {min_quality:.2}",
        ticks.last().map_or(0.0, |d| d.t_s)
    );
    let replace = args.replace;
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
