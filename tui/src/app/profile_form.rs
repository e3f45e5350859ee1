//! The profile form (docs/design.md §3 "Profiles", §4.14): create or edit a guidance
//! profile field by field, validated as you type with the same checks as
//! `budde validate` (parse with [`Source`], [`check_profile`], and against
//! the robot when there is one), written with `toml_edit` into the existing
//! document so comments and layout are kept.

use super::home::{Catalog, diagnostic_lines_for_text};
use super::keys::Command;
use budde_core::config::validate::Validator;
use budde_core::config::validate::limits::{check_profile, check_profile_against_robot};
use budde_core::config::{Diagnostic, Profile, Robot, Source};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget, Wrap};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml_edit::{DocumentMut, Item, Value};

/// One field of [`Profile`] as the form shows it.
#[derive(Debug, Clone, Copy)]
pub struct FieldSpec {
    pub key: &'static str,
    pub unit: &'static str,
    /// Written as a TOML string (else parsed as a TOML value, e.g. a number).
    pub is_text: bool,
    pub hint: &'static str,
}

const fn f(key: &'static str, unit: &'static str, is_text: bool, hint: &'static str) -> FieldSpec {
    FieldSpec {
        key,
        unit,
        is_text,
        hint,
    }
}

/// The fields, in the order of [`Profile`].
pub const FIELDS: [FieldSpec; 9] = [
    f("name", "", true, "the profile's name"),
    f("vision", "", true, "blind or low-vision"),
    f("d0_m", "m", false, "robot–user distance kept"),
    f("force_ref_n", "N", false, "handle pull reference"),
    f("speed_cap_mps", "m/s", false, "top guiding speed"),
    f("curve_force_change_n", "N", false, "pull change in curves"),
    f("low_speed_start_s", "s", false, "low-speed start phase"),
    f("cue_verbosity", "", true, "minimal, normal or verbose"),
    f("language", "", true, "cue language, e.g. en"),
];

/// A new profile starts from the blind defaults (docs/design.md §4.14).
const TEMPLATE: &str = r#"#:schema ../../schemas/profile.schema.json
# A guidance profile (docs/design.md §3 "Profiles"), started from the blind defaults.
name = "new-profile"
vision = "blind"            # blind or low-vision
d0_m = 1.5                  # robot–user distance along the path
force_ref_n = 5.0           # ≈ 0.5 kgf on the handle
speed_cap_mps = 1.2
curve_force_change_n = -1.0 # lighter pull in curves
low_speed_start_s = 3.0
cue_verbosity = "normal"    # minimal, normal or verbose
language = "en"
"#;

/// The form's state.
#[derive(Debug, Clone)]
pub struct ProfileForm {
    /// The file written (for a new profile: its folder joined with the name at save).
    pub path: PathBuf,
    pub is_new: bool,
    pub selected: usize,
    /// The text of the field being edited.
    pub editing: Option<String>,
    /// Findings on the document as it would be written now.
    pub diagnostics: Vec<Diagnostic>,
    doc: DocumentMut,
    robot: Option<Arc<Robot>>,
}

fn load_robot(robot: Option<&Path>) -> Option<Arc<Robot>> {
    robot.and_then(|p| Validator::default().robot(p))
}

impl ProfileForm {
    /// Opens an existing profile.
    pub fn open(path: &Path, robot: Option<&Path>) -> Result<Self, String> {
        let text =
            budde_core::limits::read_to_string_bounded(path, budde_core::limits::MAX_CONFIG_BYTES)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let doc: DocumentMut = text.parse().map_err(|e| {
            format!(
                "{} is not valid TOML, fix it in an editor first: {e}",
                path.display()
            )
        })?;
        let mut form = Self {
            path: path.to_path_buf(),
            is_new: false,
            selected: 0,
            editing: None,
            diagnostics: Vec::new(),
            doc,
            robot: load_robot(robot),
        };
        form.validate();
        Ok(form)
    }

