//! `budde record --site maps/<site> (--from A --to B [--via …] | --script FILE)`
//! and `budde record --undo`: drive the simulated robot and record the
//! driven path into the site's route graph, atomically (docs/site-setup.md).
//!
//! The robot is the robot file's dynamics with noisy sensors and the user on
//! the tether, no crowd (`budde_recorder::route::sim_drive`); the recorder
//! gets the localizer's poses and quality. A guided drive is steered by the
//! built-in pilot (`budde_recorder::route::pilot`) on the localized pose; a
//! script replays a teleop script's joystick commands.
//!
//! A recording is written only into the site it is told. A recording cut off
//! (process killed) leaves a journal beside the routes file; the next
//! `record` asks for `--journal recover` or `--journal discard`.

use budde_core::config::{Site, Source};
use budde_core::planning::routes::Environment;
use budde_recorder::route::{
    CommitOutcome, EndPoint, GuidedRoute, PilotParams, RecordedRoute, RecordingSession, RouteStore,
    SimSite, TeleopScript, journal_path_for, parse_via, record_guided, record_script,
};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn fail(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(1)
}

fn fail_with_help(message: impl std::fmt::Display, help: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    eprintln!("  help: {help}");
    ExitCode::from(1)
}

/// `--environment`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EnvironmentArg {
    Indoor,
    Outdoor,
}

/// `--journal`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum JournalChoice {
    /// Save the cut-off recording as an edge ending where it stopped.
    Recover,
    /// Drop the cut-off recording.
    Discard,
}

/// The site and route graph a recording goes into.
#[derive(Debug, Clone)]
pub struct Target {
    pub site_toml: PathBuf,
    pub routes: PathBuf,
    /// The map image named by the site's map YAML (its hash goes in the edge).
    pub map_image: Option<PathBuf>,
}

impl Target {
    /// From `--site` (a folder or its site.toml) or `--routes` (the site is
    /// the site.toml beside it); one of them is required.
    pub fn resolve(site: Option<PathBuf>, routes: Option<PathBuf>) -> Result<Target, ExitCode> {
        let site_toml = match (&site, &routes) {
            (Some(s), _) if s.is_dir() => s.join("site.toml"),
            (Some(s), _) => s.clone(),
            (None, Some(r)) => r.with_file_name("site.toml"),
            (None, None) => {
                return Err(fail_with_help(
                    "name the site to record into",
                    "add --site maps/<site> (its site.toml names the route graph)",
                ));
            }
        };
        let src = Source::read(&site_toml).map_err(|d| {
            fail_with_help(
                d.message,
                "--site names a site folder made by `budde site new`, e.g. maps/clinic",
            )
        })?;
        let parsed: Site = src.parse().map_err(|d| {
            fail_with_help(
                format!(
                    "{}:{}:{}: {}",
                    site_toml.display(),
                    d.line,
                    d.column,
                    d.message
                ),
                "run `budde validate` on the site",
            )
        })?;
        let dir = site_toml.parent().unwrap_or(Path::new(".")).to_path_buf();
        let routes = routes.unwrap_or_else(|| dir.join(&parsed.routes));
        let map_yaml = dir.join(&parsed.map);
        let map_image = budde_core::limits::read_to_string_bounded(
            &map_yaml,
            budde_core::limits::MAX_CONFIG_BYTES,
        )
        .ok()
        .and_then(|t| budde_tui::setup::new_site::image_of(&t))
        .map(|img| map_yaml.parent().unwrap_or(Path::new(".")).join(img));
        Ok(Target {
            site_toml,
            routes,
            map_image,
        })
    }
}

/// What to drive.
#[derive(Debug, Clone)]
pub enum What {
    Script(PathBuf),
    Guided {
        from: String,
        to: String,
        via: Option<String>,
        two_way: bool,
        environment: EnvironmentArg,
    },
    /// Only `--journal recover`.
    RecoverOnly,
}

