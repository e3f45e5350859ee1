//! Cue sinks (docs/design.md §4.13): the text sink collects in order; espeak-ng is used
//! only when found on PATH, and speaking never waits for the utterance.

use std::ffi::OsString;

use budde_core::supervisor::{CueEvent, CueEventKind, CueSink, EspeakSink, TextSink};

fn cue(t_s: f64, kind: CueEventKind, text: &str) -> CueEvent {
    CueEvent {
        t_s,
        kind,
        text: text.to_owned(),
    }
}

#[test]
fn text_sink_collects_in_order_and_drains() {
    let mut sink = TextSink::new();
    sink.speak(&cue(0.1, CueEventKind::Start, "Let's go to cardiology."));
    sink.speak(&cue(
        12.3,
        CueEventKind::StopReason,
        "Person ahead, waiting.",
    ));
    let texts: Vec<_> = sink.events().iter().map(|c| c.text.as_str()).collect();
    assert_eq!(texts, ["Let's go to cardiology.", "Person ahead, waiting."]);
    assert_eq!(
        TextSink::format_line(&sink.events()[1]),
        "[   12.3 s] StopReason: Person ahead, waiting."
    );
    assert_eq!(sink.drain().len(), 2);
    assert!(sink.events().is_empty());
}

#[test]
fn espeak_not_detected_on_a_path_without_it() {
    let empty = tempfile::tempdir().expect("tempdir");
    let path = std::env::join_paths([empty.path()]).expect("join");
    assert!(EspeakSink::detect_in(&path).is_none());
    assert!(EspeakSink::detect_in(&OsString::new()).is_none());
}

#[cfg(unix)]
#[test]
fn espeak_detected_and_spawned_with_the_voice_without_waiting() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("spoken.txt");
    let fake = dir.path().join("espeak-ng");
    // A stand-in espeak-ng that records its arguments.
    let script = format!("#!/bin/sh\nprintf '%s|' \"$@\" >> '{}'\n", out.display());
    std::fs::write(&fake, script).expect("write fake");
    // Not executable yet: not detected.
    let path = std::env::join_paths([dir.path()]).expect("join");
    assert!(EspeakSink::detect_in(&path).is_none());
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    let mut sink = EspeakSink::detect_in(&path)
        .expect("detected")
        .with_voice("en-GB");
    assert_eq!(sink.program(), fake.as_path());
    sink.speak(&cue(
        1.0,
        CueEventKind::Arrival,
        "We have arrived at cardiology.",
    ));
    // Reap until the child is done (bounded: about 10 s at most).
    for _ in 0..1000 {
        if sink.pending() == 0 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    assert_eq!(sink.pending(), 0);
    assert_eq!(sink.spawn_failures(), 0);
    let spoken = std::fs::read_to_string(&out).expect("the stand-in ran");
    assert_eq!(spoken, "-v|en-GB|We have arrived at cardiology.|");
}

#[test]
fn espeak_with_a_missing_program_counts_failures_instead_of_panicking() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut sink = EspeakSink::with_program(dir.path().join("no-such-espeak"));
    sink.speak(&cue(0.0, CueEventKind::Start, "hello"));
    assert_eq!(sink.spawn_failures(), 1);
    assert_eq!(sink.pending(), 0);
}
