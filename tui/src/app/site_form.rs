//! The new-site form (docs/site-setup.md, "In the TUI"): the site folder, the
//! SLAM map's map_server YAML and an optional GNSS datum, then
//! `crate::setup::new_site::create_site`, the same code as `budde site new`;
//! the new site is loaded in its place. Relative paths are read from the
//! project root (the folder holding `missions/`), where `budde tui` runs.

use super::keys::Command;
use super::map_view::MapView;
use super::screen::centred;
use super::{App, Mode, Popup};
use crate::setup::new_site::create_site;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget, Wrap};
use std::path::{Path, PathBuf};

/// The form's fields, in order.
pub const FIELDS: [&str; 3] = ["site folder", "map YAML", "GNSS datum"];
const PLACEHOLDERS: [&str; 3] = [
    "maps/<name>",
    "the SLAM tool's map_server YAML",
    "optional: LAT,LON,H",
];

/// What has been typed into the form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NewSiteForm {
    pub fields: [String; 3],
    /// The field typed into.
    pub focus: usize,
    /// Why the last attempt failed (the form stays open).
    pub error: Option<String>,
}

impl NewSiteForm {
    /// An empty form with the site folder started in `maps_dir` (shown relative).
    pub fn new(maps_dir: &str) -> Self {
        Self {
            fields: [maps_dir.to_string(), String::new(), String::new()],
            focus: 0,
            error: None,
        }
    }
}

impl App {
    pub(super) fn open_new_site_form(&mut self) {
        // The folder the current site sits in, as the technician reads it.
        let maps = self
            .site_dir
            .parent()
            .map(|p| self.catalog.shown(&absolute_in(&self.catalog.root, p)))
            .filter(|p| !p.is_empty() && !p.starts_with('/'))
            .map_or_else(|| "maps/".to_string(), |p| format!("{p}/"));
        self.popup = Some(Popup::NewSite(NewSiteForm::new(&maps)));
    }

    pub(super) fn form_command(&mut self, c: Command) {
        let Some(Popup::NewSite(form)) = &mut self.popup else {
            return;
        };
        match c {
            Command::NextField => form.focus = (form.focus + 1) % FIELDS.len(),
            Command::PreviousField => form.focus = (form.focus + FIELDS.len() - 1) % FIELDS.len(),
            Command::Erase => {
                form.fields[form.focus].pop();
            }
            Command::Accept => self.create_site_from_form(),
            _ => self.popup = None,
        }
    }

    pub(super) fn form_typed(&mut self, ch: char) {
        if let Some(Popup::NewSite(form)) = &mut self.popup {
            form.fields[form.focus].push(ch);
        }
    }

    fn create_site_from_form(&mut self) {
        let Some(Popup::NewSite(form)) = &mut self.popup else {
            return;
        };
        let root = &self.catalog.root;
        let text = |i: usize| form.fields[i].trim().to_string();
        let (dir_text, map_text, datum) = (text(0), text(1), text(2));
        if map_text.is_empty() {
            form.error = Some("name the map YAML the SLAM tool saved".into());
            form.focus = 1;
            return;
        }
        let dir = absolute_in(root, Path::new(&dir_text));
        let map = absolute_in(root, Path::new(&map_text));
        let datum = (!datum.is_empty()).then_some(datum);
        match create_site(&dir, &map, datum.as_deref()) {
            Ok(site) => {
                self.popup = None;
                self.load_site_dir(&dir);
                self.status = format!(
                    "created site `{}` in {}: p places its POIs",
                    site.name,
                    self.catalog.shown(&dir)
                );
            }
            Err(e) => {
                form.error = Some(
                    self.catalog
                        .shown_message(&format!("{} (help: {})", e.message, e.help)),
                );
            }
        }
    }

    /// Works on the site in `dir` from now on: validation, map, launcher.
    pub(super) fn load_site_dir(&mut self, dir: &Path) {
        self.site_dir = dir.to_path_buf();
        self.launcher.set_site(dir);
        self.poi = None;
        self.planned.clear();
        self.planned_mission = None;
        self.site = None;
        self.revalidate();
        if let Some(s) = &self.site {
            self.view = MapView::fit(&s.map);
        }
        self.mode = Mode::Home;
        self.home_selected = 0;
    }

    pub(super) fn render_new_site_form(form: &NewSiteForm, area: Rect, buf: &mut Buffer) {
        let mut lines = Vec::new();
        for (i, label) in FIELDS.iter().enumerate() {
            let focused = i == form.focus;
            let value = &form.fields[i];
            let shown = if value.is_empty() && !focused {
                Span::styled(PLACEHOLDERS[i], Style::new().fg(Color::DarkGray))
            } else if focused {
                Span::styled(
                    format!("{value}▏"),
                    Style::new().add_modifier(Modifier::BOLD),
                )
            } else {
                Span::raw(value.clone())
            };
            lines.push(Line::from(vec![
                Span::styled(
                    format!("{}{label:<12} ", if focused { "▸" } else { " " }),
                    Style::new().fg(Color::Yellow),
                ),
                shown,
            ]));
        }
        lines.push(Line::raw(""));
        match &form.error {
            Some(e) => lines.push(Line::styled(e.clone(), Style::new().fg(Color::Red))),
            None => lines.push(Line::styled(
                "writes the map, a localization map, an empty route graph, world.toml and site.toml",
                Style::new().fg(Color::DarkGray),
            )),
        }
        let rect = centred(area, 72, 9);
        Clear.render(rect, buf);
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(
                Block::bordered()
                    .title(" new site from a SLAM map ")
                    .border_style(Style::new().fg(Color::Yellow)),
            )
            .render(rect, buf);
    }
}

/// `p` read from `root` when relative.
fn absolute_in(root: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        root.join(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_paths_are_read_from_the_root() {
        let root = Path::new("/project");
        assert_eq!(
            absolute_in(root, Path::new("maps/clinic")),
            PathBuf::from("/project/maps/clinic")
        );
        assert_eq!(
            absolute_in(root, Path::new("/x/y.yaml")),
            PathBuf::from("/x/y.yaml")
        );
    }

    #[test]
    fn the_form_starts_in_the_maps_folder() {
        let f = NewSiteForm::new("maps/");
        assert_eq!(f.fields[0], "maps/");
        assert_eq!(f.focus, 0);
    }
}
