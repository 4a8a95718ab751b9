//! A simulated session's MCAP read by two ROS 2 readers that inhand did not write: `mcap` with
//! `mcap-ros2-support`, and `rosbags` (issue 17, item 4). The Python check is
//! `tests/support/ros2_readers.py`; `.ci/run` installs the readers in a venv and sets
//! `INHAND_ROS2_PYTHON` to its interpreter.

use super::support::scenario_with;
use inhand::cloud::PointCloud;
use inhand::geometry::Pose;
use inhand::perception::DepthFrame;
use inhand::record::{McapRecorder, PoseRecord, Recorder, RobotState, SessionInfo, SessionOutcome, StepRecord};
use inhand::session::{run_simulated, SimulatedRun};
use serde_json::json;
use std::process::Command;

/// What the session handed its recorder, and the MCAP recorder it also fed.
struct Tee {
    mcap: McapRecorder,
    info: Option<SessionInfo>,
    frames: Vec<(usize, DepthFrame)>,
    states: Vec<RobotState>,
    steps: Vec<StepRecord>,
    outcome: Option<SessionOutcome>,
}

impl Recorder for Tee {
    fn start(&mut self, info: &SessionInfo) -> inhand::Result<()> {
        self.info = Some(info.clone());
        self.mcap.start(info)
    }
    fn robot_state(&mut self, state: &RobotState) -> inhand::Result<()> {
        self.states.push(state.clone());
        self.mcap.robot_state(state)
    }
    fn depth_frame(&mut self, step: usize, frame: &DepthFrame) -> inhand::Result<()> {
        self.frames.push((step, frame.clone()));
        self.mcap.depth_frame(step, frame)
    }
    fn object_model(&mut self, step: usize, time: f64, model: &PointCloud, object_in_world: &Pose) -> inhand::Result<()> {
        self.mcap.object_model(step, time, model, object_in_world)
    }
    fn step(&mut self, record: &StepRecord) -> inhand::Result<()> {
        self.steps.push(record.clone());
        self.mcap.step(record)
    }
    fn finish(&mut self, outcome: &SessionOutcome) -> inhand::Result<()> {
        self.outcome = Some(outcome.clone());
        self.mcap.finish(outcome)
    }
}

fn stamp_ns(seconds: f64) -> u64 {
    (seconds * 1e9).round() as u64
}

/// The values the readers must decode, as `ros2_readers.py` reads them.
fn expected(tee: &Tee) -> serde_json::Value {
    let frames: Vec<_> = tee
        .frames
        .iter()
        .map(|(step, f)| {
            let i = f.intrinsics;
            json!({
                "step": step, "timestamp": f.timestamp, "stamp_ns": stamp_ns(f.timestamp),
                "width": i.width, "height": i.height, "fx_fy_cx_cy": [i.fx, i.fy, i.cx, i.cy],
                "camera": PoseRecord::from(&f.camera_in_world),
            })
        })
        .collect();
    let states: Vec<_> = tee
        .states
        .iter()
        .map(|s| {
            json!({
                "stamp_ns": stamp_ns(s.time), "joint_positions": s.joint_positions, "finger_positions": s.finger_positions,
                "fingertip_in_world": s.fingertip_in_world, "pusher_in_world": s.pusher_in_world,
            })
        })
        .collect();
    let info = tee.info.as_ref().expect("started");
    json!({
        "joint_names": info.joint_names,
        "frames": frames,
        "robot_states": states,
        "steps": tee.steps,
        "outcome": tee.outcome.as_ref().expect("finished"),
    })
}

#[test]
fn two_independent_ros2_readers_decode_every_message_to_the_values_the_session_used() {
    let Some(python) = std::env::var_os("INHAND_ROS2_PYTHON") else {
        eprintln!("note: INHAND_ROS2_PYTHON unset (`.ci/run` sets it), the ROS 2 readers were not run");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("session.mcap");
    let (scenario, text) = scenario_with("paper_hammer", "");
    let run = SimulatedRun { scenario_toml: text, seed: 2, open_loop: false, max_pushes: 3, interrupted: None };
    let mut tee = Tee {
        mcap: McapRecorder::create(&mcap).unwrap(),
        info: None,
        frames: Vec::new(),
        states: Vec::new(),
        steps: Vec::new(),
        outcome: None,
    };
    run_simulated(&scenario, &run, &mut tee).unwrap();
    assert!(tee.frames.len() >= 2 && !tee.steps.is_empty() && tee.states.len() > 10, "a session with pushes");
    assert!(tee.steps.iter().any(|s| s.plan.is_some()) && tee.steps.iter().any(|s| s.estimate.as_ref().is_some_and(|e| e.icp.is_some())));

    let expected_path = dir.path().join("expected.json");
    std::fs::write(&expected_path, expected(&tee).to_string()).unwrap();
    let depth: Vec<u8> = tee.frames.iter().flat_map(|(_, f)| f.depth.iter().flat_map(|d| d.to_le_bytes())).collect();
    let depth_path = dir.path().join("depth.u16");
    std::fs::write(&depth_path, depth).unwrap();

    let script = crate::support::repo_path("tests/support/ros2_readers.py");
    let check = |depth: &std::path::Path| Command::new(&python).arg(&script).arg(&mcap).arg(&expected_path).arg(depth).output().unwrap();
    let out = check(&depth_path);
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "the ROS 2 readers disagree with the session:\n{stderr}");
    let info = inhand::record::recording_info(&mcap).unwrap();
    let reports: Vec<serde_json::Value> = stdout.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let readers: Vec<&str> = reports.iter().map(|r| r["reader"].as_str().unwrap()).collect();
    assert_eq!(readers, ["mcap_ros2", "rosbags"]);
    for report in &reports {
        assert_eq!(report["messages"], info.message_count, "{report}: every message of the file");
        assert_eq!(report["topics"], info.topics.len(), "{report}");
    }

    // The check sees one depth unit off in one pixel.
    let mut altered = std::fs::read(&depth_path).unwrap();
    altered[1001] ^= 1;
    let altered_path = dir.path().join("altered.u16");
    std::fs::write(&altered_path, altered).unwrap();
    let out = check(&altered_path);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("16-bit values differ"), "{}", String::from_utf8_lossy(&out.stderr));
}
