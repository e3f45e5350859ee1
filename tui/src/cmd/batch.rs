//! `budde batch --missions M… --profiles P… --seeds A..B [--jobs N] [--json]`
//! (issue 6 item 7): many dry runs (missions × profiles × seeds) in parallel,
//! a table of outcomes and the aggregate figures.

use super::run::{Prepared, dry_run, prepare};
use budde_core::run::{Outcome, RunConfig, RunSummary};
use budde_core::sim::SimScenario;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// What `budde batch` was asked.
#[derive(Debug, Clone)]
pub struct BatchArgs {
    pub missions: Vec<PathBuf>,
    pub profiles: Vec<PathBuf>,
    pub seeds: (u64, u64),
    pub scenario: Option<PathBuf>,
    pub jobs: Option<usize>,
    pub json: bool,
    pub max_time_s: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Aggregate {
    runs: usize,
    arrived: usize,
    stopped: usize,
    aborted: usize,
    collisions: u32,
    user_collisions: u32,
    min_clearance_m: f64,
    handle_force_p95_max_n: f64,
    distance_error_rmse_mean_m: f64,
    sim_time_s: f64,
    wall_time_s: f64,
}

#[derive(Debug, Serialize)]
struct BatchOut<'a> {
    aggregate: Aggregate,
    runs: &'a [RunSummary],
}

/// Parses `A..B` (inclusive) or a single seed.
pub fn parse_seeds(text: &str) -> Result<(u64, u64), String> {
    let bad = || format!("seeds are `A..B` or `N`, got `{text}`");
    match text.split_once("..") {
        Some((a, b)) => {
            let (a, b) = (
                a.trim().parse().map_err(|_| bad())?,
                b.trim().parse().map_err(|_| bad())?,
            );
            if a > b { Err(bad()) } else { Ok((a, b)) }
        }
        None => text.trim().parse().map(|n| (n, n)).map_err(|_| bad()),
    }
}

pub fn run(args: &BatchArgs) -> ExitCode {
    let mut prepared: Vec<Prepared> = Vec::new();
    let profiles: Vec<Option<PathBuf>> = if args.profiles.is_empty() {
        vec![None]
    } else {
        args.profiles.iter().cloned().map(Some).collect()
    };
    for m in &args.missions {
        for p in &profiles {
            match prepare(m, p.as_deref()) {
                Ok(pr) => prepared.push(pr),
                Err(code) => return code,
            }
        }
    }
    let scenario = match &args.scenario {
        Some(p) => match super::run::load_scenario(p) {
            Ok(s) => s,
            Err(code) => return code,
        },
        None => SimScenario::default(),
    };
    let jobs: Vec<(usize, u64)> = (0..prepared.len())
        .flat_map(|i| (args.seeds.0..=args.seeds.1).map(move |s| (i, s)))
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ~{eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    if args.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build();
    let Ok(pool) = pool else {
        eprintln!("error: cannot start the worker threads");
        return ExitCode::from(2);
    };
    let start = std::time::Instant::now();
    let results: Vec<Result<RunSummary, String>> = pool.install(|| {
        jobs.par_iter()
            .map(|&(i, seed)| {
                let mut config = RunConfig {
                    scenario: SimScenario {
                        seed,
                        ..scenario.clone()
                    },
                    ..RunConfig::default()
                };
                if let Some(t) = args.max_time_s {
                    config.max_time_s = t;
                }
                let r = dry_run(&prepared[i], config, &mut [], false);
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let mut runs = Vec::new();
    for r in results {
        match r {
            Ok(s) => runs.push(s),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    }
    let count = |o: Outcome| runs.iter().filter(|r| r.outcome == o).count();
    let aggregate = Aggregate {
        runs: runs.len(),
        arrived: count(Outcome::Arrived),
        stopped: count(Outcome::Stopped),
        aborted: count(Outcome::Aborted),
        collisions: runs.iter().map(|r| r.collisions).sum(),
        user_collisions: runs.iter().map(|r| r.user_collisions).sum(),
        min_clearance_m: runs
            .iter()
            .map(|r| r.min_clearance_m)
            .fold(f64::INFINITY, f64::min),
        handle_force_p95_max_n: runs
            .iter()
            .map(|r| r.handle_force_n.p95)
            .fold(0.0, f64::max),
        distance_error_rmse_mean_m: runs.iter().map(|r| r.distance_error_m.rmse).sum::<f64>()
            / runs.len().max(1) as f64,
        sim_time_s: runs.iter().map(|r| r.sim_time_s).sum(),
        wall_time_s: wall,
    };
    let all_arrived = aggregate.arrived == aggregate.runs;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&BatchOut {
                aggregate,
                runs: &runs
            })
            .unwrap_or_default()
        );
    } else {
        println!(
            "{:<28} {:<11} {:>5} {:>9} {:>8} {:>6} {:>9} {:>9} {:>9}  reason",
            "mission",
            "profile",
            "seed",
            "outcome",
            "sim s",
            "coll",
            "clear m",
            "F p95 N",
            "d rmse m"
        );
        for r in &runs {
            println!(
                "{:<28} {:<11} {:>5} {:>9} {:>8.1} {:>6} {:>9.2} {:>9.2} {:>9.2}  {}",
                r.mission,
                r.profile,
                r.seed,
                format!("{:?}", r.outcome).to_lowercase(),
                r.sim_time_s,
                r.collisions + r.user_collisions,
                r.min_clearance_m,
                r.handle_force_n.p95,
                r.distance_error_m.rmse,
                r.reason
            );
        }
        let a = &aggregate;
        println!(
            "{} runs: {} arrived, {} stopped, {} aborted; collisions {} (user {}); min clearance {:.2} m; worst handle-force p95 {:.2} N; mean distance RMSE {:.2} m; {:.0} s simulated in {:.1} s ({:.0}× real time)",
            a.runs,
            a.arrived,
            a.stopped,
            a.aborted,
            a.collisions,
            a.user_collisions,
            a.min_clearance_m,
            a.handle_force_p95_max_n,
            a.distance_error_rmse_mean_m,
            a.sim_time_s,
            a.wall_time_s,
            a.sim_time_s / a.wall_time_s.max(1e-9)
        );
    }
    if all_arrived {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    }
}
