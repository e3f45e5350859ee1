//! One module per `budde` subcommand.

/// Exit status of a command whose standard output was closed under it
/// (`budde validate | head -1`): what a shell reports for a process ended
/// by SIGPIPE, 128 + 13.
pub const BROKEN_PIPE_EXIT: i32 = 141;

pub mod batch;
pub mod design;
pub mod drive;
pub mod floor;
pub mod hil;
pub mod live;
pub mod localize;
pub mod logs;
pub mod perceive;
pub mod plan;
pub mod record;
pub mod replay;
pub mod run;
pub mod site;
pub mod tui;
pub mod validate;
