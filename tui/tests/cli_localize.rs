//! `budde sim localize`: the localization dry run on the demo
//! mission, cut to its first 30 m (out of the entrance building through its
//! doors), prints a JSON report meeting the bar (exit 0); bad input exits 1.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn budde(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_budde"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run budde");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn localize_json_on_the_demo_mission_meets_the_bar() {
    let (code, out, err) = budde(&[
        "sim",
        "localize",
        "--mission",
        "missions/sites/niguarda/entrance-to-cardiology.toml",
        "--seed",
        "2",
        "--max-distance",
        "30",
        "--json",
    ]);
    let r: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| {
        panic!("not JSON ({e}): {out}\nstderr: {err}");
    });
    assert_eq!(code, 0, "{out}\n{err}");
    assert_eq!(r["meets_bar"], true, "{out}");
    assert_eq!(r["is_complete"], true, "{out}");
    assert_eq!(r["seed"], 2);
    assert_eq!(r["crowd"], "nominal");
    let distance = r["distance_m"].as_f64().expect("distance_m");
    // Driven along 30 m of path: the odometer of the truth agrees within 1 m.
    assert!((distance - 30.0).abs() < 1.0, "drove {distance} m");
    for key in [
        "indoor",
        "outdoor",
        "heading_rms_deg",
        "ticks_lost",
        "min_quality",
        "door_jump_max_m",
        "sim_time_s",
        "wall_time_s",
    ] {
        assert!(!r[key].is_null(), "missing {key}: {out}");
    }
    assert!(r["ticks_near_doors"].as_u64().expect("ticks") > 0, "{out}");
    assert!(r["outdoor"]["rms_m"].as_f64().expect("rms") <= 0.30);
}

#[test]
fn localize_rejects_a_missing_mission_and_a_bad_distance() {
    let (code, _, err) = budde(&["sim", "localize", "--mission", "missions/nope.toml"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("does not exist"), "{err}");
    let (code, _, err) = budde(&[
        "sim",
        "localize",
        "--mission",
        "missions/sites/niguarda/entrance-to-cardiology.toml",
        "--max-distance",
        "0",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--max-distance"), "{err}");
}
