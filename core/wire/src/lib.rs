//! The robot's device wire protocols as pure codecs (bytes in, typed messages
//! out, and back), with no I/O: the drivers and the hardware-in-the-loop twin
//! both build on them (docs/wire-tether.md, docs/wire-vcu.md). No decoder panics on any
//! bytes; each counts what it had to throw away.

pub mod slcan;
pub mod tether;
pub mod vcu;
