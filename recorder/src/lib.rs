//! Route recording and run logs (docs/design.md §3, §6).
//!
//! [`route`]: teach-by-driving route recording (docs/design.md §3 "Route
//! graph", §4.8): a stream of localized poses becomes a decimated, simplified
//! edge snapped to the route graph's nodes, committed atomically with a crash
//! journal, re-recording diffs and undo.
//!
//! [`log`]: run logs (docs/design.md §6): MCAP with Foxglove's well-known
//! schemas, and the live Foxglove WebSocket view behind the `live` feature.

pub mod log;
pub mod route;
