//! `inhand eval --tasks-from DIR` runs an earlier evaluation's tasks (its `tasks.json`) instead
//! of drawing new ones (issue 14, item 7).

use super::command::two_objects;
use crate::support::inhand;
use serde_json::Value;
use std::path::Path;

fn eval(scenarios: &Path, out: &Path, extra: &[&str]) -> (i32, String) {
    let base = ["eval", "--scenarios", scenarios.to_str().unwrap(), "--seeds", "1", "--jobs", "2", "--out", out.to_str().unwrap()];
    let (code, _, stderr) = inhand(&[&base[..], extra].concat());
    (code, stderr)
}

/// Each run's task, as `runs.json` describes it: (object, task, kind, translation, rotation).
fn tasks_of_runs(out: &Path) -> Vec<(String, u64, String, f64, f64)> {
    let runs: Value = serde_json::from_str(&std::fs::read_to_string(out.join("runs.json")).unwrap()).unwrap();
    let mut tasks: Vec<_> = runs["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let text = |k: &str| r[k].as_str().unwrap().to_string();
            (text("object"), r["task"].as_u64().unwrap(), text("task_kind"), r["task_translation_m"].as_f64().unwrap(), r["task_rotation_rad"].as_f64().unwrap())
        })
        .collect();
    tasks.sort_by(|a, b| (&a.0, a.1).cmp(&(&b.0, b.1)));
    tasks.dedup();
    tasks
}

/// The `[grasp]` and `[goal]` tables of a task file.
fn grasp_and_goal(file: &Path) -> (toml::Value, toml::Value) {
    let table: toml::Table = toml::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    (table["grasp"].clone(), table["goal"].clone())
}

#[test]
fn an_evaluation_reruns_the_frozen_tasks_of_an_earlier_one() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = two_objects(dir.path());
    let first = dir.path().join("first");
    let (code, stderr) = eval(&scenarios, &first, &["--tasks", "2", "--slips", "0"]);
    assert_eq!(code, 0, "{stderr}");
    let frozen = std::fs::read_to_string(first.join("tasks.json")).unwrap();
    assert_eq!(serde_json::from_str::<Value>(&frozen).unwrap()["objects"].as_array().unwrap().len(), 2);

    let again = dir.path().join("again");
    let first_dir = first.to_str().unwrap();
    let (code, stderr) = eval(&scenarios, &again, &["--tasks-from", first_dir, "--slips", "0.3"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(tasks_of_runs(&again), tasks_of_runs(&first), "the same tasks, at another slip level");
    assert_eq!(tasks_of_runs(&again).len(), 4);
    assert_eq!(std::fs::read_to_string(again.join("tasks.json")).unwrap(), frozen, "the set is passed on unchanged");
    for object in ["paper_plug_box", "ycb_gelatin_box"] {
        for task in 0..2 {
            let file = |out: &Path, slip: &str| out.join("tasks").join(format!("{object}_task{task}_slip{slip}.toml"));
            assert_eq!(grasp_and_goal(&file(&again, "0.3")), grasp_and_goal(&file(&first, "0")), "{object} task {task}");
        }
    }
    let summary = std::fs::read_to_string(again.join("summary.md")).unwrap();
    assert!(summary.contains("the tasks of `") && summary.contains("tasks.json"), "{summary}");

    // An object the set does not know, and --tasks beside --tasks-from, are refused.
    std::fs::copy(crate::support::repo_path("scenarios/paper_hammer.toml"), scenarios.join("paper_hammer.toml")).unwrap();
    let (code, stderr) = eval(&scenarios, &dir.path().join("third"), &["--tasks-from", first_dir]);
    assert_eq!(code, 1);
    assert!(stderr.contains("has no tasks for the object \"paper_hammer\""), "{stderr}");
    let (code, stderr) = eval(&scenarios, &dir.path().join("fourth"), &["--tasks-from", first_dir, "--tasks", "3"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("--tasks"), "{stderr}");
}
