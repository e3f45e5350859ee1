//! `budde run <mission.toml> [--profile P] [--sim] [--seed N] [--scenario FILE]
//! [--json] [--mcap FILE] [--realtime] [--live [ADDR]] [--fast]`
//! (docs/design.md §6): a dry run in the simulator (the default until hardware
//! drivers exist), optionally served live to Foxglove (see [`super::live`]). Exit 0 when the
//! mission was completed, 3 when it ended stopped or aborted, 1 on bad input.

use crate::render::render;
use budde_core::config::validate::{MissionBundle, Validator};
use budde_core::config::{Profile, Source};
use budde_core::run::{DryRun, Outcome, RunConfig, RunSummary};
use budde_core::sim::{SimScenario, WorldConfig};
use budde_core::stack::{SiteMaps, TickSink};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

/// What `budde run` was asked.
#[derive(Debug, Clone)]
pub struct RunArgs {
    pub mission: PathBuf,
    pub profile: Option<PathBuf>,
    pub seed: u64,
    pub scenario: Option<PathBuf>,
    pub json: bool,
    pub mcap: Option<PathBuf>,
    /// Paced to the wall clock (`--realtime`, or implied by `--live`).
    pub realtime: bool,
    /// Where to serve the live view (`--live`).
    pub live: Option<std::net::SocketAddr>,
    pub max_time_s: Option<f64>,
    pub trace: bool,
}

/// A mission loaded and checked, ready to run any number of times.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub bundle: MissionBundle,
    pub profile: Arc<Profile>,
    pub maps: SiteMaps,
    pub world: Option<WorldConfig>,
}

/// Loads and validates a mission (and an optional profile override); prints
/// the diagnostics. `Err` carries the exit code.
pub fn prepare(mission: &Path, profile: Option<&Path>) -> Result<Prepared, ExitCode> {
    if !mission.exists() {
        eprintln!("error: {} does not exist", mission.display());
        return Err(ExitCode::from(1));
    }
    let mut v = Validator::default();
    let bundle = v.load_mission(mission);
    let override_profile = profile.map(|p| v.profile(p));
    let report = v.finish();
    for d in &report.diagnostics {
        eprintln!("{}", render(d));
    }
    let (Some(bundle), 0) = (bundle, report.error_count()) else {
        eprintln!("error: the mission is invalid: fix the errors above (see `budde validate`)");
        return Err(ExitCode::from(1));
    };
    let profile = match override_profile {
        Some(Some((p, _))) => p,
        Some(None) => return Err(ExitCode::from(1)),
        None => bundle.profile.clone(),
    };
    let world = match &bundle.site.world_path {
        Some(p) => match WorldConfig::load(p) {
            Ok(w) => Some(w),
            Err(e) => {
                eprintln!("error: {e}");
                return Err(ExitCode::from(1));
            }
        },
        None => None,
    };
    let maps = SiteMaps::new(
        bundle.site.map.clone(),
        bundle.site.localization_map.as_ref(),
    )
    .map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(1)
    })?;
    Ok(Prepared {
        bundle,
        profile,
        maps,
        world,
    })
}

/// The stack of a prepared mission, for the commands that tick it on
/// something other than the simulator (`drive`, `replay`); prints why not.
pub fn stack_of(prepared: &Prepared) -> Result<budde_core::stack::Stack, ExitCode> {
    let b = &prepared.bundle;
    budde_core::stack::Stack::new(
        &b.mission,
        &b.site.graph,
        &prepared.maps,
        &b.robot,
        &prepared.profile,
        b.site.site.gnss_datum,
    )
    .map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(1)
    })
}

/// Loads a scenario file (TOML), with diagnostics.
/// Longest `--max-time`, s: a week of simulated guidance.
pub const MAX_SIM_TIME_S: f64 = 7.0 * 24.0 * 3600.0;

/// `--max-time`: a finite, positive number of simulated seconds, at most a week.
pub fn parse_max_time(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 && t <= MAX_SIM_TIME_S => Ok(t),
        Ok(t) => Err(format!(
            "{t} is not a time limit: give a positive number of simulated seconds, at most {MAX_SIM_TIME_S} (a week)"
        )),
        Err(_) => Err(format!("`{text}` is not a number of seconds")),
    }
}

pub fn load_scenario(path: &Path) -> Result<SimScenario, ExitCode> {
    let src = Source::read(path).map_err(|d| {
        eprintln!("{}", render(&d));
        ExitCode::from(1)
    })?;
    src.parse::<SimScenario>().map_err(|d| {
        eprintln!("{}", render(&d));
        ExitCode::from(1)
    })
}

/// One dry run of a prepared mission.
pub fn dry_run(
    p: &Prepared,
    config: RunConfig,
    sinks: &mut [&mut dyn TickSink],
    realtime: bool,
) -> Result<RunSummary, String> {
    let b = &p.bundle;
    let mut run = DryRun::new(
        &b.mission,
        &b.site.graph,
        &p.maps,
        p.world.as_ref(),
        &b.robot,
        &p.profile,
        b.site.site.gnss_datum,
        config,
    )
    .map_err(|e| e.to_string())?;
    let start = Instant::now();
    if realtime {
        // Paced: the loop sleeps between ticks, and so may the pool (on one
        // of its threads, the parallel stages start without a wake-up from
        // outside).
        rayon::scope(|_| {
            while run.step(sinks) {
                let t = run.last_outputs().map_or(0.0, |o| o.t_s);
                let ahead = t - start.elapsed().as_secs_f64();
                if ahead > 0.0 {
                    std::thread::sleep(std::time::Duration::from_secs_f64(ahead));
                }
            }
        });
    } else {
        // As fast as it goes: the pool's other threads poll for the tick's
        // parallel stages instead of falling asleep between them.
        budde_core::run::run_eager(|| while run.step(sinks) {});
    }
    Ok(run.summary(start.elapsed().as_secs_f64()))
}

