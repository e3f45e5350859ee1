//! Cue sinks (docs/design.md §4.13): where cue events go. [`TextSink`] collects (and may
//! print) them for the simulator and the TUI; [`EspeakSink`] speaks them on a
//! robot through `espeak-ng`, without ever blocking the tick.

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use super::CueEvent;

/// Receives the cues the engine produces.
pub trait CueSink {
    fn speak(&mut self, cue: &CueEvent);
}

/// Collects cue events as text; optionally echoes them to stdout.
#[derive(Debug, Clone, Default)]
pub struct TextSink {
    events: Vec<CueEvent>,
    echo: bool,
}

impl TextSink {
    /// A silent collector.
    pub fn new() -> Self {
        Self::default()
    }

    /// A collector that also prints each cue as `[  12.3 s] Start: ...`.
    pub fn printing() -> Self {
        Self {
            events: Vec::new(),
            echo: true,
        }
    }

    pub fn events(&self) -> &[CueEvent] {
        &self.events
    }

    /// Takes the collected events, leaving the sink empty.
    pub fn drain(&mut self) -> Vec<CueEvent> {
        std::mem::take(&mut self.events)
    }

    /// The line printed for a cue.
    pub fn format_line(cue: &CueEvent) -> String {
        format!("[{:7.1} s] {:?}: {}", cue.t_s, cue.kind, cue.text)
    }
}

impl CueSink for TextSink {
    fn speak(&mut self, cue: &CueEvent) {
        if self.echo {
            println!("{}", Self::format_line(cue));
        }
        self.events.push(cue.clone());
    }
}

/// The executable looked for on `PATH`.
pub const ESPEAK_PROGRAM: &str = "espeak-ng";

/// More utterances than this at once and new cues are dropped (and counted):
/// a backlog of speech is worse than a missed remaining-distance cue.
pub const ESPEAK_MAX_PENDING: usize = 4;

/// Speaks cues with `espeak-ng -v <voice> "<text>"`: spawns and returns at
/// once; finished children are reaped on each call.
#[derive(Debug)]
pub struct EspeakSink {
    program: PathBuf,
    voice: String,
    pending: Vec<Child>,
    dropped: usize,
    spawn_failures: usize,
}

impl EspeakSink {
    /// The sink if `espeak-ng` is on this process's `PATH`, with the English voice.
    pub fn detect() -> Option<Self> {
        let path = std::env::var_os("PATH").unwrap_or_default();
        Self::detect_in(&path)
    }

    /// The sink if `espeak-ng` is found in the given `PATH`-style list of
    /// directories (testable without touching the process environment).
    pub fn detect_in(path: &OsStr) -> Option<Self> {
        let program = std::env::split_paths(path)
            .map(|dir| dir.join(ESPEAK_PROGRAM))
            .find(|candidate| is_executable(candidate))?;
        Some(Self::with_program(program))
    }

    /// A sink using an explicit program (a path to `espeak-ng` or a stand-in).
    pub fn with_program(program: PathBuf) -> Self {
        Self {
            program,
            voice: "en".to_owned(),
            pending: Vec::new(),
            dropped: 0,
            spawn_failures: 0,
        }
    }

    /// Sets the espeak-ng voice, normally the profile's language tag.
    #[must_use]
    pub fn with_voice(mut self, voice: &str) -> Self {
        voice.clone_into(&mut self.voice);
        self
    }

    pub fn program(&self) -> &Path {
        &self.program
    }

    /// Utterances still running (after reaping the finished ones).
    pub fn pending(&mut self) -> usize {
        self.reap();
        self.pending.len()
    }

    /// Cues dropped because too many utterances were pending.
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// Cues that could not be spoken because the program failed to start.
    pub fn spawn_failures(&self) -> usize {
        self.spawn_failures
    }

    /// Collects finished children (non-blocking).
    pub fn reap(&mut self) {
        // An error from try_wait means the child is gone already: forget it too.
        self.pending
            .retain_mut(|child| matches!(child.try_wait(), Ok(None)));
    }
}

impl CueSink for EspeakSink {
    fn speak(&mut self, cue: &CueEvent) {
        self.reap();
        if self.pending.len() >= ESPEAK_MAX_PENDING {
            self.dropped += 1;
            return;
        }
        let mut text = OsString::new();
        if cue.text.starts_with('-') {
            // Keep a text such as "-5 metres" from being read as an option.
            text.push(" ");
        }
        text.push(&cue.text);
        let spawned = Command::new(&self.program)
            .arg("-v")
            .arg(&self.voice)
            .arg(text)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn();
        match spawned {
            Ok(child) => self.pending.push(child),
            Err(_) => self.spawn_failures += 1,
        }
    }
}

#[cfg(unix)]
fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    path.metadata()
        .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

#[cfg(not(unix))]
fn is_executable(path: &Path) -> bool {
    path.is_file()
}
