//! The technician's terminal UI (docs/design.md §1–§3), shaped as
//! ratatui's examples: [`App`] state with a [`Mode`], [`App::handle_key`]
//! dispatching through the key table ([`keys`]), [`App::tick`] advancing a
//! run or a recording by a number of steps (the event loop in [`terminal`]
//! owns wall time, so the state logic stays deterministic), and
//! `impl Widget for &App` drawing the current screen. Setting up a site
//! (docs/site-setup.md) adds the new-site form ([`site_form`]), the POI editor
//! ([`poi_edit`]) and guided recording ([`guided`]), on `crate::setup` and
//! the recorder's pilot as the command line is.

pub mod guided;
pub mod home;
pub mod hw_launcher;
pub mod keys;
pub mod map_view;
pub mod poi_edit;
pub mod profile_form;
pub mod record;
pub mod run;
mod screen;
pub mod sim_launcher;
pub mod site;
pub mod site_form;
pub mod source;
pub mod terminal;

use guided::GuidedState;
use home::{Catalog, EntryKind};
use keys::{Command, Scope};
use map_view::MapView;
use poi_edit::PoiEditor;
use profile_form::ProfileForm;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use record::RecordState;
use run::{RunState, SimSpeed};
use site::SiteData;
use site_form::NewSiteForm;
use source::Launcher;
use std::path::{Path, PathBuf};

/// The screen shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Home,
    Map,
    Record,
    Run,
    Profile,
    /// The POI editor: a cursor on the map.
    Poi,
}

/// What the event loop should do after a key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    Continue,
    Quit,
}

/// How fast the event loop should call [`App::tick`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepRate {
    /// Nothing is advancing.
    Idle,
    /// This many steps per wall-clock second.
    PerSecond(f64),
    /// As many as fit in a frame.
    AsFastAsPossible,
}

/// A question or text input drawn over the screen (with `Clear`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Popup {
    /// Naming the POI the recorded edge ends at; the text typed so far.
    NamePoi(String),
    /// A cut-off recording's journal was found: recover it?
    RecoverJournal,
    /// The recorded edge replaces existing ones: the diff lines; save?
    ConfirmReplace(Vec<String>),
    /// The new-site form.
    NewSite(NewSiteForm),
    /// Naming the POI added at the editor's cursor; the text typed so far.
    NewPoiName(String),
    /// Remove this POI?
    ConfirmRemovePoi(String),
    /// The waypoints of a guided recording, as typed.
    Via(String),
}

/// The whole UI state.
pub struct App {
    pub mode: Mode,
    pub site_dir: PathBuf,
    pub missions_dir: PathBuf,
    pub catalog: Catalog,
    /// Selected row of the home list.
    pub home_selected: usize,
    pub site: Option<SiteData>,
    pub view: MapView,
    /// The mission whose planned path the map highlights (path of its file).
    pub planned_mission: Option<PathBuf>,
    /// Its planned path (empty when it does not plan).
    pub planned: Vec<budde_core::geom::Vec2>,
    pub record: RecordState,
    pub run: RunState,
    pub form: Option<ProfileForm>,
    /// The POI editor, while it is open.
    pub poi: Option<PoiEditor>,
    pub guided: GuidedState,
    pub popup: Option<Popup>,
    pub show_help: bool,
    /// The last message for the technician (bottom line).
    pub status: String,
    launcher: Box<dyn Launcher>,
}

impl std::fmt::Debug for App {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("App")
            .field("mode", &self.mode)
            .field("site_dir", &self.site_dir)
            .field("popup", &self.popup)
            .finish_non_exhaustive()
    }
}

impl App {
    /// Loads and validates the site folder and the missions tree.
    pub fn new(site_dir: &Path, missions_dir: &Path, launcher: Box<dyn Launcher>) -> Self {
        let catalog = Catalog::load(site_dir, missions_dir);
        let (site, status) = match SiteData::load(site_dir) {
            Ok(s) => (Some(s), String::new()),
            Err(e) => (None, e),
        };
        let view = site.as_ref().map_or(
            MapView {
                centre: budde_core::geom::Vec2::zeros(),
                half_width_m: 50.0,
                follow_robot: false,
            },
            |s| MapView::fit(&s.map),
        );
        Self {
            mode: Mode::Home,
            site_dir: site_dir.to_path_buf(),
            missions_dir: missions_dir.to_path_buf(),
            catalog,
            home_selected: 0,
            site,
            view,
            planned_mission: None,
            planned: Vec::new(),
            record: RecordState::default(),
            run: RunState::default(),
            form: None,
            poi: None,
            guided: GuidedState::default(),
            popup: None,
            show_help: false,
            status,
            launcher,
        }
    }

