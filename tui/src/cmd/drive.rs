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

use budde_core::config::hardware::{CanLink, load_hardware};
use budde_core::stack::{Stack, TickSink};
use budde_onboard::drive::{Devices, DriveOptions, DriveOutcome, DriveSummary, drive};
use budde_onboard::joystick::Joystick;
use budde_onboard::lidar::LidarDriver;
use budde_onboard::links::{GnssLink, TetherLink};
use budde_onboard::speech::Speech;
use budde_onboard::vcu_link::VcuLink;
use budde_wire::slcan::Bitrate;
use budde_wire::vcu::VcuDbc;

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

fn open_devices(
    hw: &budde_core::config::hardware::HardwareFile,
    hw_path: &std::path::Path,
    sensor_height_m: f64,
) -> Result<Devices, String> {
    let (Some(msop), Some(difop)) = (hw.lidar.msop_addr(), hw.lidar.difop_addr()) else {
        return Err(format!(
            "lidar.bind `{}` is not an IP address",
            hw.lidar.bind
        ));
    };
    let lidar = LidarDriver::start(msop, difop, sensor_height_m)
        .map_err(|e| format!("cannot listen for the LiDAR on {msop} and {difop}: {e}"))?;
    let tether = TetherLink::open(&hw.tether.port, hw.tether.baud).map_err(|e| {
        format!(
            "cannot open the tether's serial port {}: {e} (is the MCU plugged in, and may this user open it? see docs/onboard.md)",
            hw.tether.port
        )
    })?;
    let dbc_path = hw_path
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .join(&hw.vcu.dbc);
    let dbc_text =
        budde_core::limits::read_to_string_bounded(&dbc_path, budde_core::limits::MAX_CONFIG_BYTES)
            .map_err(|e| format!("cannot read the VCU's DBC file {}: {e}", dbc_path.display()))?;
    let dbc = VcuDbc::parse(&dbc_text).map_err(|e| format!("{}: {e}", dbc_path.display()))?;
    let bitrate = Bitrate::from_bits_per_s(hw.vcu.bitrate)
        .ok_or_else(|| format!("vcu.bitrate {} is not a CAN bit rate", hw.vcu.bitrate))?;
    let vcu = match hw.vcu.can_link() {
        Some(CanLink::Slcan { port, baud }) => VcuLink::open_slcan(port, baud, bitrate, dbc)
            .map_err(|e| format!("cannot open the SLCAN adapter {port}: {e}"))?,
        Some(CanLink::Socketcan { interface }) => {
            return Err(format!(
                "vcu.transport = \"socketcan\" ({interface}) is not built into this version: connect the VCU through an SLCAN (USB-CAN) adapter and set transport = \"slcan\" (docs/onboard.md)"
            ));
        }
        None => {
            return Err(
                "the [vcu] table misses its transport's fields (see `budde validate`)".into(),
            );
        }
    };
    let gnss = match &hw.gnss {
        Some(g) => Some(
            GnssLink::open(&g.port, g.baud)
                .map_err(|e| format!("cannot open the GNSS receiver {}: {e}", g.port))?,
        ),
        None => None,
    };
    let argv = hw
        .speech
        .as_ref()
        .map(|s| s.command.clone())
        .unwrap_or_default();
    let speech = Speech::start(&argv)
        .map_err(|e| format!("cannot start the speech command `{}`: {e}", argv.join(" ")))?;
    let joystick = match &hw.joystick {
        Some(j) => Some(
            Joystick::start(&j.device, j.ack_button)
                .map_err(|e| format!("cannot open the joystick {}: {e}", j.device))?,
        ),
        None => None,
    };
    Ok(Devices {
        lidar,
        tether,
        vcu,
        gnss,
        speech,
        joystick,
    })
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
    let mut stack = match Stack::new(
        &b.mission,
        &b.site.graph,
        &prepared.maps,
        &b.robot,
        &prepared.profile,
        b.site.site.gnss_datum,
    ) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let mut devices = match open_devices(&hw, &args.hardware, b.robot.lidar.z_m) {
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
    let summary = {
        let mut sinks: Vec<&mut dyn TickSink> = Vec::new();
        if let Some(l) = log.as_mut() {
            sinks.push(l.as_sink());
        }
        drive(
            &mut stack,
            &stops,
            &mut devices,
            &opts,
            &interrupted,
            &mut sinks,
        )
    };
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
