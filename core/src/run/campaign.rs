//! A campaign of dry runs, as `budde batch` streams and sums it: one record
//! per run (a summary, or the error that ended the run before it had one),
//! and the aggregate that matters per safety figure (docs/results.md): the
//! arrival rate, the stops by cause, and the spread of each run's worst
//! clearance and worst handle force.

use super::summary::{Outcome, RunSummary};
use serde::Serialize;
use std::collections::BTreeMap;

/// The handle-force bar while guiding: one kilogram-force, N.
pub const FORCE_LIMIT_N: f64 = 9.81;

/// The clearance bar while moving, m.
pub const CLEARANCE_BAR_M: f64 = 0.2;

/// One run of a campaign, as it is streamed (JSON Lines, `"kind"` first).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum CampaignRecord {
    /// The run ended and was summed up.
    Run(Box<RunSummary>),
    /// The run could not be made or ended with an error (a panic included).
    Error(RunFailure),
}

/// A run that has no summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunFailure {
    pub mission: String,
    pub profile: String,
    pub seed: u64,
    /// Always `"error"`, so that every record has an outcome.
    pub outcome: &'static str,
    pub reason: String,
}

impl RunFailure {
    pub fn new(mission: &str, profile: &str, seed: u64, reason: String) -> Self {
        Self {
            mission: mission.to_owned(),
            profile: profile.to_owned(),
            seed,
            outcome: "error",
            reason,
        }
    }
}

impl CampaignRecord {
    pub fn summary(&self) -> Option<&RunSummary> {
        match self {
            CampaignRecord::Run(s) => Some(s),
            CampaignRecord::Error(_) => None,
        }
    }

    pub fn seed(&self) -> u64 {
        match self {
            CampaignRecord::Run(s) => s.seed,
            CampaignRecord::Error(f) => f.seed,
        }
    }

    pub fn reason(&self) -> &str {
        match self {
            CampaignRecord::Run(s) => &s.reason,
            CampaignRecord::Error(f) => &f.reason,
        }
    }
}

/// Order statistics of one figure over the runs (nearest rank).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Spread {
    pub count: usize,
    pub min: f64,
    pub p1: f64,
    pub p5: f64,
    pub median: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: &[f64]) -> Spread {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Spread::default();
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let at = |q: f64| v[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        Spread {
            count: n,
            min: v[0],
            p1: at(0.01),
            p5: at(0.05),
            median: at(0.5),
            p95: at(0.95),
            p99: at(0.99),
            max: v[n - 1],
        }
    }
}

/// The campaign's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampaignAggregate {
    pub runs: usize,
    pub arrived: usize,
    pub stopped: usize,
    pub aborted: usize,
    /// Runs with no summary (see [`CampaignRecord::Error`]).
    pub errors: usize,
    /// Arrived runs per hundred runs.
    pub arrival_pct: f64,
    /// Every run that did not arrive, by its cause (the reason with its
    /// numbers taken out, see [`cause_of`]).
    pub not_arrived_by_cause: BTreeMap<String, usize>,
    pub collisions: u32,
    pub user_collisions: u32,
    /// Runs in which the robot or the user collided.
    pub runs_with_collision: usize,
    /// Each run's smallest clearance while moving, m, over the runs.
    pub min_clearance_m: Spread,
    /// Runs whose clearance while moving fell below [`CLEARANCE_BAR_M`].
    pub runs_clearance_below_bar: usize,
    /// Each run's smallest clearance while driving (not braking to a stop), m.
    pub min_clearance_driving_m: Spread,
    /// Runs whose clearance while driving fell below [`CLEARANCE_BAR_M`].
    pub runs_clearance_driving_below_bar: usize,
    /// Each run's largest handle force while guiding, N, over the runs.
    pub handle_force_max_n: Spread,
    /// Each run's 95th percentile of the handle force while guiding, N.
    pub handle_force_p95_n: Spread,
    /// Runs whose handle force while guiding exceeded [`FORCE_LIMIT_N`].
    pub runs_force_above_limit: usize,
    pub distance_error_rmse_mean_m: f64,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second, over the whole campaign.
    pub real_time_factor: f64,
}

