//! Drawing the whole screen: a title line, the mode's screen, the status
//! line and the key bar (from the key table), with the `?` help overlay and
//! popups drawn over it after `Clear`.

use super::keys::{self, KeyBinding};
use super::map_view::{MapScene, Overlay};
use super::{App, Mode, Popup};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget, Wrap};

/// A rectangle of at most `width × height` centred in `area`.
pub fn centred(area: Rect, width: u16, height: u16) -> Rect {
    let w = width.min(area.width);
    let h = height.min(area.height);
    Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    )
}

/// The key bar for the live bindings, packed into rows of `width` cells
/// (a binding never splits across rows).
pub fn key_bar_lines(bindings: &[&KeyBinding], width: u16) -> Vec<Line<'static>> {
    let width = usize::from(width.max(1));
    let mut rows: Vec<Vec<Span<'static>>> = vec![Vec::new()];
    let mut used = 0;
    for b in bindings {
        let key = Span::styled(b.label, Style::new().fg(Color::Black).bg(Color::Gray));
        let text = Span::raw(format!(" {}  ", b.short));
        let w = key.width() + text.width();
        if used > 0 && used + w > width {
            rows.push(Vec::new());
            used = 0;
        }
        used += w;
        if let Some(row) = rows.last_mut() {
            row.push(key);
            row.push(text);
        }
    }
    rows.into_iter().map(Line::from).collect()
}

impl App {
    fn title(&self) -> String {
        let site = self.site.as_ref().map_or("no site", |s| s.name.as_str());
        let screen = match self.mode {
            Mode::Home => "home",
            Mode::Map => "map",
            Mode::Record => "record",
            Mode::Run => "run",
            Mode::Profile => "profile",
            Mode::Poi => "POIs",
        };
        format!(" BUDD-e · site {site} · {screen}")
    }

    fn render_help(&self, area: Rect, buf: &mut Buffer) {
        let scopes = self.scopes();
        let mut lines = Vec::new();
        for s in &scopes {
            lines.push(Line::styled(
                s.title(),
                Style::new().add_modifier(Modifier::BOLD),
            ));
            for b in keys::bindings_of(&[*s]) {
                lines.push(Line::from(vec![
                    Span::styled(format!("  {:<10}", b.label), Style::new().fg(Color::Yellow)),
                    Span::raw(b.description),
                ]));
            }
        }
        let height = lines.len() as u16 + 2;
        let popup = centred(area, 76, height);
        Clear.render(popup, buf);
        Paragraph::new(lines)
            .block(Block::bordered().title(" help (? closes) "))
            .render(popup, buf);
    }

    fn render_popup(&self, popup: &Popup, area: Rect, buf: &mut Buffer) {
        let text_input = |text: &str| {
            vec![
                Line::from(format!("{text}▏")),
                Line::styled(
                    "Enter accepts, Esc cancels",
                    Style::new().fg(Color::DarkGray),
                ),
            ]
        };
        let (title, lines): (&str, Vec<Line<'_>>) = match popup {
            Popup::NewSite(form) => {
                App::render_new_site_form(form, area, buf);
                return;
            }
            Popup::NewPoiName(text) => (" name the new POI ", text_input(text)),
            Popup::Via(text) => (" waypoints: X,Y;X,Y in metres ", text_input(text)),
            Popup::ConfirmRemovePoi(name) => (
                " remove POI? ",
                vec![Line::from(format!(
                    "Remove POI `{name}` from the route graph? (y/n)"
                ))],
            ),
            Popup::NamePoi(text) => (" name the end POI ", text_input(text)),
            Popup::RecoverJournal => (
                " cut-off recording found ",
                vec![
                    Line::from("A recording was cut off before it was saved."),
                    Line::from("Recover it and go on driving? (y/n)"),
                ],
            ),
            Popup::ConfirmReplace(diffs) => {
                let mut l = vec![Line::from("This recording replaces existing edges:")];
                l.extend(diffs.iter().map(|d| Line::from(format!("  {d}"))));
                l.push(Line::from("Save it and replace them? (y/n)"));
                (" replace edges? ", l)
            }
        };
        let height = lines.len() as u16 + 2;
        let rect = centred(area, 64, height);
        Clear.render(rect, buf);
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(
                Block::bordered()
                    .title(title)
                    .border_style(Style::new().fg(Color::Yellow)),
            )
            .render(rect, buf);
    }

    fn render_map_mode(&self, area: Rect, buf: &mut Buffer) {
        let overlay = Overlay::default();
        let title = self
            .planned_mission
            .as_ref()
            .and_then(|p| p.file_stem())
            .map_or_else(
                || "site map".to_string(),
                |s| format!("map · {}", s.to_string_lossy()),
            );
        MapScene {
            title: &title,
            view: &self.view,
            pyramid: self.site.as_ref().map(|s| &s.pyramid),
            graph: self.site.as_ref().map(|s| &s.graph),
            planned: &self.planned,
            overlay: &overlay,
        }
        .render(area, buf);
    }
}

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let bindings = keys::bindings_of(&self.scopes());
        let bar = key_bar_lines(&bindings, area.width);
        let bar_height = (bar.len() as u16).clamp(1, 3);
        let [title, body, status, bar_area] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Min(3),
            Constraint::Length(1),
            Constraint::Length(bar_height),
        ])
        .areas(area);
        Line::styled(self.title(), Style::new().add_modifier(Modifier::BOLD)).render(title, buf);
        match self.mode {
            Mode::Home => super::home::render_home(&self.catalog, self.home_selected, body, buf),
            Mode::Map => self.render_map_mode(body, buf),
            Mode::Record => self.render_record(body, buf),
            Mode::Run => self.render_run(body, buf),
            Mode::Profile => {
                if let Some(form) = &self.form {
                    form.render(&self.catalog, body, buf);
                }
            }
            Mode::Poi => self.render_poi(body, buf),
        }
        Line::styled(self.status.clone(), Style::new().fg(Color::Cyan)).render(status, buf);
        Paragraph::new(bar).render(bar_area, buf);
        if let Some(p) = &self.popup {
            self.render_popup(p, body, buf);
        }
        if self.show_help {
            self.render_help(area, buf);
        }
    }
}