    /// The scopes whose bindings are live now, most specific first.
    pub fn scopes(&self) -> Vec<Scope> {
        match &self.popup {
            Some(Popup::NamePoi(_) | Popup::NewPoiName(_) | Popup::Via(_)) => {
                return vec![Scope::Text];
            }
            Some(Popup::NewSite(_)) => return vec![Scope::Form],
            Some(_) => return vec![Scope::Confirm, Scope::Global],
            None => {}
        }
        if self.form.as_ref().is_some_and(ProfileForm::is_editing) && self.mode == Mode::Profile {
            return vec![Scope::Text];
        }
        let own = match self.mode {
            Mode::Home => Scope::Home,
            Mode::Map => Scope::Map,
            Mode::Record if self.guided.is_driving() => Scope::Guided,
            Mode::Record if self.guided.is_picking() => Scope::GuidedPick,
            Mode::Record if self.record.is_driving() => Scope::Record,
            Mode::Record => Scope::RecordPick,
            Mode::Run if self.run.is_running() => Scope::Running,
            Mode::Run => Scope::RunPick,
            Mode::Profile => Scope::Profile,
            Mode::Poi => Scope::PoiEdit,
        };
        vec![own, Scope::Global]
    }

    /// Handles one key press.
    pub fn handle_key(&mut self, key: KeyEvent) -> Action {
        // Ctrl-C quits from anywhere, as in every terminal program.
        if key.modifiers.contains(KeyModifiers::CONTROL) && key.code == KeyCode::Char('c') {
            return Action::Quit;
        }
        let scopes = self.scopes();
        let code = if scopes[0] == Scope::PoiEdit && key.modifiers.contains(KeyModifiers::SHIFT) {
            shifted(key.code)
        } else {
            key.code
        };
        let command = keys::lookup(&scopes, code);
        if scopes == [Scope::Form] {
            match (command, key.code) {
                (Some(c), _) => self.form_command(c),
                (None, KeyCode::Char(ch)) => self.form_typed(ch),
                _ => {}
            }
            return Action::Continue;
        }
        if scopes == [Scope::Text] {
            match (command, key.code) {
                (Some(c), _) => self.text_command(c),
                (None, KeyCode::Char(ch)) => self.text_typed(ch),
                _ => {}
            }
            return Action::Continue;
        }
        let Some(command) = command else {
            return Action::Continue;
        };
        match command {
            Command::Quit => return Action::Quit,
            Command::Help => self.show_help = !self.show_help,
            c if scopes[0] == Scope::Confirm => self.confirm_command(c),
            c => match self.mode {
                Mode::Home => self.home_command(c),
                Mode::Map => self.map_command(c),
                Mode::Record if self.guided.is_driving() => self.guided_command(c),
                Mode::Record if self.guided.is_picking() => self.guided_pick_command(c),
                Mode::Record => self.record_command(c),
                Mode::Run => self.run_command(c),
                Mode::Profile => self.profile_command(c),
                Mode::Poi => self.poi_command(c),
            },
        }
        Action::Continue
    }

    /// Advances what is in progress by `steps` (run ticks or 0.1 s teleop steps).
    pub fn tick(&mut self, steps: u32) {
        match self.mode {
            Mode::Record if self.guided.is_driving() => self.guided_tick(steps),
            Mode::Record => self.record_tick(steps),
            Mode::Run => self.run_tick(steps),
            _ => {}
        }
    }

    /// How often the event loop should call [`tick`](Self::tick).
    pub fn step_rate(&self) -> StepRate {
        match self.mode {
            Mode::Record if self.guided.is_driving() => StepRate::AsFastAsPossible,
            Mode::Record if self.record.is_driving() => StepRate::PerSecond(record::TELEOP_RATE_HZ),
            Mode::Run if self.run.on_robot() && self.run.finished.is_none() => {
                SimSpeed::RealTime.rate()
            }
            Mode::Run if self.run.is_running() && self.run.finished.is_none() => {
                self.run.speed.rate()
            }
            _ => StepRate::Idle,
        }
    }

    fn home_command(&mut self, c: Command) {
        let n = self.catalog.entries.len();
        match c {
            Command::Up => self.home_selected = self.home_selected.saturating_sub(1),
            Command::Down => self.home_selected = (self.home_selected + 1).min(n.saturating_sub(1)),
            Command::Revalidate => self.revalidate(),
            Command::OpenMap => self.mode = Mode::Map,
            Command::OpenRecord => self.enter_record(),
            Command::OpenRun => self.enter_run(),
            Command::NewProfile => self.open_profile(None),
            Command::NewSite => self.open_new_site_form(),
            Command::EditPois => self.enter_poi_editor(None),
            Command::EditProfile | Command::Select => {
                let Some(e) = self.catalog.entries.get(self.home_selected) else {
                    return;
                };
                let path = e.path.clone();
                match e.kind {
                    EntryKind::Profile => self.open_profile(Some(&path)),
                    EntryKind::Mission if c == Command::Select => {
                        self.select_mission(&path);
                        self.mode = Mode::Map;
                    }
                    EntryKind::Site if c == Command::Select => self.mode = Mode::Map,
                    _ => self.status = "only profiles can be edited here".into(),
                }
            }
            _ => {}
        }
    }

