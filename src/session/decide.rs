//! The loop's decisions that replay must re-derive exactly as the live session made them: the
//! re-plan from an estimate, the pushing arm's side, and the registration guesses after a push.
//! Both `run` and `replay` call these, so the two cannot drift apart.

use super::task::{predicted_object_in_fingertip, Task};
use super::SessionConfig;
use crate::control::{DualArmModel, JointVector, RobotConfig};
use crate::geometry::{Pose, SlidingPlane, Tolerance};
use crate::perception::GraspEstimate;
use super::reach::ArmReach;
use crate::planner::{Continuation, Plan, PlanTask, Planner, Push, PushMotion};
use crate::record::Verdict;
use crate::{Error, Infeasible, Result};
use nalgebra::{Point3, Vector2};

/// A plan the planner did not give: the verdict the loop ends with, and the planner's reason
/// (for a `no_plan`, its explanation's summary: where the search ended and the rules that
/// rejected the candidates there).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Refused {
    pub(super) verdict: Verdict,
    pub(super) why: String,
    /// For a `no_plan`, the lattice search's feasible pushes towards the goal, when they bring
    /// the grasp at least one lattice step nearer ([`crate::planner::Explanation::progress`]).
    pub(super) progress: Option<Plan>,
}

impl Refused {
    /// The step's decision: the verdict, then why.
    pub(super) fn decision(&self) -> String {
        format!("{}: {}", self.verdict.as_str(), self.why)
    }
}

/// The robot a plan is made for: its model and configuration, its joint state, and the push
/// points to avoid. The pushing arm's reach and side come from it.
pub(super) struct ArmState<'a> {
    pub(super) model: &'a DualArmModel,
    pub(super) robot: &'a RobotConfig,
    pub(super) joints: JointVector,
    pub(super) fingers: [f64; 2],
    pub(super) avoid: &'a [Point3<f64>],
}

/// Plans from the grasp `object_in_fingertip` to the task's goal with the session's planner
/// (the loop's settings, [`loop_planner`]), the pushing arm's side, and its reach from `arms`'
/// joint state as the planner's admissibility predicate, holding on to what is left of the
/// previous plan when it still works ([`Planner::plan_continuing`]).
pub(super) fn replan(
    task: &Task,
    planner: &mut Planner,
    object_in_fingertip: &Pose,
    tolerance: Tolerance,
    arms: &ArmState<'_>,
    continuation: Option<&Continuation>,
) -> Result<std::result::Result<Plan, Refused>> {
    let pusher_side = pusher_side_object(arms.model, arms.robot, &arms.joints, arms.fingers, object_in_fingertip);
    let reach = ArmReach::new(arms.model, arms.robot, &arms.joints, arms.fingers, arms.avoid);
    let (initial, goal) = task.replan_grasps(object_in_fingertip)?;
    let plan_task = PlanTask {
        initial,
        goal,
        tolerance: Some(tolerance),
        pusher_side,
        admissibility: Some(&reach),
    };
    let points = planner.cloud().len();
    let planned = planner.plan_continuing(&plan_task, continuation);
    match &planned {
        Ok(plan) => {
            tracing::info!(pushes = plan.pushes.len(), points, search = plan.search.name(), "planned");
            for push in &plan.pushes {
                tracing::debug!(before = ?(push.before.contact.x, push.before.contact.y, push.before.angle), "planned {:?}", push.motion);
            }
        }
        Err(e) => {
            tracing::info!(points, "no plan: {e}");
            // The candidates one by one at `-vv` (the JSON of `inhand plan` carries them too).
            if let Error::Infeasible(Infeasible::NoPlan(explanation)) = e {
                for candidate in &explanation.candidates {
                    tracing::debug!(rule = candidate.rejection.rule.name(), "rejected {:?}", candidate.motion);
                }
            }
        }
    }
    let refused = |verdict, why: String| Ok(Err(Refused { verdict, why, progress: None }));
    match planned {
        Ok(plan) => Ok(Ok(plan)),
        Err(Error::Infeasible(Infeasible::RegraspNeeded)) => refused(Verdict::RegraspNeeded, Infeasible::RegraspNeeded.to_string()),
        Err(Error::Infeasible(Infeasible::NoPlan(explanation))) => {
            let why = explanation.summary();
            Ok(Err(Refused { verdict: Verdict::NoPlan, why, progress: explanation.progress }))
        }
        Err(Error::Infeasible(infeasible)) => refused(Verdict::NoPlan, infeasible.to_string()),
        // A grasp estimate far from the model is the perception's problem, not the user's.
        Err(Error::InvalidGrasp(why)) => refused(Verdict::ObjectLost, why),
        Err(e) => Err(e),
    }
}

