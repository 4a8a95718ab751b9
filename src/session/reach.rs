//! The pushing arm's reach as the planner's admissibility predicate: a push is admitted when the
//! pushing arm's inverse kinematics reaches its approach and end poses from the current joints,
//! and, for a push from the plan's start contact (the one the loop executes before it re-plans),
//! follows the poses its motion sequence passes through (IV-B steps 1-4: the free move to above
//! the approach pose and down to it, the guarded approach, the push, back and up;
//! [`approach_waypoints`], [`push_waypoints`]), each solved from the solution before, as the
//! tracking moves; with the object where the plan has it by then (it has slid and turned in the
//! hand) and the grasping fingertip where it is now (a = 1: only the pusher moves). A chain of a few inverse
//! kinematics solutions, not a simulation of the whole primitive (`check_reachable`, which the
//! primitive runs before executing); push points that failed when tried are refused too.
//!
//! Solving only the approach and end poses, each from the current joints, admitted pushes whose
//! approach the tracking could not follow (a wrist at its limit on the way): on paper_hammer task
//! 9 six plans in a row were refused by the primitive's check before the loop gave up.

use crate::control::{
    approach_waypoints, push_waypoints, solve_pose, Arm, ArmJoints, DualArmModel, IkConfig, IkOutcome, JointVector, PushCommand,
    PushMotion as ArmMotion, PushStep, RobotConfig,
};
use crate::geometry::{unit_at, PlanarGrasp, Pose, SlidingPlane};
use crate::planner::{CandidatePush, PushAdmissibility, PushMotion};
use nalgebra::Point3;
use std::cell::RefCell;
use std::collections::HashMap;

/// Radius around a push point that failed (unreachable, or the push did not move the grasp) in
/// which no push is planned again, metres.
pub const AVOID_RADIUS: f64 = 0.03;

/// A joint moving this close to a limit (radians, about 0.6°) is at it: the tracking slows every
/// joint down as one nears its limit, where the solver only clamps it. A chosen figure.
const NEAR_LIMIT: f64 = 0.01;

