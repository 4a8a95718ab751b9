//! The simulated lab as perception meets it: a shipped scenario's robot holding the object, its
//! camera, what perception is told of the robot, and the simulator's per-pixel ground truth.

use crate::support::scenario;
use inhand::control::{Arm, DualArm, DualArmModel, JointVector};
use inhand::nalgebra::Point3;
use inhand::session::{gripper_bodies, PerceptionConfig, RobotView, Task};
use inhand::sim::{CameraConfig, DepthCamera, RenderedFrame, SimRobot, SurfaceLabel};

/// A shipped scenario's lab: the simulated robot holding the object, and its camera, adjusted by
/// `camera`.
pub(super) fn lab_with(stem: &str, camera: impl Fn(&mut CameraConfig)) -> (SimRobot, DepthCamera, Task, PerceptionConfig) {
    let mut s = scenario(stem);
    camera(&mut s.camera);
    let task = Task::from_scenario(&s).unwrap();
    let object = s.object.model().unwrap().expect("a simulated object");
    let robot = SimRobot::new(object, task.initial_object_in_fingertip, &s.robot, s.sim.clone()).unwrap();
    let camera = DepthCamera::new(&s.camera, robot.world()).unwrap();
    (robot, camera, task, s.perception.clone())
}

/// Both grippers' finger positions.
fn fingers(robot: &SimRobot) -> [f64; 2] {
    [robot.finger_position(Arm::Left), robot.finger_position(Arm::Right)]
}

/// What perception is told of the robot at `joints`.
pub(super) fn view_at(robot: &SimRobot, joints: &JointVector) -> RobotView {
    let model = DualArmModel::yumi();
    RobotView {
        fingertip_in_world: robot.world().fingertip_in_world(),
        bodies: gripper_bodies(&model, joints, fingers(robot)),
        parts: model.placed_parts(joints, fingers(robot)),
    }
}

/// The simulator's label of each point of a world-frame view (the pixel it was read from, through
/// the true camera).
pub(super) fn labels_of(points: &[Point3<f64>], camera: &DepthCamera, rendered: &RenderedFrame) -> Vec<SurfaceLabel> {
    let k = camera.intrinsics();
    let world_in_camera = camera.camera_in_world().inverse();
    points
        .iter()
        .map(|p| {
            let c = world_in_camera * p;
            let (col, row) = ((k.fx * c.x / c.z + k.cx).round() as usize, (k.fy * c.y / c.z + k.cy).round() as usize);
            rendered.labels[row * k.width as usize + col]
        })
        .collect()
}
