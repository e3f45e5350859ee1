//! `budde hil <mission> [--seed N] [--scenario FILE] [--fault KIND@START+DURATION]…
//! [--hardware-out FILE]`: the hardware-in-the-loop twin (docs/onboard.md).
//! The simulator runs in real time as the robot's devices on their own
//! wires: RS16 datagrams to loopback, pseudo-terminals for the tether MCU,
//! the GNSS receiver and the SLCAN adapter. It writes the hardware file that
//! connects `budde drive` to it, then plays until the drive has been silent
//! for `--idle-exit` seconds, the time limit or SIGINT/SIGTERM, and prints
//! what the ground truth saw (collisions, force, clearance, the devices' own
//! stops) as JSON. Exit 0 when no collision happened, 3 otherwise, 1 on bad
//! input.

use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};

use budde_core::config::paths::{normalise, project_root_of};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use budde_core::run::{DryRun, RunConfig};
use budde_onboard::twin::{Twin, TwinOptions, TwinPorts, WireFault};

/// What `budde hil` was asked.
#[derive(Debug, Clone)]
pub struct HilArgs {
    pub mission: PathBuf,
    pub profile: Option<PathBuf>,
    pub seed: u64,
    pub scenario: Option<PathBuf>,
    pub faults: Vec<WireFault>,
    /// Where the hardware file goes (inside the project; default target/hil.toml).
    pub hardware_out: Option<PathBuf>,
    pub max_time_s: f64,
    pub idle_exit_s: f64,
    pub msop_port: Option<u16>,
    pub difop_port: Option<u16>,
    pub json_out: Option<PathBuf>,
}

/// A free UDP port on loopback (bound, read and released: a small race with
/// other programs, which is why `--msop-port` exists).
fn free_udp_port() -> std::io::Result<u16> {
    Ok(UdpSocket::bind("127.0.0.1:0")?.local_addr()?.port())
}

/// `to` written relative to the folder `from` (both absolute).
fn relative_path(from: &Path, to: &Path) -> String {
    let (from, to) = (normalise(from), normalise(to));
    let common = from
        .components()
        .zip(to.components())
        .take_while(|(a, b)| a == b)
        .count();
    let mut out = PathBuf::new();
    for _ in from.components().skip(common) {
        out.push("..");
    }
    for c in to.components().skip(common) {
        out.push(c);
    }
    out.to_string_lossy().replace('\\', "/")
}

/// The VCU's DBC file of `robot` in the project: `missions/robots/<robot>-vcu.dbc`,
/// else the only DBC file there.
fn dbc_of(root: &Path, robot: &str) -> Result<PathBuf, String> {
    let dir = root.join("missions").join("robots");
    let named = dir.join(format!("{robot}-vcu.dbc"));
    if named.is_file() {
        return Ok(named);
    }
    let found: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "dbc"))
                .collect()
        })
        .unwrap_or_default();
    match found.as_slice() {
        [one] => Ok(one.clone()),
        _ => Err(format!(
            "no DBC file for the VCU of robot `{robot}`: expected {}",
            named.display()
        )),
    }
}

/// The hardware file that reaches the twin's wires (`dbc` relative to the
/// file's own folder, as the hardware file's rule wants).
pub fn hardware_toml(ports: &TwinPorts, robot: &str, dbc: &str) -> String {
    format!(
        "# Written by `budde hil`: the hardware-in-the-loop twin's wires.\n\
         name = \"hil-twin\"\n\
         robot = \"{robot}\"\n\n\
         [lidar]\nbind = \"127.0.0.1\"\nmsop_port = {msop}\ndifop_port = {difop}\ntimeout_s = 0.3\n\n\
         [tether]\nport = \"{tether}\"\nbaud = 115200\ntimeout_s = 0.1\n\n\
         [vcu]\ntransport = \"slcan\"\nport = \"{slcan}\"\nbaud = 115200\nbitrate = 500000\ndbc = \"{dbc}\"\ntimeout_s = 0.2\n\n\
         [gnss]\nport = \"{gnss}\"\nbaud = 115200\n\n\
         [speech]\ncommand = []\n",
        msop = ports.msop_port,
        difop = ports.difop_port,
        tether = ports.tether,
        slcan = ports.slcan,
        gnss = ports.gnss,
    )
}

