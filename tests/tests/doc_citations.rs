//! Citations in the repository's text sources point inside the repository:
//! the design and the style guide are `docs/` files, cited by section number
//! or heading, and no comment, test or document names a tracker's ticket
//! number instead of saying the thing itself.
//!
//! Every `*.rs`, `*.toml`, `*.md`, `*.sh`, `*.py` and `*.snap` file under
//! `core/`, `tui/`, `recorder/`, `tests/`, `missions/`, `maps/` and `docs/`,
//! and the top-level README and ARCHITECTURE files, is read (build output and
//! VCS folders skipped). Lines are joined with their comment markers removed,
//! so a citation wrapped over two comment lines is seen whole. The checks:
//!
//! 1. no citation of the old specification or style files outside the
//!    repository (the needles are built from pieces so this file passes);
//! 2. no ticket number: the word for a tracker ticket followed by a number
//!    (or `#` and a number), in any case;
//! 3. every `docs/<name>.md` names a file under `docs/`; a section cited
//!    after it with `§` and a number (and any `§` numbers chained on with
//!    commas, dashes or `+`) is a heading of that file whose text starts with
//!    the number followed by a space or `. `; a quoted heading cited after it
//!    is a heading of that file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use budde_tests::project_root;

/// Folders walked, relative to the project root.
const ROOTS: [&str; 7] = [
    "core", "tui", "recorder", "tests", "missions", "maps", "docs",
];
/// Single files read at the project root.
const TOP_FILES: [&str; 2] = ["README.md", "ARCHITECTURE.md"];
/// Extensions of the text sources.
const EXTENSIONS: [&str; 6] = ["rs", "toml", "md", "sh", "py", "snap"];

/// One text source: its path relative to the root and its lines joined.
struct Source {
    rel: String,
    lines: Vec<String>,
    joined: String,
    /// Byte offset in `joined` where each line's content starts.
    starts: Vec<usize>,
}

impl Source {
    fn new(rel: String, text: &str) -> Self {
        let lines: Vec<String> = text.lines().map(str::to_owned).collect();
        let mut joined = String::new();
        let mut starts = Vec::with_capacity(lines.len());
        for line in &lines {
            if !joined.is_empty() {
                joined.push(' ');
            }
            starts.push(joined.len());
            joined.push_str(strip_comment_marker(line));
        }
        Self {
            rel,
            lines,
            joined,
            starts,
        }
    }

    /// `path:line: text` for the line holding byte `offset` of `joined`.
    fn locate(&self, offset: usize, why: &str) -> String {
        let i = self
            .starts
            .partition_point(|&s| s <= offset)
            .saturating_sub(1);
        let text: String = self
            .lines
            .get(i)
            .map_or("", |l| l.trim())
            .chars()
            .take(120)
            .collect();
        format!("{}:{}: {why}: {text}", self.rel, i + 1)
    }
}

/// The line without its indentation and leading comment or list markers
/// (`//!`, `///`, `//`, `#`, `*`, `>`), so wrapped comments join as prose.
fn strip_comment_marker(line: &str) -> &str {
    line.trim()
        .trim_start_matches(['/', '!', '#', '*', '>'])
        .trim()
}

/// Every text source of the project, sorted by path.
fn sources() -> Vec<Source> {
    let root = project_root();
    let mut files = Vec::new();
    for dir in ROOTS {
        walk(&root.join(dir), &mut files);
    }
    for top in TOP_FILES {
        let p = root.join(top);
        if p.is_file() {
            files.push(p);
        }
    }
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            let rel = p
                .strip_prefix(&root)
                .unwrap_or(&p)
                .to_string_lossy()
                .replace('\\', "/");
            Source::new(rel, &String::from_utf8_lossy(&bytes))
        })
        .collect()
}

/// Text sources under `dir`, skipping build output and hidden folders (`.git`).
fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        let Ok(kind) = e.file_type() else { continue };
        if kind.is_dir() {
            if name != "target" && !name.starts_with('.') {
                walk(&p, out);
            }
        } else if kind.is_file()
            && p.extension()
                .is_some_and(|x| EXTENSIONS.iter().any(|want| x == *want))
        {
            out.push(p);
        }
    }
}

/// Fails with every offence, one `path:line` a line.
fn assert_none(what: &str, offences: &[String]) {
    assert!(
        offences.is_empty(),
        "{what} ({} found):\n{}",
        offences.len(),
        offences.join("\n")
    );
}

