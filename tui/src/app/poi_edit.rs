//! The POI editor (docs/site-setup.md, "In the TUI"): POIs placed, moved,
//! named and removed with a cursor on the map. At the cursor the robot's
//! footprint and the user's room d0 behind it (the rectangles `check_poi`
//! covers) are drawn green where the check passes and red where it does not,
//! with the check's message in the status line. Every edit goes through
//! `crate::setup::poi`, the same checks and atomic write as `budde site poi`.

use super::home::EntryKind;
use super::keys::Command;
use super::map_view::{MapScene, MapView, Overlay};
use super::{App, Mode, Popup};
use crate::setup::poi::{
    self as setup_poi, DEFAULT_FOOTPRINT_M, Hints, SiteFiles, edges_of, poi_yaw_rad,
};
use budde_core::config::validate::poi::{PoiFit, PoiProblem, PoiRule, check_poi, checked_rects};
use budde_core::geom::{Vec2, wrap_angle};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Widget, Wrap};

/// One press of an arrow, m.
pub const CURSOR_STEP_M: f64 = 0.1;
/// One press with shift (or the capital letter), m.
pub const CURSOR_FAR_STEP_M: f64 = 1.0;
/// One press of `[` or `]`, degrees.
pub const YAW_STEP_DEG: f64 = 15.0;
/// At most this half width when the editor opens, m: a footprint must show.
const EDIT_VIEW_HALF_WIDTH_M: f64 = 5.0;

/// The POI editor's state.
#[derive(Debug, Clone)]
pub struct PoiEditor {
    pub cursor: Vec2,
    /// The heading the robot leaves along; `None`: any heading that fits
    /// (as `site poi add --at X,Y`, no yaw written).
    pub yaw_rad: Option<f64>,
    /// The POI selected with Tab.
    pub selected: Option<String>,
    /// The POI picked up with Enter: Enter again puts it down at the cursor.
    pub moving: Option<String>,
    pub rule: PoiRule,
    /// Where the footprint comes from, for the side panel.
    pub footprint_from: String,
    /// `check_poi` at the cursor.
    pub check: Result<PoiFit, PoiProblem>,
    /// The last edit's outcome, in full.
    pub message: String,
    files: SiteFiles,
}

impl PoiEditor {
    /// The heading drawn: the fixed one, else the one the check found, else 0.
    pub fn heading_rad(&self) -> f64 {
        match (&self.check, self.yaw_rad) {
            (_, Some(y)) => y,
            (Ok(fit), None) => fit.heading_rad,
            (Err(PoiProblem::UserRoom { heading_rad, .. }), None) => *heading_rad,
            (Err(_), None) => 0.0,
        }
    }

    /// The check's verdict in one line.
    pub fn check_message(&self) -> String {
        match &self.check {
            Ok(fit) => format!(
                "fits at ({:.2}, {:.2}) m: leaving along {:.0}°, the user stands at ({:.2}, {:.2}) m",
                self.cursor.x,
                self.cursor.y,
                fit.heading_rad.to_degrees(),
                fit.user_at.x,
                fit.user_at.y
            ),
            Err(p) => format!("does not fit: {p}"),
        }
    }

    /// The POI names, sorted.
    fn names(&self) -> Vec<String> {
        let mut n: Vec<String> = self
            .files
            .graph
            .poi_names()
            .map(|(n, _)| n.to_string())
            .collect();
        n.sort();
        n
    }

    fn recheck(&mut self) {
        self.check = check_poi(&self.files.map, self.cursor, self.yaw_rad, &self.rule);
    }
}

