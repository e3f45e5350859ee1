//! `budde sim floor`: writes a generated hospital floor into a folder, says
//! what it wrote, and writes the same bytes for the same seed; an unusable
//! name exits 1.

use std::path::Path;
use std::process::Command;

fn budde(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_budde"))
        .args(args)
        .output()
        .expect("run budde");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn floor(dir: &Path, seed: &str) -> (i32, String, String) {
    let out = dir.to_str().expect("utf-8 temp path");
    budde(&[
        "sim", "floor", "--seed", seed, "--out", out, "--name", "ward",
    ])
}

#[test]
fn sim_floor_writes_the_files_it_names() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (code, out, err) = floor(a.path(), "4");
    assert_eq!(code, 0, "{out}\n{err}");
    for name in [
        "ward.yaml",
        "ward.pgm",
        "ward-localization.yaml",
        "ward-localization.pgm",
        "pois.json",
        "route_hints.json",
        "world-extras.toml",
        "world.toml",
    ] {
        let path = a.path().join(name);
        assert!(path.is_file(), "{name} missing");
        assert!(
            out.contains(&path.display().to_string()),
            "{name} not named in:\n{out}"
        );
    }
    assert!(
        out.contains("entrance") && out.contains("reception"),
        "{out}"
    );
    let (code, _, err) = floor(b.path(), "4");
    assert_eq!(code, 0, "{err}");
    for name in ["ward.pgm", "pois.json", "route_hints.json", "world.toml"] {
        let x = std::fs::read(a.path().join(name)).unwrap();
        let y = std::fs::read(b.path().join(name)).unwrap();
        assert_eq!(x, y, "{name} differs for the same seed");
    }
}

#[test]
fn sim_floor_refuses_a_bad_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let (code, _, err) = budde(&["sim", "floor", "--out", out, "--name", "../up"]);
    assert_eq!(code, 1);
    assert!(err.contains("invalid floor name"), "{err}");
}