/// The pushing arm's reach from one joint state (module docs).
#[derive(Debug)]
pub struct ArmReach<'a> {
    model: &'a DualArmModel,
    robot: &'a RobotConfig,
    joints: JointVector,
    pusher_finger: f64,
    fingertip_in_world: Pose,
    /// The pusher's pose P in F now, where every push's approach starts.
    pusher_in_fingertip: Pose,
    avoid: &'a [Point3<f64>],
    ik: IkConfig,
    answers: RefCell<HashMap<[i64; 15], Result<(), String>>>,
    approaches: RefCell<HashMap<[i64; 7], Result<ArmJoints, String>>>,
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
        let arm = robot.grasping_arm.other();
        let pusher_finger = match arm {
            Arm::Left => fingers[0],
            Arm::Right => fingers[1],
        };
        let pusher_in_world = model.arm(arm).tool_pose(&arm.joints(joints), &model.pusher_in_flange(pusher_finger));
        Self {
            model,
            robot,
            joints: *joints,
            pusher_finger,
            fingertip_in_world,
            pusher_in_fingertip: fingertip_in_world.inv_mul(&pusher_in_world),
            avoid,
            ik: IkConfig::screening(),
            answers: RefCell::new(HashMap::new()),
            approaches: RefCell::new(HashMap::new()),
        }
    }

    /// Whether the pushing arm follows `command`'s motion sequence: its approach and end poses
    /// each solved from the current joints (cheap, and most refusals), then, when `chained`, the
    /// chain through the approach's waypoints (kept per approach pose: every rotation and step
    /// from one push point shares it) and on through the push's.
    fn follows(&self, command: &PushCommand, chained: bool) -> Result<(), String> {
        let (approach_pose, end_pose) = (command.approach_pose(self.robot.push.approach_distance), command.end_pose());
        let approach = pose_key(&approach_pose);
        let mut key = [0; 15];
        key[..7].copy_from_slice(&approach);
        key[7..14].copy_from_slice(&pose_key(&end_pose));
        key[14] = i64::from(chained);
        if let Some(answer) = self.answers.borrow().get(&key) {
            return answer.clone();
        }
        let answer = self.check_push(command, &approach_pose, &end_pose, approach, chained);
        self.answers.borrow_mut().insert(key, answer.clone());
        answer
    }

    /// [`Self::follows`] without the kept answers.
    fn check_push(&self, command: &PushCommand, approach_pose: &Pose, end_pose: &Pose, approach: [i64; 7], chained: bool) -> Result<(), String> {
        let start = arm_joints(self.robot, &self.joints);
        self.reaches(PushStep::Approach, approach_pose, &start)?;
        self.reaches(PushStep::Push, end_pose, &start)?;
        if chained {
            let contact = self.approached(approach, command)?;
            self.solve(&push_waypoints(self.robot, command), &contact)?;
        }
        Ok(())
    }

    /// Whether the pushing arm reaches `pose` (P in F) solved from `start`, a joint at its
    /// limit or not.
    fn reaches(&self, step: PushStep, pose: &Pose, start: &ArmJoints) -> Result<(), String> {
        let arm = self.robot.grasping_arm.other();
        let chain = self.model.arm(arm);
        match solve_pose(chain, &self.model.pusher_in_flange(self.pusher_finger), &(self.fingertip_in_world * pose), start, &self.ik) {
            IkOutcome::Solved(_) => Ok(()),
            IkOutcome::Failed { joint_at_limit, position_error, .. } => Err(self.failure(step, joint_at_limit, position_error)),
        }
    }

    /// The joints at the contact after the approach's waypoints, kept per approach pose.
    fn approached(&self, key: [i64; 7], command: &PushCommand) -> Result<ArmJoints, String> {
        if let Some(answer) = self.approaches.borrow().get(&key) {
            return answer.clone();
        }
        let answer = self.solve(&approach_waypoints(self.robot, command, &self.pusher_in_fingertip), &arm_joints(self.robot, &self.joints));
        self.approaches.borrow_mut().insert(key, answer.clone());
        answer
    }

    /// Inverse kinematics through `waypoints` (P in F), each solved from the last solution,
    /// the first from `start`; the joints at the last.
    fn solve(&self, waypoints: &[(PushStep, Pose)], start: &ArmJoints) -> Result<ArmJoints, String> {
        let arm = self.robot.grasping_arm.other();
        let tool = self.model.pusher_in_flange(self.pusher_finger);
        let chain = self.model.arm(arm);
        let (lower, upper) = (chain.lower_limits(), chain.upper_limits());
        let to_limit = |q: &ArmJoints, i: usize| (q[i] - lower[i]).min(upper[i] - q[i]);
        let mut joints = *start;
        for (step, waypoint) in waypoints {
            let target = self.fingertip_in_world * waypoint;
            joints = match solve_pose(chain, &tool, &target, &joints, &self.ik) {
                // A solution that moves a joint into the last NEAR_LIMIT of its range took it
                // where the tracking would stop (the ECTS scales the whole motion down at a limit,
                // it does not hand the motion to the other joints).
                IkOutcome::Solved(q) => match (0..q.len()).find(|&i| to_limit(&q, i) < NEAR_LIMIT && to_limit(&q, i) < to_limit(&joints, i)) {
                    Some(j) => return Err(self.failure(*step, Some(j), 0.0)),
                    None => q,
                },
                IkOutcome::Failed { joint_at_limit, position_error, .. } => return Err(self.failure(*step, joint_at_limit, position_error)),
            };
        }
        Ok(joints)
    }

    /// Why the pushing arm's inverse kinematics failed at `step`: a joint (chain index) at its
    /// limit, or the position error left.
    fn failure(&self, step: PushStep, joint_at_limit: Option<usize>, position_error: f64) -> String {
        let arm = self.robot.grasping_arm.other();
        match joint_at_limit {
            Some(j) => format!("{}: the {} arm's {} is at its limit", step_name(step), arm_name(arm), self.model.arm(arm).joints[j].name),
            None => format!("{}: the {} arm stays {:.0} mm short", step_name(step), arm_name(arm), position_error * 1000.0),
        }
    }
}

/// The pushing arm's joints of `joints`.
fn arm_joints(robot: &RobotConfig, joints: &JointVector) -> ArmJoints {
    robot.grasping_arm.other().joints(joints)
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
        // Only a plan's first push is executed before the loop re-plans (from a new estimate,
        // with the arm's new joints): the pushes from the start contact get the whole chain.
        self.follows(&command, push.before.contact.norm() < 1e-9)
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

fn step_name(step: PushStep) -> &'static str {
    match step {
        PushStep::Approach => "approach",
        PushStep::GuardedApproach => "guarded approach",
        PushStep::Push => "push",
        PushStep::Retreat => "retreat",
    }
}

fn arm_name(arm: Arm) -> &'static str {
    match arm {
        Arm::Left => "left",
        Arm::Right => "right",
    }
}
