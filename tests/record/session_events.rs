//! A session-shaped sequence of events, built by hand, and a recorder that writes it.

use inhand::cloud::PointCloud;
use inhand::geometry::Pose;
use inhand::nalgebra::{Point3, Translation3, Unit, UnitQuaternion, Vector3};
use inhand::perception::{CameraIntrinsics, DepthFrame};
use inhand::record::{
    EstimateRecord, GraspRecord, IcpRecord, McapRecorder, PlanRecord, PlannedPush, PoseRecord, PushRecord, Recorder,
    RobotState, SessionInfo, SessionOutcome, StepRecord, Verdict,
};
use std::path::Path;

/// Cycles of the hand-made session.
pub(crate) const CYCLES: usize = 3;
/// Robot states per cycle.
pub(crate) const STATES_PER_CYCLE: usize = 4;

/// The events of one session.
#[derive(Debug, Clone)]
pub(crate) struct SessionEvents {
    pub(crate) info: SessionInfo,
    pub(crate) states: Vec<RobotState>,
    pub(crate) frames: Vec<(usize, DepthFrame)>,
    pub(crate) objects: Vec<(usize, f64, Pose)>,
    pub(crate) steps: Vec<StepRecord>,
    pub(crate) outcome: SessionOutcome,
}

fn pose(seed: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(0.1 * seed + 1e-13, -0.3 + seed / 7.0, 0.25 + seed.sin() / 3.0),
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(Vector3::new(seed, 1.0, 0.3)), 0.1 + seed / 3.0),
    )
}

fn state(time: f64, k: usize) -> RobotState {
    let x = k as f64;
    RobotState {
        time,
        joint_positions: (0..14).map(|j| (j as f64 * 0.1 + x / 3.0).sin()).collect(),
        joint_velocities: (0..14).map(|j| (j as f64 - x) / 9.0).collect(),
        finger_positions: [0.0125 + x * 1e-4, 0.01 / 3.0],
        fingertip_in_world: PoseRecord::from(&pose(x)),
        pusher_in_world: PoseRecord::from(&pose(x + 0.5)),
    }
}

fn frame(time: f64, k: usize) -> DepthFrame {
    let intrinsics = CameraIntrinsics::kinect_v2();
    let (w, h) = (intrinsics.width as usize, intrinsics.height as usize);
    // A pattern with zeros, the full u16 range and odd/even bytes, different per frame.
    let depth = (0..w * h).map(|i| if i % 97 == 0 { 0 } else { ((i * 31 + k * 1009) % 65536) as u16 }).collect();
    DepthFrame::new(depth, intrinsics, pose(10.0 + k as f64), time).expect("valid frame")
}

fn step_record(k: usize, time: f64, frame_time: f64) -> StepRecord {
    let grasp = GraspRecord { contact: [0.01 * k as f64, -0.02 / 3.0], angle: 0.7 / (k as f64 + 1.0), object_in_fingertip: PoseRecord::from(&pose(k as f64 / 3.0)) };
    let push = PlannedPush {
        kind: "rotation".into(),
        push_point: [0.1 / 3.0, 0.2, 0.3],
        push_direction: [0.0, 1.0, 0.0],
        rotation: Some(0.1 / 7.0),
        translation: None,
        contact_before: grasp.contact,
        angle_before: grasp.angle,
    };
    StepRecord {
        step: k,
        time,
        estimate: Some(EstimateRecord {
            grasp,
            position_sigma_m: 1e-3 / 3.0,
            angle_sigma_rad: 0.01 / 7.0,
            icp: (k > 0).then(|| IcpRecord { converged: true, status: "converged".into(), iterations: 12, inlier_ratio: 0.9 / 1.1, rmse: 4e-4 / 3.0 }),
            model_points: 1000 + k,
            frame_times: vec![frame_time],
        }),
        truth: Some(grasp),
        plan: (k + 1 < CYCLES).then(|| PlanRecord { pushes: vec![push.clone()], final_contact: [0.05, 0.0], final_angle: 1.0 / 3.0 }),
        push: (k + 1 < CYCLES).then(|| PushRecord { plan_index: 0, push, report: vec!["moved".into()], executed: true }),
        decision: if k + 1 < CYCLES { "push".into() } else { "reached".into() },
        avoided: if k == 1 { vec![[0.01, -0.02, 1.0 / 3.0]] } else { Vec::new() },
    }
}

/// The hand-made session: per cycle, robot states, a 512×424 frame, an object model, a step.
pub(crate) fn session_events() -> SessionEvents {
    let info = SessionInfo {
        scenario_name: "hammer".into(),
        scenario_toml: "[object]\nkind = \"hammer\"\n# ünïcode\n".into(),
        scenario_path: "/tmp/scénario.toml".into(),
        seed: u64::MAX - 7,
        open_loop: false,
        max_pushes: 10,
        version: "0.1.0".into(),
        grasping_arm: "right".into(),
        joint_names: (0..14).map(|j| format!("yumi_joint_{j}")).collect(),
    };
    let (mut states, mut frames, mut objects, mut steps) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..CYCLES {
        let base = k as f64 * 1.5;
        for s in 0..STATES_PER_CYCLE {
            states.push(state(base + s as f64 * 0.1, k * STATES_PER_CYCLE + s));
        }
        // Not on a nanosecond grid: the exact timestamp must survive.
        let frame_time = base + 0.1 + 0.2 + 0.5;
        frames.push((k, frame(frame_time, k)));
        objects.push((k, frame_time + 0.25, pose(20.0 + k as f64)));
        steps.push(step_record(k, frame_time + 0.25, frame_time));
    }
    let outcome = SessionOutcome {
        success: true,
        seed: info.seed,
        pushes_executed: CYCLES - 1,
        replans: 1,
        position_error_m: 1e-3 / 3.0,
        angle_error_rad: 0.02 / 7.0,
        estimate_error_m: 5e-4 / 3.0,
        estimate_error_rad: 0.01 / 9.0,
        verdict: Verdict::Reached,
        calibration: Default::default(),
        robot_point_fractions: vec![0.0, 1.0 / 3.0, 2e-3],
        registered_errors_m: vec![4e-4, 1e-3 / 3.0],
        registered_errors_rad: vec![2e-3, 0.01 / 7.0],
    };
    SessionEvents { info, states, frames, objects, steps, outcome }
}

/// Writes the events in session order (per cycle: states, frame, model, step); `finish` last
/// when `finished`.
pub(crate) fn write_session(path: &Path, events: &SessionEvents, finished: bool) {
    let model = PointCloud::new(vec![Point3::new(0.0, 0.0, 0.0)], None).expect("cloud");
    let mut recorder = McapRecorder::create(path).expect("create");
    recorder.start(&events.info).expect("start");
    for k in 0..CYCLES {
        for s in &events.states[k * STATES_PER_CYCLE..(k + 1) * STATES_PER_CYCLE] {
            recorder.robot_state(s).expect("robot state");
        }
        let (step, frame) = &events.frames[k];
        recorder.depth_frame(*step, frame).expect("frame");
        let (step, time, object) = &events.objects[k];
        recorder.object_model(*step, *time, &model, object).expect("model");
        recorder.step(&events.steps[k]).expect("step");
    }
    if finished {
        recorder.finish(&events.outcome).expect("finish");
    } else {
        // A killed process: the file stays as the last flush left it (no summary, no footer).
        std::mem::forget(recorder);
    }
}
