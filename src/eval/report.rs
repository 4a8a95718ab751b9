//! The evaluation's reports: `summary.md` (tables for people), `runs.json` (every run) and the
//! JSON summary `eval --json` prints.

use super::runs::{Mode, RunRecord};
use super::summary::{ModeStats, Summary};
use super::EvalObject;
use serde_json::{json, Map, Value};
use std::fmt::Write;

/// What the evaluation was, for the reports' headers.
#[derive(Debug, Clone)]
pub struct EvalHeader {
    /// Tasks asked per object.
    pub tasks: usize,
    /// Seeds per task.
    pub seeds: u64,
    /// Slip levels.
    pub slips: Vec<f64>,
    /// The seed the tasks were drawn from.
    pub task_seed: u64,
    /// The bound on pushes of every run.
    pub max_pushes: usize,
    /// What the runs planned on.
    pub plan_on: crate::session::PlanOn,
    /// The lab they ran in.
    pub lab: super::Lab,
    /// Whether the evaluation was stopped before every run was made.
    pub interrupted: bool,
    /// The part of the run list made, when sharded (`None`: all of it, or a merge of the parts).
    pub shard: Option<super::Shard>,
    /// The folder whose `tasks.json` gave the tasks (`None`: drawn from `task_seed`).
    pub tasks_from: Option<std::path::PathBuf>,
}

