//! `budde hil` and `budde drive` as two processes, in real time, through
//! real UDP sockets and pseudo-terminals (docs/onboard.md): the drive
//! arrives with no collision, through the entrance's two doors, with the
//! same supervisor states as a dry run of the same seed; `kill -9` of the
//! drive makes the twin's VCU brake on its own within 0.3 s of the last
//! command; a silent LiDAR, tether or VCU stops the robot within its
//! watchdog and guidance resumes after the acknowledgement.
//!
//! Real time: about a minute each. They are `#[ignore]`d in the debug test
//! run and run by `.ci/run` in release:
//! `cargo test --release -p budde-tui --test hil -- --ignored`.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use budde_tui::app::hw_launcher::HardwareLauncher;
use budde_tui::app::{App, Mode};
use ratatui::crossterm::event::KeyCode;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read dir") {
        let e = e.expect("entry");
        let target = to.join(e.file_name());
        if e.file_type().expect("type").is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).expect("copy");
        }
    }
}

/// A project with the demo site whose route node 4 (28, 38), past the two
/// entrance doors 34 m from the entrance, is named `hall`; and a mission
/// from the entrance to it.
fn project() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = dir.path();
    for sub in [
        "missions/robots",
        "missions/profiles",
        "maps/niguarda",
        "schemas",
    ] {
        copy_dir(&root().join(sub), &p.join(sub));
    }
    let routes = p.join("maps/niguarda/routes.geojson");
    let mut g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&routes).expect("routes")).expect("json");
    let node = g["features"]
        .as_array_mut()
        .expect("features")
        .iter_mut()
        .find(|f| f["properties"]["id"] == 4 && f["geometry"]["type"] == "Point")
        .expect("node 4");
    node["properties"]["metadata"] = serde_json::json!({ "name": "hall" });
    std::fs::write(&routes, serde_json::to_string_pretty(&g).expect("json")).expect("write");
    let mission = p.join("missions/sites/niguarda/entrance-to-hall.toml");
    std::fs::create_dir_all(mission.parent().expect("parent")).expect("mkdir");
    std::fs::write(
        &mission,
        "name = \"entrance-to-hall\"\n\
         site = \"../../../maps/niguarda/site.toml\"\n\
         robot = \"../../robots/yape.toml\"\n\
         profile = \"../../profiles/blind.toml\"\n\
         start = \"entrance\"\n\n\
         [[stops]]\npoi = \"hall\"\n",
    )
    .expect("mission");
    (dir, mission)
}

fn budde() -> Command {
    Command::new(env!("CARGO_BIN_EXE_budde"))
}

/// Starts the twin (with `extra` arguments) and waits for its hardware file.
fn start_twin_with(
    project: &Path,
    mission: &Path,
    seed: u64,
    extra: &[String],
) -> (Child, PathBuf, PathBuf) {
    let hw = project.join("target/hil.toml");
    let summary = project.join("target/twin.json");
    let child = budde()
        .args([
            "hil",
            mission.to_str().expect("utf-8"),
            "--seed",
            &seed.to_string(),
        ])
        .args(["--hardware-out", hw.to_str().expect("utf-8")])
        .args(["--json-out", summary.to_str().expect("utf-8")])
        .args(["--max-time", "300", "--idle-exit", "2"])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("budde hil starts");
    let t0 = Instant::now();
    while !hw.exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no hardware file from the twin"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    (child, hw, summary)
}

fn start_twin(project: &Path, mission: &Path, seed: u64) -> (Child, PathBuf, PathBuf) {
    start_twin_with(project, mission, seed, &[])
}

