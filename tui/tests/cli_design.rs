//! `budde design`: without the `lmi` feature it says how to
//! enable it and exits 1; with it, re-designing yape reproduces the stored gains.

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

#[cfg(not(feature = "lmi"))]
#[test]
fn without_the_feature_design_exits_1_and_says_how() {
    let (code, _, stderr) = budde(&["design", "--robot", "missions/robots/yape.toml", "--json"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("--features lmi"), "{stderr}");
}

#[cfg(feature = "lmi")]
#[test]
fn redesign_reproduces_the_stored_gains() {
    let (code, stdout, stderr) =
        budde(&["design", "--robot", "missions/robots/yape.toml", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let d: serde_json::Value = serde_json::from_str(&stdout).expect("json");
    assert_eq!(d["certified"], true);
    for mode in ["acc", "dec"] {
        let rho = d["spectral_radius"][mode].as_f64().expect("rho");
        assert!(rho < 1.0, "{mode}: {rho}");
    }
    let text = std::fs::read_to_string(root().join("missions/robots/yape.toml")).expect("robot");
    let robot: toml::Value = toml::from_str(&text).expect("toml");
    let stored = robot["controller"]["k"].as_array().expect("k");
    for (i, s) in stored.iter().enumerate() {
        let s = s.as_float().expect("float");
        let k = d["k"][i].as_f64().expect("k");
        // The interior-point solver's tolerance: gains agree to 1e-6 relative.
        assert!(
            (s - k).abs() <= 1e-6 * s.abs().max(1.0),
            "k{}: stored {s}, designed {k}",
            i + 1
        );
    }
}

#[cfg(feature = "lmi")]
#[test]
fn write_keeps_comments_and_validates() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A copy inside a project-shaped tree so validation resolves it.
    let robot = dir.path().join("yape.toml");
    let text = std::fs::read_to_string(root().join("missions/robots/yape.toml")).expect("robot");
    let changed = text.replace(
        "q_diag = [1.0, 10.0, 1.0, 0.1]",
        "q_diag = [1.0, 20.0, 1.0, 0.1]",
    );
    std::fs::write(&robot, &changed).expect("write");
    let path = robot.to_string_lossy().into_owned();
    let (code, _, _) = budde(&["validate", &path]);
    assert_eq!(code, 1, "changed weights make the stored gains stale");
    let (code, _, stderr) = budde(&["design", "--robot", &path, "--write"]);
    assert_eq!(code, 0, "{stderr}");
    let after = std::fs::read_to_string(&robot).expect("read");
    assert!(after.contains("# Gains written by `budde design --write`"));
    assert!(after.contains("q_diag = [1.0, 20.0, 1.0, 0.1]"));
    let (code, stdout, stderr) = budde(&["validate", &path]);
    assert_eq!(code, 0, "{stdout}{stderr}");
}