pub fn hil(args: &HilArgs) -> ExitCode {
    let prepared = match super::run::prepare(&args.mission, args.profile.as_deref()) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let scenario = match &args.scenario {
        Some(path) => match super::run::load_scenario(path) {
            Ok(s) => s,
            Err(code) => return code,
        },
        None => Default::default(),
    };
    let mut config = RunConfig {
        scenario,
        ..RunConfig::default()
    };
    config.scenario.seed = args.seed;
    let b = &prepared.bundle;
    let world = match DryRun::new(
        &b.mission,
        &b.site.graph,
        &prepared.maps,
        prepared.world.as_ref(),
        &b.robot,
        &prepared.profile,
        b.site.site.gnss_datum,
        config,
    ) {
        Ok(run) => run.into_world(),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let port = |given: Option<u16>| match given {
        Some(p) => Ok(p),
        None => free_udp_port(),
    };
    let (msop, difop) = match (port(args.msop_port), port(args.difop_port)) {
        (Ok(m), Ok(d)) if m != d => (m, d),
        (Ok(_), Ok(_)) => {
            eprintln!("error: the MSOP and DIFOP ports must differ");
            return ExitCode::from(1);
        }
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: no free UDP port on 127.0.0.1: {e}");
            return ExitCode::from(1);
        }
    };
    let opts = TwinOptions {
        max_time_s: args.max_time_s,
        idle_exit_s: args.idle_exit_s,
        ack_delay_s: 1.0,
        faults: args.faults.clone(),
        msop: SocketAddr::from(([127, 0, 0, 1], msop)),
        difop: SocketAddr::from(([127, 0, 0, 1], difop)),
    };
    let mut twin = match Twin::open(world, opts) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let robot_name = b.robot.name.clone();
    let root = project_root_of(&args.mission);
    let out = args
        .hardware_out
        .clone()
        .unwrap_or_else(|| root.join("target").join("hil.toml"));
    let out_abs = match std::path::absolute(&out) {
        Ok(p) => normalise(&p),
        Err(e) => {
            eprintln!("error: {}: {e}", out.display());
            return ExitCode::from(1);
        }
    };
    if !out_abs.starts_with(normalise(&root)) {
        eprintln!(
            "error: --hardware-out {} is outside the project ({}): the hardware file names the robot and its DBC file inside it; write it e.g. to target/hil.toml",
            out.display(),
            root.display()
        );
        return ExitCode::from(1);
    }
    let dbc = match dbc_of(&root, &robot_name) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let folder = out_abs.parent().map(Path::to_path_buf).unwrap_or_default();
    let text = hardware_toml(twin.ports(), &robot_name, &relative_path(&folder, &dbc));
    // Written whole, then renamed, so a drive that waits for the file never
    // reads half of it.
    if let Err(e) = std::fs::create_dir_all(&folder).and_then(|()| {
        budde_core::atomic_write::write_atomic(&out_abs, text.as_bytes()).map_err(Into::into)
    }) {
        eprintln!("error: cannot write {}: {e}", out.display());
        return ExitCode::from(1);
    }
    eprintln!("budde hil: the twin's hardware file is {}", out.display());
    let interrupted = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let _ = signal_hook::flag::register(sig, Arc::clone(&interrupted));
    }
    eprintln!("budde hil: playing the robot in real time (SIGINT ends)");
    let summary = twin.run(&interrupted);
    let json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    match &args.json_out {
        Some(path) => {
            if let Err(e) = std::fs::write(path, &json) {
                eprintln!("error: cannot write {}: {e}", path.display());
                return ExitCode::from(1);
            }
        }
        None => println!("{json}"),
    }
    eprintln!(
        "budde hil: {} after {:.1} s; {:.1} m driven; collisions robot {}, user {}; force max {:.1} N, p95 {:.1} N",
        summary.why_ended,
        summary.t_s,
        summary.distance_m,
        summary.robot_collisions,
        summary.user_collisions,
        summary.force_max_n,
        summary.force_p95_n
    );
    if summary.robot_collisions + summary.user_collisions > 0 {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    }
}
