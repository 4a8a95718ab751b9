//! A frozen task set: `OUT/tasks.json`, written by every evaluation, read back by `inhand eval
//! --tasks-from DIR` (issue 14, item 7). The task draw keeps only tasks the planner solves, so a
//! better planner changes the draw; figures before and after a change compare fairly only on the
//! same tasks, and this file carries them exactly (f64 round trip).

use super::tasks::{DrawnTasks, EvalTask, TaskKind};
use super::EvalObject;
use crate::geometry::ObjectGrasp;
use crate::{Error, Result};
use nalgebra::{Point3, Unit, Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file's name in an evaluation's output folder.
pub const TASKS_FILE: &str = "tasks.json";

#[derive(Debug, Serialize, Deserialize)]
struct FrozenSet {
    schema_version: u32,
    objects: Vec<FrozenObject>,
}

#[derive(Debug, Serialize, Deserialize)]
struct FrozenObject {
    name: String,
    candidates: usize,
    tasks: Vec<FrozenTask>,
}

#[derive(Debug, Serialize, Deserialize)]
struct FrozenTask {
    index: usize,
    kind: TaskKind,
    contact: [f64; 3],
    closing_axis: [f64; 3],
    angle: f64,
    goal_offset: [f64; 2],
    goal_angle: f64,
}

/// Writes the objects' tasks to `out/tasks.json`.
pub fn write_frozen_tasks(out: &Path, objects: &[EvalObject]) -> Result<()> {
    let set = FrozenSet {
        schema_version: 1,
        objects: objects
            .iter()
            .map(|o| FrozenObject {
                name: o.name.clone(),
                candidates: o.drawn.candidates,
                tasks: o.drawn.tasks.iter().map(freeze).collect(),
            })
            .collect(),
    };
    let path = out.join(TASKS_FILE);
    let text = serde_json::to_string_pretty(&set).map_err(|e| Error::file(&path, format!("cannot encode: {e}")))?;
    std::fs::write(&path, text + "\n").map_err(|e| Error::io(&path, e))
}

/// The tasks of every object in `dir/tasks.json`, by object name.
pub fn read_frozen_tasks(dir: &Path) -> Result<Vec<(String, DrawnTasks)>> {
    let path = dir.join(TASKS_FILE);
    let set: FrozenSet =
        serde_json::from_str(&crate::files::read_text(&path, crate::files::MAX_REPORT_BYTES, "a task set")?).map_err(|e| Error::file(&path, format!("not a task set: {e}")))?;
    if set.schema_version != 1 {
        return Err(Error::file(&path, format!("task set schema_version {} (this inhand reads 1)", set.schema_version)));
    }
    set.objects
        .into_iter()
        .map(|o| {
            let tasks = o.tasks.iter().map(|t| thaw(t).map_err(|e| Error::file(&path, format!("{}: task {}: {e}", o.name, t.index))));
            let tasks = tasks.collect::<Result<_>>()?;
            Ok((o.name, DrawnTasks { tasks, candidates: o.candidates }))
        })
        .collect()
}

fn freeze(task: &EvalTask) -> FrozenTask {
    let g = &task.grasp;
    FrozenTask {
        index: task.index,
        kind: task.kind,
        contact: g.contact.coords.into(),
        closing_axis: g.closing_axis.into_inner().into(),
        angle: g.angle,
        goal_offset: task.goal_offset.into(),
        goal_angle: task.goal_angle,
    }
}

fn thaw(t: &FrozenTask) -> std::result::Result<EvalTask, String> {
    let values = t.contact.iter().chain(&t.closing_axis).chain(&t.goal_offset).chain([&t.angle, &t.goal_angle]);
    if values.into_iter().any(|v| !v.is_finite()) {
        return Err("a value is not finite".into());
    }
    let axis = Vector3::from(t.closing_axis);
    if (axis.norm() - 1.0).abs() > 1e-9 {
        return Err(format!("closing_axis {:?} is not a unit vector", t.closing_axis));
    }
    Ok(EvalTask {
        index: t.index,
        kind: t.kind,
        grasp: ObjectGrasp { contact: Point3::from(t.contact), closing_axis: Unit::new_unchecked(axis), angle: t.angle },
        goal_offset: Vector2::from(t.goal_offset),
        goal_angle: t.goal_angle,
    })
}
