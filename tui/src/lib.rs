//! The technician's terminal UI (`budde tui`, docs/design.md §1–§3),
//! as a library so its screens can be tested on ratatui's `TestBackend`, and
//! the site set-up steps (`setup`) that the command line and the TUI share.

pub mod app;
pub mod setup;
