//! Human rendering of diagnostics with miette: file:line:col, a snippet with
//! the offending span labelled, the code and the hint.

use budde_core::config::{Diagnostic, Severity};
use miette::{LabeledSpan, MietteDiagnostic, NamedSource, Report};
use std::path::{Path, PathBuf};

/// A path as the user should see it: relative to the working folder if inside it.
pub fn shown(path: &Path) -> PathBuf {
    std::env::current_dir()
        .ok()
        .and_then(|cwd| path.strip_prefix(&cwd).ok().map(Path::to_path_buf))
        .unwrap_or_else(|| path.to_path_buf())
}

/// A message with the working folder's absolute prefix taken out of any path.
pub fn shown_message(message: &str) -> String {
    match std::env::current_dir() {
        Ok(cwd) => message.replace(&format!("{}/", cwd.display()), ""),
        Err(_) => message.to_string(),
    }
}

/// Renders one diagnostic as miette does, with the snippet from its file.
pub fn render(d: &Diagnostic) -> String {
    let file = shown(&d.file);
    let location = if d.line > 0 {
        format!("{}:{}:{}", file.display(), d.line, d.column)
    } else {
        file.display().to_string()
    };
    let mut md = MietteDiagnostic::new(format!("{location}: {}", shown_message(&d.message)))
        .with_code(d.code.clone())
        .with_severity(match d.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        });
    if let Some(h) = &d.help {
        md = md.with_help(h.clone());
    }
    let text = d.span.as_ref().and_then(|_| {
        budde_core::limits::read_to_string_bounded(&d.file, budde_core::limits::MAX_ROUTES_BYTES)
            .ok()
    });
    match (&d.span, text) {
        (Some(span), Some(text)) if span.start <= text.len() => {
            let len = span
                .end
                .saturating_sub(span.start)
                .min(text.len() - span.start);
            md = md.with_label(LabeledSpan::at(span.start..span.start + len, "here"));
            let report = Report::new(md)
                .with_source_code(NamedSource::new(file.display().to_string(), text));
            format!("{report:?}")
        }
        _ => format!("{:?}", Report::new(md)),
    }
}
