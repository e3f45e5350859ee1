//! Route recording and run logs (SPEC §3, §6). Grows with issues 6 and 7.
//!
//! [`route`]: teach-by-driving route recording (issue 7 item 1; SPEC §3 "Route
//! graph", §4.8): a stream of localized poses becomes a decimated, simplified
//! edge snapped to the route graph's nodes, committed atomically with a crash
//! journal, re-recording diffs and undo.
//!
//! [`log`]: run logs (issue 6 item 8; SPEC §6): MCAP with Foxglove's well-known
//! schemas, and the live Foxglove WebSocket view behind the `live` feature.

pub mod log;
pub mod route;
