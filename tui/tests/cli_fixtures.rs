//! Runs the real `budde` binary on every fixture under `tests/valid/` and
//! `tests/invalid/`: each invalid case must exit 1 with the
//! diagnostic its `expect.toml` names (code, file, line).

use serde::Deserialize;
use std::path::{Component, Path, PathBuf};
use std::process::Command;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Expect {
    entry: String,
    code: Option<String>,
    file: Option<String>,
    line: Option<usize>,
}

#[derive(Debug, Deserialize)]
struct JsonDiag {
    file: String,
    line: usize,
    column: usize,
    severity: String,
    code: String,
    message: String,
}

fn root() -> PathBuf {
    normalise(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".."))
}

fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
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

fn cases(kind: &str) -> Vec<(PathBuf, Expect)> {
    let dir = root().join("tests").join(kind);
    let mut out: Vec<(PathBuf, Expect)> = std::fs::read_dir(&dir)
        .expect("fixture folder")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .map(|p| {
            let text = std::fs::read_to_string(p.join("expect.toml")).expect("expect.toml");
            let e: Expect = toml::from_str(&text).expect("expect.toml parses");
            (p, e)
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn every_invalid_fixture_exits_1_with_its_diagnostic() {
    let cases = cases("invalid");
    assert!(
        cases.len() >= 25,
        "the suite keeps at least 25 invalid fixtures, found {}",
        cases.len()
    );
    let mut failures = Vec::new();
    for (dir, e) in &cases {
        let entry = dir.join(&e.entry);
        let entry_rel = entry.strip_prefix(root()).expect("inside root");
        let (code, stdout, stderr) = budde(&["validate", "--json", &entry_rel.to_string_lossy()]);
        let name = dir
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        if code != 1 {
            failures.push(format!("{name}: exit {code}, stderr {stderr}"));
            continue;
        }
        let diags: Vec<JsonDiag> = serde_json::from_str(&stdout).expect("JSON diagnostics");
        let want_code = e.code.as_deref().expect("invalid fixtures name a code");
        let want_file = e.file.as_deref().map(|f| normalise(&dir.join(f)));
        let hit = diags.iter().any(|d| {
            d.severity == "error"
                && d.code == want_code
                && want_file
                    .as_ref()
                    .is_none_or(|f| normalise(&root().join(&d.file)) == *f)
                && e.line.is_none_or(|l| d.line == l)
                && d.column >= 1
                && !d.message.is_empty()
        });
        if !hit {
            failures.push(format!(
                "{name}: wanted {want_code} at {:?}:{:?}, got {diags:?}",
                e.file, e.line
            ));
        }
        // No absolute paths leak into what a technician reads.
        assert!(
            !stdout.contains(&root().display().to_string()),
            "{name} prints an absolute path"
        );
    }
    assert!(
        failures.is_empty(),
        "{} fixtures failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn every_valid_fixture_exits_0() {
    for (dir, e) in cases("valid") {
        let entry = dir.join(&e.entry);
        let (code, stdout, stderr) = budde(&["validate", "--json", &entry.to_string_lossy()]);
        assert_eq!(code, 0, "{}: {stdout} {stderr}", dir.display());
        let diags: Vec<JsonDiag> = serde_json::from_str(&stdout).expect("JSON");
        assert!(diags.iter().all(|d| d.severity != "error"), "{diags:?}");
    }
}

#[test]
fn the_bundled_tree_validates() {
    let (code, stdout, stderr) = budde(&["validate"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("0 errors"), "{stdout}");
}

#[test]
fn human_output_names_file_line_column_and_hint() {
    let (code, _, stderr) = budde(&["validate", "tests/invalid/unknown-key/profile.toml"]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("tests/invalid/unknown-key/profile.toml:5:1"),
        "{stderr}"
    );
    assert!(stderr.contains("config::unknown-key"), "{stderr}");
    assert!(stderr.contains("did you mean `d0_m`?"), "{stderr}");
}

#[test]
fn missing_path_is_an_error_exit_1() {
    let (code, _, stderr) = budde(&["validate", "no/such/file.toml"]);
    assert_eq!(code, 1, "{stderr}");
}

#[test]
fn plan_prints_the_legs() {
    let (code, stdout, stderr) = budde(&[
        "plan",
        "missions/sites/niguarda/entrance-bar-cardiology.toml",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("plan JSON");
    let legs = v["legs"].as_array().expect("legs");
    assert_eq!(legs.len(), 2);
    assert_eq!(legs[0]["from"], "entrance");
    assert_eq!(legs[0]["to"], "bar");
    assert_eq!(legs[1]["to"], "cardiology");
    let sum: f64 = legs
        .iter()
        .map(|l| l["length_m"].as_f64().expect("length"))
        .sum();
    let total = v["length_m"].as_f64().expect("total");
    assert!((sum - total).abs() < 0.01, "legs {sum} vs total {total}");
    // Duration at the profile's speed cap (low-vision: 1.3 m/s).
    let dur = v["expected_duration_s"].as_f64().expect("duration");
    assert!((dur - total / 1.3).abs() < 0.01);
    let names: Vec<&str> = legs[1]["nodes"]
        .as_array()
        .expect("nodes")
        .iter()
        .filter_map(|n| n["name"].as_str())
        .collect();
    assert_eq!(names, ["bar", "entrance", "cardiology"]);
}

#[test]
fn plan_with_another_profile_changes_the_duration() {
    let mission = "missions/sites/niguarda/entrance-to-cardiology.toml";
    let (_, a, _) = budde(&["plan", mission, "--json"]);
    let (_, b, _) = budde(&[
        "plan",
        mission,
        "--json",
        "--profile",
        "missions/profiles/low-vision.toml",
    ]);
    let a: serde_json::Value = serde_json::from_str(&a).expect("json");
    let b: serde_json::Value = serde_json::from_str(&b).expect("json");
    assert_eq!(a["length_m"], b["length_m"]);
    assert_eq!(a["profile"], "blind");
    assert_eq!(b["profile"], "low-vision");
    assert!(b["expected_duration_s"].as_f64() < a["expected_duration_s"].as_f64());
}
