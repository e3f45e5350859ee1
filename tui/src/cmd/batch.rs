//! `budde batch --missions M… --profiles P… --seeds A..B [--jobs N] [--json | --jsonl]`:
//! many dry runs (missions × profiles × seeds) in parallel, each reported as
//! it finishes (a table row, or a JSON line), a failed run kept as a record
//! of its own, then the aggregate figures (docs/results.md).

use super::BROKEN_PIPE_EXIT;
use super::run::{Prepared, dry_run, prepare};
use budde_core::run::RunConfig;
use budde_core::run::campaign::{self, CampaignAggregate, CampaignRecord, RunFailure};
use budde_core::sim::SimScenario;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::io::Write;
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
    /// One JSON line per run as it finishes, then the aggregate's line.
    pub jsonl: bool,
    pub max_time_s: Option<f64>,
}

#[derive(Debug, Serialize)]
struct BatchOut<'a> {
    aggregate: CampaignAggregate,
    runs: &'a [CampaignRecord],
}

/// At most this many runs in one batch: a campaign beyond it is several
/// batches (a day of the machine's time at a few seconds a run).
pub const MAX_RUNS: u64 = 100_000;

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

/// The seed range's runs per mission and profile, or the reason it is refused.
fn seed_count(seeds: (u64, u64), prepared: usize) -> Result<u64, String> {
    let span = seeds
        .1
        .checked_sub(seeds.0)
        .ok_or_else(|| format!("seeds {}..{} run backwards", seeds.0, seeds.1))?;
    match span
        .checked_add(1)
        .and_then(|per| per.checked_mul(prepared as u64))
    {
        Some(n) if n <= MAX_RUNS => Ok(n),
        _ => Err(format!(
            "seeds {}..{} with {prepared} mission-profile pairs ask for more than {MAX_RUNS} runs; \
             hint: split the campaign into several batches",
            seeds.0, seeds.1
        )),
    }
}

/// One table row of a record.
fn row(r: &CampaignRecord) -> String {
    match r {
        CampaignRecord::Run(r) => format!(
            "{:<28} {:<11} {:>5} {:>9} {:>8.1} {:>6} {:>9.2} {:>9.2} {:>9.2}  {}",
            r.mission,
            r.profile,
            r.seed,
            format!("{:?}", r.outcome).to_lowercase(),
            r.sim_time_s,
            r.collisions + r.user_collisions,
            r.min_clearance_m,
            r.handle_force_n.max,
            r.distance_error_m.rmse,
            r.reason
        ),
        CampaignRecord::Error(f) => format!(
            "{:<28} {:<11} {:>5} {:>9} {:>8} {:>6} {:>9} {:>9} {:>9}  {}",
            f.mission, f.profile, f.seed, "error", "-", "-", "-", "-", "-", f.reason
        ),
    }
}

