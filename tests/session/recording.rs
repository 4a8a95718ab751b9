//! A session recorded to MCAP: the file holds the ROS 2 topics, replays to the same estimates and
//! plans, and a copy cut off mid-way still replays up to its last complete chunk.

use crate::support::repo_path;
use std::process::Command;

fn inhand(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_inhand")).args(args).output().expect("the binary runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

#[test]
fn a_recorded_session_replays_to_the_same_estimates_and_plans() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("session.mcap");
    let scenario = repo_path("scenarios/paper_plug_box.toml");
    let (code, stdout, stderr) =
        inhand(&["run", "--scenario", scenario.to_str().unwrap(), "--seed", "3", "--mcap", mcap.to_str().unwrap(), "--json"]);
    assert!(code == 0 || code == 2, "{stderr}");
    let run = json(&stdout);
    let pushes = run["pushes_executed"].as_u64().unwrap();
    assert!(pushes >= 2);

    let (code, stdout, stderr) = inhand(&["info", mcap.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let info = json(&stdout);
    let topics = info["topics"].as_array().unwrap();
    let schema = |topic: &str| -> (String, u64) {
        let t = topics.iter().find(|t| t["topic"] == topic).unwrap_or_else(|| panic!("no topic {topic}"));
        (t["schema_name"].as_str().unwrap().to_string(), t["message_count"].as_u64().unwrap())
    };
    assert_eq!(schema("/camera/depth/image_raw").0, "sensor_msgs/msg/Image");
    assert_eq!(schema("/camera/depth/camera_info").0, "sensor_msgs/msg/CameraInfo");
    assert_eq!(schema("/joint_states").0, "sensor_msgs/msg/JointState");
    assert_eq!(schema("/tf").0, "tf2_msgs/msg/TFMessage");
    let (_, frames) = schema("/camera/depth/image_raw");
    let (_, steps) = schema("/inhand/step");
    assert_eq!(schema("/camera/depth/camera_info").1, frames, "one CameraInfo per image");
    assert!(frames >= pushes + 1, "a frame before every push and one after the last");
    assert!(steps >= pushes + 1);
    assert_eq!(schema("/inhand/outcome").1, 1);
    assert_eq!(info["truncated"], false);

    let (code, stdout, stderr) = inhand(&["replay", mcap.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let replay = json(&stdout);
    assert_eq!(replay["format"], "mcap");
    assert_eq!(replay["truncated"], false);
    let replayed = replay["steps"].as_array().unwrap();
    assert!(replayed.len() as u64 >= pushes + 1, "{replay}");
    assert!(replay["max_contact_diff_m"].as_f64().unwrap() <= 1e-9, "{replay}");
    assert!(replay["max_angle_diff_rad"].as_f64().unwrap() <= 1e-9, "{replay}");
    assert!(replayed.iter().filter(|s| s["pushes_planned"].as_u64().unwrap() > 0).count() as u64 >= pushes);

    // Cut off mid-way, as a killed process would leave it.
    let bytes = std::fs::read(&mcap).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let (code, stdout, stderr) = inhand(&["replay", cut.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("warning") && stderr.contains("cut off"), "{stderr}");
    let partial = json(&stdout);
    assert_eq!(partial["truncated"], true);
    let partial_steps = partial["steps"].as_array().unwrap();
    assert!(!partial_steps.is_empty() && partial_steps.len() < replayed.len());
    for (a, b) in partial_steps.iter().zip(replayed) {
        assert_eq!(a, b, "the complete prefix replays as before");
    }

    // Nothing complete left: invalid input.
    std::fs::write(&cut, &bytes[..40]).unwrap();
    let (code, _, stderr) = inhand(&["replay", cut.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
}
