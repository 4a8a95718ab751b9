//! The evaluation suite (`inhand eval`): random reachable tasks on every object of a folder of
//! scenarios, each run closed loop and open loop on the same seeds at several slip levels, and
//! the figures a user chooses a method by.
//!
//! 1. [`prepare`]: every `*.toml` of the folder is an object (its `[grasp]` closing axis is how
//!    the object is held); [`draw_tasks`] draws the tasks; each task at each slip level is
//!    written as a scenario file under `OUT/tasks/`, so every run can be repeated with
//!    `inhand run`;
//! 2. [`run_all`]: the sessions, in parallel;
//! 3. [`Summary`], [`write_reports`]: `summary.md`, `runs.json`, `success_vs_slip.png`.
//!
//! A large evaluation runs as disjoint parts on several machines ([`Shard`]) and is merged
//! back into the same reports ([`merge`]).
//!
//! [`planning_census`] plans tasks drawn the same way, without the planner filter, and counts
//! what the planner makes of them (`--planning-only`).

mod causes;
mod census;
mod compare;
mod frozen_tasks;
mod lab;
mod merge;
mod plot;
mod report;
mod runs;
mod shard;
mod summary;
mod task_file;
mod tasks;

pub use causes::FailureCause;
pub use census::{census, census_json, census_markdown, CensusRow};
pub use compare::{compare, comparison_json, comparison_markdown, Comparison, PairedModes};
pub use report::{runs_json, summary_json, summary_markdown, EvalHeader};
pub use frozen_tasks::{read_frozen_tasks, write_frozen_tasks, TASKS_FILE};
pub use lab::Lab;
pub use merge::{merge, Merged};
pub use runs::{run_all, Mode, RunRecord, RunSpec};
pub use shard::{Shard, ShardManifest, SHARD_FILE};
pub use summary::{percentile, ModeStats, ObjectSummary, SlipSummary, Summary};
pub use task_file::task_scenario_toml;
pub use tasks::{draw_candidates, draw_tasks, task_planner, DrawnTasks, EvalTask, TaskKind, TaskRanges};

use crate::planner::{Goal, GoalContact, Planner};
use crate::scenario::{ObjectSource, Scenario};
use crate::session::Task;
use crate::sim::{ObjectModel, SimRobot};
use crate::{Error, Result};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// One object of the evaluation and its tasks.
#[derive(Debug, Clone)]
pub struct EvalObject {
    /// The scenario's name.
    pub name: String,
    /// The scenario file.
    pub scenario: PathBuf,
    /// The tasks drawn on it.
    pub drawn: DrawnTasks,
}

/// What to evaluate.
#[derive(Debug, Clone)]
pub struct EvalConfig {
    /// The folder of scenarios.
    pub scenarios: PathBuf,
    /// Tasks per object.
    pub tasks: usize,
    /// Seeds per task, numbered from 0.
    pub seeds: u64,
    /// Slip levels.
    pub slips: Vec<f64>,
    /// The seed the tasks are drawn from.
    pub task_seed: u64,
    /// The sizes of the tasks.
    pub ranges: TaskRanges,
    /// Where the task files go (`OUT/tasks`).
    pub out: PathBuf,
    /// What the runs plan on (`[perception] plan_on` of every task file).
    pub plan_on: crate::session::PlanOn,
    /// The lab the runs are made in (the keys of every task file it sets).
    pub lab: Lab,
    /// Take the tasks from this folder's `tasks.json` (an earlier evaluation's) instead of
    /// drawing them.
    pub tasks_from: Option<PathBuf>,
}

/// The evaluation ready to run.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The objects with their tasks.
    pub objects: Vec<EvalObject>,
    /// Scenarios left out, and why (objects without a surface to simulate).
    pub skipped: Vec<(PathBuf, String)>,
    /// Every run to make.
    pub specs: Vec<RunSpec>,
}

/// Reads the scenarios, draws the tasks (on `pool`) and writes their scenario files.
pub fn prepare(config: &EvalConfig, pool: &rayon::ThreadPool) -> Result<Prepared> {
    if let Some(bad) = config.slips.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
        return Err(Error::InvalidConfig(format!("slip level {bad} must be finite and >= 0")));
    }
    let files = scenario_files(&config.scenarios)?;
    let mut loaded = Vec::new();
    let mut skipped = Vec::new();
    for path in files {
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let scenario = Scenario::parse(&text, &path)?;
        match scenario.object.source {
            ObjectSource::Mesh(_) | ObjectSource::Procedural(_) => loaded.push((scenario, text)),
            _ => skipped.push((path, "its object has no surface to simulate (a cloud or a depth image)".to_string())),
        }
    }
    if loaded.is_empty() {
        return Err(Error::file(&config.scenarios, "no scenario with a mesh or shape object to evaluate"));
    }
    let drawn: Vec<Result<DrawnTasks>> = match &config.tasks_from {
        Some(dir) => frozen_for(dir, &loaded)?,
        None => pool.install(|| {
            loaded
                .par_iter()
                .map(|(scenario, _)| {
                    let model = scenario.object.model()?.ok_or_else(|| Error::file(&scenario.path, "no surface to simulate"))?;
                    draw_tasks(scenario, config.tasks, config.task_seed, &config.ranges, &mut |planner, t| {
                        lab_plans(scenario, &model, planner, t)
                    })
                })
                .collect()
        }),
    };
    let tasks_folder = config.out.join("tasks");
    std::fs::create_dir_all(&tasks_folder).map_err(|e| Error::io(&tasks_folder, e))?;
    let mut objects = Vec::new();
    let mut specs = Vec::new();
    for (index, ((scenario, text), drawn)) in loaded.iter().zip(drawn).enumerate() {
        let drawn = drawn?;
        for task in &drawn.tasks {
            for &slip in &config.slips {
                let name = format!("{}_task{}_slip{slip}", scenario.name, task.index);
                let scenario_file = tasks_folder.join(format!("{name}.toml"));
                let scenario_toml = task_scenario_toml(text, &scenario.path, &name, task, (slip, config.plan_on, config.lab))?;
                std::fs::write(&scenario_file, &scenario_toml).map_err(|e| Error::io(&scenario_file, e))?;
                for seed in 0..config.seeds {
                    for mode in Mode::BOTH {
                        let scenario_toml = scenario_toml.clone();
                        let scenario_file = scenario_file.clone();
                        specs.push(RunSpec { object: index, task: task.index, slip, seed, mode, scenario_file, scenario_toml });
                    }
                }
            }
        }
        objects.push(EvalObject { name: scenario.name.clone(), scenario: scenario.path.clone(), drawn });
    }
    write_frozen_tasks(&config.out, &objects)?;
    Ok(Prepared { objects, skipped, specs })
}

