//! One tick as the runner hands it to the recorder and the screens.

use super::io::{Inputs, Outputs};
use crate::sim::GroundTruth;

/// A tick's inputs, outputs and (in simulation) ground truth.
#[derive(Debug, Clone, Copy)]
pub struct TickRecord<'a> {
    pub tick: u64,
    pub inputs: &'a Inputs,
    pub outputs: &'a Outputs,
    pub truth: Option<&'a GroundTruth>,
}

/// Whoever wants every tick: the MCAP writer, the TUI, the summary.
pub trait TickSink: Send {
    fn record(&mut self, tick: &TickRecord<'_>);
}