impl App {
    /// Opens the POI editor with the cursor at `at` (the site's centre if `None`).
    pub(super) fn enter_poi_editor(&mut self, at: Option<Vec2>) {
        let Some(site) = &self.site else {
            self.status = "no site loaded: create one (s) or fix its diagnostics".into();
            return;
        };
        let files = match setup_poi::load_site(&self.site_dir) {
            Ok(f) => f,
            Err(e) => {
                self.status = self.catalog.shown_message(&e.to_string());
                return;
            }
        };
        let d0_m = setup_poi::project_d0_m(&self.missions_dir.join("profiles"));
        let robot = self.catalog.of_kind(EntryKind::Robot).next();
        let default_rule = PoiRule {
            length_m: DEFAULT_FOOTPRINT_M.0,
            width_m: DEFAULT_FOOTPRINT_M.1,
            margin_m: files.site.route_margin_m,
            d0_m,
        };
        let (rule, footprint_from) = match robot {
            Some(r) => match setup_poi::robot_rule(&r.path, d0_m, &files) {
                Ok(rule) => (rule, format!("from robot {}", r.name)),
                Err(e) => (
                    default_rule,
                    format!("default ({} unreadable: {})", r.name, e.message),
                ),
            },
            None => (default_rule, "default (no robot file)".into()),
        };
        let cursor = at.unwrap_or_else(|| MapView::fit(&site.map).centre);
        self.view.centre = cursor;
        self.view.half_width_m = self.view.half_width_m.min(EDIT_VIEW_HALF_WIDTH_M);
        self.view.follow_robot = false;
        let mut editor = PoiEditor {
            cursor,
            yaw_rad: None,
            selected: None,
            moving: None,
            rule,
            footprint_from,
            check: Ok(PoiFit {
                heading_rad: 0.0,
                user_at: cursor,
            }),
            message: String::new(),
            files,
        };
        editor.recheck();
        self.status = editor.check_message();
        self.poi = Some(editor);
        self.mode = Mode::Poi;
    }

    pub(super) fn poi_command(&mut self, c: Command) {
        let Some(ed) = &mut self.poi else {
            self.mode = Mode::Home;
            return;
        };
        let step = |dx: f64, dy: f64| Vec2::new(dx, dy);
        let moved = match c {
            Command::CursorWest => Some(step(-CURSOR_STEP_M, 0.0)),
            Command::CursorEast => Some(step(CURSOR_STEP_M, 0.0)),
            Command::CursorNorth => Some(step(0.0, CURSOR_STEP_M)),
            Command::CursorSouth => Some(step(0.0, -CURSOR_STEP_M)),
            Command::CursorFarWest => Some(step(-CURSOR_FAR_STEP_M, 0.0)),
            Command::CursorFarEast => Some(step(CURSOR_FAR_STEP_M, 0.0)),
            Command::CursorFarNorth => Some(step(0.0, CURSOR_FAR_STEP_M)),
            Command::CursorFarSouth => Some(step(0.0, -CURSOR_FAR_STEP_M)),
            _ => None,
        };
        if let Some(d) = moved {
            // Rounded to the step so the cursor reads 12.50, not 12.4999….
            let to = ed.cursor + d;
            ed.cursor = Vec2::new(round_to(to.x, CURSOR_STEP_M), round_to(to.y, CURSOR_STEP_M));
            self.cursor_changed();
            return;
        }
        match c {
            Command::YawLeft | Command::YawRight => {
                let sign = if c == Command::YawLeft { 1.0 } else { -1.0 };
                let deg = ed.yaw_rad.map_or(0.0, |y| y.to_degrees()).round() + sign * YAW_STEP_DEG;
                ed.yaw_rad = Some(wrap_angle(deg.to_radians()));
                self.cursor_changed();
            }
            Command::AnyHeading => {
                ed.yaw_rad = match ed.yaw_rad {
                    Some(_) => None,
                    None => Some(ed.check.as_ref().map_or(0.0, |f| f.heading_rad)),
                };
                self.cursor_changed();
            }
            Command::NextPoi => {
                let names = ed.names();
                if names.is_empty() {
                    self.status = "the site has no POI yet: a adds one at the cursor".into();
                    return;
                }
                let at = ed
                    .selected
                    .as_ref()
                    .and_then(|s| names.iter().position(|n| n == s));
                let i = at.map_or(0, |i| (i + 1) % names.len());
                let name = names[i].clone();
                if let Some(node) = ed.files.graph.node_by_name(&name) {
                    ed.cursor = node.position;
                }
                ed.yaw_rad = poi_yaw_rad(&ed.files.graph, &name);
                ed.selected = Some(name);
                ed.moving = None;
                self.cursor_changed();
            }
            Command::PlacePoi if ed.moving.is_some() => self.put_down_poi(),
            Command::PlacePoi => self.pick_up_poi(),
            Command::AddPoi => match &ed.check {
                Ok(_) => self.popup = Some(Popup::NewPoiName(String::new())),
                Err(problem) => {
                    // The same refusal `site poi add` gives, with the nearest fit.
                    let e = setup_poi::refusal(
                        &ed.files,
                        &ed.rule,
                        "new",
                        ed.cursor,
                        ed.yaw_rad,
                        problem,
                        Hints::Tui,
                    );
                    ed.message = format!("not added: {problem}; {}", e.help);
                    self.status = ed.message.clone();
                }
            },
            Command::RemovePoi => match &ed.selected {
                Some(name) => self.popup = Some(Popup::ConfirmRemovePoi(name.clone())),
                None => self.status = "select a POI with Tab first".into(),
            },
            Command::ZoomIn => self.view.zoom(0.5),
            Command::ZoomOut => self.view.zoom(2.0),
            Command::Back if ed.moving.is_some() => {
                ed.moving = None;
                self.status = "not moved".into();
            }
            Command::Back => {
                self.poi = None;
                self.mode = Mode::Home;
            }
            _ => {}
        }
    }

