//! `inhand eval compare BASE OTHER [BASE OTHER ...]`: two evaluations of the same tasks and seeds
//! (the second run with `--tasks-from` the first's folder) compared run by run. A change is
//! judged by the paired difference of the success rates: pairs that agree carry no information,
//! so the interval comes from the discordant pairs (the paired-proportions interval of Newcombe
//! 1998, Wald form), far narrower than two independent rates' would be. Several pairs of folders
//! (evaluations of different task draws, `--task-seed`) pool their runs into one comparison,
//! each run paired only within its own pair of folders.

use super::{FailureCause, Mode};
use crate::record::Verdict;
use crate::{Error, Result};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Identifies a run in both evaluations: object, task, slip (as written), seed.
type PairKey = (String, u64, String, u64);

/// How a run ended, as `runs.json` says: reached the goal, or failed for a cause.
type RunEnd = Option<FailureCause>;

/// A run reached in one evaluation only, and why it failed in the other.
#[derive(Debug, Clone, PartialEq)]
pub struct ChangedRun {
    /// `object task T slip S seed N` (with the other folder first, when several are pooled).
    pub run: String,
    /// The failure in the evaluation that did not reach it.
    pub failure: FailureCause,
}

/// The paired comparison of one mode's runs.
#[derive(Debug, Clone, PartialEq)]
pub struct PairedModes {
    /// The loop mode (`closed_loop` or `open_loop`).
    pub mode: &'static str,
    /// Runs present in both evaluations.
    pub pairs: usize,
    /// Successes in the base and in the other evaluation, over the pairs.
    pub successes: (usize, usize),
    /// Pairs reached only in the base, and only in the other.
    pub discordant: (usize, usize),
    /// The runs reached only in the base, with the other's failure.
    pub lost: Vec<ChangedRun>,
    /// The runs reached only in the other, with the base's failure.
    pub gained: Vec<ChangedRun>,
    /// The same counts per object.
    pub by_object: BTreeMap<String, ObjectPairs>,
}

/// One object's pairs of a mode.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ObjectPairs {
    /// Runs of the object present in both evaluations.
    pub pairs: usize,
    /// Successes in the base and in the other evaluation.
    pub successes: (usize, usize),
    /// Pairs reached only in the base, and only in the other.
    pub discordant: (usize, usize),
}

impl ObjectPairs {
    /// One more pair: whether the base and the other reached the goal.
    fn add(&mut self, base: bool, other: bool) {
        self.pairs += 1;
        self.successes.0 += usize::from(base);
        self.successes.1 += usize::from(other);
        self.discordant.0 += usize::from(base && !other);
        self.discordant.1 += usize::from(!base && other);
    }
}

impl PairedModes {
    /// The other's success rate minus the base's, as a fraction.
    pub fn difference(&self) -> f64 {
        if self.pairs == 0 {
            return 0.0;
        }
        (self.successes.1 as f64 - self.successes.0 as f64) / self.pairs as f64
    }

    /// The 95 % interval of [`Self::difference`] over the pairs.
    pub fn interval_95(&self) -> (f64, f64) {
        let n = self.pairs as f64;
        if self.pairs == 0 {
            return (0.0, 0.0);
        }
        let (b, c) = (self.discordant.0 as f64, self.discordant.1 as f64);
        let spread = 1.96 * ((b + c) - (c - b).powi(2) / n).max(0.0).sqrt() / n;
        (self.difference() - spread, self.difference() + spread)
    }
}

/// Both evaluations' runs, paired.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Per mode, closed loop first.
    pub modes: Vec<PairedModes>,
    /// Runs of either evaluation without a partner in the other.
    pub unpaired: usize,
}