/// What `budde record` was asked.
#[derive(Debug, Clone)]
pub struct RecordArgs {
    pub target: Target,
    pub what: What,
    pub replace: bool,
    pub journal: Option<JournalChoice>,
    pub robot: PathBuf,
    pub profile: PathBuf,
    pub seed: u64,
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

fn now_rfc3339() -> String {
    let unix_s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    budde_tui::app::source::rfc3339_utc(unix_s)
}

fn map_sha256(target: &Target) -> Result<String, ExitCode> {
    let Some(image) = &target.map_image else {
        return Err(fail_with_help(
            format!(
                "the map YAML of {} names no image",
                target.site_toml.display()
            ),
            "run `budde validate` on the site",
        ));
    };
    budde_core::limits::read_bounded(image, budde_core::limits::MAX_IMAGE_BYTES)
        .map(|bytes| format!("{:x}", Sha256::digest(&bytes)))
        .map_err(|e| {
            fail(format!(
                "cannot read the site's map image {}: {e}",
                image.display()
            ))
        })
}

/// What to drive, read and checked before anything is simulated.
enum Drive {
    Script(TeleopScript),
    Guided(GuidedRoute),
    Nothing,
}

fn read_drive(what: &What) -> Result<Drive, ExitCode> {
    match what {
        What::Script(path) => TeleopScript::load(path).map(Drive::Script).map_err(fail),
        What::Guided {
            from,
            to,
            via,
            two_way,
            environment,
        } => {
            let via =
                via.as_deref().map(parse_via).transpose().map_err(|e| {
                    fail_with_help(e, "write the waypoints as \"X,Y;X,Y\" in metres")
                })?;
            Ok(Drive::Guided(GuidedRoute {
                from: from.clone(),
                to: to.clone(),
                via: via.unwrap_or_default(),
                two_way: *two_way,
                environment: match environment {
                    EnvironmentArg::Indoor => Environment::Indoor,
                    EnvironmentArg::Outdoor => Environment::Outdoor,
                },
            }))
        }
        What::RecoverOnly => Ok(Drive::Nothing),
    }
}

pub fn run(args: &RecordArgs) -> ExitCode {
    let routes = args.target.routes.as_path();
    let drive = match read_drive(&args.what) {
        Ok(d) => d,
        Err(code) => return code,
    };
    let map_sha256 = match map_sha256(&args.target) {
        Ok(s) => s,
        Err(code) => return code,
    };
    // A cut-off recording first: never lost, never in the way.
    let journal = journal_path_for(routes);
    if journal.exists() {
        match args.journal {
            None => {
                return fail_with_help(
                    format!(
                        "a recording into {} was cut off; its journal {} holds what it drove",
                        routes.display(),
                        journal.display()
                    ),
                    "run again with --journal recover (save it as an edge ending where it stopped) or --journal discard (drop it)",
                );
            }
            Some(JournalChoice::Discard) => {
                if let Err(e) = std::fs::remove_file(&journal) {
                    return fail(format!("cannot remove {}: {e}", journal.display()));
                }
                println!("discarded the cut-off recording {}", journal.display());
            }
            Some(JournalChoice::Recover) => {
                let route = match RecordingSession::recover(&journal) {
                    Ok(Some(mut session)) => {
                        match session.finish(
                            EndPoint::Junction,
                            false,
                            now_rfc3339(),
                            map_sha256.clone(),
                        ) {
                            Ok(r) => r,
                            Err(e) => {
                                return fail_with_help(
                                    format!(
                                        "the journal {} cannot be made into an edge: {e}",
                                        journal.display()
                                    ),
                                    "drop it with --journal discard",
                                );
                            }
                        }
                    }
                    Ok(None) => return fail(format!("{} vanished", journal.display())),
                    Err(e) => {
                        return fail_with_help(
                            format!("cannot read the journal {}: {e}", journal.display()),
                            "drop it with --journal discard",
                        );
                    }
                };
                let code = commit(routes, &route, args.replace);
                if code != ExitCode::SUCCESS || matches!(args.what, What::RecoverOnly) {
                    return code;
                }
            }
        }
    } else if matches!(args.what, What::RecoverOnly) {
        return fail(format!(
            "there is no cut-off recording to recover ({} does not exist)",
            journal.display()
        ));
    }
    let site = match SimSite::load(&args.target.site_toml, &args.robot, &args.profile) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let recorded_at = now_rfc3339();
    let result = match &drive {
        Drive::Script(script) => {
            record_script(&site, routes, script, args.seed, recorded_at, map_sha256)
        }
        Drive::Guided(route) => record_guided(
            &site,
            routes,
            route,
            args.seed,
            recorded_at,
            map_sha256,
            &PilotParams::default(),
        ),
        Drive::Nothing => return ExitCode::SUCCESS,
    };
    let (route, ticks) = match result {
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
    commit(routes, &route, args.replace)
}

fn commit(routes: &Path, route: &RecordedRoute, replace: bool) -> ExitCode {
    let mut store = match RouteStore::open(routes) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    match store.commit_edge(route, replace) {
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
            // Nothing was committed: the journal of this recording is not a
            // cut-off one, so it must not block the --replace rerun.
            let _ = std::fs::remove_file(journal_path_for(routes));
            eprintln!(
                "error: the recording would replace existing edges; run again with --replace to confirm"
            );
            ExitCode::from(3)
        }
        Err(e) => fail(e),
    }
}
