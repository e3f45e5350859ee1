//! `budde validate [PATH...] [--json]`. Exit 0 valid (warnings
//! allowed), 1 invalid, 2 usage or I/O.

use crate::render::{render, shown, shown_message};
use budde_core::config::validate::validate_paths_with;
use budde_core::config::{Diagnostic, Source};
use budde_recorder::route::{RecorderError, TeleopScript};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Serialize)]
struct JsonDiagnostic<'a> {
    file: String,
    line: usize,
    column: usize,
    severity: budde_core::config::Severity,
    code: &'a str,
    message: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    help: Option<String>,
}

pub fn run(paths: Vec<PathBuf>, json: bool) -> ExitCode {
    let paths = if paths.is_empty() {
        vec![PathBuf::from("missions")]
    } else {
        paths
    };
    for p in &paths {
        if !p.exists() {
            eprintln!("error: {} does not exist", p.display());
            eprintln!("  help: run from the project root, or name files or folders to validate");
            return ExitCode::FAILURE;
        }
    }
    let report = validate_paths_with(&paths, &mut teleop_script);
    if json {
        let list: Vec<JsonDiagnostic<'_>> = report
            .diagnostics
            .iter()
            .map(|d| JsonDiagnostic {
                file: shown(&d.file).display().to_string(),
                line: d.line,
                column: d.column,
                severity: d.severity,
                code: &d.code,
                message: shown_message(&d.message),
                help: d.help.as_deref().map(shown_message),
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&list).unwrap_or_else(|_| "[]".into())
        );
    } else {
        for d in &report.diagnostics {
            eprintln!("{}", render(d));
        }
        print_gaps(&report.gaps);
        println!(
            "validated {} files: {} errors, {} warnings",
            report.files.len(),
            report.error_count(),
            report.warning_count()
        );
    }
    if report.error_count() > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Each edge's narrowest gap (the clearance rule of `docs/clearance.md`:
/// a gap under the site's margin is an error, reported above).
fn print_gaps(gaps: &[budde_core::config::validate::EdgeGapRow]) {
    let mut last: Option<&std::path::Path> = None;
    for g in gaps {
        if last != Some(g.routes.as_path()) {
            println!(
                "narrowest gap of each edge in {} (footprint {:.2} × {:.2} m; the rule: ≥ {:.2} m):",
                shown(&g.routes).display(),
                g.footprint_m.0,
                g.footprint_m.1,
                g.margin_m
            );
            last = Some(g.routes.as_path());
        }
        let what = match (g.gap.gap_m, g.gap.robot_at) {
            (None, _) => "the footprint touches a wall (see the error)".to_string(),
            (Some(m), None) => format!("≥ {m:.2} m"),
            (Some(m), Some(at)) => {
                let flag = if m < g.margin_m {
                    " (under the rule)"
                } else {
                    ""
                };
                format!("{m:.2} m{flag}, robot at ({:.2}, {:.2}) m", at.x, at.y)
            }
        };
        println!("  edge {} ({} → {}): {what}", g.edge_id, g.from, g.to);
    }
}

/// A teleop script (its `#:schema` line names `teleop.schema.json`) checked
/// as what it is: the recorder's own parser and rules.
fn teleop_script(src: &Source) -> Option<Vec<Diagnostic>> {
    let schema_line = src
        .text
        .lines()
        .find(|l| l.trim_start().starts_with("#:schema"))?;
    if !schema_line.contains("teleop.schema.json") {
        return None;
    }
    let found = match TeleopScript::parse(&src.text, &src.path.display().to_string()) {
        Ok(_) => Vec::new(),
        Err(RecorderError::Script {
            line,
            column,
            message,
            ..
        }) => vec![
            Diagnostic::error(&src.path, "teleop::invalid", message)
                .at_line_col(&src.text, line, column)
                .with_help("see schemas/teleop.schema.json for the script's fields"),
        ],
        Err(e) => vec![Diagnostic::error(
            &src.path,
            "teleop::invalid",
            e.to_string(),
        )],
    };
    Some(found)
}