    /// The check again at the cursor, its message in the status line; the view follows.
    fn cursor_changed(&mut self) {
        let Some(ed) = &mut self.poi else { return };
        ed.recheck();
        self.view.centre = ed.cursor;
        self.status = ed.check_message();
    }

    fn pick_up_poi(&mut self) {
        let Some(ed) = &mut self.poi else { return };
        let Some(name) = ed.selected.clone() else {
            self.status = "select a POI with Tab first".into();
            return;
        };
        // Refused up front as `site poi move` would refuse it when put down.
        let used = ed
            .files
            .graph
            .node_by_name(&name)
            .map(|n| edges_of(&ed.files.graph, n.id))
            .unwrap_or_default();
        if used.is_empty() {
            self.status =
                format!("moving `{name}`: move the cursor, Enter puts it down, Esc leaves it");
            ed.moving = Some(name);
        } else {
            ed.message = format!(
                "POI `{name}` is used by edges {}: it stays",
                used.join(", ")
            );
            self.status = ed.message.clone();
        }
    }

    fn put_down_poi(&mut self) {
        let Some(ed) = &mut self.poi else { return };
        let Some(name) = ed.moving.clone() else {
            return;
        };
        let result = setup_poi::move_poi(
            &ed.files,
            &ed.rule,
            &name,
            ed.cursor,
            ed.yaw_rad,
            Hints::Tui,
        );
        if result.is_ok() {
            ed.moving = None;
        }
        self.after_poi_edit(result);
    }

    /// Adds the POI named in the popup at the cursor.
    pub(super) fn add_poi_named(&mut self, name: &str) {
        let Some(ed) = &mut self.poi else { return };
        let result =
            setup_poi::add_poi(&ed.files, &ed.rule, name, ed.cursor, ed.yaw_rad, Hints::Tui);
        if result.is_ok() {
            ed.selected = Some(name.to_string());
        }
        self.after_poi_edit(result);
    }

    /// Removes the POI after the y of its question.
    pub(super) fn answer_remove_poi(&mut self, name: &str, yes: bool) {
        let Some(ed) = &mut self.poi else { return };
        if !yes {
            self.status = format!("`{name}` stays");
            return;
        }
        let result = setup_poi::remove_poi(&ed.files, name);
        if result.is_ok() {
            ed.selected = None;
        }
        self.after_poi_edit(result);
    }