/// Reads `base/runs.json` and `other/runs.json` of each pair of folders and pairs their runs
/// (a run only with its partner in the same pair of folders; the runs' names carry the other
/// folder when there is more than one pair).
pub fn compare(folders: &[(&Path, &Path)]) -> Result<Comparison> {
    let mut modes: Vec<PairedModes> = Mode::BOTH
        .iter()
        .map(|mode| PairedModes {
            mode: mode.as_str(),
            pairs: 0,
            successes: (0, 0),
            discordant: (0, 0),
            lost: vec![],
            gained: vec![],
            by_object: BTreeMap::new(),
        })
        .collect();
    let mut unpaired = 0;
    for (base, other) in folders {
        let (base_runs, other_runs) = (read_runs(base)?, read_runs(other)?);
        unpaired += base_runs.keys().filter(|k| !other_runs.contains_key(*k)).count();
        unpaired += other_runs.keys().filter(|k| !base_runs.contains_key(*k)).count();
        let prefix = if folders.len() > 1 { format!("{}: ", other.display()) } else { String::new() };
        for paired in &mut modes {
            for ((run_mode, key), &was) in base_runs.iter().filter(|((m, _), _)| m == paired.mode) {
                let Some(&is) = other_runs.get(&(run_mode.clone(), key.clone())) else { continue };
                paired.by_object.entry(key.0.clone()).or_default().add(was.is_none(), is.is_none());
                let run = format!("{prefix}{} task {} slip {} seed {}", key.0, key.1, key.2, key.3);
                match (was, is) {
                    (None, Some(failure)) => paired.lost.push(ChangedRun { run, failure }),
                    (Some(failure), None) => paired.gained.push(ChangedRun { run, failure }),
                    _ => {}
                }
            }
        }
    }
    // The mode's counts are its objects'.
    for paired in &mut modes {
        let objects = paired.by_object.values();
        paired.pairs = objects.clone().map(|o| o.pairs).sum();
        paired.successes = (objects.clone().map(|o| o.successes.0).sum(), objects.map(|o| o.successes.1).sum());
        paired.discordant = (paired.lost.len(), paired.gained.len());
    }
    Ok(Comparison { modes, unpaired })
}

/// `dir/runs.json` as (mode, run) → how it ended.
fn read_runs(dir: &Path) -> Result<BTreeMap<(String, PairKey), RunEnd>> {
    let path = dir.join("runs.json");
    let text = crate::files::read_text(&path, crate::files::MAX_REPORT_BYTES, "an evaluation's runs")?;
    let json: Value = serde_json::from_str(&text).map_err(|e| Error::file(&path, format!("not JSON: {e}")))?;
    let runs = json["runs"].as_array().ok_or_else(|| Error::file(&path, "no `runs` list"))?;
    let mut found = BTreeMap::new();
    for (index, run) in runs.iter().enumerate() {
        let field = |name: &str| run.get(name).ok_or_else(|| Error::file(&path, format!("run {index} has no `{name}`")));
        let text_of = |name: &str| field(name).and_then(|v| v.as_str().map(str::to_string).ok_or_else(|| Error::file(&path, format!("run {index}: `{name}` is not a string"))));
        let count_of = |name: &str| field(name).and_then(|v| v.as_u64().ok_or_else(|| Error::file(&path, format!("run {index}: `{name}` is not a count"))));
        let slip = field("slip")?.as_f64().ok_or_else(|| Error::file(&path, format!("run {index}: `slip` is not a number")))?;
        let success = field("success")?.as_bool().ok_or_else(|| Error::file(&path, format!("run {index}: `success` is not true or false")))?;
        // A run that could not be made says `"verdict": "error"`.
        let end = match Verdict::parse(&text_of("verdict")?) {
            Some(verdict) => {
                let pushes = if success { 0 } else { count_of("pushes_executed")? as usize };
                FailureCause::of_outcome(success, verdict, pushes, run["why"].as_str().unwrap_or(""))
            }
            None => (!success).then_some(FailureCause::Error),
        };
        let key = (text_of("mode")?, (text_of("object")?, count_of("task")?, slip.to_string(), count_of("seed")?));
        if found.insert(key, end).is_some() {
            return Err(Error::file(&path, format!("run {index} repeats an earlier run's object, task, slip, seed and mode")));
        }
    }
    Ok(found)
}