pub fn run(args: &RunArgs) -> ExitCode {
    // Said before any work: the option parses in every build.
    #[cfg(not(feature = "live"))]
    if args.live.is_some() {
        eprintln!("error: --live: {}", super::live::BUILT_WITHOUT_LIVE);
        return ExitCode::from(1);
    }
    let prepared = match prepare(&args.mission, args.profile.as_deref()) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let mut scenario = match &args.scenario {
        Some(path) => match load_scenario(path) {
            Ok(s) => s,
            Err(code) => return code,
        },
        None => SimScenario::default(),
    };
    scenario.seed = args.seed;
    let mut config = RunConfig {
        scenario,
        ..RunConfig::default()
    };
    if let Some(t) = args.max_time_s {
        config.max_time_s = t;
    }
    let mut log = match &args.mcap {
        Some(path) => match crate::cmd::logs::open(path, &prepared) {
            Ok(l) => Some(l),
            Err(e) => {
                eprintln!("error: cannot write {}: {e}", path.display());
                return ExitCode::from(1);
            }
        },
        None => None,
    };
    #[cfg(feature = "live")]
    let mut live = match args.live {
        Some(bind) => match super::live::start(bind, &prepared) {
            Ok(view) => {
                let addr = view.local_addr();
                // Stdout is the JSON summary's with --json.
                let say = format!(
                    "live view on ws://{addr}: open Foxglove, \"Open connection\", Foxglove WebSocket, ws://{addr}"
                );
                if args.json {
                    eprintln!("{say}");
                } else {
                    println!("{say}");
                }
                Some(view)
            }
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        },
        None => None,
    };
    let mut printer = crate::cmd::logs::CuePrinter {
        enabled: !args.json && !args.trace,
    };
    let mut tracer = crate::cmd::logs::TracePrinter;
    let summary = {
        let mut sinks: Vec<&mut dyn TickSink> = vec![&mut printer];
        if args.trace {
            sinks.push(&mut tracer);
        }
        if let Some(l) = log.as_mut() {
            sinks.push(l.as_sink());
        }
        #[cfg(feature = "live")]
        if let Some(v) = live.as_mut() {
            sinks.push(v);
        }
        match dry_run(&prepared, config, &mut sinks, args.realtime) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    };
    #[cfg(feature = "live")]
    if let Some(v) = live {
        v.stop();
    }
    if let Some(l) = log {
        match l.finish() {
            Ok(stats) if !args.json => {
                let total: u64 = stats.messages_per_channel.values().sum();
                println!(
                    "wrote {total} messages on {} channels to the MCAP log",
                    stats.messages_per_channel.len()
                );
            }
            Ok(_) => {}
            Err(e) => {
                eprintln!("error: the log: {e}");
                return ExitCode::from(1);
            }
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        );
    } else {
        print_summary(&summary);
    }
    if summary.outcome == Outcome::Arrived {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    }
}

pub fn print_summary(s: &RunSummary) {
    println!(
        "{} with profile {} (seed {}): {:?} — {}",
        s.mission, s.profile, s.seed, s.outcome, s.reason
    );
    println!(
        "  simulated {:.1} s in {:.2} s wall ({:.0}× real time), {:.1} m driven",
        s.sim_time_s,
        s.wall_time_s,
        if s.wall_time_s > 0.0 {
            s.sim_time_s / s.wall_time_s
        } else {
            0.0
        },
        s.distance_m
    );
    println!(
        "  collisions: robot {}, user {}; minimum clearance {:.2} m driving, {:.2} m moving (braking to a stop included), {:.2} m standing included; ticks on non-navigable cells {}",
        s.collisions,
        s.user_collisions,
        s.min_clearance_driving_m,
        s.min_clearance_m,
        s.min_clearance_any_m,
        s.non_navigable_ticks
    );
    println!(
        "  handle force while guiding: mean {:.2} N, p95 {:.2} N, max {:.2} N (all states: mean {:.2} N)",
        s.handle_force_n.mean,
        s.handle_force_n.p95,
        s.handle_force_n.max,
        s.handle_force_all_n.mean
    );
    println!(
        "  robot–user distance error: RMSE {:.2} m, max {:.2} m (mean distance {:.2} m); user selected in {:.1} % of ticks",
        s.distance_error_m.rmse,
        s.distance_error_m.max,
        s.mean_user_distance_m,
        100.0 * s.user_selection_accuracy
    );
    let times: Vec<String> = s
        .fsm_time_s
        .iter()
        .map(|(k, v)| format!("{k} {v:.1} s"))
        .collect();
    println!("  time in states: {}", times.join(", "));
    for t in &s.transitions {
        println!(
            "  {:>7.1} s  {} → {}  ({:?}: {})",
            t.t_s, t.from, t.to, t.transition, t.reason
        );
    }
}
