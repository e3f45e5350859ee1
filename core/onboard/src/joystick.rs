//! The supervisor's joystick (Linux evdev): a press of the acknowledgement
//! button counts as the handle button. The 24-byte `input_event` of 64-bit
//! Linux is read by hand (time 16 bytes, type u16, code u16, value i32); no
//! crate is needed for one button.

use std::io::Read;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

/// `EV_KEY`, the key and button event type.
const EV_KEY: u16 = 1;
/// Bytes of one `input_event` on 64-bit Linux.
pub const EVENT_LEN: usize = 24;

/// The presses of `button` in a run of whole events (a partial tail is ignored).
pub fn presses(bytes: &[u8], button: u16) -> usize {
    bytes
        .chunks_exact(EVENT_LEN)
        .filter(|e| {
            let kind = u16::from_ne_bytes([e[16], e[17]]);
            let code = u16::from_ne_bytes([e[18], e[19]]);
            let value = i32::from_ne_bytes([e[20], e[21], e[22], e[23]]);
            kind == EV_KEY && code == button && value == 1
        })
        .count()
}

/// The reader of one evdev device.
#[derive(Debug)]
pub struct Joystick {
    pub presses: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Joystick {
    pub fn start(device: &str, button: u16) -> std::io::Result<Joystick> {
        let mut file = std::fs::File::open(device)?;
        let count = Arc::new(AtomicU64::new(0));
        let stop = Arc::new(AtomicBool::new(false));
        let (p, s) = (Arc::clone(&count), Arc::clone(&stop));
        let thread = std::thread::spawn(move || {
            let mut buf = [0u8; EVENT_LEN * 16];
            let mut have = 0;
            while !s.load(Ordering::Relaxed) {
                match file.read(&mut buf[have..]) {
                    Ok(0) | Err(_) => std::thread::sleep(Duration::from_millis(20)),
                    Ok(n) => {
                        have += n;
                        let whole = have - have % EVENT_LEN;
                        p.fetch_add(
                            self::presses(&buf[..whole], button) as u64,
                            Ordering::Relaxed,
                        );
                        buf.copy_within(whole..have, 0);
                        have -= whole;
                    }
                }
            }
        });
        Ok(Joystick {
            presses: count,
            stop,
            thread: Some(thread),
        })
    }
}

impl Drop for Joystick {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        // A blocking read on an idle device would hold the join: detach it.
        self.thread.take();
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;

    fn event(kind: u16, code: u16, value: i32) -> [u8; EVENT_LEN] {
        let mut e = [0u8; EVENT_LEN];
        e[16..18].copy_from_slice(&kind.to_ne_bytes());
        e[18..20].copy_from_slice(&code.to_ne_bytes());
        e[20..24].copy_from_slice(&value.to_ne_bytes());
        e
    }

    #[test]
    fn only_presses_of_the_button_count() {
        let mut bytes = Vec::new();
        for (k, c, v) in [
            (1, 304, 1),
            (1, 304, 0),
            (1, 305, 1),
            (3, 304, 1),
            (1, 304, 2),
            (1, 304, 1),
        ] {
            bytes.extend_from_slice(&event(k, c, v));
        }
        bytes.extend_from_slice(&[1, 2, 3]);
        assert_eq!(presses(&bytes, 304), 2);
    }

    /// The reader thread on a device file that grows: an event split across
    /// two reads is counted once it is whole, and every press is counted.
    #[test]
    fn the_reader_counts_presses_split_across_reads() {
        use std::io::Write;
        let dir = std::env::temp_dir().join(format!("budde-joy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("event0");
        let press = event(EV_KEY, 304, 1);
        let release = event(EV_KEY, 304, 0);
        let mut f = std::fs::File::create(&path).unwrap();
        f.write_all(&press).unwrap();
        f.write_all(&release).unwrap();
        f.write_all(&press[..10]).unwrap(); // half an event
        f.flush().unwrap();
        let joy = Joystick::start(path.to_str().unwrap(), 304).unwrap();
        let wait_for = |n: u64| {
            for _ in 0..250 {
                if joy.presses.load(Ordering::Relaxed) >= n {
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            joy.presses.load(Ordering::Relaxed)
        };
        assert_eq!(wait_for(1), 1);
        f.write_all(&press[10..]).unwrap();
        f.write_all(&event(EV_KEY, 305, 1)).unwrap(); // another button
        f.write_all(&press).unwrap();
        f.flush().unwrap();
        assert_eq!(wait_for(3), 3);
        drop(joy);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