/// The comparison of `folders` as Markdown: a table per mode and the runs that changed.
pub fn comparison_markdown(folders: &[(&Path, &Path)], comparison: &Comparison) -> String {
    let mut md = String::from("# inhand eval compare\n\n");
    for (base, other) in folders {
        let _ = writeln!(md, "Base `{}`, other `{}`.", base.display(), other.display());
    }
    md.push('\n');
    md.push_str("| mode | pairs | base reached | other reached | difference | 95 % interval | lost | gained |\n|---|---|---|---|---|---|---|---|\n");
    let percent = |x: f64| format!("{:+.1} points", 100.0 * x);
    for m in &comparison.modes {
        let rate = |s: usize| if m.pairs == 0 { "-".to_string() } else { format!("{s} ({:.1} %)", 100.0 * s as f64 / m.pairs as f64) };
        let (low, high) = m.interval_95();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} .. {} | {} | {} |",
            label(m.mode),
            m.pairs,
            rate(m.successes.0),
            rate(m.successes.1),
            percent(m.difference()),
            percent(low),
            percent(high),
            m.discordant.0,
            m.discordant.1
        );
    }
    for m in comparison.modes.iter().filter(|m| m.by_object.len() > 1) {
        let _ = writeln!(md, "\n| {} by object | pairs | base reached | other reached | lost | gained |\n|---|---|---|---|---|---|", label(m.mode));
        for (object, o) in &m.by_object {
            let _ = writeln!(md, "| {object} | {} | {} | {} | {} | {} |", o.pairs, o.successes.0, o.successes.1, o.discordant.0, o.discordant.1);
        }
    }
    if comparison.unpaired > 0 {
        let _ = writeln!(md, "\n{} run(s) have no partner in the other evaluation (not the same tasks, slips or seeds).", comparison.unpaired);
    }
    for m in &comparison.modes {
        for (what, other, runs) in [("Lost", "the other", &m.lost), ("Gained", "the base", &m.gained)] {
            if !runs.is_empty() {
                let causes: Vec<String> = causes_of(runs).iter().map(|(cause, n)| format!("{cause} {n}")).collect();
                let names: Vec<String> = runs.iter().map(|r| format!("{} ({})", r.run, r.failure.as_str())).collect();
                let _ = writeln!(md, "\n{what} ({}), by how {other} failed: {}. The runs: {}.", label(m.mode), causes.join(", "), names.join("; "));
            }
        }
    }
    md
}

/// How many of `runs` failed for each cause, in [`FailureCause`] order, by the causes' names.
fn causes_of(runs: &[ChangedRun]) -> Vec<(&'static str, usize)> {
    let mut counts: BTreeMap<FailureCause, usize> = BTreeMap::new();
    for run in runs {
        *counts.entry(run.failure).or_default() += 1;
    }
    counts.into_iter().map(|(cause, n)| (cause.as_str(), n)).collect()
}

/// A mode's name in tables.
fn label(mode: &str) -> String {
    mode.replace('_', " ")
}

