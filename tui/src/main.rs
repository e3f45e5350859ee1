//! `budde`: the technician's command line (SPEC §1).

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "budde",
    version,
    about = "BUDD-e guide stack: validate, plan, design and run missions"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Validate missions, profiles, robots and sites (default: the whole missions/ tree).
    Validate {
        paths: Vec<std::path::PathBuf>,
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Validate { .. } => {
            eprintln!("not yet implemented");
            ExitCode::from(2)
        }
    }
}