fn twin_summary(mut twin: Child, path: &Path) -> serde_json::Value {
    let t0 = Instant::now();
    loop {
        if twin.try_wait().expect("wait").is_some() {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the twin did not end after the drive"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    serde_json::from_str(&std::fs::read_to_string(path).expect("twin summary")).expect("json")
}

/// Keeps a test's measurements for the docs: with `BUDDE_HIL_FIGURES` set
/// to a folder, `name.json` there holds `value` (tests/hil-figures.sh
/// writes docs/onboard.md's figures from them).
fn keep_figures(name: &str, value: serde_json::Value) {
    if let Some(dir) = std::env::var_os("BUDDE_HIL_FIGURES") {
        let dir = PathBuf::from(dir);
        std::fs::create_dir_all(&dir).expect("figures folder");
        std::fs::write(
            dir.join(format!("{name}.json")),
            serde_json::to_string_pretty(&value).expect("json"),
        )
        .expect("write figures");
    }
}

/// The states a run entered, in order, without repeats in a row.
fn entered(states: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in states {
        if out.last() != Some(&s) {
            out.push(s);
        }
    }
    out
}

#[test]
#[ignore = "real time (about a minute): run in release by .ci/run"]
fn a_drive_against_the_twin_arrives_as_the_dry_run_does() {
    let (dir, mission) = project();
    let seed = 17;
    let (twin, hw, twin_json) = start_twin(dir.path(), &mission, seed);
    let log = dir.path().join("target/drive.mcap");
    let out = budde()
        .args(["drive", mission.to_str().expect("utf-8"), "--hardware"])
        .arg(&hw)
        .args(["--json", "--max-time", "240", "--mcap"])
        .arg(&log)
        .output()
        .expect("budde drive runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let drive: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("drive JSON: {e}; stderr: {stderr}"));
    let twin = twin_summary(twin, &twin_json);
    eprintln!("drive: {drive:#}\ntwin: {twin:#}");
    keep_figures(
        "nominal",
        serde_json::json!({ "seed": seed, "drive": drive, "twin": twin }),
    );
    assert_eq!(out.status.code(), Some(0), "stderr: {stderr}");
    assert_eq!(drive["outcome"], "arrived");
    assert_eq!(drive["reached"], serde_json::json!(["hall"]));
    assert_eq!(twin["robot_collisions"], 0);
    assert_eq!(twin["user_collisions"], 0);
    assert!(
        twin["distance_m"].as_f64().expect("distance") > 30.0,
        "34 m through the doors"
    );
    assert!(twin["force_p95_n"].as_f64().expect("force") < 9.81);
    // Every datagram and frame decoded: the wires carry what was sent.
    assert_eq!(drive["lidar"]["bad_packets"], 0);
    assert_eq!(drive["vcu"]["bad_frames"], 0);
    assert_eq!(drive["tether_errors"], 0);
    assert!(drive["lidar"]["rotations"].as_u64().expect("rotations") > 100);

    // The dry run of the same seed enters the same supervisor states.
    let dry = budde()
        .args([
            "run",
            mission.to_str().expect("utf-8"),
            "--seed",
            &seed.to_string(),
            "--json",
        ])
        .output()
        .expect("budde run");
    let dry: serde_json::Value = serde_json::from_slice(&dry.stdout).expect("run JSON");
    let dry_states = entered(
        std::iter::once(
            dry["transitions"][0]["from"]
                .as_str()
                .unwrap_or_default()
                .to_string(),
        )
        .chain(
            dry["transitions"]
                .as_array()
                .expect("transitions")
                .iter()
                .map(|t| t["to"].as_str().unwrap_or_default().to_string()),
        ),
    );
    let drive_states = entered(
        drive["states"]
            .as_array()
            .expect("states")
            .iter()
            .map(|s| s.as_str().unwrap_or_default().to_string()),
    );
    assert_eq!(drive_states.last(), dry_states.last());
    assert_eq!(
        drive_states[1..],
        dry_states[dry_states.len() + 1 - drive_states.len()..],
        "drive {drive_states:?}, dry run {dry_states:?}"
    );

    // The log replays exactly: the same stack on the logged inputs (the
    // LiDAR's from its datagrams) answers every command as it was sent.
    assert_eq!(drive["log_dropped"], 0);
    let replay = budde()
        .args(["replay", mission.to_str().expect("utf-8")])
        .arg(&log)
        .arg("--json")
        .output()
        .expect("budde replay runs");
    let replay: serde_json::Value = serde_json::from_slice(&replay.stdout).unwrap_or_else(|e| {
        panic!(
            "replay JSON: {e}; stderr: {}",
            String::from_utf8_lossy(&replay.stderr)
        )
    });
    eprintln!("replay: {replay:#}");
    assert_eq!(replay["identical"], true, "{replay}");
    assert_eq!(replay["ticks"], drive["ticks"]);
    assert_eq!(replay["rotations"], drive["lidar"]["rotations"]);
}

#[test]
#[ignore = "real time (about half a minute): run in release by .ci/run"]
fn a_killed_drive_is_stopped_by_the_twins_vcu() {
    let (dir, mission) = project();
    let (twin, hw, twin_json) = start_twin(dir.path(), &mission, 23);
    let mut drive = budde()
        .args(["drive", mission.to_str().expect("utf-8"), "--hardware"])
        .arg(&hw)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("budde drive starts");
    // Guidance is under way after the start acknowledgement.
    std::thread::sleep(Duration::from_secs(15));
    drive.kill().expect("SIGKILL");
    let _ = drive.wait();
    let twin = twin_summary(twin, &twin_json);
    eprintln!("twin: {twin:#}");
    keep_figures("kill", serde_json::json!({ "seed": 23, "twin": twin }));
    assert!(
        twin["distance_m"].as_f64().expect("distance") > 2.0,
        "the robot was moving"
    );
    let stops = twin["device_stops"].as_array().expect("stops");
    let vcu = stops
        .iter()
        .find(|s| s["device"] == "vcu")
        .unwrap_or_else(|| panic!("the VCU did not stop on its own: {stops:?}"));
    let after_s = vcu["t_s"].as_f64().expect("t") - vcu["last_command_t_s"].as_f64().expect("t");
    assert!(
        after_s <= 0.3,
        "braked {after_s:.3} s after the last command: {vcu}"
    );
    assert!(
        vcu["standstill_t_s"].as_f64().is_some(),
        "the robot came to a stand"
    );
    assert_eq!(twin["robot_collisions"], 0);
}

#[test]
#[ignore = "real time (about a minute and a half): run in release by .ci/run"]
fn each_silent_device_stops_the_robot_within_its_watchdog_and_guidance_resumes() {
    let (dir, mission) = project();
    // The watchdogs of the twin's hardware file: LiDAR 0.3 s, tether 0.1 s, VCU 0.2 s.
    let faults = [
        ("lidar-silent", 12.0, 0.3),
        ("tether-silent", 26.0, 0.1),
        ("vcu-silent", 40.0, 0.2),
    ];
    let args: Vec<String> = faults
        .iter()
        .flat_map(|(kind, at, _)| ["--fault".to_string(), format!("{kind}@{at}+1")])
        .collect();
    let (twin, hw, summary) = start_twin_with(dir.path(), &mission, 29, &args);
    let out = budde()
        .args(["drive", mission.to_str().expect("utf-8"), "--hardware"])
        .arg(&hw)
        .args(["--json", "--max-time", "240"])
        .output()
        .expect("budde drive runs");
    let drive: serde_json::Value = serde_json::from_slice(&out.stdout).expect("drive JSON");
    let twin = twin_summary(twin, &summary);
    eprintln!("drive: {drive:#}\ntwin: {twin:#}");
    keep_figures(
        "silent",
        serde_json::json!({ "seed": 29, "drive": drive, "twin": twin }),
    );
    // Guidance resumed after every fault (the acknowledgement the FSM asks for).
    assert_eq!(drive["outcome"], "arrived");
    assert_eq!(twin["robot_collisions"], 0);
    assert_eq!(twin["user_collisions"], 0);
    let reactions = twin["fault_reactions"].as_array().expect("reactions");
    assert_eq!(reactions.len(), faults.len());
    let mut measured = 0;
    for (kind, _, watchdog_s) in faults {
        let r = reactions
            .iter()
            .find(|r| r["kind"] == kind)
            .unwrap_or_else(|| panic!("no reaction to {kind}"));
        if r["moving_at_start"] != true {
            continue;
        }
        measured += 1;
        // Silent longer than the watchdog, noticed at the next tick (0.1 s);
        // that tick's own work and the twin's 0.02 s poll take at most one
        // tick more before the zero reference reaches the wheels.
        let after = r["stop_commanded_after_s"]
            .as_f64()
            .expect("a stop was commanded");
        assert!(
            after <= watchdog_s + 2.0 * 0.1 + 1e-9,
            "{kind}: stop commanded {after:.2} s after the device went silent (watchdog {watchdog_s} s)"
        );
        assert!(
            r["standstill_after_s"].as_f64().is_some(),
            "{kind}: the robot came to a stand"
        );
    }
    assert!(
        measured >= 2,
        "at least two faults must begin while the robot moves: {reactions:?}"
    );
    let trips = drive["trips"].as_array().expect("trips");
    for (kind, _, _) in faults {
        let device = kind.trim_end_matches("-silent");
        assert!(
            trips.iter().any(|t| t["device"] == device),
            "no {device} watchdog trip: {trips:?}"
        );
    }
}

#[test]
#[ignore = "real time (about a minute): run in release by .ci/run"]
fn garbage_on_every_wire_is_counted_and_the_drive_goes_on() {
    let (dir, mission) = project();
    // Each wire's fault in a window of its own: dropped LiDAR datagrams,
    // random bytes between the tether MCU's frames and between the NMEA
    // sentences, and the VCU's frames with a wrong checksum (rejected, so
    // the VCU watchdog stops the robot until they are good again).
    let faults = [
        "lidar-drop@12+4",
        "tether-garbage@20+4",
        "can-bad-checksum@30+1",
        "gnss-garbage@36+8",
    ];
    let args: Vec<String> = faults
        .iter()
        .flat_map(|f| ["--fault".to_string(), (*f).to_string()])
        .collect();
    let (twin, hw, summary) = start_twin_with(dir.path(), &mission, 31, &args);
    let out = budde()
        .args(["drive", mission.to_str().expect("utf-8"), "--hardware"])
        .arg(&hw)
        .args(["--json", "--max-time", "240"])
        .output()
        .expect("budde drive runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    // No panic: a summary, and the exit code of a drive that ended.
    let drive: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("drive JSON: {e}; stderr: {stderr}"));
    let twin = twin_summary(twin, &summary);
    eprintln!("drive: {drive:#}\ntwin: {twin:#}");
    keep_figures(
        "garbage",
        serde_json::json!({ "seed": 31, "faults": faults, "drive": drive, "twin": twin }),
    );
    assert!(
        matches!(out.status.code(), Some(0 | 3)),
        "exit {:?}: {stderr}",
        out.status.code()
    );
    assert!(drive["lidar"]["dropped_packets"].as_u64().expect("count") > 0);
    assert!(drive["tether_errors"].as_u64().expect("count") > 0);
    assert!(drive["vcu"]["bad_frames"].as_u64().expect("count") > 0);
    assert!(
        drive["gnss_dropped_lines"].as_u64().expect("a GNSS line") > 0,
        "{drive}"
    );
    // The good frames between the bad bytes still came through.
    assert!(drive["tether_frames_ok"].as_u64().expect("count") > 1000);
    assert_eq!(drive["outcome"], "arrived");
    assert_eq!(twin["robot_collisions"], 0);
    assert_eq!(twin["user_collisions"], 0);
}

#[test]
#[ignore = "real time (about a minute): run in release by .ci/run"]
fn the_tui_run_screen_drives_the_robot_through_the_hardware_file() {
    let (dir, mission) = project();
    let (twin, hw, twin_json) = start_twin(dir.path(), &mission, 37);
    let site = dir.path().join("maps/niguarda");
    let missions = dir.path().join("missions");
    let mut app = App::new(
        &site,
        &missions,
        Box::new(HardwareLauncher::new(&site, &missions, &hw)),
    );
    // Run mode; the project's one mission with the first profile (blind).
    common::press(&mut app, KeyCode::Char('g'));
    assert_eq!(app.mode, Mode::Run);
    common::press(&mut app, KeyCode::Enter);
    assert!(app.run.is_running(), "{}", app.status);
    assert!(app.run.on_robot());
    assert_eq!(app.run.title, "entrance-to-hall with blind");
    // The speed keys do not leave real time on the robot.
    common::press(&mut app, KeyCode::Char('3'));
    assert_eq!(app.step_rate(), budde_tui::app::StepRate::PerSecond(10.0));
    // The screen's event loop: a step a tick until the drive ends.
    let t0 = Instant::now();
    let mut frames = 0;
    while app.run.finished.is_none() {
        assert!(
            t0.elapsed() < Duration::from_secs(240),
            "the drive did not end"
        );
        app.tick(1);
        frames += 1;
    }
    let finished = app.run.finished.clone().expect("finished");
    let cues: Vec<String> = app.run.cues.iter().map(|c| c.1.clone()).collect();
    // Leaving the screen ends the drive's thread.
    common::press(&mut app, KeyCode::Esc);
    drop(app);
    let twin = twin_summary(twin, &twin_json);
    eprintln!("screen: {finished}\ncues: {cues:?}\ntwin: {twin:#}");
    assert!(
        finished.starts_with("arrived on the robot: reached hall"),
        "{finished}"
    );
    assert!(frames > 200, "{frames} ticks drawn");
    assert!(
        cues.iter().any(|c| c.contains("hall")),
        "the cues reached the screen: {cues:?}"
    );
    assert_eq!(twin["robot_collisions"], 0);
    assert_eq!(twin["user_collisions"], 0);
    assert!(twin["distance_m"].as_f64().expect("distance") > 30.0);
}
