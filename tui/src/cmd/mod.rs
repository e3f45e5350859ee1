//! One module per `budde` subcommand.

pub mod batch;
pub mod design;
pub mod floor;
pub mod live;
pub mod localize;
pub mod logs;
pub mod perceive;
pub mod plan;
pub mod record;
pub mod run;
pub mod site;
pub mod tui;
pub mod validate;