/// `summary.md`.
pub fn summary_markdown(header: &EvalHeader, objects: &[EvalObject], summary: &Summary) -> String {
    let mut md = String::new();
    let runs = summary.overall[0].runs + summary.overall[1].runs;
    let _ = writeln!(md, "# inhand eval\n");
    let tasks = match &header.tasks_from {
        Some(dir) => format!("the tasks of `{}`", dir.join(super::TASKS_FILE).display()),
        None => format!("up to {} random reachable tasks per object (drawn from seed {})", header.tasks, header.task_seed),
    };
    let _ = writeln!(
        md,
        "{runs} runs: {tasks} × {} seed(s) × slip {} × closed and open loop, planning on {}, in {}; at most {} pushes a run (inhand {}).{}\n",
        header.seeds,
        list(&header.slips),
        header.plan_on.label(),
        header.lab.label(),
        header.max_pushes,
        env!("CARGO_PKG_VERSION"),
        if header.interrupted { " **Interrupted: the runs not made are missing.**" } else { "" }
    );
    if let Some(shard) = header.shard {
        let _ = writeln!(md, "**Part {shard} of the run list** (`inhand eval merge` combines the parts into the whole).\n");
    }
    let _ = writeln!(md, "Success is the reached test on the simulator's true grasp. Errors are the true grasp's final distance to cd; angles in degrees.\n");
    let _ = writeln!(md, "## Per object, every slip level\n");
    let _ = writeln!(md, "| object | mode | success | median position error (mm) | p95 position error (mm) | median angle error (°) | p95 angle error (°) | mean pushes | mean re-plans |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for object in &summary.objects {
        for (mode, stats) in Mode::BOTH.iter().zip(&object.modes) {
            let _ = writeln!(md, "| {} | {} | {} |", object.name, mode.label(), stats_cells(stats));
        }
    }
    for (mode, stats) in Mode::BOTH.iter().zip(&summary.overall) {
        let _ = writeln!(md, "| **all** | {} | {} |", mode.label(), stats_cells(stats));
    }
    let _ = writeln!(md, "\n## How the runs ended\n");
    let _ = writeln!(md, "| mode | verdicts |\n|---|---|");
    for (mode, stats) in Mode::BOTH.iter().zip(&summary.overall) {
        let verdicts: Vec<String> = stats.verdicts.iter().map(|(verdict, n)| format!("{verdict} {n}")).collect();
        let _ = writeln!(md, "| {} | {} |", mode.label(), verdicts.join(", "));
    }
    let _ = writeln!(md, "\n## Why the runs failed\n");
    let _ = writeln!(md, "`no_plan_at_start`: no plan before the first push (first view and every look); `no_plan_part_way`: none after some pushes; `unreachable_push`: the pushing arm reached none of the push points planned in turn; `missed_contact`: the pusher found no object in several pushes in a row; `registration`: no trusted estimate in a row of looks; `push_budget`: `max_pushes`; `false_reached`: the loop said reached while the true grasp was not.\n");
    let _ = writeln!(md, "| mode | causes | false reached |\n|---|---|---|");
    for (mode, stats) in Mode::BOTH.iter().zip(&summary.overall) {
        let causes: Vec<String> = stats.failures.iter().map(|(cause, n)| format!("{cause} {n}")).collect();
        let _ = writeln!(md, "| {} | {} | {} |", mode.label(), causes.join(", "), stats.false_reached);
    }
    let _ = writeln!(md, "\n## How honest the estimates' uncertainty is\n");
    let _ = writeln!(md, "Registered estimates whose covariance's χ²(3) 99 % bound (squared Mahalanobis distance below 11.34) held the simulator's true grasp (p_x, p_y, α) (of those with a covariance), and how far the registered estimates were from it (contact in mm, angle in degrees).\n");
    let _ = writeln!(md, "| mode | estimates | truth inside the bound | median error (mm) | p95 error (mm) | median angle error (°) | p95 angle error (°) |\n|---|---|---|---|---|---|---|");
    for (mode, stats) in Mode::BOTH.iter().zip(&summary.overall) {
        let c = stats.calibration;
        let fraction = if c.checked == 0 { "–".to_string() } else { format!("{} of {} ({:.1} %)", c.covered, c.checked, 100.0 * c.covered as f64 / c.checked as f64) };
        let e = stats.estimate_errors;
        let (mm, deg) = (|v| millimetres(v, 2), |v| degrees(v, 2));
        let _ = writeln!(md, "| {} | {} | {} | {} | {} | {} | {} |", mode.label(), e.estimates, fraction, mm(e.median_m), mm(e.p95_m), deg(e.median_rad), deg(e.p95_rad));
    }
    let _ = writeln!(md, "\n## Robot points left in the object's view\n");
    let _ = writeln!(md, "Per frame the loop segmented, the fraction of the object's view read from pixels the simulator drew the robot in (an arm link, the body, a gripper).\n");
    let _ = writeln!(md, "| mode | frames | median | 95th percentile |\n|---|---|---|---|");
    for (mode, stats) in Mode::BOTH.iter().zip(&summary.overall) {
        let r = stats.robot_points;
        let percent = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{:.2} %", 100.0 * v));
        let _ = writeln!(md, "| {} | {} | {} | {} |", mode.label(), r.frames, percent(r.median), percent(r.p95));
    }
    let _ = writeln!(md, "\n## Success rate against slip, every object\n");
    let _ = writeln!(md, "| slip | closed loop | open loop |\n|---|---|---|");
    for level in &summary.slips {
        let _ = writeln!(md, "| {} | {} | {} |", level.slip, success_cell(&level.modes[0]), success_cell(&level.modes[1]));
    }
    let _ = writeln!(md, "\n![success rate against slip](success_vs_slip.png)\n");
    let _ = writeln!(md, "## Tasks\n");
    let _ = writeln!(md, "| object | scenario | tasks | candidates drawn | translations (mm) | rotations (°) |\n|---|---|---|---|---|---|");
    for object in objects {
        let tasks = &object.drawn.tasks;
        let _ = writeln!(
            md,
            "| {} | `{}` | {} | {} | {} | {} |",
            object.name,
            object.scenario.display(),
            tasks.len(),
            object.drawn.candidates,
            range(tasks.iter().map(|t| t.translation_m() * 1e3).filter(|&t| t > 0.0)),
            range(tasks.iter().map(|t| t.rotation_rad().to_degrees()).filter(|&r| r > 0.0)),
        );
    }
    md
}

/// A length in metres as millimetres with `decimals` decimals ("–" for none).
fn millimetres(v: Option<f64>, decimals: usize) -> String {
    v.map_or("–".into(), |v| format!("{:.decimals$}", v * 1e3))
}

