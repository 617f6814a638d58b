//! The append-only episode journal: one JSON line per finished episode, flushed to disk before the
//! next episode is recorded, so an interrupted run loses at most the episode being written.
//!
//! # Format (`cerebra.journal/1`)
//! The first line is a header `{"type": "header", "schema": "cerebra.journal/1", "config_hash",
//! "config", "shard"}`; every other line is `{"type": "episode", ...}` with an
//! [`crate::episode::EpisodeRecord`]. A torn last line (a kill during a write) is
//! dropped when the journal is reopened. Reopening with another configuration is refused, so results
//! of different settings never mix; episodes are keyed by (task, type, trial, seed) and a rerun skips
//! keys already present, except interrupted ones ([`crate::episode::Culprit::Infrastructure`]),
//! which it runs again (the later line of a key replaces the earlier one).

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::episode::{EpisodeKey, EpisodeRecord};

/// The journal schema tag.
pub const JOURNAL_SCHEMA: &str = "cerebra.journal/1";

/// A journal problem.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum JournalError {
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The journal.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A line is not a journal entry.
    #[error("{path}:{line}: {message}")]
    Corrupt {
        /// The journal.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The journal was written with another configuration.
    #[error(
        "{path}: written with configuration {found}, this run has {expected}; use another --journal or the same settings"
    )]
    ConfigMismatch {
        /// The journal.
        path: PathBuf,
        /// Hash in the journal.
        found: String,
        /// Hash of this run.
        expected: String,
    },
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
enum Line {
    Header {
        schema: String,
        config_hash: String,
        config: Value,
        #[serde(default)]
        shard: Option<String>,
    },
    Episode(Box<EpisodeRecord>),
}

/// The contents of a journal file.
#[derive(Debug, Clone)]
pub struct JournalContents {
    /// The config hash in the header.
    pub config_hash: String,
    /// The resolved configuration in the header.
    pub config: Value,
    /// Episodes by key (a later duplicate replaces an earlier one).
    pub episodes: BTreeMap<EpisodeKey, EpisodeRecord>,
    /// Whether a torn last line was dropped.
    pub torn_tail: bool,
}

/// Reads a journal.
///
/// # Errors
/// [`JournalError`] for I/O errors and corrupt lines other than a torn last line.
pub fn read(path: &Path) -> Result<JournalContents, JournalError> {
    let io = |e| JournalError::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let f = File::open(path).map_err(io)?;
    let lines: Vec<String> = BufReader::new(f)
        .lines()
        .collect::<Result<_, _>>()
        .map_err(io)?;
    let mut out = JournalContents {
        config_hash: String::new(),
        config: Value::Null,
        episodes: BTreeMap::new(),
        torn_tail: false,
    };
    let n = lines.len();
    for (i, l) in lines.iter().enumerate() {
        if l.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<Line>(l) {
            Ok(Line::Header {
                schema,
                config_hash,
                config,
                ..
            }) => {
                if schema != JOURNAL_SCHEMA {
                    return Err(JournalError::Corrupt {
                        path: path.to_path_buf(),
                        line: i + 1,
                        message: format!("schema '{schema}' is not '{JOURNAL_SCHEMA}'"),
                    });
                }
                out.config_hash = config_hash;
                out.config = config;
            }
            Ok(Line::Episode(r)) => {
                out.episodes.insert(r.key.clone(), *r);
            }
            Err(_) if i + 1 == n => out.torn_tail = true,
            Err(e) => {
                return Err(JournalError::Corrupt {
                    path: path.to_path_buf(),
                    line: i + 1,
                    message: e.to_string(),
                });
            }
        }
    }
    Ok(out)
}

/// An open journal for appending.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
}

impl Journal {
    /// Opens `path`, creating it with a header, or reopening it after checking the config hash.
    /// Returns the journal and the episodes already recorded.
    ///
    /// # Errors
    /// [`JournalError`] for I/O errors, corruption and a configuration mismatch.
    pub fn open(
        path: &Path,
        config_hash: &str,
        config: &Value,
        shard: Option<String>,
    ) -> Result<(Journal, BTreeMap<EpisodeKey, EpisodeRecord>), JournalError> {
        let io = |e| JournalError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let mut done = BTreeMap::new();
        let exists = path.is_file()
            && std::fs::metadata(path)
                .map(|m| m.len() > 0)
                .unwrap_or(false);
        if exists {
            let c = read(path)?;
            if c.config_hash != config_hash {
                return Err(JournalError::ConfigMismatch {
                    path: path.to_path_buf(),
                    found: c.config_hash,
                    expected: config_hash.to_string(),
                });
            }
            if c.torn_tail {
                // Cut the torn line so appends start on a fresh line.
                let text = std::fs::read_to_string(path).map_err(io)?;
                let keep = text.rfind('\n').map(|i| i + 1).unwrap_or(0);
                let f = OpenOptions::new().write(true).open(path).map_err(io)?;
                f.set_len(keep as u64).map_err(io)?;
                f.sync_all().map_err(io)?;
            }
            // Interrupted episodes (a policy server went away) measured nothing: run them again.
            done = c.episodes;
            done.retain(|_, r| r.culprit != Some(crate::episode::Culprit::Infrastructure));
        } else if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let mut file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io)?;
        if !exists {
            let h = Line::Header {
                schema: JOURNAL_SCHEMA.into(),
                config_hash: config_hash.into(),
                config: config.clone(),
                shard,
            };
            let mut s = serde_json::to_string(&h).map_err(|e| io(std::io::Error::other(e)))?;
            s.push('\n');
            file.write_all(s.as_bytes()).map_err(io)?;
            file.sync_data().map_err(io)?;
        }
        Ok((
            Journal {
                path: path.to_path_buf(),
                file: Mutex::new(file),
            },
            done,
        ))
    }

    /// Appends one episode and syncs it to disk.
    ///
    /// # Errors
    /// [`JournalError::Io`].
    pub fn append(&self, r: &EpisodeRecord) -> Result<(), JournalError> {
        let io = |e| JournalError::Io {
            path: self.path.clone(),
            source: e,
        };
        let mut s = serde_json::to_string(&Line::Episode(Box::new(r.clone())))
            .map_err(|e| io(std::io::Error::other(e)))?;
        s.push('\n');
        let mut f = self.file.lock().unwrap_or_else(|p| p.into_inner());
        f.write_all(s.as_bytes()).map_err(io)?;
        f.sync_data().map_err(io)
    }

    /// The path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