/// Whether the loop's first plan finds a plan on `planner`'s model for `task` with the robot
/// `arms` in the state it holds the object in: from the task's grasp, with the pushing arm's
/// reach at that joint state as the planner's admissibility predicate, the pushing arm's side,
/// and the tolerances of an estimate at the uncertainty floors. (`inhand eval` draws only such
/// tasks.)
pub fn plans_from(arms: &dyn crate::control::DualArm, robot: &RobotConfig, task: &Task, planner: &mut Planner) -> Result<bool> {
    use crate::control::Arm;
    let model = DualArmModel::yumi();
    let fingers = [arms.finger_position(Arm::Left), arms.finger_position(Arm::Right)];
    let state = ArmState { model: &model, robot, joints: arms.joint_positions(), fingers, avoid: &[] };
    let tolerance = uncertain_tolerance(&SessionConfig::default(), task, 0.0, 0.0);
    Ok(replan(task, planner, &task.initial_object_in_fingertip, tolerance, &state, None)?.is_ok())
}

/// The decision of a push towards a goal that no plan on the fused model reaches yet (`why`:
/// the planner's explanation).
pub(super) fn progress_decision(why: &str) -> String {
    format!("{PROGRESS_DECISION} no plan reaches it on what has been seen ({why})")
}

/// How the decision of a push towards the goal starts ([`progress_decision`]; replay keys on it:
/// the step's plan is the explanation's progress plan).
pub(super) const PROGRESS_DECISION: &str = "push towards the goal:";

/// The decision of a `no_plan` after the pushing arm reached none of the `tried` push points
/// planned one after the other (each re-plan avoiding the ones before).
pub(super) fn unreachable_decision(tried: usize) -> String {
    format!("{UNREACHABLE_PUSHES} the {tried} push points planned in turn")
}

/// How the decision of a `no_plan` starts when the pushing arm reached none of the push points
/// planned ([`unreachable_decision`]; the evaluation's causes key on it).
pub(crate) const UNREACHABLE_PUSHES: &str = "no_plan: the pushing arm reaches none of";

/// How the decision of a `no_plan` starts when the guarded approach found no object in
/// `max_missed_pushes` pushes in a row (the evaluation's causes key on it).
pub(crate) const MISSED_CONTACTS: &str = "no_plan: the pusher found no object";

/// The tolerances the loop stops at for an estimate: δ and r_Δ / 2 less `stop_margin_sigmas`
/// times the larger of the estimate's uncertainty and its floor, in position and in angle. The
/// planner plans to the same test, so that a plan ends where the loop will call the grasp
/// reached (a plan to wider tolerances could be empty for a grasp the loop calls not reached).
pub(super) fn stop_tolerance(config: &SessionConfig, task: &Task, grasp: &GraspEstimate) -> Tolerance {
    uncertain_tolerance(config, task, grasp.position_sigma_m, grasp.angle_sigma_rad)
}

/// [`stop_tolerance`] for an estimate with these uncertainties (0 stands for the floors).
pub(super) fn uncertain_tolerance(config: &SessionConfig, task: &Task, position_sigma_m: f64, angle_sigma_rad: f64) -> Tolerance {
    let sigmas = config.stop_margin_sigmas;
    let position = position_sigma_m.max(config.min_position_uncertainty_m) * sigmas;
    let angle = angle_sigma_rad.max(config.min_angle_uncertainty_rad) * sigmas;
    task.tolerance_with_margin(position, angle)
}

/// The planner settings the loop plans with: δ reduced to the tolerance the loop stops at (a
/// plan that stops at δ could never make the uncertainty-reduced test pass).
pub fn loop_planner(config: &SessionConfig, planner: &crate::planner::PlannerConfig) -> crate::planner::PlannerConfig {
    let margin = config.stop_margin_sigmas * config.min_position_uncertainty_m;
    crate::planner::PlannerConfig { delta: (planner.delta - margin).max(planner.delta / 4.0), ..planner.clone() }
}

/// The grasping fingertip frame F in the world by forward kinematics.
pub(super) fn fingertip_in_world(model: &DualArmModel, robot: &RobotConfig, joints: &JointVector, fingers: [f64; 2]) -> Pose {
    let arm = robot.grasping_arm;
    let finger = fingers[arm_index(arm)];
    model.arm(arm).tool_pose(&arm.joints(joints), &model.fingertip_in_flange(finger))
}