/// The dry run of one job; a panic inside it becomes the run's error.
fn one_run(p: &Prepared, config: RunConfig) -> CampaignRecord {
    let seed = config.scenario.seed;
    let failure = |reason: String| {
        CampaignRecord::Error(RunFailure::new(
            &p.bundle.mission.name,
            &p.profile.name,
            seed,
            reason,
        ))
    };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        dry_run(p, config, &mut [], false)
    })) {
        Ok(Ok(s)) => CampaignRecord::Run(Box::new(s)),
        Ok(Err(e)) => failure(e),
        Err(payload) => {
            let text = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_default();
            failure(format!("the run panicked: {text}"))
        }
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
    let total = match seed_count(args.seeds, prepared.len()) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let threads = match args.jobs {
        Some(0) => {
            eprintln!("error: --jobs 0 runs nothing; hint: leave it out for one job per core");
            return ExitCode::from(1);
        }
        Some(j) if j > cores => {
            eprintln!("note: --jobs {j} capped at the machine's {cores} cores");
            cores
        }
        Some(j) => j,
        None => cores,
    };
    let jobs: Vec<(usize, u64)> = (0..prepared.len())
        .flat_map(|i| (args.seeds.0..=args.seeds.1).map(move |s| (i, s)))
        .collect();
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ~{eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // Without a terminal for the bar, a JSON campaign shows its progress as a
    // line per run on standard error (the table's rows show it themselves).
    let plain_progress = bar.is_hidden() && (args.json || args.jsonl);
    let mut out = std::io::stdout().lock();
    let emit = |out: &mut std::io::StdoutLock, text: &str| {
        if bar
            .suspend(|| writeln!(out, "{text}").and_then(|()| out.flush()))
            .is_err()
        {
            // The reader has gone (`| head`): stop quietly.
            std::process::exit(BROKEN_PIPE_EXIT);
        }
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
    let Ok(pool) = pool else {
        eprintln!("error: cannot start the worker threads");
        return ExitCode::FAILURE;
    };
    if !args.json && !args.jsonl {
        let header = format!(
            "{:<28} {:<11} {:>5} {:>9} {:>8} {:>6} {:>9} {:>9} {:>9}  reason",
            "mission",
            "profile",
            "seed",
            "outcome",
            "sim s",
            "coll",
            "clear m",
            "F max N",
            "d rmse m"
        );
        emit(&mut out, &header);
    }
    let start = std::time::Instant::now();
    let (tx, rx) = std::sync::mpsc::channel::<(usize, CampaignRecord)>();
    let mut records: Vec<Option<CampaignRecord>> = vec![None; jobs.len()];
    std::thread::scope(|scope| {
        let (prepared, jobs, scenario) = (&prepared, &jobs, &scenario);
        scope.spawn(move || {
            pool.install(|| {
                jobs.par_iter()
                    .enumerate()
                    .for_each_with(tx, |tx, (k, &(i, seed))| {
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
                        // The receiver lives until every sender is gone.
                        let _ = tx.send((k, one_run(&prepared[i], config)));
                    });
            });
        });
        // Each record as it finishes: a JSON line or a table row.
        for (done, (k, record)) in rx.iter().enumerate() {
            if args.jsonl {
                emit(
                    &mut out,
                    &serde_json::to_string(&record).unwrap_or_default(),
                );
            } else if !args.json {
                emit(&mut out, &row(&record));
            }
            if plain_progress {
                eprintln!(
                    "[{}/{}] {} {} seed {}: {}",
                    done + 1,
                    jobs.len(),
                    record.summary().map_or("-", |s| s.mission.as_str()),
                    record.summary().map_or("-", |s| s.profile.as_str()),
                    record.seed(),
                    record.reason()
                );
            }
            bar.inc(1);
            records[k] = Some(record);
        }
    });
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let records: Vec<CampaignRecord> = records.into_iter().flatten().collect();
    let aggregate = campaign::aggregate(&records, wall);
    let all_arrived = aggregate.arrived == aggregate.runs;
    let printed = if args.jsonl {
        #[derive(Serialize)]
        struct Tagged<'a> {
            kind: &'static str,
            #[serde(flatten)]
            aggregate: &'a CampaignAggregate,
        }
        let line = serde_json::to_string(&Tagged {
            kind: "aggregate",
            aggregate: &aggregate,
        })
        .unwrap_or_default();
        writeln!(out, "{line}")
    } else if args.json {
        let doc = serde_json::to_string_pretty(&BatchOut {
            aggregate,
            runs: &records,
        })
        .unwrap_or_default();
        writeln!(out, "{doc}")
    } else {
        writeln!(out, "{}", summary_line(&aggregate))
    };
    if printed.and_then(|()| out.flush()).is_err() {
        return ExitCode::from(BROKEN_PIPE_EXIT as u8);
    }
    if all_arrived {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    }
}

/// The aggregate in a paragraph.
fn summary_line(a: &CampaignAggregate) -> String {
    let mut text = format!(
        "{} runs: {} arrived ({:.1} %), {} stopped, {} aborted, {} errors; collisions {} (user {}) in {} runs; \
         clearance while moving min {:.2} m, p5 {:.2} m, below {} m in {} runs; \
         handle force while guiding max {:.1} N, p95 of the runs' maxima {:.1} N, above {} N in {} runs; \
         mean distance RMSE {:.2} m; {:.0} s simulated in {:.1} s ({:.1}× real time)",
        a.runs,
        a.arrived,
        a.arrival_pct,
        a.stopped,
        a.aborted,
        a.errors,
        a.collisions,
        a.user_collisions,
        a.runs_with_collision,
        a.min_clearance_m.min,
        a.min_clearance_m.p5,
        campaign::CLEARANCE_BAR_M,
        a.runs_clearance_below_bar,
        a.handle_force_max_n.max,
        a.handle_force_max_n.p95,
        campaign::FORCE_LIMIT_N,
        a.runs_force_above_limit,
        a.distance_error_rmse_mean_m,
        a.sim_time_s,
        a.wall_time_s,
        a.real_time_factor
    );
    for (cause, n) in &a.not_arrived_by_cause {
        text.push_str(&format!("\n  {n:>5} × {cause}"));
    }
    text
}
