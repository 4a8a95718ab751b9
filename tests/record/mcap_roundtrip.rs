//! A session written with `McapRecorder` reads back exactly, and `recording_info` lists it.

use super::session_events::{session_events, write_session, CYCLES, STATES_PER_CYCLE};
use inhand::geometry::Pose;
use inhand::record::{read_recording, recording_info, PoseRecord, Recorder, McapRecorder};

fn assert_poses_close(a: &Pose, b: &Pose) {
    assert!((a.translation.vector - b.translation.vector).norm() < 1e-12, "{a:?} vs {b:?}");
    assert!(a.rotation.angle_to(&b.rotation) < 1e-12, "{a:?} vs {b:?}");
}

fn pose(record: &PoseRecord) -> Pose {
    Pose::from(record)
}

#[test]
fn a_recorded_session_reads_back_exactly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("session.mcap");
    let events = session_events();
    write_session(&path, &events, true);

    let recording = read_recording(&path).expect("readable");
    assert!(!recording.truncated, "{:?}", recording.warning);
    assert_eq!(recording.warning, None);
    assert_eq!(recording.session, events.info);
    assert_eq!(recording.steps, events.steps);
    assert_eq!(recording.outcome, Some(events.outcome));

    assert_eq!(recording.frames.len(), CYCLES);
    for (read, (step, written)) in recording.frames.iter().zip(&events.frames) {
        assert_eq!(read.step, *step);
        assert_eq!(read.frame.depth, written.depth, "depth must be bit-identical");
        assert_eq!(read.frame.intrinsics, written.intrinsics);
        assert_eq!(read.frame.timestamp.to_bits(), written.timestamp.to_bits());
        assert_poses_close(&read.frame.camera_in_world, &written.camera_in_world);
    }

    assert_eq!(recording.robot_states.len(), CYCLES * STATES_PER_CYCLE);
    for (read, written) in recording.robot_states.iter().zip(&events.states) {
        assert!((read.time - written.time).abs() <= 1e-9, "stamps hold nanoseconds");
        assert_eq!(read.joint_positions, written.joint_positions);
        assert_eq!(read.joint_velocities, written.joint_velocities);
        assert_eq!(read.finger_positions, written.finger_positions);
        assert_poses_close(&pose(&read.fingertip_in_world), &pose(&written.fingertip_in_world));
        assert_poses_close(&pose(&read.pusher_in_world), &pose(&written.pusher_in_world));
    }

    assert_eq!(recording.object_estimates.len(), CYCLES);
    for (read, (_, time, object)) in recording.object_estimates.iter().zip(&events.objects) {
        assert!((read.time - time).abs() <= 1e-9);
        assert_poses_close(&read.object_in_world, object);
    }
}

#[test]
fn recording_info_lists_topics_schemas_and_message_counts() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("session.mcap");
    let events = session_events();
    write_session(&path, &events, true);

    let info = recording_info(&path).expect("info");
    assert_eq!(info.profile, "ros2");
    assert!(!info.truncated);
    let states = (CYCLES * STATES_PER_CYCLE) as u64;
    let cycles = CYCLES as u64;
    let expected = [
        ("/tf_static", "tf2_msgs/msg/TFMessage", "ros2msg", "cdr", 1),
        ("/joint_states", "sensor_msgs/msg/JointState", "ros2msg", "cdr", states),
        ("/tf", "tf2_msgs/msg/TFMessage", "ros2msg", "cdr", states + 2 * cycles),
        ("/inhand/frame", "inhand_msgs/msg/FrameStamp", "ros2msg", "cdr", cycles),
        ("/camera/depth/camera_info", "sensor_msgs/msg/CameraInfo", "ros2msg", "cdr", cycles),
        ("/camera/depth/image_raw", "sensor_msgs/msg/Image", "ros2msg", "cdr", cycles),
        ("/inhand/step", "inhand_msgs/msg/Step", "ros2msg", "cdr", cycles),
        ("/inhand/outcome", "inhand_msgs/msg/SessionOutcome", "ros2msg", "cdr", 1),
    ];
    let listed: Vec<_> = info
        .topics
        .iter()
        .map(|t| (t.topic.as_str(), t.schema_name.as_str(), t.schema_encoding.as_str(), t.message_encoding.as_str(), t.message_count))
        .collect();
    assert_eq!(listed, expected);
    assert_eq!(info.message_count, expected.iter().map(|e| e.4).sum::<u64>());
    assert_eq!(info.start_time_s, Some(0.0));
    let last_step_time = events.steps.last().expect("steps").time;
    assert!((info.end_time_s.expect("end") - last_step_time).abs() < 1e-9);
    let keys = &info.metadata["session"];
    for key in ["schema_version", "clock", "scenario_name", "scenario_toml", "seed", "version", "open_loop", "max_pushes", "grasping_arm", "session_info_json"] {
        assert!(keys.iter().any(|k| k == key), "metadata key {key} missing from {keys:?}");
    }
    let json = serde_json::to_value(&info).expect("serializable");
    assert_eq!(json["topics"][5]["schema_name"], "sensor_msgs/msg/Image");
}

#[test]
fn finish_is_safe_to_call_again_and_events_after_it_are_errors() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("session.mcap");
    let events = session_events();
    let mut recorder = McapRecorder::create(&path).expect("create");
    recorder.start(&events.info).expect("start");
    recorder.finish(&events.outcome).expect("finish");
    recorder.finish(&events.outcome).expect("second finish is a no-op");
    assert!(recorder.step(&events.steps[0]).is_err());
    let recording = read_recording(&path).expect("readable");
    assert_eq!(recording.outcome, Some(events.outcome));
    assert!(recording.frames.is_empty() && !recording.truncated);
}

#[test]
fn events_before_start_and_frames_not_in_millimetres_are_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let events = session_events();
    let mut recorder = McapRecorder::create(dir.path().join("a.mcap")).expect("create");
    assert!(recorder.step(&events.steps[0]).is_err(), "step before start");
    recorder.start(&events.info).expect("start");
    let mut frame = events.frames[0].1.clone();
    frame.intrinsics.depth_scale = 0.0001;
    assert!(recorder.depth_frame(0, &frame).is_err());
}