#[test]
fn no_citation_of_the_outside_specification() {
    let needles = [
        concat!("SP", "EC §"),
        concat!("SP", "EC.md"),
        concat!("ST", "YLE.md"),
        concat!("ST", "YLE \""),
    ];
    let mut offences = Vec::new();
    for src in sources() {
        for needle in needles {
            for (at, _) in src.joined.match_indices(needle) {
                offences.push(src.locate(at, &format!("`{needle}`")));
            }
        }
    }
    assert_none(
        "citations of files outside the repository: cite the design and style files under docs/ instead",
        &offences,
    );
}

#[test]
fn no_ticket_numbers() {
    let mut offences = Vec::new();
    for src in sources() {
        for at in ticket_numbers(&src.joined) {
            offences.push(src.locate(at, "ticket number"));
        }
    }
    assert_none(
        "ticket numbers in the sources: say what the behaviour is, or which docs/ file documents it",
        &offences,
    );
}

/// Offsets of the word `issue` (any case, `issues` too, not inside another
/// word such as `tissue`) followed by a number or `#` and a number.
fn ticket_numbers(text: &str) -> Vec<usize> {
    let lower = text.to_ascii_lowercase();
    let word = "issue";
    let mut found = Vec::new();
    for (at, _) in lower.match_indices(word) {
        let before = lower[..at].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let mut rest = &lower[at + word.len()..];
        rest = rest.strip_prefix('s').unwrap_or(rest);
        let spaced = rest.trim_start();
        let hashed = spaced.strip_prefix('#').map_or(spaced, str::trim_start);
        if hashed.starts_with(|c: char| c.is_ascii_digit()) {
            found.push(at);
        }
    }
    found
}

/// One `docs/<name>.md` mention with what it cites in the file.
struct Citation {
    offset: usize,
    path: String,
    sections: Vec<String>,
    title: Option<String>,
}

/// Every `docs/<name>.md` mention of `text` (not part of a longer path).
fn citations(text: &str) -> Vec<Citation> {
    let is_path_char = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/');
    let mut out = Vec::new();
    for (at, _) in text.match_indices("docs/") {
        if text[..at].chars().next_back().is_some_and(is_path_char) {
            continue;
        }
        let run_len = text[at..]
            .find(|c: char| !is_path_char(c))
            .unwrap_or(text.len() - at);
        // A full stop after the path ends the sentence, not the path.
        let path = text[at..at + run_len].trim_end_matches('.');
        if !path.ends_with(".md") {
            continue;
        }
        let ticked = text[at + path.len()..].trim_start_matches('`');
        let mut rest = ticked.trim_start();
        // A quote right after the path closes a string; a title is spaced off.
        let mut titled = rest.len() < ticked.len();
        let mut sections = Vec::new();
        let mut title = None;
        if let Some(after) = rest.strip_prefix('§') {
            rest = after.trim_start();
            titled = true;
            while let Some((n, after)) = section_number(rest) {
                sections.push(n.to_owned());
                let next = after.trim_start_matches([' ', ',', '–', '-', '+']);
                match next.strip_prefix('§') {
                    Some(more) if section_number(more.trim_start()).is_some() => {
                        rest = more.trim_start();
                    }
                    _ => break,
                }
            }
        }
        if sections.is_empty() && titled {
            title = quoted(rest).map(str::to_owned);
        }
        out.push(Citation {
            offset: at,
            path: path.to_owned(),
            sections,
            title,
        });
    }
    out
}

/// A section number such as `4`, `4.7` or `4.14` at the start of `s`, and
/// what follows it.
fn section_number(s: &str) -> Option<(&str, &str)> {
    let digits = |t: &str| t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let mut end = digits(s);
    if end == 0 {
        return None;
    }
    while s[end..].starts_with('.') && s[end + 1..].starts_with(|c: char| c.is_ascii_digit()) {
        end += 1 + digits(&s[end + 1..]);
    }
    Some((&s[..end], &s[end..]))
}

/// The text between double quotes at the start of `s`, if it is quoted.
fn quoted(s: &str) -> Option<&str> {
    let inner = s.strip_prefix('"')?;
    let end = inner.find('"')?;
    // A heading is short; a longer run between quotes is code, not a title.
    (1..=60).contains(&end).then(|| &inner[..end])
}

/// The headings of a markdown text, outside fenced code, without the `#`s.
fn headings(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fenced = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with("```") || t.starts_with("~~~") {
            fenced = !fenced;
            continue;
        }
        if fenced || line.len() - t.len() > 3 {
            continue;
        }
        let hashes = t.len() - t.trim_start_matches('#').len();
        if hashes == 0 || hashes > 6 {
            continue;
        }
        let rest = &t[hashes..];
        if rest.is_empty() || rest.starts_with([' ', '\t']) {
            out.push(rest.trim().to_owned());
        }
    }
    out
}

