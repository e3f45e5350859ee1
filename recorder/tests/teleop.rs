//! Teleop scripts (`budde record --script`): parsing, errors with line and
//! column, the committed JSON Schema, and the unicycle integrator against closed forms.

mod common;

use std::path::PathBuf;

use budde_core::geom::Pose2;
use budde_core::planning::routes::{CueKind, Environment};
use budde_recorder::route::teleop::ScriptStart;
use budde_recorder::route::{EndPoint, RecorderError, StartPoint, TeleopScript, drive_unicycle};

const EXAMPLE: &str = r#"#:schema ../../schemas/teleop.schema.json
start = "bar"            # existing POI (or junction id) to start from
end = { new_poi = "pharmacy" }   # or end = "snap"
two_way = true
environment = "indoor"
[[commands]]
duration_s = 4.0
v_mps = 0.8
omega_rps = 0.0
[[commands]]
duration_s = 2.0
v_mps = 0.5
omega_rps = 0.4
cue = { kind = "door", text = "automatic door" }  # optional, annotated at the start of this command
"#;

#[test]
fn the_issue_example_parses() {
    let s = TeleopScript::parse(EXAMPLE, "example.toml").expect("parse");
    assert_eq!(s.start_point(), StartPoint::ExistingPoi("bar".into()));
    assert_eq!(s.end_point(), EndPoint::NewPoi("pharmacy".into()));
    assert!(s.two_way);
    assert_eq!(s.environment(), Environment::Indoor);
    assert_eq!(s.commands.len(), 2);
    assert_eq!(s.duration_s(), 6.0);
    let cues = s.cue_schedule();
    assert_eq!(cues.len(), 1);
    assert_eq!(
        (cues[0].t_s, cues[0].kind, cues[0].text.as_deref()),
        (4.0, CueKind::Door, Some("automatic door"))
    );
}

#[test]
fn other_start_and_end_forms() {
    let base = "[[commands]]\nduration_s = 1.0\nv_mps = 0.5\nomega_rps = 0.0\n";
    let cases = [
        (
            "start = 12\nend = \"snap\"\n",
            StartPoint::ExistingNode(12),
            EndPoint::Snap,
        ),
        (
            "start = \"auto\"\nend = \"junction\"\n",
            StartPoint::Auto,
            EndPoint::Junction,
        ),
        (
            "start = { new_poi = \"lobby\" }\nend = \"snap\"\n",
            StartPoint::NewPoi("lobby".into()),
            EndPoint::Snap,
        ),
    ];
    for (head, start, end) in cases {
        let s = TeleopScript::parse(&format!("{head}{base}"), "t.toml").expect(head);
        assert_eq!((s.start_point(), s.end_point()), (start, end), "{head}");
        assert!(!s.two_way);
    }
    assert!(matches!(
        TeleopScript::parse(&format!("start = 3\nend = \"snap\"\n{base}"), "t")
            .expect("id")
            .start,
        ScriptStart::NodeId(3)
    ));
}

fn script_error(text: &str) -> (usize, usize, String) {
    match TeleopScript::parse(text, "bad.toml") {
        Err(RecorderError::Script {
            file,
            line,
            column,
            message,
        }) => {
            assert_eq!(file, "bad.toml");
            (line, column, message)
        }
        other => panic!("expected a script error, got {other:?}"),
    }
}

