//! Planning on what the camera sees (the default): the loop plans on the fused view, and when
//! nothing it has seen gives a plan it turns the held object to look from another view first.

use crate::support::{inhand, repo_path};
use std::path::{Path, PathBuf};

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

/// A scenario file `name`.toml in `dir`: the glue bottle, with `tables` (grasp, goal, sim).
fn glue_bottle_scenario(dir: &Path, name: &str, tables: &str) -> PathBuf {
    let scenario = dir.join(format!("{name}.toml"));
    std::fs::write(&scenario, format!("name = \"{name}\"\n[object]\nshape = \"glue_bottle\"\n{tables}")).unwrap();
    scenario
}

/// Replays `file` (the `.mcap` or `.rrd` of `recording`'s session) and asserts it re-derives
/// every step within 1e-5 with the same plans; returns the replay's JSON.
fn assert_replays_exactly(recording: &inhand::record::Recording, file: &Path) -> serde_json::Value {
    let (code, stdout, stderr) = inhand(&["replay", file.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let replay = json(&stdout);
    assert!(replay["max_contact_diff_m"].as_f64().unwrap() <= 1e-5, "{replay}");
    assert!(replay["max_angle_diff_rad"].as_f64().unwrap() <= 1e-5, "{replay}");
    let steps = replay["steps"].as_array().unwrap();
    let planned = recording.steps.iter().filter(|s| s.plan.is_some()).count();
    assert_eq!(steps.iter().filter(|s| s["pushes_planned"].as_u64().unwrap() > 0).count(), planned, "{replay}");
    assert!(steps.iter().all(|s| s["plan_matches"] == true), "{replay}");
    replay
}

/// The plug box's goal needs a push on a face the first view sees edge-on: with the known mesh
/// the loop plans at once; on the perceived view it must look from another view first.
#[test]
fn a_goal_unplannable_on_the_first_view_is_reached_after_a_look_and_replays_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (mcap, rrd) = (dir.path().join("session.mcap"), dir.path().join("session.rrd"));
    let scenario = repo_path("scenarios/paper_plug_box.toml");
    let (code, stdout, stderr) = inhand(&[
        "run", "--scenario", scenario.to_str().unwrap(), "--seed", "0", "--mcap", mcap.to_str().unwrap(), "--rrd",
        rrd.to_str().unwrap(), "--json",
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let outcome = json(&stdout);
    assert_eq!(outcome["verdict"], "reached", "{stdout}");
    // Every registered estimate was checked against the simulator's truth, in the JSON and the MCAP.
    let (checked, covered) = (outcome["estimates_checked"].as_u64().unwrap(), outcome["estimates_covered"].as_u64().unwrap());
    assert!(checked >= 1 && covered <= checked, "{stdout}");

    // And each one's error: the last is the final estimate's, the truth unmoved since.
    let errors = |field: &str| -> Vec<f64> { outcome[field].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect() };
    let (errors_m, errors_rad) = (errors("registered_errors_m"), errors("registered_errors_rad"));
    assert!(errors_m.len() as u64 >= checked && errors_rad.len() == errors_m.len(), "{stdout}");
    assert!(errors_m.iter().chain(&errors_rad).all(|e| e.is_finite() && *e >= 0.0), "{stdout}");
    assert!((errors_m.last().unwrap() - outcome["estimate_error_m"].as_f64().unwrap()).abs() < 1e-12, "{stdout}");
    assert!((errors_rad.last().unwrap() - outcome["estimate_error_rad"].as_f64().unwrap()).abs() < 1e-12, "{stdout}");

    let recording = inhand::record::read_recording(&mcap).unwrap();
    let recorded_outcome = recording.outcome.as_ref().expect("finished");
    assert_eq!((&recorded_outcome.registered_errors_m, &recorded_outcome.registered_errors_rad), (&errors_m, &errors_rad));
    let recorded = recorded_outcome.calibration;
    assert_eq!((recorded.checked as u64, recorded.covered as u64), (checked, covered));
    let registered = recording.steps.iter().filter(|s| s.estimate.as_ref().is_some_and(|e| e.icp.is_some())).count();
    assert!(checked as usize <= registered, "{checked} checked of {registered} registered estimates");
    let decisions: Vec<&str> = recording.steps.iter().map(|s| s.decision.as_str()).collect();
    let look = decisions.iter().position(|d| d.starts_with("look:")).unwrap_or_else(|| panic!("no look in {decisions:?}"));
    assert_eq!(look, 0, "the first view gives no plan: {decisions:?}");
    assert!(recording.steps[look].plan.is_none() && recording.steps[look].estimate.is_some());
    // The turn is recorded: the joint states between the look and the next frame move the arms.
    let look_time = recording.steps[look].time;
    let next_frame = recording.frames.iter().find(|f| f.step > look).expect("a frame after the look");
    let turning: Vec<_> =
        recording.robot_states.iter().filter(|s| s.time > look_time && s.time <= next_frame.frame.timestamp).collect();
    assert!(turning.len() >= 5, "{} joint states during the turn", turning.len());
    let (first, last) = (turning.first().unwrap(), turning.last().unwrap());
    let moved = first.joint_positions.iter().zip(&last.joint_positions).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(moved > 0.05, "the arms moved by at most {moved} rad during the turn");

    for file in [&mcap, &rrd] {
        let replay = assert_replays_exactly(&recording, file);
        assert!(replay["steps"].as_array().unwrap().len() >= 3, "{replay}");
    }
}

/// The same task planned on the known mesh (the baseline) needs no look.
#[test]
fn the_known_model_baseline_plans_without_looking() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo_path("scenarios/paper_plug_box.toml")).unwrap();
    let scenario = dir.path().join("plug_box_model.toml");
    std::fs::write(&scenario, format!("{text}\n[perception]\nplan_on = \"model\"\n")).unwrap();
    let mcap = dir.path().join("session.mcap");
    let (code, stdout, stderr) =
        inhand(&["run", "--scenario", scenario.to_str().unwrap(), "--seed", "0", "--mcap", mcap.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let recording = inhand::record::read_recording(&mcap).unwrap();
    assert!(recording.steps.iter().all(|s| !s.decision.starts_with("look:")));
}

/// A slide of the glue bottle whose push face lies between the grasping fingers, where no view
/// sees it (a task `inhand eval` draws): the loop looks from every view, then ends `no_plan`,
/// and every look and the verdict say which rules rejected which candidates.
#[test]
fn a_goal_no_view_makes_plannable_ends_no_plan_with_the_planners_reasons() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = glue_bottle_scenario(
        dir.path(),
        "glue_bottle_hidden_face",
        r#"[grasp]
contact = [-0.049291657069530787, 0.002666412673460769, 0.021825234080086908]
closing_axis = [0.0, 0.0, -1.0]
angle = -2.864489883659724
[goal]
offset = [-0.029999876303105882, 0.012193162172395567]
angle = -2.864489883659724
"#,
    );
    let mcap = dir.path().join("session.mcap");
    let (code, stdout, stderr) =
        inhand(&["run", "--scenario", scenario.to_str().unwrap(), "--seed", "0", "--mcap", mcap.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2, "a clean negative verdict: {stdout}{stderr}");
    let outcome = json(&stdout);
    assert_eq!(outcome["verdict"], "no_plan", "{stdout}");
    let recording = inhand::record::read_recording(&mcap).unwrap();
    let decisions: Vec<&str> = recording.steps.iter().map(|s| s.decision.as_str()).collect();
    assert_eq!(outcome["why"].as_str(), decisions.last().copied(), "`run --json` says why: {stdout}");
    let looks: Vec<&&str> = decisions.iter().filter(|d| d.starts_with("look:")).collect();
    assert_eq!(looks.len(), 3, "{decisions:?}");
    let last = decisions.last().expect("steps");
    assert!(last.starts_with("no_plan: "), "{decisions:?}");
    for decision in looks.iter().map(|d| **d).chain([*last]) {
        assert!(decision.contains("candidates rejected (") && decision.contains("no_border"), "{decision}");
    }
}

/// A turn and slide of the glue bottle (a task `inhand eval` draws) that no view makes plannable
/// from the start: after the looks, the loop pushes as far towards the goal as what it has seen
/// allows, sees more, plans again and reaches it; replay re-derives every step.
#[test]
fn a_push_towards_an_unplannable_goal_uncovers_a_plan_and_replays_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = glue_bottle_scenario(
        dir.path(),
        "glue_bottle_progress",
        r#"[grasp]
contact = [-0.014984358496686346, -0.002443193211084445, 0.02183986465661883]
closing_axis = [0.0, 0.0, -1.0]
angle = -0.08438023536178063
[goal]
offset = [0.03276382701571664, 0.0029705177236127624]
angle = 0.9098503866649397
[sim]
slip = 0.15
rotation_slip = 0.15
[perception]
finger_clearance_m = 0.0
"#,
    );
    // The registrations keep the points next to the fingers here: without them this grasp of
    // the bottle's round body is estimated 2-5 mm off instead of 1 mm, and the loop does not
    // reach the goal in 10 pushes (the default's cost on this task; `inhand eval` measures it
    // over many, docs/evaluation.md).
    let (mcap, rrd) = (dir.path().join("session.mcap"), dir.path().join("session.rrd"));
    let (code, stdout, stderr) = inhand(&[
        "run", "--scenario", scenario.to_str().unwrap(), "--seed", "0", "--mcap", mcap.to_str().unwrap(), "--rrd",
        rrd.to_str().unwrap(), "--json",
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert_eq!(json(&stdout)["verdict"], "reached", "{stdout}");
    let recording = inhand::record::read_recording(&mcap).unwrap();
    let decisions: Vec<&str> = recording.steps.iter().map(|s| s.decision.as_str()).collect();
    let progress = decisions.iter().position(|d| d.starts_with("push towards the goal:")).unwrap_or_else(|| panic!("{decisions:?}"));
    // Every look came first, and the push towards the goal says why no plan reached it.
    assert_eq!(decisions[..progress].iter().filter(|d| d.starts_with("look:")).count(), 3, "{decisions:?}");
    assert!(decisions[progress].contains("candidates rejected ("), "{}", decisions[progress]);
    let step = &recording.steps[progress];
    assert!(step.plan.as_ref().is_some_and(|p| !p.pushes.is_empty()), "the step carries its pushes");
    assert!(step.push.as_ref().is_some_and(|p| p.executed), "the push towards the goal was executed");
    // After it, a plan to the goal: a plain push follows.
    assert!(decisions[progress + 1..].contains(&"push"), "{decisions:?}");

    for file in [&mcap, &rrd] {
        assert_replays_exactly(&recording, file);
    }
}
