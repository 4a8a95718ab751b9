//! A push that does not move the grasp is not repeated: its push point is avoided from then on.
//!
//! On this grasp of the YCB spatula (a rotation task drawn by `inhand eval`), the first view's
//! model puts the handle's face at the rotation's push point where the mesh has another face:
//! the pusher touches it, its orbit slides off, and the grasp does not turn. Planning again from
//! the same estimate gives the same push, which the loop used to repeat until its push budget
//! was spent.

use crate::support::{inhand, repo_path};

#[test]
fn a_push_that_did_not_turn_the_grasp_is_avoided_and_the_loop_reaches_its_goal() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("ycb_spatula_rotation.toml");
    let mesh = repo_path("data/ycb/033_spatula.stl");
    std::fs::write(
        &scenario,
        format!(
            r#"name = "ycb_spatula_rotation"

[goal]
angle = 2.0104897990853283
offset = [0.0, 0.0]

[grasp]
angle = 2.6157270400310546
closing_axis = [0.0, 0.0, -1.0]
contact = [0.08575461056309472, -0.15335036616303244, 0.008824295538396032]

[object]
mesh = "{}"

[sim]
slip = 0.0
rotation_slip = 0.0
"#,
            mesh.display()
        ),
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
