//! The home screen (docs/design.md §3 "Every file is validated…"): the site, missions,
//! profiles and robots of the `maps/` and `missions/` trees with their
//! validation status, and the selected file's diagnostics as
//! `file:line:col code message`, the offending line and the help.

use budde_core::config::paths::normalise;
use budde_core::config::validate::{robot_files, toml_files, validate_paths};
use budde_core::config::{Diagnostic, Severity};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, List, ListItem, ListState, Paragraph, StatefulWidget, Widget, Wrap};
use std::path::{Path, PathBuf};

/// What a listed file is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum EntryKind {
    Site,
    Mission,
    Profile,
    Robot,
    /// Files named by others (maps, routes, worlds) outside the site folder.
    Other,
}

impl EntryKind {
    fn tag(self) -> &'static str {
        match self {
            EntryKind::Site => "site",
            EntryKind::Mission => "mission",
            EntryKind::Profile => "profile",
            EntryKind::Robot => "robot",
            EntryKind::Other => "other",
        }
    }
}

/// One listed file and what validation found in it (and, for the site, in
/// the files of its folder).
#[derive(Debug, Clone)]
pub struct CatalogEntry {
    pub kind: EntryKind,
    pub name: String,
    pub path: PathBuf,
    pub diagnostics: Vec<Diagnostic>,
}

impl CatalogEntry {
    pub fn errors(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.is_error()).count()
    }

    pub fn warnings(&self) -> usize {
        self.diagnostics.len() - self.errors()
    }

    /// The status in at most 11 cells for the list: `✓`, `2 err`, `1 err 3 warn`.
    pub fn short_status(&self) -> String {
        match (self.errors(), self.warnings()) {
            (0, 0) => "✓".into(),
            (e, 0) => format!("{e} err"),
            (0, w) => format!("{w} warn"),
            (e, w) => format!("{e} err {w} warn"),
        }
    }

    /// `✓`, `2 errors`, `1 warning`, `1 error, 2 warnings`.
    pub fn status(&self) -> String {
        let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
        match (self.errors(), self.warnings()) {
            (0, 0) => "✓".into(),
            (e, 0) => plural(e, "error"),
            (0, w) => plural(w, "warning"),
            (e, w) => format!("{}, {}", plural(e, "error"), plural(w, "warning")),
        }
    }
}

/// The listed files, in a fixed order: site, missions, profiles, robots.
#[derive(Debug, Clone, Default)]
pub struct Catalog {
    pub entries: Vec<CatalogEntry>,
    /// Paths are shown relative to this folder (the project root).
    pub root: PathBuf,
}

impl Catalog {
    /// Lists and validates the site folder and the missions tree.
    pub fn load(site_dir: &Path, missions_dir: &Path) -> Catalog {
        let site_dir = absolute(site_dir);
        let missions_dir = absolute(missions_dir);
        let root = missions_dir
            .parent()
            .map_or_else(|| missions_dir.clone(), Path::to_path_buf);
        let mut entries = Vec::new();
        let site_file = site_dir.join("site.toml");
        entries.push(entry(EntryKind::Site, &site_file));
        for (kind, sub) in [
            (EntryKind::Mission, "sites"),
            (EntryKind::Profile, "profiles"),
            (EntryKind::Robot, "robots"),
        ] {
            let dir = missions_dir.join(sub);
            // Hardware files sit beside the robots: not robots themselves.
            let files = if kind == EntryKind::Robot {
                robot_files(&dir)
            } else {
                toml_files(&dir)
            };
            for f in files {
                entries.push(entry(kind, &f));
            }
        }
        let report = validate_paths(&[site_file, missions_dir.clone()]);
        let mut other = entry(EntryKind::Other, &root.join("(other files)"));
        for d in report.diagnostics {
            let file = normalise(&d.file);
            if let Some(e) = entries.iter_mut().find(|e| e.path == file) {
                e.diagnostics.push(d);
            } else if file.starts_with(&site_dir) {
                entries[0].diagnostics.push(d);
            } else {
                other.diagnostics.push(d);
            }
        }
        if !other.diagnostics.is_empty() {
            entries.push(other);
        }
        Catalog { entries, root }
    }

    pub fn of_kind(&self, kind: EntryKind) -> impl Iterator<Item = &CatalogEntry> {
        self.entries.iter().filter(move |e| e.kind == kind)
    }

    /// A path as the technician should read it: relative to the project root.
    pub fn shown(&self, path: &Path) -> String {
        path.strip_prefix(&self.root)
            .unwrap_or(path)
            .display()
            .to_string()
    }

