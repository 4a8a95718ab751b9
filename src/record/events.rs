//! The events a session records: plain data with serde, so that the recordings (MCAP's
//! `inhand_msgs`, the Rerun file's JSON fields) and replay reports share one definition. Poses are stored at full f64 precision.

use crate::geometry::Pose;
use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// A rigid pose as translation (metres) and unit quaternion (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseRecord {
    /// Metres.
    pub translation: [f64; 3],
    /// Unit quaternion, x y z w.
    pub rotation_xyzw: [f64; 4],
}

impl From<&Pose> for PoseRecord {
    fn from(pose: &Pose) -> Self {
        let t = pose.translation.vector;
        let q = pose.rotation.quaternion();
        Self { translation: [t.x, t.y, t.z], rotation_xyzw: [q.i, q.j, q.k, q.w] }
    }
}

impl From<&PoseRecord> for Pose {
    fn from(record: &PoseRecord) -> Self {
        let [x, y, z, w] = record.rotation_xyzw;
        let [tx, ty, tz] = record.translation;
        Pose::from_parts(Translation3::new(tx, ty, tz), UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)))
    }
}

/// What a session is: everything needed to interpret (and replay) its recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionInfo {
    /// The scenario's name.
    pub scenario_name: String,
    /// The scenario file's text, as read.
    pub scenario_toml: String,
    /// Where the scenario file was (its relative paths are relative to it).
    #[serde(default)]
    pub scenario_path: String,
    /// The seed of the simulator's errors and the camera noise.
    pub seed: u64,
    /// Whether the first plan is executed without feedback.
    pub open_loop: bool,
    /// The bound on pushes.
    pub max_pushes: usize,
    /// `inhand` version that recorded it.
    pub version: String,
    /// The grasping arm ("left" or "right").
    pub grasping_arm: String,
    /// Names of the 14 joints, in the order of [`RobotState::joint_positions`].
    pub joint_names: Vec<String>,
}

/// The arms at one instant (joint values as the backend reports them, poses by forward
/// kinematics in the robot base frame = world).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    /// Session clock, seconds.
    pub time: f64,
    /// 14 joint positions, rad (left 1,2,7,3,4,5,6 then right).
    pub joint_positions: Vec<f64>,
    /// 14 joint velocities, rad/s.
    pub joint_velocities: Vec<f64>,
    /// Finger openings of the left and right grippers, metres (URDF prismatic value).
    pub finger_positions: [f64; 2],
    /// The grasping fingertip frame F in the world.
    pub fingertip_in_world: PoseRecord,
    /// The pusher's contact frame P in the world.
    pub pusher_in_world: PoseRecord,
}

/// A planar grasp c = <p, α> with the pose it comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraspRecord {
    /// p, sliding-plane frame of the task (origin p0), metres.
    pub contact: [f64; 2],
    /// α, radians.
    pub angle: f64,
    /// The object's pose in F.
    pub object_in_fingertip: PoseRecord,
}

/// The registration behind an estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IcpRecord {
    /// Whether it converged (and was trusted).
    pub converged: bool,
    /// `IcpStatus` in words.
    pub status: String,
    /// Iterations.
    pub iterations: usize,
    /// Inlier fraction.
    pub inlier_ratio: f64,
    /// Point-to-plane RMSE of inliers, metres.
    pub rmse: f64,
}

/// The grasp estimate of one cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EstimateRecord {
    /// The estimated grasp.
    pub grasp: GraspRecord,
    /// One-sigma position uncertainty, metres.
    pub position_sigma_m: f64,
    /// One-sigma angle uncertainty, radians.
    pub angle_sigma_rad: f64,
    /// The registration (None for the first view, which defines the model).
    pub icp: Option<IcpRecord>,
    /// Points in the fused model after this view.
    pub model_points: usize,
    /// Timestamps of the frames this estimate used, seconds.
    pub frame_times: Vec<f64>,
}

/// One push of a plan, as the `plan` command reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedPush {
    /// "rotation" or "translation".
    pub kind: String,
    /// Object frame, metres.
    pub push_point: [f64; 3],
    /// Pusher's unit motion relative to the grasping gripper, object axes.
    pub push_direction: [f64; 3],
    /// Finger rotation, radians (rotations).
    pub rotation: Option<f64>,
    /// Contact translation (dx, dy), metres (translations).
    pub translation: Option<[f64; 2]>,
    /// The planned grasp before the push: contact (plane frame) and angle.
    pub contact_before: [f64; 2],
    /// α before the push.
    pub angle_before: f64,
}

