//! The pushing arm's reach as the planner's admissibility predicate: a push is admitted when the
//! pushing arm's inverse kinematics reaches its approach pose (IV-B step 1) and the pose where the
//! push ends, with the object where the plan has it by then (it has slid and turned in the hand)
//! and the grasping fingertip where it is now (a = 1: only the pusher moves). A cheap check of
//! two poses, not a simulation of the whole primitive; push points the primitive later found
//! unreachable anyway are refused too.

use crate::control::{
    solve_pose, Arm, DualArmModel, IkConfig, IkOutcome, JointVector, PushCommand, PushMotion as ArmMotion, RobotConfig,
};
use crate::geometry::{unit_at, PlanarGrasp, Pose, SlidingPlane};
use crate::planner::{CandidatePush, PushAdmissibility, PushMotion};
use nalgebra::Point3;
use std::cell::RefCell;
use std::collections::HashMap;

/// Radius around a push point that failed (unreachable, or the push did not move the grasp) in
/// which no push is planned again, metres.
pub const AVOID_RADIUS: f64 = 0.03;

/// The pushing arm's reach from one joint state (module docs).
#[derive(Debug)]
pub struct ArmReach<'a> {
    model: &'a DualArmModel,
    robot: &'a RobotConfig,
    joints: JointVector,
    pusher_finger: f64,
    fingertip_in_world: Pose,
    avoid: &'a [Point3<f64>],
    ik: IkConfig,
    answers: RefCell<HashMap<[i64; 7], Result<(), String>>>,
}

impl<'a> ArmReach<'a> {
    /// The reach of the pushing arm at joint positions `joints` (fingers `fingers`, left and
    /// right), refusing push points within [`AVOID_RADIUS`] of `avoid` (object frame: push points that
    /// failed when tried).
    pub fn new(
        model: &'a DualArmModel,
        robot: &'a RobotConfig,
        joints: &JointVector,
        fingers: [f64; 2],
        avoid: &'a [Point3<f64>],
    ) -> Self {
        let fingertip_in_world = super::decide::fingertip_in_world(model, robot, joints, fingers);
        let pusher_finger = match robot.grasping_arm.other() {
            Arm::Left => fingers[0],
            Arm::Right => fingers[1],
        };
        Self {
            model,
            robot,
            joints: *joints,
            pusher_finger,
            fingertip_in_world,
            avoid,
            ik: IkConfig::default(),
            answers: RefCell::new(HashMap::new()),
        }
    }

    /// Whether the pushing arm reaches `pose_in_fingertip` (P in F). Answers are kept per pose:
    /// the search asks again for the same approach pose (every rotation from one configuration
    /// tries the same push points first).
    fn reaches(&self, pose_in_fingertip: &Pose) -> Result<(), String> {
        let key = pose_key(pose_in_fingertip);
        if let Some(answer) = self.answers.borrow().get(&key) {
            return answer.clone();
        }
        let answer = self.solve(pose_in_fingertip);
        self.answers.borrow_mut().insert(key, answer.clone());
        answer
    }

    fn solve(&self, pose_in_fingertip: &Pose) -> Result<(), String> {
        let arm = self.robot.grasping_arm.other();
        let target = self.fingertip_in_world * pose_in_fingertip;
        let tool = self.model.pusher_in_flange(self.pusher_finger);
        let chain = self.model.arm(arm);
        match solve_pose(chain, &tool, &target, &arm.joints(&self.joints), &self.ik) {
            IkOutcome::Solved(_) => Ok(()),
            IkOutcome::Failed { joint_at_limit: Some(j), .. } => {
                Err(format!("the {} arm's {} is at its limit", arm_name(arm), chain.joints[j].name))
            }
            IkOutcome::Failed { position_error, .. } => {
                Err(format!("the {} arm stays {:.0} mm short", arm_name(arm), position_error * 1000.0))
            }
        }
    }
}

impl PushAdmissibility for ArmReach<'_> {
    fn check(&self, push: &CandidatePush<'_>) -> Result<(), String> {
        let point = push.point.point_object;
        if let Some(a) = self.avoid.iter().find(|a| (*a - point).norm() <= AVOID_RADIUS) {
            return Err(format!("within {AVOID_RADIUS} m of ({:.3}, {:.3}, {:.3}), which failed when tried", a.x, a.y, a.z));
        }
        let object_in_fingertip = object_in_fingertip_at(push.plane, &push.before).map_err(|e| e.to_string())?;
        let motion = match push.motion {
            PushMotion::Translation(t) => ArmMotion::Translation { distance: t.norm() },
            PushMotion::Rotation(r) => ArmMotion::Rotation { angle: -r },
        };
        let direction = push.plane.direction_to_object(&push.point.direction_plane);
        let command = PushCommand::from_object_frame(&object_in_fingertip, &point, &direction, motion).map_err(|e| e.to_string())?;
        self.reaches(&command.approach_pose(self.robot.push.approach_distance)).map_err(|why| format!("approach: {why}"))?;
        self.reaches(&command.end_pose()).map_err(|why| format!("push end: {why}"))
    }
}

/// A pose to 0.1 µm and 1e-9 of its unit quaternion: equal keys are the same pose.
fn pose_key(pose: &Pose) -> [i64; 7] {
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    let at = |v: f64, scale: f64| (v * scale).round() as i64;
    [at(t.x, 1e7), at(t.y, 1e7), at(t.z, 1e7), at(q.x, 1e9), at(q.y, 1e9), at(q.z, 1e9), at(q.w, 1e9)]
}

/// The object's pose in F when the fingertip is at the planar grasp `grasp` of `plane`.
pub(super) fn object_in_fingertip_at(plane: &SlidingPlane, grasp: &PlanarGrasp) -> crate::Result<Pose> {
    let contact = plane.to_object(&grasp.contact, 0.0);
    let finger = plane.direction_to_object(&unit_at(grasp.angle));
    crate::sim::object_in_fingertip(&contact, &plane.normal(), &finger)
}

fn arm_name(arm: Arm) -> &'static str {
    match arm {
        Arm::Left => "left",
        Arm::Right => "right",
    }
}
