//! What the Rerun recording draws of the task, as plain geometry in the world frame (f32, Rerun's
//! precision): a plan as the paper's figures draw it (path red, finger directions blue, goal
//! green), push arrows, and grasp markers; and the conversions every drawing uses (the robot's
//! own drawing is [`super::rerun_robot`]). Pure functions, so the recorder only decides when and
//! where to log them.

use super::events::{GraspRecord, PlanRecord};
use crate::geometry::{unit_at, Pose, SlidingPlane};
use nalgebra::{Point3, Vector2, Vector3};

/// Length of the drawn finger directions and push arrows, metres.
pub(super) const ARROW_LENGTH: f64 = 0.03;

/// The paper's colours: planned path red, finger directions blue, goal green.
pub(super) const PATH_RED: [u8; 4] = [220, 40, 40, 255];
pub(super) const FINGER_BLUE: [u8; 4] = [40, 90, 230, 255];
pub(super) const GOAL_GREEN: [u8; 4] = [40, 190, 70, 255];
/// Push points and directions.
pub(super) const PUSH_ORANGE: [u8; 4] = [250, 150, 20, 255];
/// The estimated grasp and the simulator's true grasp.
pub(super) const ESTIMATE_CYAN: [u8; 4] = [0, 200, 220, 255];
pub(super) const TRUTH_MAGENTA: [u8; 4] = [220, 0, 200, 255];

pub(super) fn f32x3(p: &Point3<f64>) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

pub(super) fn f32v3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// A pose as Rerun's translation and quaternion (x, y, z, w).
pub(super) fn f32_pose(pose: &Pose) -> ([f32; 3], [f32; 4]) {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    ([t.x as f32, t.y as f32, t.z as f32], [q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

/// A grasp <p, α> in the world: its contact point and finger direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct GraspMarker {
    pub contact: [f32; 3],
    pub finger: [f32; 3],
}

/// Where the object frame is in the world when the grasp is `object_in_fingertip` and the
/// fingertip frame F is at `fingertip_in_world`.
pub(super) fn object_in_world(fingertip_in_world: &Pose, grasp: &GraspRecord) -> Pose {
    fingertip_in_world * Pose::from(&grasp.object_in_fingertip)
}

fn marker(plane: &SlidingPlane, object_in_world: &Pose, contact: [f64; 2], angle: f64) -> GraspMarker {
    let p = object_in_world * plane.to_object(&Vector2::from(contact), 0.0);
    let d = object_in_world.rotation * plane.direction_to_object(&unit_at(angle));
    GraspMarker { contact: f32x3(&p), finger: f32v3(&(d * ARROW_LENGTH)) }
}

/// A recorded grasp (task-plane contact and angle) placed in the world.
pub(super) fn grasp_marker(plane: &SlidingPlane, fingertip_in_world: &Pose, grasp: &GraspRecord) -> GraspMarker {
    marker(plane, &object_in_world(fingertip_in_world, grasp), grasp.contact, grasp.angle)
}

/// A plan drawn on the object at `object_in_world` (the estimate it was made from).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct PlanDrawing {
    /// The contact's path: the grasp before each push, then the planned final grasp.
    pub path: Vec<[f32; 3]>,
    /// The finger direction at every point of the path (origins on the path).
    pub fingers: Vec<GraspMarker>,
    /// Each push: where the pusher starts (origin) and its motion until the push point.
    pub pushes: Vec<([f32; 3], [f32; 3])>,
}

/// Algorithm 3's output as the paper's figures show it.
pub(super) fn plan_drawing(plane: &SlidingPlane, object_in_world: &Pose, plan: &PlanRecord) -> PlanDrawing {
    let fingers: Vec<GraspMarker> = plan
        .pushes
        .iter()
        .map(|push| marker(plane, object_in_world, push.contact_before, push.angle_before))
        .chain(std::iter::once(marker(plane, object_in_world, plan.final_contact, plan.final_angle)))
        .collect();
    let pushes = plan
        .pushes
        .iter()
        .map(|push| {
            let point = object_in_world * Point3::from(push.push_point);
            let direction = object_in_world.rotation * Vector3::from(push.push_direction) * ARROW_LENGTH;
            (f32x3(&(point - direction)), f32v3(&direction))
        })
        .collect();
    PlanDrawing { path: fingers.iter().map(|m| m.contact).collect(), fingers, pushes }
}

/// The goal cd on the object at `object_in_world`.
pub(super) fn goal_marker(plane: &SlidingPlane, object_in_world: &Pose, goal_contact: [f64; 2], goal_angle: f64) -> GraspMarker {
    marker(plane, object_in_world, goal_contact, goal_angle)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::PlannedPush;

    fn plane() -> SlidingPlane {
        SlidingPlane::new(Point3::origin(), &Vector3::z()).expect("plane")
    }

    #[test]
    fn a_plan_is_drawn_through_every_grasp_and_ends_at_the_planned_final_grasp() {
        let object = Pose::translation(0.1, 0.2, 0.3);
        let push = PlannedPush {
            kind: "translation".into(),
            push_point: [0.05, 0.0, 0.0],
            push_direction: [-1.0, 0.0, 0.0],
            rotation: None,
            translation: Some([0.02, 0.0]),
            contact_before: [0.0, 0.0],
            angle_before: 0.0,
        };
        let plan = PlanRecord { pushes: vec![push], final_contact: [0.02, 0.0], final_angle: 0.0 };
        let drawing = plan_drawing(&plane(), &object, &plan);
        assert_eq!(drawing.path.len(), 2);
        let end = drawing.path[1];
        let expected = object * plane().to_object(&Vector2::new(0.02, 0.0), 0.0);
        assert!((end[0] - expected.x as f32).abs() < 1e-6 && (end[2] - 0.3).abs() < 1e-6, "{end:?}");
        // The pusher arrives at the push point moving along its direction.
        let (origin, motion) = drawing.pushes[0];
        let tip = [origin[0] + motion[0], origin[1] + motion[1], origin[2] + motion[2]];
        assert!((tip[0] - 0.15).abs() < 1e-6 && (tip[1] - 0.2).abs() < 1e-6, "{tip:?}");
        assert!(motion[0] < 0.0);
    }
}
