//! `budde replay <mission> <log.mcap> [--profile P] [--json]`: a drive
//! replayed from its log (docs/onboard.md, "The drive log"). The LiDAR
//! datagrams go through the driver's rotation assembler again, in the order
//! the driver took them; each tick record gives what the tick took of the
//! other devices; the same stack ticks on them, and every command it answers
//! is compared, bit for bit, with the one the drive sent. Exit 0 when every
//! tick is identical, 3 at the first that is not (it is printed), 1 on bad
//! input.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::ExitCode;

use budde_core::control::TetherMode;
use budde_core::stack::{Buttons, Inputs, Stack};
use budde_onboard::lidar::RotationAssembler;
use budde_onboard::wirelog::{DRIVE_TICK_TOPIC, DriveTick, Wire};
use serde::Serialize;

/// The first difference between the drive and its replay.
#[derive(Debug, Clone, Serialize)]
pub struct Divergence {
    pub tick: u64,
    pub t_s: f64,
    pub what: String,
    pub logged: String,
    pub replayed: String,
}

/// What a replay found.
#[derive(Debug, Clone, Serialize)]
pub struct ReplaySummary {
    pub ticks: u64,
    pub rotations: u64,
    pub identical: bool,
    pub divergence: Option<Divergence>,
}

/// Why a log cannot be replayed.
fn bad_log(log: &Path, why: impl std::fmt::Display) -> String {
    format!(
        "{}: {why} (a drive log is written by `budde drive --mcap`)",
        log.display()
    )
}

/// Replays `log` on `stack`; `sensor_height_m` is the robot's LiDAR height.
pub fn replay(
    stack: &mut Stack,
    sensor_height_m: f64,
    log: &Path,
) -> Result<ReplaySummary, String> {
    let bytes = budde_core::limits::read_bounded(log, budde_core::limits::MAX_DRIVE_LOG_BYTES)
        .map_err(|e| bad_log(log, e))?;
    let stream = mcap::MessageStream::new(&bytes).map_err(|e| bad_log(log, e))?;
    let mut assembler = RotationAssembler::new(sensor_height_m);
    // Rotations by the receive time of their last datagram, until a tick takes them.
    let mut rotations = BTreeMap::new();
    let mut out = ReplaySummary {
        ticks: 0,
        rotations: 0,
        identical: true,
        divergence: None,
    };
    for message in stream {
        let message = message.map_err(|e| bad_log(log, e))?;
        let topic = message.channel.topic.as_str();
        if topic == Wire::LidarMsop.topic() {
            if let Some(scan) = assembler.push_msop(&message.data) {
                rotations.insert(message.log_time, scan);
                out.rotations += 1;
            }
        } else if topic == Wire::LidarDifop.topic() {
            assembler.push_difop(&message.data);
        } else if topic == DRIVE_TICK_TOPIC {
            let t: DriveTick = serde_json::from_slice(&message.data)
                .map_err(|e| bad_log(log, format!("a tick record does not read: {e}")))?;
            let mut scan = match t.scan_at_ns {
                Some(at) => Some(rotations.remove(&at).ok_or_else(|| {
                    bad_log(
                        log,
                        format!(
                            "tick {} took a rotation completed at {at} ns that the datagrams do not give",
                            t.tick
                        ),
                    )
                })?),
                None => None,
            };
            // Older rotations were never taken (the drive took the newest).
            if let Some(at) = t.scan_at_ns {
                rotations.retain(|&k, _| k > at);
            }
            let imu = t.imu();
            if let Some(s) = scan.as_mut() {
                s.col_pitch_rad.fill(imu.pitch_rad);
                s.col_roll_rad.fill(imu.roll_rad);
            }
            let inputs = Inputs {
                t_s: t.t_s,
                scan,
                odometry: t.odometry(),
                imu,
                nmea: t.nmea.clone(),
                tether: t.tether.report(),
                buttons: Buttons {
                    acknowledge: t.acknowledge,
                    manual_stop: t.manual_stop,
                },
            };
            let o = stack.tick(&inputs, t.dt_s);
            let (v, w) = if t.tripped {
                (0.0, 0.0)
            } else {
                (o.v_ref_mps, o.omega_ref_rps)
            };
            let stop = t.tripped || o.tether.mode == TetherMode::Stop;
            let float = |x: f64| format!("{x:?}");
            let checks = [
                ("state", t.state.clone(), o.state.paper_name().to_string()),
                ("v_ref_mps", float(t.v_ref_mps), float(o.v_ref_mps)),
                (
                    "omega_ref_rps",
                    float(t.omega_ref_rps),
                    float(o.omega_ref_rps),
                ),
                ("v_sent_mps", float(t.v_sent_mps), float(v)),
                ("omega_sent_rps", float(t.omega_sent_rps), float(w)),
                ("tether_stop", t.tether_stop.to_string(), stop.to_string()),
                (
                    "force_ref_n",
                    float(t.force_ref_n),
                    float(o.tether.force_ref_n),
                ),
            ];
            out.ticks += 1;
            // `{:?}` of an f64 is its shortest exact form: equal strings are equal bits.
            if let Some((what, logged, replayed)) = checks.into_iter().find(|c| c.1 != c.2) {
                out.identical = false;
                out.divergence = Some(Divergence {
                    tick: t.tick,
                    t_s: t.t_s,
                    what: what.to_string(),
                    logged,
                    replayed,
                });
                break;
            }
        }
    }
    if out.ticks == 0 {
        return Err(bad_log(log, "it holds no tick records"));
    }
    Ok(out)
}

pub fn run(mission: &Path, log: &Path, profile: Option<&Path>, json: bool) -> ExitCode {
    let prepared = match super::run::prepare(mission, profile) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let b = &prepared.bundle;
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
    let summary = match replay(&mut stack, b.robot.lidar.z_m, log) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        );
    } else if let Some(d) = &summary.divergence {
        println!(
            "replayed {} ticks of {}: tick {} (t = {:.1} s) differs in {}: the drive sent {}, the replay gives {}",
            summary.ticks,
            log.display(),
            d.tick,
            d.t_s,
            d.what,
            d.logged,
            d.replayed
        );
    } else {
        println!(
            "replayed {} ticks and {} LiDAR rotations of {}: every command identical",
            summary.ticks,
            summary.rotations,
            log.display()
        );
    }
    if summary.identical {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    }
}
