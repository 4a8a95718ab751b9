//! The robot in the Rerun recording: every URDF mesh is in the `.rrd` once, with its triangles,
//! and its instances are posed at every joint state (a moved joint turns its link and everything
//! after it, a finger opening moves the fingers). Read back with Rerun's own decoder.

use inhand::control::{yumi::default_grasp_configuration, DualArmModel};
use inhand::geometry::Pose;
use inhand::record::{PoseRecord, Recorder, RerunRecorder, RerunSink, RobotState};
use rerun::components::{RotationQuat, Translation3D, TriangleIndices};
use rerun::log::{Chunk, LogMsg, RowId};
use rerun::{ComponentIdentifier, StoreKind};
use std::collections::BTreeMap;
use std::path::Path;

const LINKS: [&str; 7] = ["link_1", "link_2", "link_3", "link_4", "link_5", "link_6", "link_7"];

fn mesh_entity(part: &str) -> String {
    format!("/world/robot/mesh/{part}")
}

/// One instance pose as logged: translation and quaternion (x, y, z, w).
type Instance = ([f32; 3], [f32; 4]);

/// What the file holds for the robot's meshes: per entity, the triangle count of its mesh and
/// its instance poses, one list per logged row (logging order).
#[derive(Debug, Default)]
struct RobotInFile {
    triangles: BTreeMap<String, usize>,
    poses: BTreeMap<String, Vec<(RowId, Vec<Instance>)>>,
}

fn read_robot(path: &Path) -> RobotInFile {
    let bytes = std::fs::read(path).expect("the .rrd reads");
    let mut robot = RobotInFile::default();
    for message in re_log_encoding::DecoderApp::decode_lazy(bytes.as_slice()) {
        let LogMsg::ArrowMsg(store, arrow) = message.expect("a sound message") else { continue };
        if store.kind() != StoreKind::Recording {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).expect("a sound chunk");
        let entity = chunk.entity_path().to_string();
        if !entity.starts_with("/world/robot/mesh/") {
            continue;
        }
        for (row, id) in chunk.row_ids().enumerate() {
            let indices = chunk.component_batch::<TriangleIndices>(ComponentIdentifier::from("Mesh3D:triangle_indices"), row);
            if let Some(indices) = indices {
                let previous = robot.triangles.insert(entity.clone(), indices.expect("triangle indices decode").len());
                assert!(previous.is_none(), "{entity}: the mesh is logged more than once");
            }
            let translations = chunk.component_batch::<Translation3D>(ComponentIdentifier::from("InstancePoses3D:translations"), row);
            let Some(translations) = translations else { continue };
            let quaternions = chunk.component_batch::<RotationQuat>(ComponentIdentifier::from("InstancePoses3D:quaternions"), row);
            let translations = translations.expect("translations decode");
            let quaternions = quaternions.expect("rotations beside the translations").expect("rotations decode");
            assert_eq!(translations.len(), quaternions.len(), "{entity}");
            let instances = translations.iter().zip(&quaternions).map(|(t, q)| (t.0 .0, q.0 .0)).collect();
            robot.poses.entry(entity.clone()).or_default().push((id, instances));
        }
    }
    for rows in robot.poses.values_mut() {
        rows.sort_by_key(|(id, _)| *id);
    }
    robot
}

fn state(time: f64, joints: &[f64], fingers: [f64; 2]) -> RobotState {
    let identity = PoseRecord::from(&Pose::identity());
    RobotState {
        time,
        joint_positions: joints.to_vec(),
        joint_velocities: vec![0.0; joints.len()],
        finger_positions: fingers,
        fingertip_in_world: identity,
        pusher_in_world: identity,
    }
}

