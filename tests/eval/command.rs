//! `inhand eval` on a tiny configuration: the table, the JSON and the plot agree with the runs,
//! and every run can be repeated from its task file.

use crate::support::{inhand, repo_path};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// A folder with the paper's plug box and the YCB gelatin box (by an absolute mesh path).
pub(super) fn two_objects(dir: &Path) -> std::path::PathBuf {
    let scenarios = dir.join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    std::fs::copy(repo_path("scenarios/paper_plug_box.toml"), scenarios.join("paper_plug_box.toml")).unwrap();
    let gelatin = std::fs::read_to_string(repo_path("scenarios/ycb_gelatin_box.toml")).unwrap();
    let mesh = repo_path("data/ycb/009_gelatin_box.stl");
    let gelatin = gelatin.replace("../data/ycb/009_gelatin_box.stl", mesh.to_str().unwrap());
    std::fs::write(scenarios.join("ycb_gelatin_box.toml"), gelatin).unwrap();
    std::fs::write(scenarios.join("notes.txt"), "not a scenario").unwrap();
    scenarios
}

/// `successes/runs` of each row of the per-object table: (object, mode) → (successes, runs).
fn table_counts(summary: &str) -> Vec<(String, String, usize, usize)> {
    let table = summary.split("## Per object").nth(1).expect("a per-object table");
    let table = table.split("\n## ").next().unwrap_or(table);
    table
        .lines()
        .filter(|line| line.starts_with("| ") && !line.starts_with("| object") && !line.starts_with("| **all**"))
        .map(|line| {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let (successes, runs) = cells[3].split(' ').next().unwrap().split_once('/').unwrap();
            (cells[1].to_string(), cells[2].replace(' ', "_"), successes.parse().unwrap(), runs.parse().unwrap())
        })
        .collect()
}

#[test]
fn tiny_eval_writes_a_table_json_and_plot_that_agree() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = two_objects(dir.path());
    let out = dir.path().join("out");
    let args = ["eval", "--scenarios", scenarios.to_str().unwrap(), "--tasks", "2", "--seeds", "1", "--slips", "0,0.3"];
    let (code, stdout, stderr) = inhand(&[&args[..], &["--out", out.to_str().unwrap(), "--json"]].concat());
    assert_eq!(code, 0, "{stderr}");
    let summary: Value = serde_json::from_str(&stdout).expect("one JSON object on stdout");
    assert_eq!(summary["schema_version"], 1);
    let runs: Value = serde_json::from_str(&std::fs::read_to_string(out.join("runs.json")).unwrap()).unwrap();
    let runs = runs["runs"].as_array().unwrap();
    // 2 objects × 2 tasks × 2 slip levels × 1 seed × 2 modes.
    assert_eq!(runs.len(), 16);
    assert_eq!(summary["runs"], 16);

    let table = table_counts(&std::fs::read_to_string(out.join("summary.md")).unwrap());
    assert_eq!(table.len(), 4, "two objects, two modes: {table:?}");
    for (object, mode, successes, count) in &table {
        let of_row: Vec<&Value> = runs.iter().filter(|r| r["object"] == object.as_str() && r["mode"] == mode.as_str()).collect();
        let reached = of_row.iter().filter(|r| r["success"] == true).count();
        assert_eq!((*successes, *count), (reached, of_row.len()), "{object} {mode}: the table counts the runs");
        let stats = &summary["per_object"][object][mode];
        assert_eq!((stats["successes"].as_u64(), stats["runs"].as_u64()), (Some(reached as u64), Some(of_row.len() as u64)));
    }
    for mode in ["closed_loop", "open_loop"] {
        let of_mode: Vec<&Value> = runs.iter().filter(|r| r["mode"] == mode).collect();
        let rate = of_mode.iter().filter(|r| r["success"] == true).count() as f64 / of_mode.len() as f64;
        assert_eq!(summary[format!("{mode}_success_rate")].as_f64(), Some(rate));
    }
    // Every run has the fields of `run --json`, and says why exactly when it did not end reached.
    for run in runs {
        for field in ["success", "seed", "pushes_executed", "replans", "position_error_m", "angle_error_rad", "verdict"] {
            assert!(!run[field].is_null(), "{field} in {run}");
        }
        let reached = run["verdict"] == "reached";
        assert_eq!(run["why"].as_str().is_some_and(|why| !why.is_empty()), !reached, "{run}");
    }
    assert!(runs.iter().any(|r| r["why"].is_string()), "some run of the tiny evaluation fails and says why");

    let png = std::fs::read(out.join("success_vs_slip.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((width, height), (800, 500));

    // A run repeated from its task file ends the same way, for the same reason.
    let run = runs.iter().find(|r| r["mode"] == "open_loop" && r["why"].is_string()).or(runs.iter().find(|r| r["mode"] == "open_loop")).unwrap();
    let seed = run["seed"].to_string();
    let file = run["scenario_file"].as_str().unwrap();
    let (_, again, stderr) = inhand(&["run", "--scenario", file, "--seed", &seed, "--open-loop", "--json"]);
    let again: Value = serde_json::from_str(&again).unwrap_or_else(|_| panic!("{stderr}"));
    assert_eq!(again["verdict"], run["verdict"]);
    assert_eq!(again["position_error_m"], run["position_error_m"]);
    assert_eq!(again["why"], run["why"]);
}

#[test]
fn eval_of_a_folder_without_scenarios_is_a_one_line_error() {
    let dir = tempfile::tempdir().unwrap();
    let (code, stdout, stderr) = inhand(&["eval", "--scenarios", dir.path().to_str().unwrap(), "--out", dir.path().join("out").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(stdout.is_empty());
    assert!(stderr.contains("no scenario files") && stderr.trim().lines().count() == 1, "{stderr}");
    let (code, _, stderr) = inhand(&["eval", "--scenarios", "scenarios", "--slips", "0,nan"]);
    assert_eq!(code, 1, "{stderr}");
    // `compare` takes folders in pairs.
    let folder = dir.path().to_str().unwrap();
    let (code, stdout, stderr) = inhand(&["eval", "compare", folder, folder, folder]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stdout.is_empty() && stderr.contains("folders in pairs") && stderr.trim().lines().count() == 1, "{stderr}");
}

#[test]
fn ctrl_c_writes_the_reports_of_the_runs_made_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = dir.path().join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    std::fs::copy(repo_path("scenarios/paper_plug_box.toml"), scenarios.join("paper_plug_box.toml")).unwrap();
    let out = dir.path().join("out");
    // 4 tasks x 4 slip levels x 3 seeds x 2 modes = 96 runs, one at a time: far longer than the wait.
    let args = ["eval", "--scenarios", scenarios.to_str().unwrap(), "--tasks", "4", "--seeds", "3", "--jobs", "1"];
    let child = Command::new(env!("CARGO_BIN_EXE_inhand"))
        .args(args)
        .args(["--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !out.join("tasks").exists() && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.contains("Interrupted"), "{summary}");
    let runs: Value = serde_json::from_str(&std::fs::read_to_string(out.join("runs.json")).unwrap()).unwrap();
    let made = runs["runs"].as_array().unwrap().len();
    assert!(made < 96, "{made} runs");
    let counted: usize = table_counts(&summary).iter().map(|row| row.3).sum();
    assert_eq!(counted, made, "the table counts exactly the runs made");
}
