//! A sharded evaluation merged equals the unsharded one (issue 17, item 6): same runs, same
//! figures, same plot.

use super::command::two_objects;
use crate::support::inhand;
use std::path::Path;

fn eval_args(scenarios: &Path) -> Vec<String> {
    ["eval", "--scenarios", scenarios.to_str().unwrap(), "--tasks", "2", "--seeds", "1", "--slips", "0,0.3", "--jobs", "2", "--json"]
        .map(String::from)
        .to_vec()
}

fn run(args: &[String]) -> String {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, stderr) = inhand(&args);
    assert_eq!(code, 0, "{args:?}: {stderr}");
    stdout
}

/// `runs.json` with the output folder taken out of the task files' paths.
fn runs_json(out: &Path) -> String {
    std::fs::read_to_string(out.join("runs.json")).unwrap().replace(out.to_str().unwrap(), "OUT")
}

#[test]
fn three_shards_merged_give_the_unsharded_reports_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = two_objects(dir.path());
    let whole = dir.path().join("whole");
    let whole_json = run(&[eval_args(&scenarios), vec!["--out".into(), whole.display().to_string()]].concat());

    let parts: Vec<_> = (1..=3).map(|i| dir.path().join(format!("part{i}"))).collect();
    let mut runs_in_parts = 0;
    for (i, part) in parts.iter().enumerate() {
        let shard = format!("{}/3", i + 1);
        run(&[eval_args(&scenarios), vec!["--out".into(), part.display().to_string(), "--shard".into(), shard.clone()]].concat());
        let part_summary = std::fs::read_to_string(part.join("summary.md")).unwrap();
        assert!(part_summary.contains(&format!("Part {shard} of the run list")), "{part_summary}");
        let runs: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(part.join("runs.json")).unwrap()).unwrap();
        runs_in_parts += runs["runs"].as_array().unwrap().len();
        assert!(part.join("shard.json").is_file());
    }
    assert_eq!(runs_in_parts, 16, "the parts split the 16 runs");

    let merged = dir.path().join("merged");
    let mut merge: Vec<String> = vec!["eval".into(), "merge".into()];
    merge.extend(parts.iter().rev().map(|p| p.display().to_string())); // in any order
    merge.extend(["--out".into(), merged.display().to_string(), "--json".into()]);
    let merged_json = run(&merge);

    assert_eq!(merged_json, whole_json, "the JSON summary");
    assert_eq!(runs_json(&merged), runs_json(&whole), "runs.json, run for run");
    let summary = |out: &Path| std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert_eq!(summary(&merged), summary(&whole));
    let plot = |out: &Path| std::fs::read(out.join("success_vs_slip.png")).unwrap();
    assert_eq!(plot(&merged), plot(&whole));
    let tasks = |out: &Path| std::fs::read_dir(out.join("tasks")).unwrap().count();
    assert_eq!(tasks(&merged), tasks(&whole), "every task file written again");

    // A part left out, or given twice, is refused with what is wrong.
    let (code, _, stderr) = inhand(&["eval", "merge", parts[0].to_str().unwrap(), parts[1].to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(stderr.contains("parts 3/3 are missing"), "{stderr}");
    let (code, _, stderr) = inhand(&["eval", "merge", parts[0].to_str().unwrap(), parts[0].to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(stderr.contains("part 1/3 is given twice"), "{stderr}");
    let (code, _, stderr) = inhand(&["eval", "--shard", "4/3"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("1 <= I <= N"), "{stderr}");
}