#[test]
fn errors_name_the_line_and_column() {
    // A misspelt key on line 9, column 1.
    let (line, column, message) =
        script_error(&EXAMPLE.replace("omega_rps = 0.0", "omega_rad = 0.0"));
    assert_eq!((line, column), (9, 1), "{message}");
    assert!(message.contains("omega_rad"), "{message}");
    // A bad value on line 6 (the first command's header names the entry).
    let (line, _, message) =
        script_error(&EXAMPLE.replace("duration_s = 4.0", "duration_s = -4.0"));
    assert_eq!(line, 6, "{message}");
    assert!(
        message.contains("commands[0]") && message.contains("duration_s"),
        "{message}"
    );
    let (line, _, message) = script_error(&EXAMPLE.replace("v_mps = 0.5", "v_mps = 2.5"));
    assert_eq!(line, 10, "{message}");
    assert!(
        message.contains("commands[1]") && message.contains("v_mps"),
        "{message}"
    );
    let (_, _, message) = script_error(&EXAMPLE.replace("kind = \"door\"", "kind = \"window\""));
    assert!(message.contains("window"), "{message}");
    let (line, _, message) = script_error("start = \"bar\"\nend = \"snap\"\ncommands = []\n");
    assert_eq!(line, 1, "{message}");
    // Not TOML at all: the error still has a position and no panic.
    let (line, _, _) = script_error("start = \n");
    assert_eq!(line, 1);
}

#[test]
fn load_reads_a_file_and_reports_missing_ones() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("drive.toml");
    std::fs::write(&path, EXAMPLE).expect("write");
    assert_eq!(TeleopScript::load(&path).expect("load").commands.len(), 2);
    assert!(matches!(
        TeleopScript::load(&dir.path().join("missing.toml")),
        Err(RecorderError::Io { .. })
    ));
}

#[test]
fn committed_schema_matches_the_type() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../schemas/teleop.schema.json");
    let fresh = TeleopScript::json_schema();
    if std::env::var_os("BUDDE_UPDATE_SCHEMAS").is_some() {
        std::fs::write(&path, &fresh).expect("write schema");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "schemas/teleop.schema.json drifted; run BUDDE_UPDATE_SCHEMAS=1 cargo test -p budde-recorder --test teleop"
    );
}

#[test]
fn unicycle_matches_closed_forms() {
    // Constant v, ω: a circle of radius v/ω. Half a turn (t = π/ω) ends at
    // (0, 2r) heading π; a full turn returns to the start. Tolerance 1e-9
    // (the integrator is exact per step; only rounding accumulates).
    let circle = |duration_s: f64| {
        let text = format!(
            "start = \"auto\"\nend = \"snap\"\n[[commands]]\nduration_s = {duration_s:?}\nv_mps = 0.5\nomega_rps = 0.25\n"
        );
        TeleopScript::parse(&text, "c.toml").expect("circle")
    };
    let r = 0.5 / 0.25;
    let half = drive_unicycle(Pose2::default(), &circle(std::f64::consts::PI / 0.25), 0.1);
    let (t, end) = *half.last().expect("pose");
    assert!((t - std::f64::consts::PI / 0.25).abs() < 1e-9);
    assert!(
        end.x_m.abs() < 1e-9 && (end.y_m - 2.0 * r).abs() < 1e-9,
        "{end:?}"
    );
    assert!((end.yaw_rad.abs() - std::f64::consts::PI).abs() < 1e-9);
    let full = drive_unicycle(Pose2::default(), &circle(std::f64::consts::TAU / 0.25), 0.1);
    let (_, end) = *full.last().expect("pose");
    assert!(end.x_m.abs() < 1e-9 && end.y_m.abs() < 1e-9, "{end:?}");
    // Every pose is on the circle centred (0, r).
    assert!(
        full.iter()
            .all(|(_, p)| ((p.x_m.powi(2) + (p.y_m - r).powi(2)).sqrt() - r).abs() < 1e-9)
    );
    // The L drive of the recorder tests ends at (21, 11) heading +y.
    let (t, end) = *common::l_drive_truth().last().expect("pose");
    assert!((t - (30.0 + std::f64::consts::PI)).abs() < 1e-9);
    assert!(
        (end.x_m - 21.0).abs() < 1e-9 && (end.y_m - 11.0).abs() < 1e-9,
        "{end:?}"
    );
    // Hostile step sizes give just the start, not a hang or a panic.
    assert_eq!(
        drive_unicycle(Pose2::default(), &circle(1.0), f64::NAN).len(),
        1
    );
    assert_eq!(drive_unicycle(Pose2::default(), &circle(1.0), 0.0).len(), 1);
}