    /// Validates everything again and reloads the site.
    pub fn revalidate(&mut self) {
        self.catalog = Catalog::load(&self.site_dir, &self.missions_dir);
        self.home_selected = self
            .home_selected
            .min(self.catalog.entries.len().saturating_sub(1));
        self.reload_site();
        let errors: usize = self
            .catalog
            .entries
            .iter()
            .map(home::CatalogEntry::errors)
            .sum();
        self.status = format!(
            "validated {} files: {errors} errors",
            self.catalog.entries.len()
        );
    }

    /// Highlights `mission`'s planned path on the map.
    pub fn select_mission(&mut self, mission: &Path) {
        match self.site.as_ref().map(|s| s.plan_for(mission)) {
            Some(Ok(path)) => self.planned = path,
            Some(Err(e)) => {
                self.planned.clear();
                self.status = e;
            }
            None => self.planned.clear(),
        }
        self.planned_mission = Some(mission.to_path_buf());
    }

    fn reload_site(&mut self) {
        match SiteData::load(&self.site_dir) {
            Ok(s) => self.site = Some(s),
            Err(e) => self.status = e,
        }
    }

    fn map_command(&mut self, c: Command) {
        match c {
            Command::PanLeft => self.view.pan(-1.0, 0.0),
            Command::PanRight => self.view.pan(1.0, 0.0),
            Command::PanUp => self.view.pan(0.0, 1.0),
            Command::PanDown => self.view.pan(0.0, -1.0),
            Command::ZoomIn => self.view.zoom(0.5),
            Command::ZoomOut => self.view.zoom(2.0),
            Command::Recentre => {
                if let Some(s) = &self.site {
                    self.view = MapView::fit(&s.map);
                }
            }
            Command::Follow => self.view.follow_robot = !self.view.follow_robot,
            Command::EditPois => self.enter_poi_editor(Some(self.view.centre)),
            Command::Back => self.mode = Mode::Home,
            _ => {}
        }
    }

    fn confirm_command(&mut self, c: Command) {
        let yes = c == Command::Yes;
        match self.popup.take() {
            Some(Popup::RecoverJournal) => self.answer_recovery(yes),
            Some(Popup::ConfirmReplace(_)) => self.answer_replace(yes),
            Some(Popup::ConfirmRemovePoi(name)) => self.answer_remove_poi(&name, yes),
            other => self.popup = other,
        }
    }

    fn text_command(&mut self, c: Command) {
        if let Some(Popup::NamePoi(text) | Popup::NewPoiName(text) | Popup::Via(text)) =
            &mut self.popup
        {
            match c {
                Command::Accept => {
                    let text = text.trim().to_string();
                    match self.popup.take() {
                        Some(Popup::NamePoi(_)) => {
                            self.record.end_name = (!text.is_empty()).then_some(text);
                        }
                        Some(Popup::NewPoiName(_)) if !text.is_empty() => {
                            self.add_poi_named(&text);
                        }
                        Some(Popup::Via(_)) => self.set_guided_via(text),
                        _ => {}
                    }
                }
                Command::Erase => {
                    text.pop();
                }
                _ => self.popup = None,
            }
            return;
        }
        if let Some(form) = &mut self.form {
            form.text_command(c);
        }
    }

    fn text_typed(&mut self, ch: char) {
        if let Some(Popup::NamePoi(text) | Popup::NewPoiName(text) | Popup::Via(text)) =
            &mut self.popup
        {
            text.push(ch);
        } else if let Some(form) = &mut self.form {
            form.typed(ch);
        }
    }

    fn open_profile(&mut self, path: Option<&Path>) {
        let robot = self
            .catalog
            .of_kind(EntryKind::Robot)
            .next()
            .map(|e| e.path.clone());
        let result = match path {
            Some(p) => ProfileForm::open(p, robot.as_deref()),
            None => Ok(ProfileForm::new_in(
                &self.missions_dir.join("profiles"),
                robot.as_deref(),
            )),
        };
        match result {
            Ok(f) => {
                self.form = Some(f);
                self.mode = Mode::Profile;
            }
            Err(e) => self.status = e,
        }
    }

    fn profile_command(&mut self, c: Command) {
        let Some(form) = &mut self.form else {
            self.mode = Mode::Home;
            return;
        };
        match c {
            Command::Back => {
                self.form = None;
                self.mode = Mode::Home;
            }
            Command::Save => match form.save() {
                Ok(path) => {
                    self.revalidate();
                    self.status = format!("wrote {}", self.catalog.shown(&path));
                }
                Err(e) => self.status = e,
            },
            c => form.command(c),
        }
    }
}

/// Shift with an arrow: the capital letter bound to the long cursor step
/// (the key table matches codes, and crossterm reports shift apart).
fn shifted(code: KeyCode) -> KeyCode {
    match code {
        KeyCode::Left => KeyCode::Char('H'),
        KeyCode::Right => KeyCode::Char('L'),
        KeyCode::Up => KeyCode::Char('K'),
        KeyCode::Down => KeyCode::Char('J'),
        other => other,
    }
}