fn distance(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The triangle count a binary STL declares (bytes 80..84).
fn stl_triangles(relative: &str) -> usize {
    let bytes = std::fs::read(crate::support::data_file(&format!("yumi/meshes/{relative}"))).expect("the STL reads");
    u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize
}

#[test]
fn the_recording_draws_every_link_mesh_posed_at_every_joint_state() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("robot.rrd");
    let mut recorder = RerunRecorder::create(&RerunSink::File(path.clone())).expect("the .rrd is created");
    let info = crate::support::bare_session_info("robot");
    recorder.start(&info).expect("the session starts");
    // Three states 10 ms apart: the left arm's 4th joint (chain order: it turns link_4) moves,
    // then the left fingers open 5 mm.
    let q0: Vec<f64> = default_grasp_configuration().iter().copied().collect();
    let mut q1 = q0.clone();
    q1[3] += 0.3;
    for (time, q, fingers) in [(0.00, &q0, [0.010, 0.010]), (0.01, &q1, [0.010, 0.010]), (0.02, &q1, [0.015, 0.010])] {
        recorder.robot_state(&state(time, q, fingers)).expect("the state is recorded");
    }
    recorder.finish(&crate::support::no_plan_outcome()).expect("the recording is finished");

    let robot = read_robot(&path);
    // Each mesh once, with all the triangles of its STL.
    let meshes = [("body", "coarse/body.stl"), ("gripper_base", "gripper/coarse/base.stl"), ("finger", "gripper/coarse/finger.stl")];
    let links = LINKS.map(|link| (link, format!("coarse/{link}.stl")));
    for (part, stl) in meshes.iter().map(|&(p, s)| (p, s.to_string())).chain(links) {
        let triangles = robot.triangles.get(&mesh_entity(part)).copied();
        assert_eq!(triangles, Some(stl_triangles(&stl)), "{part}: {:?}", robot.triangles);
    }
    assert!(!robot.poses.contains_key(&mesh_entity("body")), "the body does not move");

    // Every state posed every moving part: each link and gripper base for both arms, 4 fingers.
    let rows = |part: &str| -> Vec<Vec<Instance>> {
        robot.poses.get(&mesh_entity(part)).unwrap_or_else(|| panic!("no poses of {part}")).iter().map(|r| r.1.clone()).collect()
    };
    for part in LINKS.iter().chain(&["gripper_base"]) {
        let rows = rows(part);
        assert_eq!(rows.len(), 3, "{part}");
        assert!(rows.iter().all(|r| r.len() == 2), "{part}: {rows:?}");
    }
    // The moved joint turns its own link and those after it, of the left arm only.
    for (i, link) in LINKS.iter().enumerate() {
        let rows = rows(link);
        let (left_moved, right_moved) = (rows[0][0] != rows[1][0], rows[0][1] != rows[1][1]);
        assert_eq!(left_moved, i >= 3, "{link} left: {:?} then {:?}", rows[0][0], rows[1][0]);
        assert!(!right_moved, "{link} right");
        assert_eq!(rows[1], rows[2], "{link}: only the fingers changed");
    }
    // Turning about its own axis keeps link_4's origin and turns it by the joint's angle.
    let link_4 = rows("link_4");
    assert!(distance(link_4[0][0].0, link_4[1][0].0) < 1e-6);
    let dot: f32 = (0..4).map(|k| link_4[0][0].1[k] * link_4[1][0].1[k]).sum();
    assert!((2.0 * dot.abs().min(1.0).acos() - 0.3).abs() < 1e-4, "turned by {} rad", 2.0 * dot.abs().acos());

    // Opening the left fingers by 5 mm moves each left finger 5 mm; the right ones stay.
    let fingers = rows("finger");
    assert!(fingers.iter().all(|r| r.len() == 4), "{fingers:?}");
    for (k, (before, after)) in fingers[1].iter().zip(&fingers[2]).enumerate() {
        let moved = distance(before.0, after.0);
        let expected = if k < 2 { 0.005 } else { 0.0 };
        assert!((moved - expected).abs() < 1e-6, "finger {k} moved {moved} m");
        assert_eq!(before.1, after.1, "finger {k} does not turn");
    }
    // And they are where the model puts them.
    let model = DualArmModel::yumi();
    let q = inhand::control::JointVector::from_column_slice(&q1);
    let grasping = model.finger_poses(inhand::control::Arm::Left, &inhand::control::Arm::Left.joints(&q), 0.015)[0];
    let t = grasping.translation.vector;
    assert!(distance(fingers[2][0].0, [t.x as f32, t.y as f32, t.z as f32]) < 1e-6, "{:?} vs {t:?}", fingers[2][0].0);
}
