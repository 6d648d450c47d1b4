//! What a batch's runs add up to: per (program, cell) and in all.

use super::{FailureKind, RunResult};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Smallest, median and largest of a set of durations [s].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    pub min: f64,
    pub median: f64,
    pub max: f64,
}

impl Spread {
    /// None for an empty set.
    pub fn of(values: &[f64]) -> Option<Spread> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        Some(Spread {
            min: v[0],
            median,
            max: v[n - 1],
        })
    }
}

/// The runs of one program in one cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Group {
    pub file: String,
    pub cell: String,
    pub passed: u32,
    pub failed: u32,
    /// the failing run of the smallest seed
    pub first_failure: Option<FirstFailure>,
    /// the smallest clearance of any run [mm]
    pub worst_clearance_mm: Option<f64>,
    /// the durations of the runs that ran (not those that did not compile)
    pub cycle_s: Option<Spread>,
    pub max_joint_speed_ratio: f64,
    pub max_joint_acc_ratio: f64,
    pub max_joint_torque_ratio: Option<f64>,
}

/// A group's first failure: its seed and the failure in the JUnit form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FirstFailure {
    pub seed: u64,
    pub reason: String,
}

/// The whole batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub runs: u32,
    pub passed: u32,
    pub failed: u32,
    /// failures by kind (every kind, 0 included)
    pub by_kind: BTreeMap<FailureKind, u32>,
}

/// The groups of `runs` (which are in batch order), in the order of
/// `files` then `cells`; a pair with no run (another shard's) is left out.
pub fn groups(files: &[String], cells: &[String], runs: &[RunResult]) -> Vec<Group> {
    let mut out = Vec::new();
    for f in files {
        for c in cells {
            let mine: Vec<&RunResult> = runs
                .iter()
                .filter(|r| &r.file == f && &r.cell == c)
                .collect();
            if mine.is_empty() {
                continue;
            }
            let ran = |r: &&&RunResult| {
                !matches!(
                    r.outcome.failure.as_ref().map(|f| f.kind),
                    Some(FailureKind::Compile | FailureKind::Panic)
                )
            };
            let durations: Vec<f64> = mine
                .iter()
                .filter(ran)
                .map(|r| r.outcome.duration_s)
                .collect();
            let first_failure = mine
                .iter()
                .filter_map(|r| r.outcome.failure.as_ref().map(|f| (r.seed, f)))
                .min_by_key(|(seed, _)| *seed)
                .map(|(seed, f)| FirstFailure {
                    seed,
                    reason: f.to_string(),
                });
            let passed = mine.iter().filter(|r| r.outcome.passed()).count() as u32;
            out.push(Group {
                file: f.clone(),
                cell: c.clone(),
                passed,
                failed: mine.len() as u32 - passed,
                first_failure,
                worst_clearance_mm: mine
                    .iter()
                    .filter_map(|r| r.outcome.clearance_mm)
                    .reduce(f64::min),
                cycle_s: Spread::of(&durations),
                max_joint_speed_ratio: mine
                    .iter()
                    .map(|r| r.outcome.max_joint_speed_ratio)
                    .fold(0.0, f64::max),
                max_joint_acc_ratio: mine
                    .iter()
                    .map(|r| r.outcome.max_joint_acc_ratio)
                    .fold(0.0, f64::max),
                max_joint_torque_ratio: mine
                    .iter()
                    .filter_map(|r| r.outcome.max_joint_torque_ratio)
                    .reduce(f64::max),
            });
        }
    }
    out
}

pub fn summary(runs: &[RunResult]) -> Summary {
    let mut by_kind: BTreeMap<FailureKind, u32> =
        FailureKind::ALL.iter().map(|&k| (k, 0)).collect();
    for r in runs {
        if let Some(f) = &r.outcome.failure {
            *by_kind.entry(f.kind).or_insert(0) += 1;
        }
    }
    let passed = runs.iter().filter(|r| r.outcome.passed()).count() as u32;
    Summary {
        runs: runs.len() as u32,
        passed,
        failed: runs.len() as u32 - passed,
        by_kind,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_of_odd_and_even_sets() {
        assert_eq!(Spread::of(&[]), None);
        let s = Spread::of(&[3.0, 1.0, 2.0]).unwrap();
        assert_eq!((s.min, s.median, s.max), (1.0, 2.0, 3.0));
        let s = Spread::of(&[4.0, 1.0, 2.0, 3.0]).unwrap();
        assert_eq!((s.min, s.median, s.max), (1.0, 2.5, 4.0));
    }
}