    /// Shows an edit's outcome; after a write, reads the site again (the
    /// editor's files, the map's graph, the validation of the home screen).
    fn after_poi_edit(&mut self, result: Result<String, crate::setup::SetupError>) {
        let Some(ed) = &mut self.poi else { return };
        match result {
            Ok(done) => {
                match setup_poi::load_site(&self.site_dir) {
                    Ok(files) => ed.files = files,
                    Err(e) => ed.message = e.to_string(),
                }
                ed.recheck();
                ed.message = done;
                self.status = ed.message.clone();
                // The record screen's store holds the graph as it was.
                self.record.close_store();
                self.after_routes_changed();
            }
            Err(e) => {
                ed.message = format!("not written: {} ({})", e.message, e.help);
                self.status = ed.message.clone();
            }
        }
    }

    pub(super) fn render_poi(&self, area: Rect, buf: &mut Buffer) {
        let Some(ed) = &self.poi else { return };
        let [map_area, side] =
            Layout::horizontal([Constraint::Percentage(62), Constraint::Percentage(38)])
                .areas(area);
        let fits = ed.check.is_ok();
        let color = if fits { Color::Green } else { Color::Red };
        let (footprint, room) = checked_rects(ed.cursor, ed.heading_rad(), &ed.rule);
        let overlay = Overlay {
            outlines: vec![(footprint.to_vec(), color), (room.to_vec(), color)],
            ..Overlay::default()
        };
        MapScene {
            title: "POIs",
            view: &self.view,
            pyramid: self.site.as_ref().map(|s| &s.pyramid),
            graph: Some(&ed.files.graph),
            planned: &[],
            overlay: &overlay,
        }
        .render(map_area, buf);
        let heading = match ed.yaw_rad {
            Some(y) => format!("{:.0}° (fixed)", y.to_degrees()),
            None => format!("any (drawn {:.0}°)", ed.heading_rad().to_degrees()),
        };
        let used = |name: &str| {
            ed.files
                .graph
                .node_by_name(name)
                .map_or(0, |n| edges_of(&ed.files.graph, n.id).len())
        };
        let mut lines = vec![
            Line::from(format!("cursor  {:.2}, {:.2} m", ed.cursor.x, ed.cursor.y)),
            Line::from(format!("heading {heading}")),
            Line::from(format!(
                "robot   {:.2} × {:.2} m",
                ed.rule.length_m, ed.rule.width_m
            )),
            Line::from(format!("        {}", ed.footprint_from)),
            Line::from(format!(
                "d0      {:.2} m, margin {:.2}",
                ed.rule.d0_m, ed.rule.margin_m
            )),
            Line::styled(
                if fits {
                    "check   fits"
                } else {
                    "check   does not fit"
                },
                Style::new().fg(color),
            ),
            Line::from(match (&ed.moving, &ed.selected) {
                (Some(m), _) => format!("moving  {m}"),
                (None, Some(s)) => format!("POI     {s} ({} edges)", used(s)),
                (None, None) => "POI     (Tab selects)".to_string(),
            }),
            Line::raw(""),
        ];
        let names = ed.names();
        lines.push(Line::from(format!("POIs ({})", names.len())));
        for n in &names {
            let p = ed.files.graph.node_by_name(n).map(|x| x.position);
            let mark = if ed.selected.as_ref() == Some(n) {
                "▸"
            } else {
                " "
            };
            lines.push(Line::from(format!(
                "{mark}{n:<12} {}",
                p.map(|p| format!("{:.1}, {:.1}", p.x, p.y))
                    .unwrap_or_default()
            )));
        }
        if !ed.message.is_empty() {
            lines.push(Line::raw(""));
            lines.push(Line::from(self.catalog.shown_message(&ed.message)));
        }
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered().title(" place POIs "))
            .render(side, buf);
    }
}

/// `x` to the nearest multiple of `step` (a decimal one: 0.1 → divided by
/// 10, so 1.5 is written 1.5, not 1.5000000000000002).
fn round_to(x: f64, step: f64) -> f64 {
    (x / step).round() / step.recip()
}
