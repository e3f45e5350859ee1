//! `budde`: the technician's command line (docs/design.md §1).

mod cmd;
mod render;

use clap::{Parser, Subcommand};
use cmd::BROKEN_PIPE_EXIT;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "budde",
    version,
    about = "BUDD-e guide stack: validate, plan, design and run guiding missions"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Validate missions, profiles, robots and sites (default: the whole missions/ tree).
    Validate {
        /// Files or folders to validate.
        paths: Vec<PathBuf>,
        /// Print the diagnostics as a JSON list.
        #[arg(long)]
        json: bool,
    },
    /// Plan a mission: legs, node sequences, lengths and expected duration.
    Plan {
        /// The mission file, e.g. missions/sites/niguarda/entrance-to-cardiology.toml.
        mission: PathBuf,
        /// A profile to plan for instead of the mission's default.
        #[arg(long)]
        profile: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Design the distance controller's gains (robust H2 over both modes; needs `--features lmi`).
    Design {
        /// The robot file, e.g. missions/robots/yape.toml.
        #[arg(long)]
        robot: PathBuf,
        /// State weights Q = diag(a, b, c, d) for x = [v_ref, p, v, a].
        #[arg(long, value_delimiter = ',', num_args = 1)]
        q: Option<Vec<f64>>,
        /// Input weight R.
        #[arg(long)]
        r: Option<f64>,
        #[arg(long)]
        json: bool,
        /// Store the gains, weights and model hash in the robot file (comments kept).
        #[arg(long)]
        write: bool,
    },
    /// A dry run of a mission in the simulator.
    Run {
        /// The mission file.
        mission: PathBuf,
        /// A profile instead of the mission's default.
        #[arg(long)]
        profile: Option<PathBuf>,
        /// Run in the simulator (always, for `run`: on the robot, `budde drive`).
        #[arg(long, default_value_t = true)]
        sim: bool,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// A scenario file (crowd level, actors, faults) for the simulator.
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// Write the run to an MCAP file for Foxglove.
        #[arg(long)]
        mcap: Option<PathBuf>,
        /// Run at the speed of the real robot.
        #[arg(long)]
        realtime: bool,
        /// Serve the run live to Foxglove over WebSocket on ADDR (HOST:PORT or
        /// a port on 127.0.0.1; default 127.0.0.1:8765); implies --realtime.
        /// Needs the `live` feature.
        #[arg(long, value_name = "ADDR", num_args = 0..=1,
              default_missing_value = cmd::live::DEFAULT_LIVE_ADDR,
              value_parser = cmd::live::parse_live_addr)]
        live: Option<std::net::SocketAddr>,
        /// Run as fast as the machine allows, even with --live.
        #[arg(long, conflicts_with = "realtime")]
        fast: bool,
        /// End the run after this much simulated time, s.
        #[arg(long, value_parser = cmd::run::parse_max_time)]
        max_time: Option<f64>,
        /// Print one line per tick (state, commands, estimates against the truth).
        #[arg(long)]
        trace: bool,
    },
    /// Run a mission on the robot: the device drivers of a hardware file feed
    /// the same stack as a dry run, at 10 Hz in real time (docs/onboard.md).
    Drive {
        /// The mission file.
        mission: PathBuf,
        /// The hardware file: each device's port or address (e.g. missions/robots/yape-hw.toml).
        #[arg(long)]
        hardware: PathBuf,
        /// A profile instead of the mission's default.
        #[arg(long)]
        profile: Option<PathBuf>,
        /// End the drive after this many seconds.
        #[arg(long, value_parser = cmd::run::parse_max_time)]
        max_time: Option<f64>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// Write the drive to an MCAP file: the run log's views for
        /// Foxglove, every wire's bytes with their receive times, and each
        /// tick's record (`budde replay` reruns it).
        #[arg(long)]
        mcap: Option<PathBuf>,
    },
    /// Replay a drive from its log (`budde drive --mcap`): the same stack on
    /// the same inputs, every command compared bit for bit with the one sent.
    Replay {
        /// The mission the drive ran.
        mission: PathBuf,
        /// The drive's MCAP log.
        log: PathBuf,
        /// The profile the drive used, when not the mission's.
        #[arg(long)]
        profile: Option<PathBuf>,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// The hardware-in-the-loop twin: the simulator in real time as the
    /// robot's devices on their own wires (UDP, pseudo-terminals), for
    /// `budde drive` to connect to (docs/onboard.md).
    Hil {
        /// The mission file (its site and world are played).
        mission: PathBuf,
        /// A profile instead of the mission's default (the simulated user).
        #[arg(long)]
        profile: Option<PathBuf>,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// A scenario file (crowd, actors, sensor faults) for the simulator.
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// A fault on a wire, KIND@START+DURATION in seconds (repeatable):
        /// lidar-silent, lidar-drop, tether-garbage, tether-silent,
        /// gnss-garbage, vcu-silent, can-bad-checksum.
        #[arg(long = "fault", value_parser = budde_onboard::twin::WireFault::parse)]
        faults: Vec<budde_onboard::twin::WireFault>,
        /// Write the hardware file that reaches the twin here (default: standard output).
        #[arg(long)]
        hardware_out: Option<PathBuf>,
        /// Write the twin's summary (JSON) here (default: standard output).
        #[arg(long)]
        json_out: Option<PathBuf>,
        /// Stop after this many seconds.
        #[arg(long, default_value_t = 900.0, value_parser = cmd::run::parse_max_time)]
        max_time: f64,
        /// Stop this many seconds after the drive went silent.
        #[arg(long, default_value_t = 3.0, value_parser = cmd::run::parse_max_time)]
        idle_exit: f64,
        /// UDP port the RS16 data packets go to (default: a free one).
        #[arg(long)]
        msop_port: Option<u16>,
        /// UDP port the RS16 device-info packets go to (default: a free one).
        #[arg(long)]
        difop_port: Option<u16>,
    },
    /// Many dry runs (missions × profiles × seeds) in parallel, with a table and aggregates.
    Batch {
        /// Mission files.
        #[arg(long, num_args = 1.., required = true)]
        missions: Vec<PathBuf>,
        /// Profiles (default: each mission's own).
        #[arg(long, num_args = 1..)]
        profiles: Vec<PathBuf>,
        /// Seeds, `A..B` inclusive or one number.
        #[arg(long, default_value = "1..4", value_parser = cmd::batch::parse_seeds)]
        seeds: (u64, u64),
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Worker threads (default and most: one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Every run and the aggregate as one JSON document, at the end.
        #[arg(long, conflicts_with = "jsonl")]
        json: bool,
        /// One JSON line per run as it finishes (`"kind": "run"` or
        /// `"error"`), then the aggregate's line (`"kind": "aggregate"`).
        #[arg(long)]
        jsonl: bool,
        #[arg(long, value_parser = cmd::run::parse_max_time)]
        max_time: Option<f64>,
    },
    /// Record a route by driving along a teleop script (timed velocity commands).
    Record {
        /// The site to record into (its folder or site.toml): its map, world
        /// and the route graph its site.toml names.
        #[arg(long)]
        site: Option<PathBuf>,
        /// The route graph to record into, when not the one the site names
        /// (its site is the site.toml beside it).
        #[arg(long)]
        routes: Option<PathBuf>,
        /// Drive a teleop script (TOML, schemas/teleop.schema.json).
        #[arg(long, conflicts_with_all = ["from", "undo"])]
        script: Option<PathBuf>,
        /// A guided drive from this POI (with --to): the built-in pilot
        /// drives, closed loop on the localized pose, and stops on --to.
        #[arg(long, requires = "to", conflicts_with = "undo")]
        from: Option<String>,
        /// The POI a guided drive ends on.
        #[arg(long, requires = "from")]
        to: Option<String>,
        /// Waypoints of a guided drive, "X,Y;X,Y;…" in metres (e.g. the door
        /// centres and the corners before them).
        #[arg(long, requires = "from", allow_hyphen_values = true)]
        via: Option<String>,
        /// Record the guided drive as two edges, one each way.
        #[arg(long, requires = "from")]
        two_way: bool,
        /// Indoor or outdoor, for the edges of a guided drive.
        #[arg(long, requires = "from", default_value = "indoor")]
        environment: cmd::record::EnvironmentArg,
        /// Replace existing edges between the same nodes (after seeing the diff).
        #[arg(long)]
        replace: bool,
        /// What to do with the journal of a recording that was cut off:
        /// `recover` saves what it holds as an edge, `discard` drops it.
        #[arg(long)]
        journal: Option<cmd::record::JournalChoice>,
        /// Undo the last recording instead.
        #[arg(long)]
        undo: bool,
        /// The robot driven in the simulator.
        #[arg(long, default_value = "missions/robots/yape.toml")]
        robot: PathBuf,
        /// The person on the tether in the simulator.
        #[arg(long, default_value = "missions/profiles/blind.toml")]
        profile: PathBuf,
        /// Seed of the simulator's sensor noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// The technician's terminal UI: sites, validation, map, recording and
    /// runs, in the simulator or, with --hardware, on the robot.
    Tui {
        #[arg(long, default_value = "maps/niguarda")]
        site: PathBuf,
        #[arg(long, default_value = "missions")]
        missions: PathBuf,
        /// The robot's hardware file: the run screen drives the robot's
        /// devices (as `budde drive`) instead of the simulator.
        #[arg(long)]
        hardware: Option<PathBuf>,
    },
    /// Run the perception pipeline on a range image from elsewhere.
    Perceive {
        /// Little-endian float32, rows × columns, row 0 the top laser, 0 = no return.
        #[arg(long)]
        range_image: PathBuf,
        /// JSON with rows, cols, row_angles_deg, col_angles_deg, pitch_deg,
        /// sensor_height_m (other fields are reported and ignored).
        #[arg(long)]
        meta: PathBuf,
        #[arg(long)]
        json: bool,
        /// Write one little-endian u32 per pixel, row-major: 0 no return or
        /// no cluster, 1 ground, k + 2 a pixel of cluster k (as listed).
        #[arg(long)]
        labels_out: Option<PathBuf>,
        /// Run the pipeline N times on the image and report the warm runs'
        /// median and p99 per stage (the first, cold, run left out).
        #[arg(long, default_value_t = 1)]
        repeat: usize,
    },
    /// The simulator's tools.
    Sim {
        #[command(subcommand)]
        command: SimCommand,
    },
    /// Set up a facility: a site from a SLAM map, and its POIs.
    Site {
        #[command(subcommand)]
        command: SiteCommand,
    },
}

#[derive(Debug, Subcommand)]
enum SiteCommand {
    /// A new site folder from a SLAM map (map_server YAML + PGM/PNG), e.g.
    /// `budde site new maps/clinic --map ~/slam/clinic.yaml`.
    New {
        /// The site folder to create, e.g. maps/clinic.
        dir: PathBuf,
        /// The SLAM map's map_server YAML; its image is copied beside it.
        #[arg(long)]
        map: PathBuf,
        /// Where the map frame's origin is on the Earth, for GNSS: LAT,LON,H
        /// (degrees, degrees, metres above the WGS-84 ellipsoid).
        #[arg(long, allow_hyphen_values = true)]
        datum: Option<String>,
    },
    /// Add, move, remove or list the POIs of a site.
    Poi {
        /// The site folder (or its site.toml), e.g. maps/clinic.
        site: PathBuf,
        #[command(subcommand)]
        action: PoiCommand,
        /// The robot whose footprint must fit at a POI.
        #[arg(long, default_value = "missions/robots/yape.toml", global = true)]
        robot: PathBuf,
        /// The user's distance behind the robot to keep free (default: the
        /// largest d0 of missions/profiles/).
        #[arg(long, global = true)]
        d0: Option<f64>,
    },
}

#[derive(Debug, Subcommand)]
enum PoiCommand {
    /// A new POI; checked: the robot's footprint free, room for the user d0 behind it.
    Add {
        name: String,
        /// X,Y in metres in the map frame, or X,Y,YAW_DEG with the heading
        /// the robot leaves along (the user stands behind it).
        #[arg(long, allow_hyphen_values = true)]
        at: String,
    },
    /// Move a POI that no edge uses yet.
    Move {
        name: String,
        #[arg(long, allow_hyphen_values = true)]
        at: String,
    },
    /// Remove a POI that no edge uses (names the edges that do).
    Remove { name: String },
    /// The POIs with their places and edges.
    List {
        #[arg(long)]
        json: bool,
    },
}

#[derive(Debug, Subcommand)]
enum SimCommand {
    /// One simulated RS16 scan in a site's world, through the perception pipeline.
    Scan {
        /// The site folder, e.g. maps/niguarda.
        #[arg(long)]
        site: PathBuf,
        /// The robot's pose: X,Y,YAW (m, m, rad).
        #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true)]
        at: Vec<f64>,
        /// People standing around: "X,Y;X,Y".
        #[arg(long, allow_hyphen_values = true)]
        people: Option<String>,
        #[arg(long, default_value = "missions/robots/yape.toml")]
        robot: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        json: bool,
    },
    /// Drive a mission's path as a technician would and score the localization against the truth.
    Localize {
        /// The mission file, e.g. missions/sites/niguarda/entrance-to-cardiology.toml.
        #[arg(long)]
        mission: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Pedestrians: none, nominal or dense.
        #[arg(long, default_value = "nominal", value_parser = cmd::localize::parse_crowd)]
        crowd: budde_core::sim::CrowdLevel,
        /// Drive only this far along the path, m.
        #[arg(long)]
        max_distance: Option<f64>,
        #[arg(long)]
        json: bool,
    },
    /// Generate a hospital floor: SLAM-style map, POIs, route hints and world.
    Floor {
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The folder to write into (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// The map's file name stem: NAME.yaml, NAME.pgm.
        #[arg(long, default_value = "floor")]
        name: String,
    },
}

/// The standard library ignores SIGPIPE, so a write to a closed pipe fails
/// and `println!` panics. A closed pipe is the reader saying it has enough:
/// end the whole process quietly from whichever thread wrote (a dry run's
/// trace is printed from a worker thread, and a panic there would leave the
/// others waiting), and keep the usual report for every other panic.
fn install_broken_pipe_hook() {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let text = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if text.starts_with("failed printing to std") && text.contains("Broken pipe") {
            std::process::exit(BROKEN_PIPE_EXIT);
        }
        default_hook(info);
    }));
}

