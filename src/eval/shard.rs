//! Where one machine is not enough: `inhand eval --shard I/N` runs the I-th of N disjoint parts
//! of the evaluation's run list, and `inhand eval merge DIR...` combines the parts into the reports
//! one unsharded evaluation writes (issue 17, item 6).
//!
//! Every shard draws the same tasks (they depend on the scenarios and `--task-seed` only) and
//! takes the runs whose index in the run list is I − 1 modulo N, so the parts are disjoint and
//! together cover the list. Each part's folder holds its `runs.json` and a `shard.json`: the
//! evaluation's parameters and which part it is. The merge draws the tasks again from those
//! parameters, checks that the parts are of one evaluation and cover every run exactly once,
//! reads the runs back in the list's order and writes the same `summary.md`, `runs.json`,
//! `success_vs_slip.png` and JSON summary.

use super::{EvalHeader, Lab, RunSpec};
use crate::session::PlanOn;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The name of the part's description in its output folder.
pub const SHARD_FILE: &str = "shard.json";

/// Part `index` (from 1) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// From 1 to `count`.
    pub index: usize,
    /// How many parts.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// `I/N` with 1 ≤ I ≤ N.
    fn from_str(text: &str) -> std::result::Result<Self, String> {
        let parsed = text.split_once('/').and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
        match parsed {
            Some((index, count)) if (1..=count).contains(&index) => Ok(Self { index, count }),
            _ => Err(format!("--shard {text:?} is not I/N with 1 <= I <= N (e.g. 2/8)")),
        }
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// Whether the run at `position` of the run list is this part's.
    pub fn owns(&self, position: usize) -> bool {
        position % self.count == self.index - 1
    }

    /// This part's runs of the list, in its order.
    pub fn select(&self, specs: &[RunSpec]) -> Vec<RunSpec> {
        specs.iter().enumerate().filter(|(i, _)| self.owns(*i)).map(|(_, s)| s.clone()).collect()
    }
}

/// `shard.json`: everything the merge needs to draw the tasks again and to check the parts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardManifest {
    /// Of this file's layout.
    pub schema_version: u32,
    /// Which part.
    pub shard: Shard,
    /// The folder of scenarios, as given to `--scenarios`.
    pub scenarios: PathBuf,
    /// `--tasks`.
    pub tasks: usize,
    /// `--seeds`.
    pub seeds: u64,
    /// `--slips`, sorted, without repeats.
    pub slips: Vec<f64>,
    /// `--task-seed`.
    pub task_seed: u64,
    /// `--max-pushes`.
    pub max_pushes: usize,
    /// `--plan-on`: `perceived` or `model`.
    pub plan_on: PlanOn,
    /// `--lab`: `realistic` or `ideal` (manifests written before the option read as realistic).
    #[serde(default)]
    pub lab: Lab,
    /// `--tasks-from`, when the tasks were not drawn.
    #[serde(default)]
    pub tasks_from: Option<PathBuf>,
    /// Runs in the whole list.
    pub total_runs: usize,
    /// Whether this part was stopped before all its runs were made.
    pub interrupted: bool,
}

impl ShardManifest {
    /// The manifest of part `shard` of the evaluation `header` over `scenarios`.
    pub fn new(shard: Shard, scenarios: &Path, header: &EvalHeader, total_runs: usize) -> Self {
        Self {
            schema_version: 1,
            shard,
            scenarios: scenarios.to_path_buf(),
            tasks: header.tasks,
            seeds: header.seeds,
            slips: header.slips.clone(),
            task_seed: header.task_seed,
            max_pushes: header.max_pushes,
            plan_on: header.plan_on,
            lab: header.lab,
            tasks_from: header.tasks_from.clone(),
            total_runs,
            interrupted: header.interrupted,
        }
    }

    /// Writes `DIR/shard.json`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = dir.join(SHARD_FILE);
        let text = serde_json::to_string_pretty(self).map_err(|e| Error::file(&path, format!("cannot encode: {e}")))?;
        std::fs::write(&path, text + "\n").map_err(|e| Error::io(&path, e))
    }

    /// Reads `DIR/shard.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join(SHARD_FILE);
        let text = crate::files::read_text(&path, crate::files::MAX_REPORT_BYTES, "a shard description")?;
        let manifest: Self = serde_json::from_str(&text).map_err(|e| Error::file(&path, format!("not a shard description: {e}")))?;
        if manifest.schema_version != 1 {
            return Err(Error::file(&path, format!("shard schema_version {} (this inhand reads 1)", manifest.schema_version)));
        }
        Ok(manifest)
    }

    /// The header of the whole evaluation (`interrupted` as given).
    pub fn header(&self, interrupted: bool) -> EvalHeader {
        EvalHeader {
            tasks: self.tasks,
            seeds: self.seeds,
            slips: self.slips.clone(),
            task_seed: self.task_seed,
            max_pushes: self.max_pushes,
            plan_on: self.plan_on,
            lab: self.lab,
            interrupted,
            shard: None,
            tasks_from: self.tasks_from.clone(),
        }
    }

    /// Whether `other` is a part of the same evaluation.
    pub fn same_evaluation(&self, other: &Self) -> bool {
        let key = |m: &Self| {
            let parameters = (m.scenarios.clone(), m.tasks, m.seeds, m.slips.clone(), m.task_seed, m.max_pushes, m.plan_on, m.lab);
            (parameters, m.tasks_from.clone(), m.total_runs, m.shard.count)
        };
        key(self) == key(other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_split_the_run_list_into_disjoint_parts_that_cover_it() {
        assert_eq!("2/8".parse::<Shard>(), Ok(Shard { index: 2, count: 8 }));
        for bad in ["0/4", "5/4", "1/0", "1", "a/b", "-1/3", "1/2/3"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        let count = 3;
        let mut owners = vec![0; 10];
        for index in 1..=count {
            for (position, owner) in owners.iter_mut().enumerate() {
                if (Shard { index, count }).owns(position) {
                    *owner += 1;
                }
            }
        }
        assert!(owners.iter().all(|&n| n == 1), "{owners:?}");
    }
}