/// Whether a heading's text starts with section number `n` (`4` matches
/// "4. The onboard stack", not "4.1 Longitudinal model").
fn heading_has_number(heading: &str, n: &str) -> bool {
    heading.strip_prefix(n).is_some_and(|rest| {
        rest.is_empty() || rest.starts_with([' ', '\t']) || rest == "." || rest.starts_with(". ")
    })
}

/// Whether a heading is titled `title`, with or without its section number.
fn heading_has_title(heading: &str, title: &str) -> bool {
    let unnumbered = heading
        .trim_start_matches(|c: char| c.is_ascii_digit() || c == '.')
        .trim_start();
    [heading, unnumbered].iter().any(|h| {
        h.strip_prefix(title)
            .is_some_and(|rest| !rest.starts_with(|c: char| c.is_alphanumeric()))
    })
}

#[test]
fn docs_citations_name_existing_files_and_sections() {
    let root = project_root();
    // Headings of each cited docs file; None when it does not exist.
    let mut docs: BTreeMap<String, Option<Vec<String>>> = BTreeMap::new();
    let mut offences = Vec::new();
    for src in sources() {
        for c in citations(&src.joined) {
            let heads = docs.entry(c.path.clone()).or_insert_with(|| {
                if c.path.split('/').any(|part| part == "..") {
                    return None;
                }
                std::fs::read_to_string(root.join(&c.path))
                    .ok()
                    .map(|text| headings(&text))
            });
            let Some(heads) = heads else {
                offences.push(src.locate(c.offset, &format!("{} does not exist", c.path)));
                continue;
            };
            for n in &c.sections {
                if !heads.iter().any(|h| heading_has_number(h, n)) {
                    offences.push(src.locate(c.offset, &format!("{} has no heading §{n}", c.path)));
                }
            }
            if let Some(title) = &c.title
                && !heads.iter().any(|h| heading_has_title(h, title))
            {
                offences
                    .push(src.locate(c.offset, &format!("{} has no heading \"{title}\"", c.path)));
            }
        }
    }
    assert_none("citations of docs/ files that do not resolve", &offences);
}

#[test]
fn the_parsers_read_what_they_are_meant_to() {
    let cite = |s: &str| {
        citations(s)
            .into_iter()
            .map(|c| (c.path, c.sections, c.title))
            .collect::<Vec<_>>()
    };
    let v = |xs: &[&str]| xs.iter().map(|x| (*x).to_owned()).collect::<Vec<_>>();
    let d = concat!("docs/", "x.md");
    assert_eq!(
        cite(&format!("({d} §4.11–§4.13), {d} §3, §6; {d} §4.14: 1.0.")),
        vec![
            (d.to_owned(), v(&["4.11", "4.13"]), None),
            (d.to_owned(), v(&["3", "6"]), None),
            (d.to_owned(), v(&["4.14"]), None),
        ]
    );
    assert_eq!(
        cite(&format!("see {d}. And `{d}` \"TUI\", {d} § \"Measured\"")),
        vec![
            (d.to_owned(), vec![], None),
            (d.to_owned(), vec![], Some("TUI".to_owned())),
            (d.to_owned(), vec![], Some("Measured".to_owned())),
        ]
    );
    assert!(cite(&format!("a/{d} and docs/*.md and docs/x.mdx")).is_empty());
    assert_eq!(
        cite(&format!("open(\"{d}\", \"w\")")),
        vec![(d.to_owned(), vec![], None)]
    );

    let joined = Source::new(String::new(), "//! obstacles (see\n//! §4.10 there)").joined;
    assert_eq!(joined, "obstacles (see §4.10 there)");

    let word = "issue";
    for hit in [
        format!("{word} 4"),
        format!("({word}s 13/14)"),
        format!("I{} #587", &word[1..]),
    ] {
        assert_eq!(ticket_numbers(&hit).len(), 1, "{hit}");
    }
    for miss in [
        format!("t{word} 4"),
        format!("{word}s: 3"),
        format!("{word}r 2"),
    ] {
        assert!(ticket_numbers(&miss).is_empty(), "{miss}");
    }

    assert!(heading_has_number("4. The onboard stack", "4"));
    assert!(heading_has_number("4.7 Localization", "4.7"));
    assert!(!heading_has_number("4.1 Longitudinal model", "4"));
    assert!(!heading_has_number("4.14 Defaults", "4.1"));
    assert!(heading_has_title("TUI", "TUI"));
    assert!(heading_has_title(
        "4.7 Localization *(paper)*",
        "Localization"
    ));
    assert!(!heading_has_title("TUIs", "TUI"));
}