    /// A message with the root's absolute prefix taken out of any path in it.
    pub fn shown_message(&self, message: &str) -> String {
        message.replace(&format!("{}/", self.root.display()), "")
    }
}

fn entry(kind: EntryKind, path: &Path) -> CatalogEntry {
    let name = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let name = if kind == EntryKind::Site {
        path.parent()
            .and_then(Path::file_name)
            .map_or(name, |s| s.to_string_lossy().into_owned())
    } else {
        name
    };
    CatalogEntry {
        kind,
        name,
        path: normalise(path),
        diagnostics: Vec::new(),
    }
}

fn absolute(p: &Path) -> PathBuf {
    if p.is_absolute() {
        normalise(p)
    } else {
        std::env::current_dir().map_or_else(|_| p.to_path_buf(), |c| normalise(&c.join(p)))
    }
}

/// The lines that show one diagnostic, with the offending line read from its file.
pub fn diagnostic_lines(catalog: &Catalog, d: &Diagnostic) -> Vec<Line<'static>> {
    let text =
        budde_core::limits::read_to_string_bounded(&d.file, budde_core::limits::MAX_ROUTES_BYTES)
            .unwrap_or_default();
    diagnostic_lines_for_text(catalog, d, &text)
}

/// The lines that show one diagnostic: location and code, message, the
/// offending line of `text` with a caret under the column, and the help.
pub fn diagnostic_lines_for_text(
    catalog: &Catalog,
    d: &Diagnostic,
    text: &str,
) -> Vec<Line<'static>> {
    let colour = match d.severity {
        Severity::Error => Color::Red,
        Severity::Warning => Color::Yellow,
    };
    let location = if d.line > 0 {
        format!("{}:{}:{}", catalog.shown(&d.file), d.line, d.column)
    } else {
        catalog.shown(&d.file)
    };
    let mut lines = vec![
        Line::from(vec![
            Span::styled(location, Style::new().add_modifier(Modifier::BOLD)),
            Span::raw(" "),
            Span::styled(d.code.clone(), Style::new().fg(colour)),
        ]),
        Line::from(format!("  {}", catalog.shown_message(&d.message))),
    ];
    if let Some(snippet) = d.line.checked_sub(1).and_then(|i| text.lines().nth(i)) {
        let gutter = d.line.to_string();
        lines.push(Line::styled(
            format!("  {gutter} │ {snippet}"),
            Style::new().fg(Color::Gray),
        ));
        let pad = " ".repeat(gutter.len());
        let caret = " ".repeat(d.column.saturating_sub(1));
        lines.push(Line::styled(
            format!("  {pad} │ {caret}^"),
            Style::new().fg(colour),
        ));
    }
    if let Some(h) = &d.help {
        lines.push(Line::styled(
            format!("  help: {}", catalog.shown_message(h)),
            Style::new().fg(Color::Cyan),
        ));
    }
    lines.push(Line::raw(""));
    lines
}

/// Draws the home screen.
pub fn render_home(catalog: &Catalog, selected: usize, area: Rect, buf: &mut Buffer) {
    let [list_area, detail_area] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(area);
    let items: Vec<ListItem<'_>> = catalog
        .entries
        .iter()
        .map(|e| {
            let colour = if e.errors() > 0 {
                Color::Red
            } else if e.warnings() > 0 {
                Color::Yellow
            } else {
                Color::Green
            };
            ListItem::new(Line::from(vec![
                Span::styled(format!("{:<6}", e.short_status()), Style::new().fg(colour)),
                Span::styled(
                    format!("{:<8}", e.kind.tag()),
                    Style::new().fg(Color::DarkGray),
                ),
                Span::raw(e.name.clone()),
            ]))
        })
        .collect();
    let mut state = ListState::default().with_selected(Some(selected));
    StatefulWidget::render(
        List::new(items)
            .block(Block::bordered().title(" files "))
            .highlight_style(Style::new().add_modifier(Modifier::REVERSED))
            .highlight_symbol("▸ "),
        list_area,
        buf,
        &mut state,
    );
    let Some(e) = catalog.entries.get(selected) else {
        return;
    };
    let mut lines = vec![Line::from(format!(
        "{} — {}",
        catalog.shown(&e.path),
        e.status()
    ))];
    lines.push(Line::raw(""));
    if e.diagnostics.is_empty() {
        lines.push(Line::styled(
            "no findings: the file is valid",
            Style::new().fg(Color::Green),
        ));
    }
    for d in &e.diagnostics {
        lines.extend(diagnostic_lines(catalog, d));
    }
    Paragraph::new(lines)
        .wrap(Wrap { trim: false })
        .block(Block::bordered().title(" diagnostics "))
        .render(detail_area, buf);
}
