//! The batch's JSON report (`lm validate --json`), the document that
//! `lm validate merge` joins: the batch it is part of, every run, the
//! groups and the summary.
//!
//! It holds no wall-clock figure: the same batch gives the same bytes, and
//! the merged shards of a batch the bytes of the whole.

use super::summary::{self, Group, Summary};
use super::{RunResult, Shard};
use serde::{Deserialize, Serialize};

/// The format's version, checked by merge.
pub const VERSION: u32 = 1;

/// What the batch is: the same for all of its shards.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BatchInfo {
    /// the programs (first file of each) as given
    pub files: Vec<String>,
    /// the cells as given
    pub cells: Vec<String>,
    /// seeds 1..=seeds
    pub seeds: u64,
    /// the part this report holds; None: the whole batch
    pub shard: Option<Shard>,
}

/// The report of a batch (or of a shard of it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BatchReport {
    pub lm_validate: u32,
    pub batch: BatchInfo,
    pub summary: Summary,
    pub groups: Vec<Group>,
    pub runs: Vec<RunResult>,
}

/// Why parts do not merge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("{part}: not a report of `lm validate --json`: {reason}")]
    Read { part: String, reason: String },
    #[error("{part}: format version {found}, this lm reads version {VERSION}")]
    Version { part: String, found: u32 },
    #[error("nothing to merge")]
    Empty,
    #[error("{part}: not a shard (a report of a whole batch has nothing to merge with)")]
    NotSharded { part: String },
    #[error("{part}: a part of another batch ({what} differ from {first}'s)")]
    OtherBatch {
        part: String,
        first: String,
        what: &'static str,
    },
    #[error("{part}: shard {shard} is given twice")]
    Twice { part: String, shard: Shard },
    #[error("shard {index}/{count} is missing")]
    Missing { index: u32, count: u32 },
}

impl BatchReport {
    /// The report of `runs` (in batch order).
    pub fn new(batch: BatchInfo, runs: Vec<RunResult>) -> BatchReport {
        BatchReport {
            lm_validate: VERSION,
            summary: summary::summary(&runs),
            groups: summary::groups(&batch.files, &batch.cells, &runs),
            batch,
            runs,
        }
    }

    /// The report as JSON text (ends with a newline).
    pub fn to_json(&self) -> String {
        // a non-finite figure is `null` in serde_json: never invalid JSON
        let mut s = serde_json::to_string_pretty(self)
            .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
        s.push('\n');
        s
    }

    /// Reads a part; `part` names it in errors.
    pub fn from_json(part: &str, text: &str) -> Result<BatchReport, MergeError> {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| MergeError::Read {
            part: part.to_string(),
            reason: e.to_string(),
        })?;
        match v.get("lm_validate").and_then(|n| n.as_u64()) {
            Some(n) if n == u64::from(VERSION) => {}
            Some(n) => {
                return Err(MergeError::Version {
                    part: part.to_string(),
                    found: n as u32,
                })
            }
            None => {
                return Err(MergeError::Read {
                    part: part.to_string(),
                    reason: "no `lm_validate` version".to_string(),
                })
            }
        }
        serde_json::from_value(v).map_err(|e| MergeError::Read {
            part: part.to_string(),
            reason: e.to_string(),
        })
    }

    /// The report the whole batch would have given, from all its shards
    /// (`parts`: each with its name for errors).
    pub fn merge(parts: Vec<(String, BatchReport)>) -> Result<BatchReport, MergeError> {
        let Some((first_name, first)) = parts.first() else {
            return Err(MergeError::Empty);
        };
        let count = match first.batch.shard {
            Some(s) => s.count,
            None => {
                return Err(MergeError::NotSharded {
                    part: first_name.clone(),
                })
            }
        };
        let mut seen = vec![false; count as usize];
        for (name, p) in &parts {
            let other = |what| MergeError::OtherBatch {
                part: name.clone(),
                first: first_name.clone(),
                what,
            };
            let Some(s) = p.batch.shard else {
                return Err(MergeError::NotSharded { part: name.clone() });
            };
            if p.batch.files != first.batch.files {
                return Err(other("the programs"));
            }
            if p.batch.cells != first.batch.cells {
                return Err(other("the cells"));
            }
            if p.batch.seeds != first.batch.seeds {
                return Err(other("the seeds"));
            }
            if s.count != count {
                return Err(other("the numbers of shards"));
            }
            let slot = &mut seen[s.index as usize - 1];
            if *slot {
                return Err(MergeError::Twice {
                    part: name.clone(),
                    shard: s,
                });
            }
            *slot = true;
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(MergeError::Missing {
                index: i as u32 + 1,
                count,
            });
        }
        let batch = BatchInfo {
            shard: None,
            ..first.batch.clone()
        };
        let place = |r: &RunResult| {
            (
                batch.files.iter().position(|f| *f == r.file),
                batch.cells.iter().position(|c| *c == r.cell),
                r.seed,
            )
        };
        let mut runs: Vec<RunResult> = parts.into_iter().flat_map(|(_, p)| p.runs).collect();
        runs.sort_by_key(place);
        Ok(BatchReport::new(batch, runs))
    }
}
