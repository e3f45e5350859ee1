//! `budde site new`: the site folder from a SLAM map (docs/site-setup.md, 1);
//! the work is `budde_tui::setup::new_site`, shared with the TUI.

use std::path::PathBuf;
use std::process::ExitCode;

use budde_tui::setup::new_site::create_site;

use super::fail_with_help;

/// What `budde site new` was asked.
#[derive(Debug, Clone)]
pub struct NewArgs {
    pub dir: PathBuf,
    pub map: PathBuf,
    pub datum: Option<String>,
}

/// `budde site new`.
pub fn new_site(args: &NewArgs) -> ExitCode {
    match create_site(&args.dir, &args.map, args.datum.as_deref()) {
        Ok(site) => {
            print!("{}", site.summary);
            ExitCode::SUCCESS
        }
        Err(e) => fail_with_help(e.message, e.help),
    }
}
