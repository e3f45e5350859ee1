//! One module per `budde` subcommand.

pub mod design;
pub mod plan;
pub mod validate;