    /// A new profile to be written in `dir`.
    pub fn new_in(dir: &Path, robot: Option<&Path>) -> Self {
        // The template is a constant known to parse (tested); an empty
        // document is the harmless fallback.
        let doc = TEMPLATE.parse().unwrap_or_default();
        let mut form = Self {
            path: dir.join("new-profile.toml"),
            is_new: true,
            selected: 0,
            editing: None,
            diagnostics: Vec::new(),
            doc,
            robot: load_robot(robot),
        };
        form.validate();
        form
    }

    pub fn is_editing(&self) -> bool {
        self.editing.is_some()
    }

    /// The field's value as the technician types it (strings without quotes).
    pub fn value_text(&self, key: &str) -> String {
        match self.doc.get(key).and_then(Item::as_value) {
            Some(Value::String(s)) => s.value().clone(),
            Some(v) => v.clone().decorated("", "").to_string(),
            None => String::new(),
        }
    }

    pub fn command(&mut self, c: Command) {
        match c {
            Command::Up => self.selected = self.selected.saturating_sub(1),
            Command::Down => self.selected = (self.selected + 1).min(FIELDS.len() - 1),
            Command::Select => self.editing = Some(self.value_text(FIELDS[self.selected].key)),
            _ => {}
        }
    }

    /// Enter, Backspace and Esc while a field is edited.
    pub fn text_command(&mut self, c: Command) {
        match c {
            Command::Accept => {
                self.doc = self.candidate();
                self.editing = None;
            }
            Command::Erase => {
                if let Some(t) = &mut self.editing {
                    t.pop();
                }
            }
            _ => self.editing = None,
        }
        self.validate();
    }

    pub fn typed(&mut self, ch: char) {
        if let Some(t) = &mut self.editing {
            t.push(ch);
        }
        self.validate();
    }

    /// The document with the field being edited set to its text.
    fn candidate(&self) -> DocumentMut {
        let mut doc = self.doc.clone();
        let (Some(text), Some(spec)) = (&self.editing, FIELDS.get(self.selected)) else {
            return doc;
        };
        let new = if spec.is_text {
            Value::from(text.as_str())
        } else {
            // A number parses as one; anything else is written as a string,
            // which validation then reports as the wrong type.
            text.trim()
                .parse::<Value>()
                .unwrap_or_else(|_| Value::from(text.as_str()))
        };
        set_keeping_comments(&mut doc, spec.key, new);
        doc
    }

    /// Runs the validator's profile checks on what would be written.
    pub fn validate(&mut self) {
        let src = Source {
            path: self.path.clone(),
            text: self.candidate().to_string(),
        };
        let mut out = Vec::new();
        match src.parse::<Profile>() {
            Ok(p) => {
                check_profile(&src, &p, &mut out);
                if let Some(r) = &self.robot {
                    check_profile_against_robot(&src, &p, r, &mut out);
                }
            }
            Err(d) => out.push(d),
        }
        self.diagnostics = out;
    }

