//! Serial lines (the tether MCU, GNSS, the SLCAN adapter): a reader thread per
//! port that hands every chunk of bytes to the driver's decoder, and a shared
//! writer for the commands.

use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serialport::SerialPort;

use crate::wirelog::{Wire, WireTap};

/// Where a port's traffic is logged: the tap, and the wire of each direction.
#[derive(Debug, Clone)]
pub struct PortLog {
    pub tap: WireTap,
    pub rx: Wire,
    pub tx: Wire,
}

/// Opens a serial device in raw mode (8N1, no flow control).
pub fn open(path: &str, baud: u32) -> Result<Box<dyn SerialPort>, serialport::Error> {
    serialport::new(path, baud)
        .timeout(Duration::from_millis(20))
        .open()
}

/// A port's writing half, shared by whoever sends commands on it.
#[derive(Clone)]
pub struct Writer {
    port: Arc<Mutex<Box<dyn SerialPort>>>,
    log: Option<(WireTap, Wire)>,
}

impl std::fmt::Debug for Writer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("serial::Writer")
    }
}

impl Writer {
    /// Writes all of `bytes`; an error is returned, never a panic.
    pub fn send(&self, bytes: &[u8]) -> std::io::Result<()> {
        let mut p = self.port.lock().unwrap_or_else(PoisonError::into_inner);
        p.write_all(bytes)?;
        p.flush()?;
        if let Some((tap, wire)) = &self.log {
            tap.record(*wire, Instant::now(), bytes);
        }
        Ok(())
    }
}

/// The reader thread of one port.
#[derive(Debug)]
pub struct Reader {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Reader {
    /// Starts reading `port`; `on_bytes` gets every chunk with its receive
    /// time. A write waits at most 5 ms for room on the line: a command that
    /// cannot go out now is stale by the next tick, and the loop must not
    /// block on a peer that does not read.
    /// With `log`, every chunk read and every write is also put on its tap.
    pub fn start(
        mut port: Box<dyn SerialPort>,
        log: Option<PortLog>,
        mut on_bytes: impl FnMut(&[u8], Instant) + Send + 'static,
    ) -> Result<(Reader, Writer), serialport::Error> {
        let mut read_half = port.try_clone()?;
        read_half.set_timeout(Duration::from_millis(50))?;
        port.set_timeout(Duration::from_millis(5))?;
        let writer = Writer {
            port: Arc::new(Mutex::new(port)),
            log: log.as_ref().map(|l| (l.tap.clone(), l.tx)),
        };
        let rx_log = log.map(|l| (l.tap, l.rx));
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let thread = std::thread::spawn(move || {
            let mut buf = [0u8; 1024];
            while !flag.load(Ordering::Relaxed) {
                match read_half.read(&mut buf) {
                    Ok(0) => std::thread::sleep(Duration::from_millis(5)),
                    Ok(n) => {
                        let at = Instant::now();
                        if let Some((tap, wire)) = &rx_log {
                            tap.record(*wire, at, &buf[..n]);
                        }
                        on_bytes(&buf[..n], at);
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    // A line that hung up (the other end closed): keep trying
                    // slowly, the watchdog reports the silence.
                    Err(_) => std::thread::sleep(Duration::from_millis(20)),
                }
            }
        });
        Ok((
            Reader {
                stop,
                thread: Some(thread),
            },
            writer,
        ))
    }
}

impl Drop for Reader {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
