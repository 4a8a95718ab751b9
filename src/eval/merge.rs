//! `inhand eval merge DIR...`: the parts of a sharded evaluation ([`super::shard`]) combined
//! into the runs, in the run list's order, that one unsharded evaluation makes.

use super::shard::ShardManifest;
use super::{prepare, EvalConfig, EvalHeader, Mode, Prepared, RunRecord, Summary, TaskRanges};
use crate::record::{EstimateCalibration, SessionOutcome, Verdict};
use crate::{Error, Result};
use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The merged evaluation, ready for [`super::write_reports`].
#[derive(Debug)]
pub struct Merged {
    /// The evaluation's parameters.
    pub header: EvalHeader,
    /// The tasks drawn again, their scenario files written under `OUT/tasks`.
    pub prepared: Prepared,
    /// Every run, in the run list's order.
    pub runs: Vec<RunRecord>,
    /// What they add up to.
    pub summary: Summary,
}

/// Identifies a run across parts: object, task, slip (bits), seed, mode.
type RunKey = (String, usize, u64, u64, &'static str);

/// Reads the parts in `dirs`, checks they are all the parts of one evaluation, draws its tasks
/// again (writing their files under `out/tasks`) and puts the runs in order.
pub fn merge(dirs: &[PathBuf], out: &Path, pool: &rayon::ThreadPool) -> Result<Merged> {
    let manifests = dirs.iter().map(|d| ShardManifest::read(d)).collect::<Result<Vec<_>>>()?;
    let Some(first) = manifests.first() else {
        return Err(Error::InvalidConfig("eval merge needs the output folders of the parts".into()));
    };
    for (dir, manifest) in dirs.iter().zip(&manifests) {
        if !first.same_evaluation(manifest) {
            return Err(Error::file(dir, format!("part {} is not of the same evaluation as {} (part {})", manifest.shard, dirs[0].display(), first.shard)));
        }
    }
    let count = first.shard.count;
    let mut given: Vec<usize> = manifests.iter().map(|m| m.shard.index).collect();
    given.sort_unstable();
    if let Some(twice) = given.windows(2).find(|w| w[0] == w[1]) {
        return Err(Error::InvalidConfig(format!("part {}/{count} is given twice", twice[0])));
    }
    let missing_parts: Vec<String> = (1..=count).filter(|i| !given.contains(i)).map(|i| format!("{i}/{count}")).collect();
    if !missing_parts.is_empty() {
        return Err(Error::InvalidConfig(format!("parts {} are missing (every part's folder must be given)", missing_parts.join(", "))));
    }

    let header = first.header(manifests.iter().any(|m| m.interrupted));
    let config = EvalConfig {
        scenarios: first.scenarios.clone(),
        tasks: header.tasks,
        seeds: header.seeds,
        slips: header.slips.clone(),
        task_seed: header.task_seed,
        ranges: TaskRanges::default(),
        out: out.to_path_buf(),
        plan_on: header.plan_on,
        lab: header.lab,
        tasks_from: header.tasks_from.clone(),
    };
    let prepared = prepare(&config, pool)?;
    if prepared.specs.len() != first.total_runs {
        return Err(Error::file(
            &first.scenarios,
            format!("the scenarios now give {} runs, the parts were {} (a scenario changed since they ran)", prepared.specs.len(), first.total_runs),
        ));
    }

    let mut found: HashMap<RunKey, (std::result::Result<SessionOutcome, String>, Option<String>)> = HashMap::new();
    for dir in dirs {
        let path = dir.join("runs.json");
        let json: Value = serde_json::from_str(&crate::files::read_text(&path, crate::files::MAX_REPORT_BYTES, "an evaluation's runs")?).map_err(|e| Error::file(&path, format!("not JSON: {e}")))?;
        let runs = json["runs"].as_array().ok_or_else(|| Error::file(&path, "no `runs` list"))?;
        for (i, run) in runs.iter().enumerate() {
            let (key, outcome) = run_from_json(run).map_err(|e| Error::file(&path, format!("run {i}: {e}")))?;
            let why = run["why"].as_str().map(str::to_string);
            if found.insert(key.clone(), (outcome, why)).is_some() {
                return Err(Error::file(&path, format!("run {key:?} is in two parts")));
            }
        }
    }
    let mut runs = Vec::with_capacity(prepared.specs.len());
    let mut first_missing = None;
    for spec in &prepared.specs {
        let key = (prepared.objects[spec.object].name.clone(), spec.task, spec.slip.to_bits(), spec.seed, spec.mode.as_str());
        match found.remove(&key) {
            Some((outcome, why)) => runs.push(RunRecord { spec: spec.clone(), outcome, why }),
            None => {
                first_missing.get_or_insert(key);
            }
        }
    }
    if let Some(missing) = first_missing.filter(|_| !header.interrupted) {
        return Err(Error::InvalidConfig(format!(
            "{} of {} runs are in no part (the first: {missing:?}), and no part says it was interrupted",
            prepared.specs.len() - runs.len(),
            prepared.specs.len()
        )));
    }
    if let Some((extra, _)) = found.into_iter().next() {
        return Err(Error::InvalidConfig(format!("run {extra:?} of a part is not in the evaluation's run list")));
    }
    let names: Vec<String> = prepared.objects.iter().map(|o| o.name.clone()).collect();
    let summary = Summary::of(&runs, &names, &header.slips);
    Ok(Merged { header, prepared, runs, summary })
}

/// A run of `runs.json` ([`super::runs_json`]): its key and how it ended.
fn run_from_json(run: &Value) -> std::result::Result<(RunKey, std::result::Result<SessionOutcome, String>), String> {
    let text = |field: &str| run[field].as_str().ok_or(format!("no text `{field}`"));
    let count = |field: &str| run[field].as_u64().ok_or(format!("no count `{field}`"));
    let number = |field: &str| match &run[field] {
        // JSON has no NaN or infinity: serde_json writes them as null.
        Value::Null => Ok(f64::NAN),
        value => value.as_f64().ok_or(format!("no number `{field}`")),
    };
    let mode = match text("mode")? {
        "closed_loop" => Mode::ClosedLoop,
        "open_loop" => Mode::OpenLoop,
        other => return Err(format!("mode {other:?}")),
    };
    let task = usize::try_from(count("task")?).map_err(|e| e.to_string())?;
    let key = (text("object")?.to_string(), task, number("slip")?.to_bits(), count("seed")?, mode.as_str());
    let verdict = text("verdict")?;
    if verdict == "error" {
        return Ok((key, Err(text("error")?.to_string())));
    }
    // Fields added after the first runs were recorded: absent reads as empty.
    let numbers = |field: &str| -> Vec<f64> { run[field].as_array().map_or_else(Vec::new, |values| values.iter().filter_map(|v| v.as_f64()).collect()) };
    let usize_of = |field: &str| count(field).and_then(|n| usize::try_from(n).map_err(|e| e.to_string()));
    let outcome = SessionOutcome {
        success: run["success"].as_bool().ok_or("no `success`")?,
        seed: count("seed")?,
        pushes_executed: usize_of("pushes_executed")?,
        replans: usize_of("replans")?,
        position_error_m: number("position_error_m")?,
        angle_error_rad: number("angle_error_rad")?,
        estimate_error_m: number("estimate_error_m")?,
        estimate_error_rad: number("estimate_error_rad")?,
        verdict: Verdict::parse(verdict).ok_or(format!("verdict {verdict:?}"))?,
        calibration: EstimateCalibration {
            checked: usize_of("estimates_checked").unwrap_or(0),
            covered: usize_of("estimates_covered").unwrap_or(0),
        },
        robot_point_fractions: numbers("robot_point_fractions"),
        registered_errors_m: numbers("registered_errors_m"),
        registered_errors_rad: numbers("registered_errors_rad"),
    };
    Ok((key, Ok(outcome)))
}