    pub fn error_count(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.is_error()).count()
    }

    /// The text that would be written.
    pub fn text(&self) -> String {
        self.candidate().to_string()
    }

    /// Writes the profile; refuses while it has errors, and never overwrites
    /// another profile with a new one.
    pub fn save(&mut self) -> Result<PathBuf, String> {
        self.validate();
        if self.error_count() > 0 {
            return Err(format!(
                "not written: {} errors to fix first",
                self.error_count()
            ));
        }
        if self.is_new {
            let name = self.value_text("name");
            let dir = self
                .path
                .parent()
                .map_or_else(PathBuf::new, Path::to_path_buf);
            let path = dir.join(format!("{name}.toml"));
            if path.exists() {
                return Err(format!("not written: {} exists already", path.display()));
            }
            self.path = path;
        }
        if let Some(dir) = self.path.parent() {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
        budde_core::atomic_write::write_atomic(&self.path, self.text().as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", self.path.display()))?;
        self.is_new = false;
        Ok(self.path.clone())
    }

    /// Draws the form: the fields with units, then the findings.
    pub fn render(&self, catalog: &Catalog, area: Rect, buf: &mut Buffer) {
        let [fields_area, diag_area] = Layout::vertical([
            Constraint::Length(FIELDS.len() as u16 + 2),
            Constraint::Min(3),
        ])
        .areas(area);
        let lines: Vec<Line<'_>> = FIELDS
            .iter()
            .enumerate()
            .map(|(i, spec)| {
                let editing = (i == self.selected)
                    .then_some(self.editing.as_ref())
                    .flatten();
                let value = editing.map_or_else(|| self.value_text(spec.key), |t| format!("{t}▏"));
                let style = match (i == self.selected, editing.is_some()) {
                    (true, true) => Style::new().fg(Color::Black).bg(Color::Yellow),
                    (true, false) => Style::new().add_modifier(Modifier::REVERSED),
                    _ => Style::new(),
                };
                Line::from(vec![
                    Span::raw(if i == self.selected { "▸ " } else { "  " }),
                    Span::raw(format!("{:<21}", spec.key)),
                    Span::styled(format!("{value:<12}"), style),
                    Span::styled(format!(" {:<4}", spec.unit), Style::new().fg(Color::Cyan)),
                    Span::styled(format!(" {}", spec.hint), Style::new().fg(Color::DarkGray)),
                ])
            })
            .collect();
        let title = format!(
            " profile {}{} ",
            catalog.shown(&self.path),
            if self.is_new { " (new)" } else { "" }
        );
        Paragraph::new(lines)
            .block(Block::bordered().title(title))
            .render(fields_area, buf);
        let text = self.text();
        let mut diag: Vec<Line<'static>> = Vec::new();
        if self.diagnostics.is_empty() {
            diag.push(Line::styled("valid", Style::new().fg(Color::Green)));
        }
        for d in &self.diagnostics {
            diag.extend(diagnostic_lines_for_text(catalog, d, &text));
        }
        Paragraph::new(diag)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(format!(" validation: {} errors ", self.error_count())))
            .render(diag_area, buf);
    }
}

/// Replaces a key's value but keeps the comment after it and the spacing
/// before it (toml_edit keeps them in the value's decor).
fn set_keeping_comments(doc: &mut DocumentMut, key: &str, new: Value) {
    match doc.get_mut(key).and_then(Item::as_value_mut) {
        Some(v) => {
            let decor = v.decor().clone();
            *v = new;
            *v.decor_mut() = decor;
        }
        None => {
            doc[key] = Item::Value(new);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn template_is_a_valid_profile() {
        let form = ProfileForm::new_in(Path::new("profiles"), None);
        assert!(form.diagnostics.is_empty(), "{:?}", form.diagnostics);
        assert_eq!(form.value_text("d0_m"), "1.5");
        assert_eq!(form.value_text("vision"), "blind");
    }

    #[test]
    fn editing_keeps_comments_and_reports_errors() {
        let mut form = ProfileForm::new_in(Path::new("profiles"), None);
        form.selected = 2; // d0_m
        form.command(Command::Select);
        form.editing = Some(String::new());
        for ch in "-2".chars() {
            form.typed(ch);
        }
        assert!(
            form.diagnostics
                .iter()
                .any(|d| d.code == "value::not-positive" && d.line == 5),
            "{:?}",
            form.diagnostics
        );
        form.text_command(Command::Erase);
        form.text_command(Command::Erase);
        for ch in "2.25".chars() {
            form.typed(ch);
        }
        form.text_command(Command::Accept);
        assert!(form.diagnostics.is_empty(), "{:?}", form.diagnostics);
        assert!(
            form.text()
                .contains("d0_m = 2.25                  # robot–user distance along the path"),
            "{}",
            form.text()
        );
        // A word where a number belongs is the framework's type error.
        form.selected = 3;
        form.editing = Some("lots".into());
        form.validate();
        assert_eq!(form.error_count(), 1, "{:?}", form.diagnostics);
    }
}