/// The frozen tasks of `dir/tasks.json` for each loaded scenario; every object of the file must
/// have its scenario in the folder and every scenario its tasks in the file.
fn frozen_for(dir: &Path, loaded: &[(Scenario, String)]) -> Result<Vec<Result<DrawnTasks>>> {
    let mut frozen = read_frozen_tasks(dir)?;
    let path = dir.join(TASKS_FILE);
    let drawn = loaded
        .iter()
        .map(|(scenario, _)| match frozen.iter().position(|(name, _)| *name == scenario.name) {
            Some(i) => Ok(frozen.swap_remove(i).1),
            None => Err(Error::file(&path, format!("has no tasks for the object {:?} ({})", scenario.name, scenario.path.display()))),
        })
        .collect();
    if let Some((name, _)) = frozen.first() {
        return Err(Error::file(&path, format!("has tasks for {name:?}, which no scenario of the folder is")));
    }
    Ok(drawn)
}

/// The planning census of every object of the folder (on `pool`), in file order.
pub fn planning_census(config: &EvalConfig, pool: &rayon::ThreadPool) -> Result<Vec<CensusRow>> {
    let mut scenarios = Vec::new();
    for path in scenario_files(&config.scenarios)? {
        let scenario = Scenario::load(&path)?;
        if matches!(scenario.object.source, ObjectSource::Mesh(_) | ObjectSource::Procedural(_)) {
            scenarios.push(scenario);
        }
    }
    pool.install(|| {
        scenarios
            .par_iter()
            .map(|scenario| {
                let model = scenario.object.model()?.ok_or_else(|| Error::file(&scenario.path, "no surface to simulate"))?;
                census(scenario, config.tasks, config.task_seed, &config.ranges, &|t| lab_holds(scenario, &model, t))
            })
            .collect()
    })
}

/// Writes `summary.md`, `runs.json` and `success_vs_slip.png` into `out`. The plot needs a
/// TrueType font; without one the other reports are still written and the error is returned
/// as a warning.
pub fn write_reports(out: &Path, header: &EvalHeader, prepared: &Prepared, runs: &[RunRecord], summary: &Summary) -> Result<Option<String>> {
    let mut markdown = summary_markdown(header, &prepared.objects, summary);
    for (path, why) in &prepared.skipped {
        markdown.push_str(&format!("\nSkipped `{}`: {why}.\n", path.display()));
    }
    let write = |name: &str, text: &str| {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))
    };
    write("summary.md", &markdown)?;
    write("runs.json", &format!("{:#}\n", runs_json(&prepared.objects, runs)))?;
    Ok(plot::write_success_vs_slip(&out.join("success_vs_slip.png"), &summary.slips).err().map(|e| e.to_string()))
}

/// The `*.toml` files of a folder, sorted by name.
fn scenario_files(folder: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(folder).map_err(|e| Error::io(folder, e))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| path.is_file() && path.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Error::file(folder, "no scenario files (*.toml) in this folder"));
    }
    Ok(files)
}

/// Whether the simulated gripper can hold the scenario's object (`model`, loaded once) in the
/// task's grasp: the object fits between the fingers.
fn lab_holds(scenario: &Scenario, model: &ObjectModel, task: &EvalTask) -> bool {
    lab_holding(scenario, model, task).is_ok()
}

/// Whether the simulated lab holds the object in the task's grasp and the loop's first plan
/// there, with the pushing arm's reach at the lab's joint state, finds a plan on `planner` (the
/// draw's [`task_planner`]): the tasks `inhand eval` keeps.
pub fn lab_plans(scenario: &Scenario, model: &ObjectModel, planner: &mut Planner, task: &EvalTask) -> bool {
    lab_holding(scenario, model, task)
        .and_then(|(robot, task)| crate::session::plans_from(&robot, &scenario.robot, &task, planner))
        .unwrap_or(false)
}

/// The simulated robot holding the object in the task's grasp, and the task as the loop takes it.
fn lab_holding(scenario: &Scenario, model: &ObjectModel, task: &EvalTask) -> Result<(SimRobot, Task)> {
    let mut scenario = scenario.clone();
    scenario.grasp = task.grasp;
    scenario.goal = Goal { contact: GoalContact::Offset(task.goal_offset), angle: task.goal_angle };
    let task = Task::from_scenario(&scenario)?;
    let robot = SimRobot::new(model.clone(), task.initial_object_in_fingertip, &scenario.robot, scenario.sim.clone())?;
    Ok((robot, task))
}
