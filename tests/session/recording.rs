//! A session recorded to MCAP: the file holds the ROS 2 topics, replays to the same estimates and
//! plans, and a copy cut off mid-way still replays up to its last complete chunk.

use crate::support::{inhand, repo_path};
use std::process::Command;

/// A copy of `recording` cut to the fraction `keep` of its bytes (as a killed process leaves it),
/// replayed: it must replay with a cut-off warning and report itself truncated; its steps.
fn replay_cut_copy(recording: &std::path::Path, keep: f64) -> Vec<serde_json::Value> {
    let bytes = std::fs::read(recording).unwrap();
    let extension = recording.extension().and_then(|e| e.to_str()).unwrap_or("bin");
    let cut = recording.with_file_name(format!("cut.{extension}"));
    std::fs::write(&cut, &bytes[..(bytes.len() as f64 * keep) as usize]).unwrap();
    let (code, stdout, stderr) = inhand(&["replay", cut.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("warning") && stderr.contains("cut off"), "{stderr}");
    let partial = json(&stdout);
    assert_eq!(partial["truncated"], true);
    partial["steps"].as_array().unwrap().clone()
}

/// `inhand run` on `scenario` with `extra` arguments, recording to `rrd` and `mcap`, in the
/// background (stdout discarded).
fn spawn_recorded_run(
    scenario: &std::path::Path,
    extra: &[&str],
    rrd: &std::path::Path,
    mcap: &std::path::Path,
    stderr: std::process::Stdio,
) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_inhand"))
        .args(["run", "--scenario", scenario.to_str().unwrap()])
        .args(extra)
        .arg("--rrd")
        .arg(rrd)
        .arg("--mcap")
        .arg(mcap)
        .stdout(std::process::Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap()
}

/// `inhand run --json` of a shipped scenario with `seed`, recording to `rrd` and `mcap`; its
/// stdout (the session must end with a verdict, exit 0 or 2).
fn run_to_files(stem: &str, seed: &str, rrd: &std::path::Path, mcap: &std::path::Path) -> String {
    let scenario = repo_path(&format!("scenarios/{stem}.toml"));
    let (code, stdout, stderr) = inhand(&[
        "run", "--scenario", scenario.to_str().unwrap(), "--seed", seed, "--rrd", rrd.to_str().unwrap(), "--mcap",
        mcap.to_str().unwrap(), "--json",
    ]);
    assert!(code == 0 || code == 2, "{stderr}");
    stdout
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
    // The robot's points left in each segmented view, counted against the simulator's labels.
    let mut fractions: Vec<f64> = run["robot_point_fractions"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(fractions.len() as u64 > pushes, "a view before every push and one after the last: {fractions:?}");
    assert!(fractions.iter().all(|f| (0.0..=1.0).contains(f)), "{fractions:?}");
    fractions.sort_by(f64::total_cmp);
    assert!(fractions[fractions.len() / 2] <= 0.005, "the median frame keeps at most 0.5 % robot points: {fractions:?}");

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
    let partial_steps = &replay_cut_copy(&mcap, 0.6);
    assert!(!partial_steps.is_empty() && partial_steps.len() < replayed.len());
    for (a, b) in partial_steps.iter().zip(replayed) {
        assert_eq!(a, b, "the complete prefix replays as before");
    }

    // Nothing complete left: invalid input.
    let cut = dir.path().join("stub.mcap");
    std::fs::write(&cut, &std::fs::read(&mcap).unwrap()[..40]).unwrap();
    let (code, _, stderr) = inhand(&["replay", cut.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
}

/// The Rerun CLI of the pinned version, when the environment provides it (`.ci/run` installs
/// `rerun-sdk==0.36.3` and sets `INHAND_RERUN_CLI`).
fn rerun_cli() -> Option<std::path::PathBuf> {
    std::env::var_os("INHAND_RERUN_CLI").map(Into::into)
}

/// `rerun rrd verify FILE`, its configuration and caches in a temporary folder (nothing in $HOME).
fn rerun_verify(cli: &std::path::Path, file: &std::path::Path) {
    let home = tempfile::tempdir().unwrap();
    let out = Command::new(cli)
        .args(["rrd", "verify"])
        .arg(file)
        .env("XDG_CONFIG_HOME", home.path())
        .env("XDG_DATA_HOME", home.path())
        .env("XDG_CACHE_HOME", home.path())
        .env("HOME", home.path())
        .output()
        .expect("the rerun CLI runs");
    assert!(out.status.success(), "rerun rrd verify {}: {}", file.display(), String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_session_streamed_to_rerun_decodes_with_the_expected_entities_and_steps() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, mcap) = (dir.path().join("out/session.rrd"), dir.path().join("out/session.mcap"));
    let scenario = repo_path("scenarios/paper_plug_box.toml");
    let run = json(&run_to_files("paper_plug_box", "5", &rrd, &mcap));
    let info = inhand::record::rrd_info(&rrd).expect("the .rrd decodes");
    assert!(!info.truncated, "{:?}", info.warning);
    assert_eq!(info.application_ids.iter().collect::<Vec<_>>(), vec![inhand::record::RERUN_APPLICATION_ID]);
    for entity in [
        "/world", "/world/robot/chain", "/world/robot/mesh/body", "/world/robot/mesh/link_1", "/world/robot/mesh/link_7",
        "/world/robot/mesh/gripper_base", "/world/robot/mesh/finger", "/world/camera", "/world/camera/depth", "/world/camera/cloud",
        "/world/object", "/world/object/model", "/world/plan/path", "/world/plan/fingers", "/world/plan/pushes", "/world/goal",
        "/world/grasp/estimate", "/world/grasp/truth", "/metrics/position_error_mm", "/metrics/angle_error_rad",
        "/metrics/icp_rmse_mm", "/metrics/pushes_executed", "/log/decisions",
    ] {
        assert!(info.entities.contains_key(entity), "no {entity} in {:?}", info.entities.keys().collect::<Vec<_>>());
    }
    // The arms move during the pushes, not only where the loop looks.
    let observations = info.entities["/world/camera/depth"].rows / 2;
    assert!(info.entities["/world/robot/chain"].rows > 3 * observations, "{:?}", info.entities["/world/robot/chain"]);
    // Every recorded joint state poses the links (the mesh itself is static).
    let link = &info.entities["/world/robot/mesh/link_4"];
    assert!(link.has_static && link.archetypes.contains("Mesh3D") && link.archetypes.contains("InstancePoses3D"), "{link:?}");
    assert_eq!(link.rows, info.entities["/world/robot"].rows + 1, "{link:?}");
    let depth = &info.entities["/world/camera/depth"];
    assert!(depth.archetypes.contains("DepthImage") && depth.archetypes.contains("Pinhole"), "{depth:?}");
    assert!(info.entities["/world/plan/path"].archetypes.contains("LineStrips3D"));

    // One step per cycle of the loop, as the MCAP archive counts them; one decision line each
    // and the outcome.
    let (_, stdout, _) = inhand(&["info", mcap.to_str().unwrap(), "--json"]);
    let mcap_info = json(&stdout);
    let steps = mcap_info["topics"].as_array().unwrap().iter().find(|t| t["topic"] == "/inhand/step").unwrap()["message_count"]
        .as_u64()
        .unwrap() as usize;
    assert_eq!(info.step_count(), steps, "{info:?}");
    assert_eq!(info.entities["/log/decisions"].rows, steps + 1);
    let pushes = run["pushes_executed"].as_u64().unwrap() as usize;
    assert!(info.entities["/metrics/pushes_executed"].rows >= pushes);

    // `inhand info` reads it too.
    let (code, stdout, stderr) = inhand(&["info", rrd.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let shown = json(&stdout);
    assert_eq!(shown["format"], "rrd");
    assert_eq!(shown["step_count"].as_u64(), Some(steps as u64));

    // Replaying the MCAP writes a Rerun recording of the re-derived session.
    let replayed = dir.path().join("replayed.rrd");
    let (code, _, stderr) = inhand(&["replay", mcap.to_str().unwrap(), "--rrd", replayed.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let again = inhand::record::rrd_info(&replayed).expect("the replay's .rrd decodes");
    assert!(again.entities.contains_key("/world/plan/path") && again.step_count() >= 1, "{again:?}");

    match rerun_cli() {
        Some(cli) => {
            rerun_verify(&cli, &rrd);
            rerun_verify(&cli, &replayed);
        }
        None => eprintln!("note: INHAND_RERUN_CLI unset, `rerun rrd verify` not run"),
    }

    // Not a Rerun file at all: a clear error.
    let (code, _, stderr) = inhand(&["info", scenario.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("Rerun"), "{stderr}");
}

#[test]
fn an_interrupted_session_still_finishes_both_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, mcap) = (dir.path().join("stopped.rrd"), dir.path().join("stopped.mcap"));
    let scenario = repo_path("scenarios/paper_hammer.toml");
    let child = spawn_recorded_run(&scenario, &["--max-pushes", "50"], &rrd, &mcap, std::process::Stdio::piped());
    // Press Ctrl-C as soon as the session has opened its recordings (the handler is installed
    // before): the session stops at its next cycle.
    let started = std::time::Instant::now();
    while !(rrd.exists() && mcap.exists()) && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let info = inhand::record::rrd_info(&rrd).expect("the .rrd was finalised");
    assert!(!info.truncated, "{:?}", info.warning);
    assert!(info.entities.contains_key("/world") && info.entities.contains_key("/log/decisions"), "{info:?}");
    let (code, stdout, stderr) = inhand(&["info", mcap.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(json(&stdout)["truncated"], false, "the MCAP was closed with its summary");
    if let Some(cli) = rerun_cli() {
        rerun_verify(&cli, &rrd);
    }
}

#[test]
fn the_rrd_of_a_session_replays_to_the_same_estimates_and_plans_as_its_mcap() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, mcap) = (dir.path().join("both.rrd"), dir.path().join("both.mcap"));
    run_to_files("paper_glue_bottle", "2", &rrd, &mcap);
    // The format is told by content: a copy of the .rrd named .mcap still replays as Rerun.
    let disguised = dir.path().join("renamed.mcap");
    std::fs::copy(&rrd, &disguised).unwrap();
    let replay = |file: &std::path::Path| {
        let (code, stdout, stderr) = inhand(&["replay", file.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{stderr}");
        json(&stdout)
    };
    let (from_mcap, from_rrd) = (replay(&mcap), replay(&disguised));
    assert_eq!(from_mcap["format"], "mcap");
    assert_eq!(from_rrd["format"], "rrd");
    assert_eq!(from_rrd["truncated"], false);
    assert!(from_rrd["max_contact_diff_m"].as_f64().unwrap() <= 1e-5, "{from_rrd}");
    assert!(from_rrd["max_angle_diff_rad"].as_f64().unwrap() <= 1e-5, "{from_rrd}");
    let (a, b) = (from_mcap["steps"].as_array().unwrap(), from_rrd["steps"].as_array().unwrap());
    assert!(!a.is_empty());
    assert_eq!(a.len(), b.len(), "{from_mcap}\n{from_rrd}");
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x["step"], y["step"]);
        assert_eq!(x["pushes_planned"], y["pushes_planned"]);
        let (cx, cy) = (x["contact"].as_array().unwrap(), y["contact"].as_array().unwrap());
        for (u, v) in cx.iter().zip(cy) {
            assert!((u.as_f64().unwrap() - v.as_f64().unwrap()).abs() <= 1e-5, "{x} vs {y}");
        }
        assert!((x["angle"].as_f64().unwrap() - y["angle"].as_f64().unwrap()).abs() <= 1e-5, "{x} vs {y}");
    }

    // Cut off mid-way: the prefix replays, with a warning.
    let partial_steps = replay_cut_copy(&rrd, 0.5);
    assert!(!partial_steps.is_empty() && partial_steps.len() <= b.len(), "{partial_steps:?}");
    assert_eq!(partial_steps[0], b[0], "the prefix replays as the whole file did");
}

#[test]
fn an_rrd_without_depth_images_or_session_is_refused_with_what_is_missing() {
    use inhand::record::{Recorder, RerunRecorder, RerunSink};
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("no_frames.rrd");
    let mut recorder = RerunRecorder::create(&RerunSink::File(empty.clone())).unwrap();
    let info = crate::support::bare_session_info("x");
    recorder.start(&info).unwrap();
    recorder.finish(&crate::support::no_plan_outcome()).unwrap();
    let (code, _, stderr) = inhand(&["replay", empty.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("no depth images"), "{stderr}");

    // Written by another program: no session parameters.
    let other = dir.path().join("other.rrd");
    let stream = rerun::RecordingStreamBuilder::new("someone_else").save(&other).unwrap();
    stream.log("points", &rerun::Points3D::new([[0.0f32, 0.0, 0.0]])).unwrap();
    stream.flush_blocking().unwrap();
    drop(stream);
    let (code, _, stderr) = inhand(&["replay", other.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("no session parameters"), "{stderr}");

    // Not a recording at all.
    let junk = dir.path().join("junk.rrd");
    std::fs::write(&junk, b"definitely not rerun").unwrap();
    let (code, _, stderr) = inhand(&["replay", junk.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
}

#[test]
fn a_session_killed_at_any_moment_leaves_recordings_that_replay_up_to_the_cut() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = repo_path("scenarios/paper_plug_box.toml");
    // Kill moments spread over a session (it records ~1 MB of MCAP): after 20 %, 50 % and 80 %.
    for (i, fraction) in [0.2, 0.5, 0.8].into_iter().enumerate() {
        let (rrd, mcap) = (dir.path().join(format!("killed{i}.rrd")), dir.path().join(format!("killed{i}.mcap")));
        let mut child = spawn_recorded_run(&scenario, &["--seed", "5"], &rrd, &mcap, std::process::Stdio::null());
        let target = (1_000_000.0 * fraction) as u64;
        let started = std::time::Instant::now();
        while std::fs::metadata(&mcap).map_or(0, |m| m.len()) < target && started.elapsed().as_secs() < 120 {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        let _ = child.kill(); // SIGKILL: no handler runs, nothing is finalised
        let _ = child.wait();
        let (code, stdout, stderr) = inhand(&["info", mcap.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "kill at {fraction}: {stderr}");
        let info = json(&stdout);
        let (code, stdout, stderr) = inhand(&["replay", mcap.to_str().unwrap(), "--json"]);
        if info["truncated"] == true {
            assert!(stderr.contains("warning"), "kill at {fraction}: {stderr}");
        }
        assert_eq!(code, 0, "kill at {fraction}: {stderr}");
        let replayed = json(&stdout);
        assert!(replayed["max_contact_diff_m"].as_f64().unwrap() <= 1e-9, "kill at {fraction}: {replayed}");
        // The .rrd is either readable up to the cut or, killed before its first flush, refused
        // with a clear one-line error (never a panic).
        let (code, _, stderr) = inhand(&["replay", rrd.to_str().unwrap(), "--json"]);
        assert!(code == 0 || (code == 1 && stderr.trim().lines().count() == 1), "kill at {fraction}: {code} {stderr}");
    }
}