fn main() -> ExitCode {
    install_broken_pipe_hook();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match cli.command {
        Command::Validate { paths, json } => cmd::validate::run(paths, json),
        Command::Site {
            command: SiteCommand::New { dir, map, datum },
        } => cmd::site::new_site(&cmd::site::NewArgs { dir, map, datum }),
        Command::Site {
            command:
                SiteCommand::Poi {
                    site,
                    action,
                    robot,
                    d0,
                },
        } => {
            let action = match action {
                PoiCommand::Add { name, at } => cmd::site::PoiAction::Add { name, at },
                PoiCommand::Move { name, at } => cmd::site::PoiAction::Move { name, at },
                PoiCommand::Remove { name } => cmd::site::PoiAction::Remove { name },
                PoiCommand::List { json } => cmd::site::PoiAction::List { json },
            };
            cmd::site::poi(&cmd::site::PoiArgs {
                site,
                action,
                robot,
                d0_m: d0,
            })
        }
        Command::Plan {
            mission,
            profile,
            json,
        } => cmd::plan::run(&mission, profile, json),
        Command::Design {
            robot,
            q,
            r,
            json,
            write,
        } => cmd::design::run(&robot, q, r, json, write),
        Command::Drive {
            mission,
            hardware,
            profile,
            max_time,
            json,
            mcap,
        } => cmd::drive::run(&cmd::drive::DriveArgs {
            mission,
            hardware,
            profile,
            max_time_s: max_time,
            json,
            mcap,
        }),
        Command::Replay {
            mission,
            log,
            profile,
            json,
        } => cmd::replay::run(&mission, &log, profile.as_deref(), json),
        Command::Hil {
            mission,
            profile,
            seed,
            scenario,
            faults,
            hardware_out,
            json_out,
            max_time,
            idle_exit,
            msop_port,
            difop_port,
        } => cmd::hil::hil(&cmd::hil::HilArgs {
            mission,
            profile,
            seed,
            scenario,
            faults,
            hardware_out,
            json_out,
            max_time_s: max_time,
            idle_exit_s: idle_exit,
            msop_port,
            difop_port,
        }),
        Command::Batch {
            missions,
            profiles,
            seeds,
            scenario,
            jobs,
            json,
            jsonl,
            max_time,
        } => cmd::batch::run(&cmd::batch::BatchArgs {
            missions,
            profiles,
            seeds,
            scenario,
            jobs,
            json,
            jsonl,
            max_time_s: max_time,
        }),
        Command::Record {
            site,
            routes,
            script,
            from,
            to,
            via,
            two_way,
            environment,
            replace,
            journal,
            undo,
            robot,
            profile,
            seed,
        } => {
            let target = match cmd::record::Target::resolve(site, routes) {
                Ok(t) => t,
                Err(code) => return code,
            };
            let what = match (undo, script, from, to) {
                (true, ..) => return cmd::record::undo(&target.routes),
                (false, Some(script), ..) => cmd::record::What::Script(script),
                (false, None, Some(from), Some(to)) => cmd::record::What::Guided {
                    from,
                    to,
                    via,
                    two_way,
                    environment,
                },
                (false, None, ..) if journal == Some(cmd::record::JournalChoice::Recover) => {
                    cmd::record::What::RecoverOnly
                }
                _ => {
                    eprintln!("error: say what to record: --from A --to B, or --script FILE");
                    eprintln!(
                        "  help: e.g. budde record --site maps/<site> --from entrance --to reception"
                    );
                    return ExitCode::FAILURE;
                }
            };
            cmd::record::run(&cmd::record::RecordArgs {
                target,
                what,
                replace,
                journal,
                robot,
                profile,
                seed,
            })
        }
        Command::Tui {
            site,
            missions,
            hardware,
        } => cmd::tui::run(&site, &missions, hardware.as_deref()),
        Command::Perceive {
            range_image,
            meta,
            json,
            labels_out,
            repeat,
        } => cmd::perceive::perceive(&cmd::perceive::PerceiveArgs {
            range_image,
            meta,
            json,
            labels_out,
            repeat,
        }),
        Command::Sim {
            command:
                SimCommand::Scan {
                    site,
                    at,
                    people,
                    robot,
                    seed,
                    json,
                },
        } => cmd::perceive::sim_scan(&site, &robot, &at, people.as_deref(), seed, json),
        Command::Sim {
            command:
                SimCommand::Localize {
                    mission,
                    seed,
                    crowd,
                    max_distance,
                    json,
                },
        } => cmd::localize::run(&mission, seed, crowd, max_distance, json),
        Command::Sim {
            command: SimCommand::Floor { seed, out, name },
        } => cmd::floor::run(seed, &out, &name),
        Command::Run {
            mission,
            profile,
            sim: _,
            seed,
            scenario,
            json,
            mcap,
            realtime,
            live,
            fast,
            max_time,
            trace,
        } => cmd::run::run(&cmd::run::RunArgs {
            trace,
            mission,
            profile,
            seed,
            scenario,
            json,
            mcap,
            realtime: cmd::live::paced(realtime, live.is_some(), fast),
            live,
            max_time_s: max_time,
        }),
    }
}