/// An angle in radians as degrees with `decimals` decimals ("–" for none).
fn degrees(v: Option<f64>, decimals: usize) -> String {
    v.map_or("–".into(), |v| format!("{:.decimals$}", v.to_degrees()))
}

fn stats_cells(stats: &ModeStats) -> String {
    let (mm, deg) = (|v| millimetres(v, 1), |v| degrees(v, 1));
    let mean = |v: Option<f64>| v.map_or("–".into(), |v| format!("{v:.2}"));
    format!(
        "{} | {} | {} | {} | {} | {} | {}",
        success_cell(stats),
        mm(stats.median_position_error_m),
        mm(stats.p95_position_error_m),
        deg(stats.median_angle_error_rad),
        deg(stats.p95_angle_error_rad),
        mean(stats.mean_pushes),
        mean(stats.mean_replans)
    )
}

/// `successes/runs (rate %)`, the form the tests read back.
fn success_cell(stats: &ModeStats) -> String {
    let errors = if stats.errors > 0 { format!(", {} error(s)", stats.errors) } else { String::new() };
    format!("{}/{} ({:.1} %{errors})", stats.successes, stats.runs, 100.0 * stats.success_rate)
}

fn list(values: &[f64]) -> String {
    values.iter().map(f64::to_string).collect::<Vec<_>>().join(", ")
}

fn range(values: impl Iterator<Item = f64>) -> String {
    let values: Vec<f64> = values.collect();
    if values.is_empty() {
        return "–".into();
    }
    let lowest = values.iter().copied().fold(f64::INFINITY, f64::min);
    let highest = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("{lowest:.0}–{highest:.0}")
}

/// `runs.json`: every run with the fields of `run --json`, and what it was.
pub fn runs_json(objects: &[EvalObject], runs: &[RunRecord]) -> Value {
    let runs: Vec<Value> = runs
        .iter()
        .map(|record| {
            let spec = &record.spec;
            let object = &objects[spec.object];
            let task = &object.drawn.tasks[spec.task];
            let mut fields = match &record.outcome {
                Ok(outcome) => outcome.to_json(),
                Err(e) => json!({
                    "schema_version": 1, "success": false, "seed": spec.seed, "verdict": "error", "error": e,
                }),
            };
            if let Value::Object(map) = &mut fields {
                map.insert("object".into(), json!(object.name));
                map.insert("mode".into(), json!(spec.mode.as_str()));
                map.insert("slip".into(), json!(spec.slip));
                map.insert("task".into(), json!(spec.task));
                map.insert("task_kind".into(), json!(task.kind));
                map.insert("task_translation_m".into(), json!(task.translation_m()));
                map.insert("task_rotation_rad".into(), json!(task.rotation_rad()));
                map.insert("scenario_file".into(), json!(spec.scenario_file.display().to_string()));
                if let Some(why) = &record.why {
                    map.insert("why".into(), json!(why));
                }
            }
            fields
        })
        .collect();
    json!({ "schema_version": 1, "runs": runs })
}

/// The JSON summary of `eval --json`.
pub fn summary_json(summary: &Summary, header: &EvalHeader) -> Value {
    let per_object: Map<String, Value> = summary
        .objects
        .iter()
        .map(|object| (object.name.clone(), modes_json(&object.modes)))
        .collect();
    let by_slip: Vec<Value> = summary
        .slips
        .iter()
        .map(|level| {
            let mut value = modes_json(&level.modes);
            if let Value::Object(map) = &mut value {
                map.insert("slip".into(), json!(level.slip));
            }
            value
        })
        .collect();
    json!({
        "schema_version": 1,
        "runs": summary.overall[0].runs + summary.overall[1].runs,
        "closed_loop_success_rate": summary.overall[0].success_rate,
        "open_loop_success_rate": summary.overall[1].success_rate,
        "per_object": per_object,
        "by_slip": by_slip,
        "interrupted": header.interrupted,
    })
}

fn modes_json(modes: &[ModeStats; 2]) -> Value {
    let map: Map<String, Value> =
        Mode::BOTH.iter().zip(modes).map(|(mode, stats)| (mode.as_str().to_string(), json!(stats))).collect();
    Value::Object(map)
}
