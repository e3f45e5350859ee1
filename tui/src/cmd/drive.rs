//! `budde drive <mission> --hardware FILE [--profile P] [--max-time S]
//! [--json] [--mcap FILE]`: the mission on the robot (docs/onboard.md). The
//! same `Stack::tick` as a dry run, at 10 Hz on the monotonic clock, fed by
//! the device drivers the hardware file names. Exit 0 when the mission was
//! completed, 3 when it ended otherwise, 1 on bad input or a device that
//! cannot be opened.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use budde_core::config::hardware::load_hardware;
use budde_onboard::drive::{DriveOptions, DriveOutcome, DriveSummary, drive};

use crate::render::render;

/// What `budde drive` was asked.
#[derive(Debug, Clone)]
pub struct DriveArgs {
    pub mission: PathBuf,
    pub hardware: PathBuf,
    pub profile: Option<PathBuf>,
    pub max_time_s: Option<f64>,
    pub json: bool,
    pub mcap: Option<PathBuf>,
}

fn print_summary(s: &DriveSummary) {
    let outcome = match s.outcome {
        DriveOutcome::Arrived => "arrived",
        DriveOutcome::Interrupted => "interrupted",
        DriveOutcome::TimeLimit => "time limit reached",
    };
    println!(
        "{outcome}: reached {}",
        if s.reached.is_empty() {
            "no stop".to_string()
        } else {
            s.reached.join(", ")
        }
    );
    let states: Vec<String> = s.states.iter().map(ToString::to_string).collect();
    println!("states: {}", states.join(" → "));
    println!(
        "ticks: {} in {:.1} s, {} late (skipped)",
        s.ticks, s.duration_s, s.late_ticks
    );
    if let Some(l) = s.latency {
        println!(
            "tick latency (deadline → commands sent): p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
            l.p50_ms, l.p99_ms, l.max_ms
        );
    }
    for t in &s.trips {
        println!(
            "watchdog: {:?} silent {:.2} s at t = {:.1} s{}",
            t.device,
            t.silent_s,
            t.t_s,
            t.cleared_t_s
                .map_or(String::from(", to the end"), |c| format!(
                    ", back at {c:.1} s"
                ))
        );
    }
    println!(
        "lidar: {} rotations, {} packets ({} bad, {} dropped, {} out of order); vcu: {} frames ({} bad, {} bad lines); tether: {} frames ({} bad)",
        s.lidar.rotations,
        s.lidar.packets,
        s.lidar.bad_packets,
        s.lidar.dropped_packets,
        s.lidar.out_of_order,
        s.vcu.frames_ok,
        s.vcu.bad_frames,
        s.vcu.bad_lines,
        s.tether_frames_ok,
        s.tether_errors
    );
    if let (Some(n), Some(bad)) = (s.gnss_sentences, s.gnss_dropped_lines) {
        println!("gnss: {n} sentences ({bad} lines dropped)");
    }
}

pub fn run(args: &DriveArgs) -> ExitCode {
    let prepared = match super::run::prepare(&args.mission, args.profile.as_deref()) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let hw = match load_hardware(&args.hardware) {
        Ok((hw, warnings)) => {
            for d in &warnings {
                eprintln!("{}", render(d));
            }
            hw
        }
        Err(diagnostics) => {
            for d in &diagnostics {
                eprintln!("{}", render(d));
            }
            eprintln!(
                "error: the hardware file is invalid: fix the errors above (see `budde validate`)"
            );
            return ExitCode::from(1);
        }
    };
    let b = &prepared.bundle;
    if hw.robot != b.robot.name {
        eprintln!(
            "error: {} is the hardware of robot `{}`, but the mission runs robot `{}`",
            args.hardware.display(),
            hw.robot,
            b.robot.name
        );
        return ExitCode::from(1);
    }
    let mut stack = match super::run::stack_of(&prepared) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let tap = if args.mcap.is_some() {
        budde_onboard::wirelog::WireTap::on()
    } else {
        budde_onboard::wirelog::WireTap::default()
    };
    let mut devices =
        match budde_onboard::devices::open(&hw, &args.hardware, b.robot.lidar.z_m, &tap) {
            Ok(d) => d,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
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
    let interrupted = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let _ = signal_hook::flag::register(sig, Arc::clone(&interrupted));
    }
    let opts = DriveOptions {
        period_s: 0.1,
        max_time_s: args.max_time_s.unwrap_or(3600.0),
        lidar_timeout_s: hw.lidar.timeout_s,
        tether_timeout_s: hw.tether.timeout_s,
        vcu_timeout_s: hw.vcu.timeout_s,
    };
    let stops: Vec<String> = b.mission.stops.iter().map(|s| s.poi.clone()).collect();
    let summary = drive(
        &mut stack,
        &stops,
        &mut devices,
        &opts,
        &interrupted,
        &mut [],
        log.as_mut()
            .map(|l| l as &mut dyn budde_onboard::wirelog::DriveLog),
    );
    if let Some(l) = log.take()
        && let Err(e) = l.finish()
    {
        eprintln!("error: the MCAP log could not be finished: {e}");
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        );
    } else {
        print_summary(&summary);
    }
    if summary.outcome == DriveOutcome::Arrived {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    }
}
