//! One module per `budde` subcommand.

pub mod plan;
pub mod validate;
