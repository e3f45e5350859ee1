//! One module per `budde` subcommand.

pub mod design;
pub mod plan;
pub mod tui;
pub mod validate;
