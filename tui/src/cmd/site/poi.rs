//! `budde site poi`: POIs as named nodes of the route graph, checked where
//! they are made (docs/site-setup.md, 2); the work is
//! `budde_tui::setup::poi`, shared with the TUI's POI editor.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use budde_tui::setup::SetupError;
use budde_tui::setup::poi::{
    Hints, add_poi, list, load_site, move_poi, parse_at, project_d0_m, remove_poi, robot_rule,
};

use super::fail_with_help;

/// `budde site poi` actions.
#[derive(Debug, Clone)]
pub enum PoiAction {
    Add { name: String, at: String },
    Move { name: String, at: String },
    Remove { name: String },
    List { json: bool },
}

/// What `budde site poi` was asked.
#[derive(Debug, Clone)]
pub struct PoiArgs {
    pub site: PathBuf,
    pub action: PoiAction,
    pub robot: PathBuf,
    pub d0_m: Option<f64>,
}

/// `budde site poi`.
pub fn poi(args: &PoiArgs) -> ExitCode {
    match poi_inner(args) {
        Ok(out) => {
            print!("{out}");
            ExitCode::SUCCESS
        }
        Err(e) => fail_with_help(e.message, e.help),
    }
}

fn poi_inner(args: &PoiArgs) -> Result<String, SetupError> {
    let files = load_site(&args.site)?;
    let hints = Hints::Cli { site: &args.site };
    // d0 from the project's profiles, read from the project root as every
    // default path of the command line is.
    let d0_m = || {
        args.d0_m
            .unwrap_or_else(|| project_d0_m(Path::new("missions/profiles")))
    };
    match &args.action {
        PoiAction::List { json } => Ok(list(&files, *json)),
        PoiAction::Add { name, at } => {
            budde_tui::setup::poi::valid_name(name)?;
            let (at, yaw) = parse_at(at)?;
            let rule = robot_rule(&args.robot, d0_m(), &files)?;
            add_poi(&files, &rule, name, at, yaw, hints).map(|s| s + "\n")
        }
        PoiAction::Move { name, at } => {
            let (at, yaw) = parse_at(at)?;
            let rule = robot_rule(&args.robot, d0_m(), &files)?;
            move_poi(&files, &rule, name, at, yaw, hints).map(|s| s + "\n")
        }
        PoiAction::Remove { name } => remove_poi(&files, name).map(|s| s + "\n"),
    }
}
