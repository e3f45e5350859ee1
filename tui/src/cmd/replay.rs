//! `budde replay <mission> <log.mcap> [--profile P] [--json]`: a drive
//! replayed from its log (docs/onboard.md, "The drive log"). The LiDAR
//! datagrams go through the driver's rotation assembler again, in the order
//! the driver took them; each tick record gives what the tick took of the
//! other devices; the same stack ticks on them, and every command it answers
//! is compared, bit for bit, with the one the drive sent. Exit 0 when every
//! tick is identical, 3 at the first that is not (it is printed), 1 on bad
//! input.

use std::path::Path;
use std::process::ExitCode;

use budde_onboard::replay::replay;

pub fn run(mission: &Path, log: &Path, profile: Option<&Path>, json: bool) -> ExitCode {
    let prepared = match super::run::prepare(mission, profile) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let b = &prepared.bundle;
    let mut stack = match super::run::stack_of(&prepared) {
        Ok(s) => s,
        Err(code) => return code,
    };
    // A log is a file: a device or a pipe is not read (it could be endless).
    if !log.is_file() {
        eprintln!(
            "error: {} is not a drive log: name the .mcap file `budde drive --mcap` wrote",
            log.display()
        );
        return ExitCode::from(1);
    }
    let bytes = match budde_core::limits::read_bounded(log, budde_core::limits::MAX_DRIVE_LOG_BYTES)
    {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: cannot read {}: {e}", log.display());
            return ExitCode::from(1);
        }
    };
    let summary = match replay(&mut stack, b.robot.lidar.z_m, &bytes) {
        Ok(s) => s,
        Err(e) => {
            eprintln!(
                "error: {}: {e} (a drive log is written by `budde drive --mcap`)",
                log.display()
            );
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