/// A plan made during a cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanRecord {
    /// The executable pushes.
    pub pushes: Vec<PlannedPush>,
    /// The planned final contact (plane frame), metres.
    pub final_contact: [f64; 2],
    /// The planned final angle.
    pub final_angle: f64,
}

/// The push executed after a cycle's plan, and what the controller reported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushRecord {
    /// Index of the push in the cycle's plan.
    pub plan_index: usize,
    /// The push as planned.
    pub push: PlannedPush,
    /// The controller's report, in words (one entry per motion step).
    pub report: Vec<String>,
    /// Whether the push was executed (false: unreachable, not attempted).
    pub executed: bool,
}

/// How a session ended (the `verdict` of `run --json`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The goal is reached (by the estimate, uncertainty taken off the tolerances).
    Reached,
    /// A re-plan said the goal needs a regrasp.
    RegraspNeeded,
    /// No plan (or no executable push) towards the goal.
    NoPlan,
    /// The bound on pushes was hit.
    MaxPushes,
    /// Perception failed repeatedly.
    PerceptionFailed,
    /// The object left the grasp.
    ObjectLost,
}

impl Verdict {
    /// Every verdict.
    pub const ALL: [Verdict; 6] =
        [Verdict::Reached, Verdict::RegraspNeeded, Verdict::NoPlan, Verdict::MaxPushes, Verdict::PerceptionFailed, Verdict::ObjectLost];

    /// The verdict of [`Verdict::as_str`]'s string.
    pub fn parse(text: &str) -> Option<Verdict> {
        Self::ALL.into_iter().find(|v| v.as_str() == text)
    }

    /// The stable string of the JSON interface.
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Reached => "reached",
            Verdict::RegraspNeeded => "regrasp_needed",
            Verdict::NoPlan => "no_plan",
            Verdict::MaxPushes => "max_pushes",
            Verdict::PerceptionFailed => "perception_failed",
            Verdict::ObjectLost => "object_lost",
        }
    }
}

/// One cycle of the loop: observe → estimate → (stop | re-plan → push).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Cycle index, from 0.
    pub step: usize,
    /// Session clock at the end of the observation, seconds.
    pub time: f64,
    /// The grasp estimate (None when perception failed this cycle).
    pub estimate: Option<EstimateRecord>,
    /// The simulator's true grasp, when known.
    pub truth: Option<GraspRecord>,
    /// The plan made from the estimate (None when the loop stopped or did not re-plan).
    pub plan: Option<PlanRecord>,
    /// The push executed after the plan.
    pub push: Option<PushRecord>,
    /// What the loop decided, in words ("push", "reached", "look_again", ...).
    pub decision: String,
    /// Push points (object frame) the plan avoided because they failed when tried: the pusher
    /// could not reach them, or the push did not move the grasp (`session::push_effect`).
    #[serde(default)]
    pub avoided: Vec<[f64; 3]>,
}

/// The result of a session (the fields of `run --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionOutcome {
    /// Reached by the true grasp (the reached test).
    pub success: bool,
    /// The seed.
    pub seed: u64,
    /// Pushes executed.
    pub pushes_executed: usize,
    /// Plans made after the first.
    pub replans: usize,
    /// In-plane distance of the true contact to p_d, metres.
    pub position_error_m: f64,
    /// |wrap(α − α_d)| of the true grasp, radians.
    pub angle_error_rad: f64,
    /// Final estimate against the true contact, metres.
    pub estimate_error_m: f64,
    /// Final estimate against the true angle, radians.
    pub estimate_error_rad: f64,
    /// How it ended.
    pub verdict: Verdict,
    /// How well the registered estimates' covariances covered the simulator's truth.
    #[serde(default)]
    pub calibration: EstimateCalibration,
    /// For each frame the loop segmented an object view from, the fraction of the view's points
    /// read from pixels the simulator drew the robot in (empty without a simulator).
    #[serde(default)]
    pub robot_point_fractions: Vec<f64>,
    /// Each registered estimate's error against the simulator's truth, in order (the trusted
    /// estimates; not a first view that defined the model): the in-plane contact distance,
    /// metres ...
    #[serde(default)]
    pub registered_errors_m: Vec<f64>,
    /// ... and |wrap(α − α_true)|, radians.
    #[serde(default)]
    pub registered_errors_rad: Vec<f64>,
}

/// The registered estimates of a session (trusted; a first view only when it was registered to a
/// known model, not when it defined the model) compared with the
/// simulator's truth: how many, and how many had the true grasp inside the χ²(3) 99 % bound of
/// their covariance ([`crate::perception::GraspEstimate::covers`]). Zero without a truth.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EstimateCalibration {
    /// Estimates compared.
    pub checked: usize,
    /// Of those, the ones whose bound held the truth.
    pub covered: usize,
}

