//! `budde batch`: one JSON line per run as it finishes, then the aggregate's
//! line; the table streams a row per run; a campaign too large to run is
//! refused before any run starts.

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

const MISSION: &str = "missions/sites/niguarda/entrance-to-cardiology.toml";

#[test]
fn jsonl_has_a_line_per_run_then_the_aggregate() {
    let (code, out, err) = budde(&[
        "batch",
        "--missions",
        MISSION,
        "--seeds",
        "7..9",
        "--max-time",
        "3",
        "--jsonl",
    ]);
    // Three seconds reach no stop: exit 3 (not every run arrived).
    assert_eq!(code, 3, "stderr: {err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .collect();
    assert_eq!(lines.len(), 4, "{out}");
    let mut seeds: Vec<u64> = lines[..3]
        .iter()
        .map(|l| {
            assert_eq!(l["kind"], "run", "{l}");
            assert_eq!(l["outcome"], "stopped", "{l}");
            l["seed"].as_u64().expect("seed")
        })
        .collect();
    seeds.sort_unstable();
    assert_eq!(seeds, vec![7, 8, 9]);
    let a = &lines[3];
    assert_eq!(a["kind"], "aggregate", "{a}");
    assert_eq!(
        (a["runs"].as_u64(), a["arrived"].as_u64()),
        (Some(3), Some(0))
    );
    let causes = a["not_arrived_by_cause"].as_object().expect("causes");
    let counted: u64 = causes.values().filter_map(serde_json::Value::as_u64).sum();
    assert_eq!(counted, 3, "{a}");
    assert!(
        causes.keys().all(|c| c.starts_with("time limit of # s")),
        "{a}"
    );
    // Each run's worst force is in the spread of the runs' maxima.
    let worst = lines[..3]
        .iter()
        .map(|l| l["handle_force_n"]["max"].as_f64().expect("force"))
        .fold(0.0, f64::max);
    assert_eq!(a["handle_force_max_n"]["max"].as_f64(), Some(worst), "{a}");
    // Not a terminal: progress goes to standard error a line per run.
    assert_eq!(
        err.matches("] entrance-to-cardiology blind seed ").count(),
        3,
        "{err}"
    );
}

#[test]
fn the_table_streams_a_row_per_run_and_sums_up_by_cause() {
    let (code, out, err) = budde(&[
        "batch",
        "--missions",
        MISSION,
        "--seeds",
        "11",
        "--max-time",
        "2",
    ]);
    assert_eq!(code, 3, "stderr: {err}");
    let rows: Vec<&str> = out.lines().collect();
    assert!(rows[0].starts_with("mission"), "{out}");
    assert!(rows[1].starts_with("entrance-to-cardiology"), "{out}");
    assert!(rows[2].starts_with("1 runs: 0 arrived (0.0 %)"), "{out}");
    assert!(
        rows[3].trim_start().starts_with("1 × time limit of # s"),
        "{out}"
    );
}

#[test]
fn a_campaign_beyond_the_limit_and_zero_jobs_are_refused() {
    let (code, _, err) = budde(&[
        "batch",
        "--missions",
        MISSION,
        "--seeds",
        "0..18446744073709551615",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("more than 100000 runs"), "{err}");
    let (code, _, err) = budde(&[
        "batch",
        "--missions",
        MISSION,
        "--seeds",
        "1",
        "--jobs",
        "0",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--jobs 0"), "{err}");
}

#[test]
fn max_time_is_a_finite_positive_time_and_its_reason_says_it() {
    for bad in ["nan", "0", "-1", "inf", "1e9"].map(|b| format!("--max-time={b}")) {
        let (code, _, err) = budde(&["batch", "--missions", MISSION, "--seeds", "1", &bad]);
        assert_eq!(code, 1, "{bad}: {err}");
        assert!(err.contains("--max-time"), "{bad}: {err}");
    }
    let (code, out, err) = budde(&[
        "batch",
        "--missions",
        MISSION,
        "--seeds",
        "1",
        "--max-time",
        "0.5",
        "--jsonl",
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(out.contains("time limit of 0.5 s reached"), "{out}");
}
