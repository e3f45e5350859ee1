//! The crash journal of a recording: every accepted pose, cue
//! and environment change is appended to `<routes>.journal` as one JSON line
//! and flushed, so a recording cut off mid-way (process killed, robot
//! rebooted) can be replayed into the same edge.
//!
//! Lines are flushed to the operating system, not fsynced: that survives a
//! killed process, not a power cut (an fsync per pose at 10 Hz would wear an
//! SD card; a simplification worth revisiting on the robot).

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use budde_core::planning::routes::{CueKind, Environment};
use serde::{Deserialize, Serialize};

use super::{RecorderError, RecorderParams, StartPoint};

/// Journal format version, in the header line.
pub const JOURNAL_VERSION: u32 = 1;

/// `routes.geojson` → `routes.geojson.journal`.
pub fn journal_path_for(graph_path: &Path) -> PathBuf {
    with_suffix(graph_path, "journal")
}

/// `routes.geojson.journal` → `routes.geojson` (`None` if the name does not end in `.journal`).
pub fn graph_path_for(journal_path: &Path) -> Option<PathBuf> {
    let name = journal_path.file_name()?.to_str()?;
    let stem = name.strip_suffix(".journal")?;
    (!stem.is_empty()).then(|| journal_path.with_file_name(stem))
}

pub(crate) fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "routes".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!("{name}.{suffix}"))
}

/// One journal line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum JournalRecord {
    Header {
        version: u32,
        params: RecorderParams,
        start: StartPoint,
    },
    /// Numbers as decimal strings: serde_json's default parser may be one ulp
    /// off, Rust's `f64` parse is exact, and recovery must rebuild the same edge.
    Pose {
        #[serde(with = "exact_f64")]
        t_s: f64,
        #[serde(with = "exact_f64")]
        x_m: f64,
        #[serde(with = "exact_f64")]
        y_m: f64,
        #[serde(with = "exact_f64")]
        yaw_rad: f64,
        #[serde(with = "exact_f64")]
        quality: f64,
    },
    Cue {
        kind: CueKind,
        text: Option<String>,
    },
    Environment(Environment),
}

/// Appends records to the journal, one flushed JSON line each.
#[derive(Debug)]
pub struct JournalWriter {
    path: PathBuf,
    file: File,
}

impl JournalWriter {
    /// Creates a new journal; fails if one exists (it holds a recording to recover).
    pub fn create(path: &Path, header: &JournalRecord) -> Result<Self, RecorderError> {
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|e| RecorderError::io(path, "create journal", &e))?;
        let mut writer = Self {
            path: path.to_owned(),
            file,
        };
        writer.append(header)?;
        Ok(writer)
    }

    /// Reopens a recovered journal, cut to its last complete line.
    fn reopen(path: &Path, valid_len: u64) -> Result<Self, RecorderError> {
        let file = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| RecorderError::io(path, "reopen journal", &e))?;
        file.set_len(valid_len)
            .map_err(|e| RecorderError::io(path, "truncate journal", &e))?;
        let mut writer = Self {
            path: path.to_owned(),
            file,
        };
        // Append after the kept lines.
        std::io::Seek::seek(&mut writer.file, std::io::SeekFrom::End(0))
            .map_err(|e| RecorderError::io(path, "seek journal", &e))?;
        Ok(writer)
    }

    pub fn append(&mut self, record: &JournalRecord) -> Result<(), RecorderError> {
        let mut line = serde_json::to_string(record).map_err(|e| RecorderError::BadFile {
            path: self.path.display().to_string(),
            line: 0,
            message: e.to_string(),
        })?;
        line.push('\n');
        // One write per line, so a kill leaves at most one partial last line.
        self.file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| RecorderError::io(&self.path, "append to journal", &e))
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// A journal read back: its header and the records after it.
#[derive(Debug)]
pub struct ReadJournal {
    pub params: RecorderParams,
    pub start: StartPoint,
    pub records: Vec<JournalRecord>,
    /// Set when a partial last line (a kill mid-write) was dropped.
    pub dropped_partial_line: bool,
    /// Writer positioned after the last complete line.
    pub writer: JournalWriter,
}

/// Reads a journal; `None` if there is none. A partial last line is dropped;
/// a bad line before the last one is an error (the file was damaged, not cut).
pub fn read_journal(path: &Path) -> Result<Option<ReadJournal>, RecorderError> {
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(RecorderError::io(path, "open journal", &e)),
    };
    let bad = |line: usize, message: String| RecorderError::BadFile {
        path: path.display().to_string(),
        line,
        message,
    };
    let mut lines = Vec::new();
    let mut reader = BufReader::new(file);
    loop {
        let mut buf = Vec::new();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| RecorderError::io(path, "read journal", &e))?;
        if n == 0 {
            break;
        }
        lines.push(buf);
    }
    let mut records = Vec::new();
    let mut valid_len = 0u64;
    let mut dropped_partial_line = false;
    let count = lines.len();
    for (i, raw) in lines.iter().enumerate() {
        let is_last = i + 1 == count;
        let complete = raw.ends_with(b"\n");
        let parsed = std::str::from_utf8(raw)
            .map_err(|e| e.to_string())
            .and_then(|s| {
                serde_json::from_str::<JournalRecord>(s.trim_end()).map_err(|e| e.to_string())
            });
        match parsed {
            Ok(record) if complete || !is_last => {
                records.push(record);
                valid_len += raw.len() as u64;
            }
            // A last line without its newline was cut mid-write, even if it parses.
            Ok(_) => dropped_partial_line = true,
            Err(_) if is_last => dropped_partial_line = true,
            Err(message) => return Err(bad(i + 1, message)),
        }
    }
    let mut records = records.into_iter();
    let Some(JournalRecord::Header {
        version,
        params,
        start,
    }) = records.next()
    else {
        return Err(bad(1, "expected a header line".into()));
    };
    if version != JOURNAL_VERSION {
        return Err(bad(
            1,
            format!("journal version {version}, expected {JOURNAL_VERSION}"),
        ));
    }
    let records: Vec<JournalRecord> = records.collect();
    if let Some(i) = records
        .iter()
        .position(|r| matches!(r, JournalRecord::Header { .. }))
    {
        return Err(bad(i + 2, "a second header line".into()));
    }
    let writer = JournalWriter::reopen(path, valid_len)?;
    Ok(Some(ReadJournal {
        params,
        start,
        records,
        dropped_partial_line,
        writer,
    }))
}

/// `f64` as its shortest round-trip decimal string (Rust's `Display`), parsed back exactly.
mod exact_f64 {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(v)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}
