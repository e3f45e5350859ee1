//! Tick sinks of the command line: spoken cues printed as they come, and (when
//! the recorder's MCAP writer is built in) the run log.

use budde_core::stack::{TickRecord, TickSink};

/// Prints each cue with its time, as the robot would speak it.
#[derive(Debug)]
pub struct CuePrinter {
    pub enabled: bool,
}

impl TickSink for CuePrinter {
    fn record(&mut self, tick: &TickRecord<'_>) {
        if !self.enabled {
            return;
        }
        for c in &tick.outputs.cues {
            println!("  {:>7.1} s  «{}»", c.t_s, c.text);
        }
    }
}

/// The MCAP run log (wired when the recorder's log module lands).
#[derive(Debug)]
pub struct RunLog;

impl RunLog {
    pub fn as_sink(&mut self) -> &mut dyn TickSink {
        self
    }

    pub fn finish(self) -> Result<(), String> {
        Ok(())
    }
}

impl TickSink for RunLog {
    fn record(&mut self, _tick: &TickRecord<'_>) {}
}

pub fn open(_path: &std::path::Path, _prepared: &super::run::Prepared) -> Result<RunLog, String> {
    Err("MCAP logs are not built into this binary yet".to_string())
}