/// The pusher's contact frame P in the world by forward kinematics.
pub(super) fn pusher_in_world(model: &DualArmModel, robot: &RobotConfig, joints: &JointVector, fingers: [f64; 2]) -> Pose {
    let arm = robot.grasping_arm.other();
    let finger = fingers[arm_index(arm)];
    model.arm(arm).tool_pose(&arm.joints(joints), &model.pusher_in_flange(finger))
}

fn arm_index(arm: crate::control::Arm) -> usize {
    match arm {
        crate::control::Arm::Left => 0,
        crate::control::Arm::Right => 1,
    }
}

/// The direction from the object towards the pushing arm's shoulder, object frame: push points
/// facing it are easier to reach (section III-E).
fn pusher_side_object(
    model: &DualArmModel,
    robot: &RobotConfig,
    joints: &JointVector,
    fingers: [f64; 2],
    object_in_fingertip: &Pose,
) -> Option<[f64; 3]> {
    let pusher = robot.grasping_arm.other();
    let shoulder = Point3::from(model.arm(pusher).link_poses(&pusher.joints(joints)).links[0].translation.vector);
    let fingertip = fingertip_in_world(model, robot, joints, fingers);
    let world_to_object = (fingertip * object_in_fingertip).inverse();
    let towards = world_to_object * shoulder - world_to_object * Point3::from(fingertip.translation.vector);
    towards.try_normalize(1e-9).map(|v| [v.x, v.y, v.z])
}

/// The planned fingertip motion of a push: (translation, rotation).
pub(super) fn motion_of(push: &Push) -> (Vector2<f64>, f64) {
    match push.motion {
        PushMotion::Translation(t) => (t, 0.0),
        PushMotion::Rotation(r) => (Vector2::zeros(), r),
    }
}

/// The part of `push` the closed loop executes before looking again: a translation longer than
/// [`SessionConfig::max_step_translation_m`] is shortened to it (same push point and direction).
pub(super) fn closed_loop_step(config: &SessionConfig, push: &Push) -> Push {
    match push.motion {
        PushMotion::Translation(t) if t.norm() > config.max_step_translation_m => {
            Push { motion: PushMotion::Translation(t * (config.max_step_translation_m / t.norm())), ..*push }
        }
        _ => *push,
    }
}

/// What the loop holds on to of `plan` once (the closed-loop step of) its first push was
/// executed.
pub(super) fn continuation_after(config: &SessionConfig, plan: &Plan) -> Option<Continuation> {
    let executed = closed_loop_step(config, plan.pushes.first()?);
    Continuation::after_first_push(plan, &executed)
}

/// After executing (the closed-loop step of) `plan`'s first push from `object_in_fingertip`: the
/// object pose it should have produced, and the registration guesses (that motion scaled by
/// each hypothesis, since slip makes the real motion differ).
pub(super) fn guesses_after(config: &SessionConfig, object_in_fingertip: &Pose, plan: &Plan) -> (Pose, Vec<Pose>) {
    guesses_after_motion(config, object_in_fingertip, &plan.plane, motion_of(&closed_loop_step(config, &plan.pushes[0])))
}

/// [`guesses_after`] for an executed push's fingertip motion (translation in `plane`, rotation),
/// as replay reads it from the recording.
pub(super) fn guesses_after_motion(
    config: &SessionConfig,
    object_in_fingertip: &Pose,
    plane: &SlidingPlane,
    (translation, rotation): (Vector2<f64>, f64),
) -> (Pose, Vec<Pose>) {
    let expected = predicted_object_in_fingertip(object_in_fingertip, plane, &translation, rotation);
    let guesses = config
        .perception
        .motion_hypotheses
        .iter()
        .map(|s| predicted_object_in_fingertip(object_in_fingertip, plane, &(translation * *s), rotation * s))
        .collect();
    (expected, guesses)
}

/// Where the loop turns the held object, when a perceived model gives no plan, to look from
/// another view: yaw offsets about the base frame's vertical through F from where the object
/// was when planning stalled (the first view, or the last push's end), radians, in order (one
/// side, the other, further). A chosen schedule: the camera looks at the
/// hand from one side, so half a radian either way shows faces the first view saw edge-on.
pub(super) const VIEW_TURNS: [f64; 3] = [0.5, -0.5, 1.0];

/// How a look step's decision starts, in the recordings (replay keys on it: the next view is
/// observed held, [`super::GraspEstimator::observe_held`]).
pub(super) const LOOK_DECISION: &str = "look:";