/// The comparison as JSON (`eval compare --json`).
pub fn comparison_json(comparison: &Comparison) -> Value {
    let modes: serde_json::Map<String, Value> = comparison
        .modes
        .iter()
        .map(|m| {
            let (low, high) = m.interval_95();
            let names = |runs: &[ChangedRun]| runs.iter().map(|r| r.run.clone()).collect::<Vec<_>>();
            let tally = |runs: &[ChangedRun]| causes_of(runs).into_iter().map(|(c, n)| (c.to_string(), json!(n))).collect::<serde_json::Map<_, _>>();
            let objects: serde_json::Map<String, Value> = m
                .by_object
                .iter()
                .map(|(object, o)| {
                    let counts = json!({ "pairs": o.pairs, "base_successes": o.successes.0, "other_successes": o.successes.1, "lost": o.discordant.0, "gained": o.discordant.1 });
                    (object.clone(), counts)
                })
                .collect();
            let value = json!({
                "pairs": m.pairs, "base_successes": m.successes.0, "other_successes": m.successes.1,
                "difference": m.difference(), "interval_95": [low, high], "lost": names(&m.lost), "gained": names(&m.gained),
                "lost_causes": tally(&m.lost), "gained_causes": tally(&m.gained), "objects": objects,
            });
            (m.mode.to_string(), value)
        })
        .collect();
    json!({ "schema_version": 1, "modes": modes, "unpaired": comparison.unpaired })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs that reached, or failed with `max_pushes` after 10 pushes.
    fn write_runs(dir: &Path, runs: &[(&str, u64, bool)]) {
        let runs: Vec<Value> = runs
            .iter()
            .map(|(mode, task, success)| {
                let verdict = if *success { "reached" } else { "max_pushes" };
                json!({ "object": "box", "task": task, "slip": 0.15, "seed": 0, "mode": mode, "success": success, "verdict": verdict, "pushes_executed": 10 })
            })
            .collect();
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(dir.join("runs.json"), json!({ "schema_version": 1, "runs": runs }).to_string()).unwrap();
    }

    #[test]
    fn runs_are_paired_by_task_and_mode_and_the_interval_comes_from_the_discordant_pairs() {
        let dir = tempfile::tempdir().unwrap();
        let (base, other) = (dir.path().join("a"), dir.path().join("b"));
        let mut base_runs = vec![("closed_loop", 0, true), ("closed_loop", 1, true), ("closed_loop", 2, false), ("open_loop", 0, false)];
        let mut other_runs = vec![("closed_loop", 0, true), ("closed_loop", 1, false), ("closed_loop", 2, false), ("open_loop", 0, true)];
        // Ten more closed-loop pairs that agree narrow the interval but leave the difference's sign.
        base_runs.extend((3..13).map(|t| ("closed_loop", t, true)));
        other_runs.extend((3..13).map(|t| ("closed_loop", t, true)));
        other_runs.push(("closed_loop", 99, true));
        write_runs(&base, &base_runs);
        write_runs(&other, &other_runs);
        let comparison = compare(&[(&base, &other)]).unwrap();
        let closed = &comparison.modes[0];
        assert_eq!((closed.mode, closed.pairs, closed.successes, closed.discordant), ("closed_loop", 13, (12, 11), (1, 0)));
        assert_eq!(closed.lost, [ChangedRun { run: "box task 1 slip 0.15 seed 0".into(), failure: FailureCause::PushBudget }]);
        assert!((closed.difference() + 1.0 / 13.0).abs() < 1e-12);
        let (low, high) = closed.interval_95();
        assert!(low < closed.difference() && closed.difference() < high && high < 0.1, "{low} .. {high}");
        let open = &comparison.modes[1];
        assert_eq!((open.pairs, open.successes, open.gained.len()), (1, (0, 1), 1));
        assert_eq!(comparison.unpaired, 1);
        let md = comparison_markdown(&[(&base, &other)], &comparison);
        assert!(md.contains("| closed loop | 13 | 12 (92.3 %) | 11 (84.6 %) | -7.7 points |"), "{md}");
        assert!(md.contains("Lost (closed loop), by how the other failed: push_budget 1. The runs: box task 1 slip 0.15 seed 0 (push_budget)."), "{md}");
        // A second pair of folders pools its runs: its task 1 is another task, paired only
        // with its own partner, and its runs are named with their folder.
        let (base2, other2) = (dir.path().join("c"), dir.path().join("d"));
        write_runs(&base2, &[("closed_loop", 1, false)]);
        write_runs(&other2, &[("closed_loop", 1, true)]);
        let pooled = compare(&[(&base, &other), (&base2, &other2)]).unwrap();
        let closed = &pooled.modes[0];
        assert_eq!((closed.pairs, closed.successes, closed.discordant), (14, (12, 12), (1, 1)));
        assert_eq!(closed.gained[0].run, format!("{}: box task 1 slip 0.15 seed 0", other2.display()));
        assert!(closed.lost[0].run.starts_with(&format!("{}: ", other.display())), "{:?}", closed.lost);
    }

    #[test]
    fn each_changed_run_says_how_the_evaluation_that_missed_it_failed() {
        let dir = tempfile::tempdir().unwrap();
        let (base, other) = (dir.path().join("a"), dir.path().join("b"));
        let run = |task: u64, verdict: &str, pushes: u64, why: &str| {
            json!({ "object": "box", "task": task, "slip": 0.0, "seed": 0, "mode": "closed_loop", "success": verdict == "reached" && why.is_empty(),
                    "verdict": verdict, "pushes_executed": pushes, "why": why })
        };
        let write = |dir: &Path, runs: Vec<Value>| {
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(dir.join("runs.json"), json!({ "runs": runs }).to_string()).unwrap();
        };
        // Base: all reached but task 3, which no plan reached before a push. Other: task 0 said
        // reached where the truth was not (a false reached), task 1 no plan part-way, task 2 an
        // error; task 3 reached.
        write(&base, (0..3).map(|t| run(t, "reached", 2, "")).chain([run(3, "no_plan", 0, "no_plan: greedy search")]).collect());
        let false_reached = json!({ "object": "box", "task": 0, "slip": 0.0, "seed": 0, "mode": "closed_loop", "success": false, "verdict": "reached", "pushes_executed": 3 });
        let error = json!({ "object": "box", "task": 2, "slip": 0.0, "seed": 0, "mode": "closed_loop", "success": false, "verdict": "error", "error": "bad mesh" });
        write(&other, vec![false_reached, run(1, "no_plan", 4, "no_plan: graph search exhausted"), error, run(3, "reached", 1, "")]);
        let comparison = compare(&[(&base, &other)]).unwrap();
        let closed = &comparison.modes[0];
        let lost: Vec<FailureCause> = closed.lost.iter().map(|r| r.failure).collect();
        assert_eq!(lost, [FailureCause::FalseReached, FailureCause::NoPlanPartWay, FailureCause::Error]);
        assert_eq!(closed.gained.iter().map(|r| r.failure).collect::<Vec<_>>(), [FailureCause::NoPlanAtStart]);
        let json = comparison_json(&comparison);
        assert_eq!(json["modes"]["closed_loop"]["lost_causes"], json!({ "false_reached": 1, "no_plan_part_way": 1, "error": 1 }));
        assert_eq!(json["modes"]["closed_loop"]["gained_causes"], json!({ "no_plan_at_start": 1 }));
        assert_eq!(json["modes"]["closed_loop"]["lost"][0], "box task 0 slip 0 seed 0");
        assert_eq!(
            closed.by_object["box"],
            ObjectPairs { pairs: 4, successes: (3, 1), discordant: (3, 1) },
            "one object: every pair is the box's"
        );
    }

    #[test]
    fn pairs_are_counted_per_object_too() {
        let dir = tempfile::tempdir().unwrap();
        let (base, other) = (dir.path().join("a"), dir.path().join("b"));
        let run = |object: &str, task: u64, success: bool| {
            let verdict = if success { "reached" } else { "max_pushes" };
            json!({ "object": object, "task": task, "slip": 0.0, "seed": 0, "mode": "closed_loop", "success": success, "verdict": verdict, "pushes_executed": 10 })
        };
        let write = |dir: &Path, runs: Vec<Value>| {
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(dir.join("runs.json"), json!({ "runs": runs }).to_string()).unwrap();
        };
        write(&base, vec![run("box", 0, true), run("box", 1, true), run("hammer", 0, false), run("hammer", 1, true)]);
        write(&other, vec![run("box", 0, false), run("box", 1, false), run("hammer", 0, true), run("hammer", 1, true)]);
        let comparison = compare(&[(&base, &other)]).unwrap();
        let objects = &comparison.modes[0].by_object;
        assert_eq!(objects["box"], ObjectPairs { pairs: 2, successes: (2, 0), discordant: (2, 0) });
        assert_eq!(objects["hammer"], ObjectPairs { pairs: 2, successes: (1, 2), discordant: (0, 1) });
        let md = comparison_markdown(&[(&base, &other)], &comparison);
        assert!(md.contains("| closed loop by object | pairs |") && md.contains("| box | 2 | 2 | 0 | 2 | 0 |") && md.contains("| hammer | 2 | 1 | 2 | 0 | 1 |"), "{md}");
        assert_eq!(comparison_json(&comparison)["modes"]["closed_loop"]["objects"]["hammer"]["gained"], 1);
    }

    #[test]
    fn a_runs_file_without_a_field_is_refused_with_the_run_named() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("runs.json"), r#"{"runs": [{"object": "box", "task": 0, "slip": 0.1, "seed": 0, "mode": "closed_loop"}]}"#).unwrap();
        let error = compare(&[(dir.path(), dir.path())]).unwrap_err().to_string();
        assert!(error.contains("run 0 has no `success`"), "{error}");
    }
}
