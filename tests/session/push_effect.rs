//! A push that does not move the grasp is not repeated: its push point is avoided from then on.
//!
//! On this grasp of the paper's hammer (a translation-and-rotation task `inhand eval` drew, in
//! the realistic lab), the first push of the plan, a rotation of 0.7 rad, meets the object 10 mm
//! past its push point and turns the grasp by 54 mrad. Planning again from the same estimate
//! gives the same push, which the loop used to repeat until its push budget was spent.

use crate::support::inhand;

#[test]
fn a_push_that_did_not_turn_the_grasp_is_avoided_and_the_loop_reaches_its_goal() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("paper_hammer_task2.toml");
    std::fs::write(
        &scenario,
        r#"name = "paper_hammer_task2_slip0"

[goal]
angle = 3.015905197217964
offset = [0.009228827121874561, -0.0574649095900148]

[grasp]
angle = 2.3158601853120198
closing_axis = [0.0, 0.0, -1.0]
contact = [0.11003058644544815, -0.010694285777840174, 0.024999999999999967]

[object]
shape = "hammer"

[sim]
rotation_slip = 0.0
slip = 0.0
"#,
    )
    .unwrap();
    let mcap = dir.path().join("session.mcap");
    let (code, stdout, stderr) =
        inhand(&["run", "--scenario", scenario.to_str().unwrap(), "--seed", "0", "--mcap", mcap.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let outcome: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(outcome["verdict"], "reached", "{stdout}");

    let recording = inhand::record::read_recording(&mcap).unwrap();
    let pushed: Vec<_> = recording.steps.iter().filter(|s| s.push.as_ref().is_some_and(|p| p.executed)).collect();
    let avoiding = pushed.iter().position(|s| !s.avoided.is_empty()).expect("a step avoids the push point that did not work");
    assert!(avoiding >= 1, "the first push has nothing to avoid yet");
    let failed = nalgebra::Point3::from(pushed[avoiding].avoided[0]);
    let tried = nalgebra::Point3::from(pushed[avoiding - 1].push.as_ref().unwrap().push.push_point);
    assert!((failed - tried).norm() < 1e-12, "the avoided point is the push executed before: {failed} against {tried}");
    for later in &pushed[avoiding..] {
        let point = nalgebra::Point3::from(later.push.as_ref().unwrap().push.push_point);
        assert!((point - failed).norm() > inhand::session::AVOID_RADIUS, "the push at {point} repeats the one at {failed}");
    }

    let (code, stdout, stderr) = inhand(&["replay", mcap.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let replay: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(replay["max_contact_diff_m"].as_f64().unwrap() <= 1e-5, "{replay}");
    assert!(replay["max_angle_diff_rad"].as_f64().unwrap() <= 1e-5, "{replay}");
    // Every recorded plan is planned again: the avoided point reaches the replay through the records.
    let replanned = replay["steps"].as_array().unwrap().iter().filter(|s| s["pushes_planned"].as_u64().unwrap() > 0).count();
    assert_eq!(replanned, recording.steps.iter().filter(|s| s.plan.is_some()).count(), "{replay}");
}
