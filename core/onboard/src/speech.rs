//! The loudspeaker: cues are queued to a speech command (espeak-ng by
//! default) on its own thread, so speaking never blocks the tick.

use std::io::Write;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;

/// Utterances waiting at most: a cue older than a few others is stale.
const QUEUE: usize = 8;

/// Queues utterances to a speech process that reads one per line on its
/// standard input.
#[derive(Debug)]
pub struct Speech {
    tx: Option<SyncSender<String>>,
    thread: Option<JoinHandle<()>>,
    /// Utterances dropped because the queue was full or the process gone.
    pub dropped: Arc<AtomicU64>,
    spoken: Arc<AtomicU64>,
}

impl Speech {
    /// Starts `argv` (the utterance is written to its standard input, one per
    /// line); an empty `argv` is a silent sink that only counts.
    pub fn start(argv: &[String]) -> std::io::Result<Speech> {
        let dropped = Arc::new(AtomicU64::new(0));
        let spoken = Arc::new(AtomicU64::new(0));
        let (tx, rx) = sync_channel::<String>(QUEUE);
        let child = match argv.split_first() {
            Some((cmd, args)) => Some(
                Command::new(cmd)
                    .args(args)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .spawn()?,
            ),
            None => None,
        };
        let (d, s) = (Arc::clone(&dropped), Arc::clone(&spoken));
        let thread = std::thread::spawn(move || speak_loop(rx, child, &d, &s));
        Ok(Speech {
            tx: Some(tx),
            thread: Some(thread),
            dropped,
            spoken,
        })
    }

    /// Queues `text`; never blocks (a full queue drops it and counts it).
    pub fn say(&self, text: &str) {
        let Some(tx) = &self.tx else { return };
        match tx.try_send(text.replace('\n', " ")) {
            Ok(()) => {}
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    pub fn spoken(&self) -> u64 {
        self.spoken.load(Ordering::Relaxed)
    }
}

fn speak_loop(
    rx: Receiver<String>,
    mut child: Option<Child>,
    dropped: &AtomicU64,
    spoken: &AtomicU64,
) {
    let mut stdin: Option<ChildStdin> = child.as_mut().and_then(|c| c.stdin.take());
    for text in rx {
        let ok = match &mut stdin {
            Some(s) => writeln!(s, "{text}").and_then(|()| s.flush()).is_ok(),
            None => true,
        };
        if ok {
            spoken.fetch_add(1, Ordering::Relaxed);
        } else {
            dropped.fetch_add(1, Ordering::Relaxed);
            stdin = None;
        }
    }
    drop(stdin);
    if let Some(mut c) = child {
        let _ = c.wait();
    }
}

impl Drop for Speech {
    fn drop(&mut self) {
        self.tx.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utterances_reach_the_command_one_per_line() {
        let dir = std::env::temp_dir().join(format!("budde-speech-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        let out = dir.join("said.txt");
        let argv = vec![
            "sh".to_string(),
            "-c".to_string(),
            format!("cat > '{}'", out.display()),
        ];
        {
            let s = Speech::start(&argv).expect("sh starts");
            s.say("Let's go to cardiology.");
            s.say("Two\nlines");
        }
        let said = std::fs::read_to_string(&out).expect("written");
        assert_eq!(said, "Let's go to cardiology.\nTwo lines\n");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_silent_sink_counts_and_never_blocks() {
        let s = Speech::start(&[]).expect("no process");
        for _ in 0..100 {
            s.say("x");
        }
        drop(s);
    }
}
