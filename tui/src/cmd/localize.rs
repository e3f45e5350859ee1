//! `budde sim localize --mission FILE [--seed N] [--crowd none|nominal|dense]
//! [--max-distance M] [--json]` (docs/design.md §4.7, §5): drives the robot
//! along the mission's path in the simulator, as a technician would, while the
//! stack's localization estimates its pose from the sensors; prints the
//! report. Exit 0 when the bar is met, 3 when not, 1 on bad input.

use super::run::prepare;
use budde_core::run::{LocalizationReport, LocalizationRun, LocalizeConfig};
use budde_core::sim::{CrowdLevel, SimScenario};
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// Parses `none|nominal|dense`.
pub fn parse_crowd(s: &str) -> Result<CrowdLevel, String> {
    match s {
        "none" => Ok(CrowdLevel::None),
        "nominal" => Ok(CrowdLevel::Nominal),
        "dense" => Ok(CrowdLevel::Dense),
        _ => Err(format!("expected none, nominal or dense, found {s:?}")),
    }
}

pub fn run(
    mission: &Path,
    seed: u64,
    crowd: CrowdLevel,
    max_distance_m: Option<f64>,
    json: bool,
) -> ExitCode {
    if max_distance_m.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
        eprintln!("error: --max-distance must be a positive number of metres");
        return ExitCode::from(1);
    }
    let p = match prepare(mission, None) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let Some(world) = p.world.as_ref() else {
        eprintln!("error: the site has no world file (world.toml): nothing to simulate");
        return ExitCode::from(1);
    };
    let b = &p.bundle;
    let config = LocalizeConfig {
        scenario: SimScenario {
            seed,
            crowd,
            ..SimScenario::default()
        },
        max_distance_m,
        ..LocalizeConfig::default()
    };
    let mut run = match LocalizationRun::new(
        &b.mission,
        &b.site.graph,
        &p.maps,
        world,
        &b.robot,
        &p.profile,
        b.site.site.gnss_datum,
        config,
    ) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let start = Instant::now();
    while run.step() {}
    let report = run.report(start.elapsed().as_secs_f64());
    if json {
        match serde_json::to_string_pretty(&report) {
            Ok(s) => println!("{s}"),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    } else {
        print_report(&report);
    }
    if report.meets_bar {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    }
}

fn print_report(r: &LocalizationReport) {
    let b = &r.bar;
    println!(
        "localization dry run: {} · seed {} · crowd {}",
        r.mission, r.seed, r.crowd
    );
    println!(
        "  {}: {:.1} m in {:.1} s simulated ({:.1} s wall), {} ticks",
        r.end_reason, r.distance_m, r.sim_time_s, r.wall_time_s, r.ticks
    );
    println!(
        "  position indoor   RMS {:.3} m  max {:.3} m  ({} ticks)   bar ≤ {:.2} m",
        r.indoor.rms_m, r.indoor.max_m, r.indoor.ticks, b.indoor_rms_max_m
    );
    println!(
        "  position outdoor  RMS {:.3} m  max {:.3} m  ({} ticks)   bar ≤ {:.2} m",
        r.outdoor.rms_m, r.outdoor.max_m, r.outdoor.ticks, b.outdoor_rms_max_m
    );
    println!(
        "  heading           RMS {:.2}°  max {:.2}°                  bar ≤ {:.1}°",
        r.heading_rms_deg, r.heading_max_deg, b.heading_rms_max_deg
    );
    println!(
        "  quality           min {:.3}, {} ticks LOST (below {:.2})   bar {} ticks",
        r.min_quality, r.ticks_lost, r.lost_threshold, b.lost_ticks_max
    );
    println!(
        "  doors             largest jump {:.3} m within 2 m of a door ({} ticks)   bar ≤ {:.2} m",
        r.door_jump_max_m, r.ticks_near_doors, b.door_jump_max_m
    );
    if r.meets_bar {
        println!("meets the bar");
    } else {
        println!("misses the bar:");
        for f in &r.failures {
            println!("  - {f}");
        }
    }
}