impl SessionOutcome {
    /// The outcome as `inhand run --json` prints it (and `inhand eval` records every run).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "schema_version": 1,
            "success": self.success,
            "seed": self.seed,
            "pushes_executed": self.pushes_executed,
            "replans": self.replans,
            "position_error_m": self.position_error_m,
            "angle_error_rad": self.angle_error_rad,
            "estimate_error_m": self.estimate_error_m,
            "estimate_error_rad": self.estimate_error_rad,
            "verdict": self.verdict.as_str(),
            "estimates_checked": self.calibration.checked,
            "estimates_covered": self.calibration.covered,
            "robot_point_fractions": self.robot_point_fractions,
            "registered_errors_m": self.registered_errors_m,
            "registered_errors_rad": self.registered_errors_rad,
        })
    }
}

/// Re-expresses a plane-frame point, direction and angle of one sliding plane in another (a
/// re-plan's plane sits at the estimated contact; records use the task's plane at p̃0).
#[derive(Debug, Clone, Copy)]
pub struct PlaneChange<'a> {
    /// The plane the values are in.
    pub from: &'a crate::geometry::SlidingPlane,
    /// The plane to express them in.
    pub to: &'a crate::geometry::SlidingPlane,
}

impl PlaneChange<'_> {
    fn point(&self, p: &nalgebra::Vector2<f64>) -> [f64; 2] {
        let q = self.to.project(&self.from.to_object(p, 0.0));
        [q.x, q.y]
    }
    fn vector(&self, v: &nalgebra::Vector2<f64>) -> [f64; 2] {
        let q = self.to.project_direction(&self.from.direction_to_object(v));
        [q.x, q.y]
    }
    fn angle(&self, a: f64) -> f64 {
        let v = self.to.project_direction(&self.from.direction_to_object(&crate::geometry::unit_at(a)));
        crate::geometry::angle_of(&v)
    }
}

impl PlannedPush {
    /// A planner push in the recorded form (the `plan` command's JSON fields), 2-D values in
    /// `planes.to`.
    pub fn from_push(push: &crate::planner::Push, planes: PlaneChange<'_>) -> Self {
        let (kind, rotation, translation) = match push.motion {
            crate::planner::PushMotion::Rotation(r) => ("rotation", Some(r), None),
            crate::planner::PushMotion::Translation(t) => ("translation", None, Some(planes.vector(&t))),
        };
        let p = push.point.point_object;
        let u = push.direction_object(planes.from);
        Self {
            kind: kind.to_string(),
            push_point: [p.x, p.y, p.z],
            push_direction: [u.x, u.y, u.z],
            rotation,
            translation,
            contact_before: planes.point(&push.before.contact),
            angle_before: planes.angle(push.before.angle),
        }
    }
}

impl PlannedPush {
    /// The fingertip motion of the push (the inverse of [`PlannedPush::from_push`]'s): its
    /// translation, recorded in `planes.from`, expressed in `planes.to`, and its rotation; `None`
    /// when `kind` has neither value.
    pub fn motion_in(&self, planes: PlaneChange<'_>) -> Option<(nalgebra::Vector2<f64>, f64)> {
        match (self.rotation, self.translation) {
            (Some(r), None) => Some((nalgebra::Vector2::zeros(), r)),
            (None, Some(t)) => {
                let [x, y] = planes.vector(&nalgebra::Vector2::from(t));
                Some((nalgebra::Vector2::new(x, y), 0.0))
            }
            _ => None,
        }
    }
}

impl PlanRecord {
    /// A plan in the recorded form, 2-D values in `report_plane`.
    pub fn from_plan(plan: &crate::planner::Plan, report_plane: &crate::geometry::SlidingPlane) -> Self {
        let planes = PlaneChange { from: &plan.plane, to: report_plane };
        Self {
            pushes: plan.pushes.iter().map(|p| PlannedPush::from_push(p, planes)).collect(),
            final_contact: planes.point(&plan.final_grasp.contact),
            final_angle: planes.angle(plan.final_grasp.angle),
        }
    }
}

impl GraspRecord {
    /// A grasp in the recorded form.
    pub fn new(grasp: &crate::geometry::PlanarGrasp, object_in_fingertip: &Pose) -> Self {
        Self { contact: [grasp.contact.x, grasp.contact.y], angle: grasp.angle, object_in_fingertip: object_in_fingertip.into() }
    }
}