/// The cause of a run's end: its reason with every number replaced by `#`,
/// so that runs that stopped the same way count together ("standing in
/// STOPPED HUMAN for # s: user # m behind, …"). Names with digits inside
/// (`d0`) keep them.
pub fn cause_of(reason: &str) -> String {
    let mut out = String::with_capacity(reason.len());
    let mut chars = reason.chars().peekable();
    let mut prev: Option<char> = None;
    while let Some(c) = chars.next() {
        let starts_number =
            c.is_ascii_digit() || (c == '-' && chars.peek().is_some_and(char::is_ascii_digit));
        let in_word = prev.is_some_and(|p| p.is_alphanumeric() || p == '_');
        if starts_number && !in_word {
            while chars
                .peek()
                .is_some_and(|d| d.is_ascii_digit() || *d == '.')
            {
                chars.next();
            }
            out.push('#');
            prev = Some('#');
        } else {
            out.push(c);
            prev = Some(c);
        }
    }
    out
}

/// Sums up a campaign's records; `wall_time_s` is the campaign's own wall
/// time (the runs overlap when they run in parallel).
pub fn aggregate(records: &[CampaignRecord], wall_time_s: f64) -> CampaignAggregate {
    let runs: Vec<&RunSummary> = records.iter().filter_map(CampaignRecord::summary).collect();
    let count = |o: Outcome| runs.iter().filter(|r| r.outcome == o).count();
    let mut by_cause = BTreeMap::new();
    for r in records {
        if r.summary().is_some_and(|s| s.outcome == Outcome::Arrived) {
            continue;
        }
        let cause = match r {
            CampaignRecord::Run(s) => cause_of(&s.reason),
            CampaignRecord::Error(f) => format!("error: {}", cause_of(&f.reason)),
        };
        *by_cause.entry(cause).or_insert(0) += 1;
    }
    let arrived = count(Outcome::Arrived);
    let sim_time_s: f64 = runs.iter().map(|r| r.sim_time_s).sum();
    let clearance: Vec<f64> = runs.iter().map(|r| r.min_clearance_m).collect();
    let driving: Vec<f64> = runs.iter().map(|r| r.min_clearance_driving_m).collect();
    let force_max: Vec<f64> = runs.iter().map(|r| r.handle_force_n.max).collect();
    let force_p95: Vec<f64> = runs.iter().map(|r| r.handle_force_n.p95).collect();
    CampaignAggregate {
        runs: records.len(),
        arrived,
        stopped: count(Outcome::Stopped),
        aborted: count(Outcome::Aborted),
        errors: records.len() - runs.len(),
        arrival_pct: 100.0 * arrived as f64 / records.len().max(1) as f64,
        not_arrived_by_cause: by_cause,
        collisions: runs.iter().map(|r| r.collisions).sum(),
        user_collisions: runs.iter().map(|r| r.user_collisions).sum(),
        runs_with_collision: runs
            .iter()
            .filter(|r| r.collisions + r.user_collisions > 0)
            .count(),
        min_clearance_m: Spread::of(&clearance),
        runs_clearance_below_bar: clearance.iter().filter(|&&c| c < CLEARANCE_BAR_M).count(),
        min_clearance_driving_m: Spread::of(&driving),
        runs_clearance_driving_below_bar: driving.iter().filter(|&&c| c < CLEARANCE_BAR_M).count(),
        handle_force_max_n: Spread::of(&force_max),
        handle_force_p95_n: Spread::of(&force_p95),
        runs_force_above_limit: force_max.iter().filter(|&&f| f > FORCE_LIMIT_N).count(),
        distance_error_rmse_mean_m: runs.iter().map(|r| r.distance_error_m.rmse).sum::<f64>()
            / runs.len().max(1) as f64,
        sim_time_s,
        wall_time_s,
        real_time_factor: sim_time_s / wall_time_s.max(1e-9),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cause_loses_its_numbers_and_keeps_its_names() {
        assert_eq!(
            cause_of(
                "standing in STOPPED HUMAN for 60 s: user 2.4 m behind, more than d0 + 1.0 m (2.3 m)"
            ),
            "standing in STOPPED HUMAN for # s: user # m behind, more than d0 + # m (# m)"
        );
        assert_eq!(
            cause_of("the robot collided at (-4.70, 1.20) m"),
            "the robot collided at (#, #) m"
        );
        assert_eq!(cause_of("lidar_16 x2"), "lidar_16 x2");
        assert_eq!(cause_of("a - b"), "a - b");
    }

    fn summary(
        seed: u64,
        outcome: Outcome,
        reason: &str,
        clearance_m: f64,
        force_max_n: f64,
    ) -> RunSummary {
        let mut s = crate::run::SummaryBuilder::new(1.5, None).finish(crate::run::SummaryHead {
            mission: "m".into(),
            profile: "p".into(),
            seed,
            outcome,
            reason: reason.into(),
            reached: Vec::new(),
            wall_time_s: 0.0,
        });
        s.sim_time_s = 100.0;
        s.min_clearance_m = clearance_m;
        s.handle_force_n.max = force_max_n;
        s
    }

    /// Four runs by hand: the counts, the causes and the bars are what a
    /// reader counts off the list.
    #[test]
    fn the_aggregate_counts_what_the_records_say() {
        let records = vec![
            CampaignRecord::Run(Box::new(summary(
                1,
                Outcome::Arrived,
                "every stop reached",
                0.30,
                5.0,
            ))),
            CampaignRecord::Run(Box::new(summary(
                2,
                Outcome::Stopped,
                "standing in STOPPED ROBOT for 60 s: x",
                0.15,
                12.0,
            ))),
            CampaignRecord::Run(Box::new(summary(
                3,
                Outcome::Stopped,
                "standing in STOPPED ROBOT for 30 s: x",
                0.25,
                9.81,
            ))),
            CampaignRecord::Error(RunFailure::new("m", "p", 4, "panicked at 3".into())),
        ];
        let a = aggregate(&records, 50.0);
        assert_eq!((a.runs, a.arrived, a.stopped, a.errors), (4, 1, 2, 1));
        assert_eq!(a.arrival_pct, 25.0);
        assert_eq!(
            a.not_arrived_by_cause.len(),
            2,
            "{:?}",
            a.not_arrived_by_cause
        );
        assert_eq!(
            a.not_arrived_by_cause["standing in STOPPED ROBOT for # s: x"],
            2
        );
        assert_eq!(a.not_arrived_by_cause["error: panicked at #"], 1);
        // 9.81 N is the limit itself, not above it.
        assert_eq!(a.runs_force_above_limit, 1);
        assert_eq!(a.runs_clearance_below_bar, 1);
        assert_eq!(
            (a.min_clearance_m.min, a.handle_force_max_n.max),
            (0.15, 12.0)
        );
        assert_eq!(a.real_time_factor, 6.0);
        let line = serde_json::to_value(&records[3]).expect("serializable");
        assert_eq!(
            (line["kind"].as_str(), line["outcome"].as_str()),
            (Some("error"), Some("error"))
        );
        let line = serde_json::to_value(&records[0]).expect("serializable");
        assert_eq!(
            (line["kind"].as_str(), line["outcome"].as_str()),
            (Some("run"), Some("arrived"))
        );
    }

    #[test]
    fn the_spread_is_by_nearest_rank() {
        let v: Vec<f64> = (1..=200).map(f64::from).collect();
        let s = Spread::of(&v);
        // Nearest rank: ceil(q·n)-th smallest.
        assert_eq!((s.min, s.p1, s.p5, s.median), (1.0, 2.0, 10.0, 100.0));
        assert_eq!((s.p95, s.p99, s.max, s.count), (190.0, 198.0, 200.0, 200));
        assert_eq!(Spread::of(&[f64::NAN]), Spread::default());
    }
}
