//! The interactive-perception loop (the paper's future work, our core): after each push, new
//! depth frames are fused into the object model with ICP, the grasp estimate is corrected, and
//! the remaining path is re-planned.
//!
//! [`run_session`] is generic over a [`DepthSource`] and a [`crate::control::DualArm`], so the
//! simulator, a recording and a real robot are interchangeable; a [`GroundTruth`] (the
//! simulator's) only feeds the outcome's errors and the records. One cycle:
//!
//! 1. **observe**: a frame from the source; filter, back-project, remove the table and the
//!    robot's own grippers (at their forward-kinematics poses), crop around the grasp;
//! 2. **register and fuse**: ICP of the view to the fused model on the grasp's own freedoms (a
//!    slide and a turn in the sliding plane; a 6-DoF refinement only when that fits poorly),
//!    started from the object pose the last push should have produced (and that motion scaled,
//!    since slip makes it differ); when none of those is trusted, a search of the whole plane
//!    around it (the object may have jumped in the hand); a registration still not trusted
//!    means *look again* (up to `max_looks`), then `perception_failed`;
//! 3. **estimate** c = <p, α> in the task's sliding plane, with its covariance (from the
//!    registration's Gauss-Newton Hessian);
//! 4. **stop** when the reached test passes with the uncertainty taken off the tolerances (so a
//!    stop means the true grasp is there), or at `max_pushes`;
//! 5. **re-plan** from the estimate with the session's planner (kept between cycles: its index is
//!    built once, and updated as views are fused); a regrasp verdict stops. On the fused model,
//!    a `no_plan` first turns the object to show the camera another side (up to
//!    `max_view_turns`), then takes the lattice search's feasible pushes towards the goal, when
//!    they bring the grasp a lattice step nearer: the fingers move off what they hid, and the
//!    next views show more (section VI);
//! 6. **push**: the first push of the new plan through the push primitive (IV-B, ECTS eq. 5).
//!    The planner only admits pushes the pushing arm reaches ([`ArmReach`]: IK chained through
//!    the poses of a first push's motion sequence); a push the primitive still finds unreachable, or
//!    one that did not move the grasp, is avoided in a new plan.

mod decide;
mod estimator;
mod hypotheses;
mod motion_gate;
mod object_view;
mod outcome;
mod overlap_gate;
mod perception_config;
mod planning;
mod push_effect;
mod refusal;
mod reach;
mod recorded_arms;
mod replay;
pub(crate) mod robot_bodies;
mod robot_surface;
mod run;
mod simulated;
mod source;
mod task;

pub use decide::{loop_planner, plans_from};
pub(crate) use decide::{MISSED_CONTACTS, UNREACHABLE_PUSHES};
pub use estimator::{Estimate, GraspEstimator, Observation};
pub use object_view::ObjectView;
pub use perception_config::{PerceptionConfig, PlanOn};
pub use motion_gate::MotionGate;
pub use replay::{replay, ReplayReport, ReplayedStep};
pub use reach::{ArmReach, AVOID_RADIUS};
pub use robot_bodies::{gripper_bodies, RobotFilterModel, RobotView};
pub use robot_surface::RobotSurfaceModel;
pub use run::{run_session, SessionParts};
pub use simulated::{run_simulated, simulated_lab, SimArms, SimCamera, SimTruth, SimulatedRun};
pub use source::{DepthFolder, DepthSource, GroundTruth};
pub use task::{predicted_object_in_fingertip, Task};

/// The cloud the loop re-plans on.
#[derive(Debug, Clone, Default)]
pub enum PlanningModel {
    /// The fused model perception built from the frames (a partial view that grows).
    #[default]
    Perceived,
    /// A known model of the object (its mesh sampled, object frame, full coverage); perception
    /// still estimates where it sits in the hand.
    Known(std::sync::Arc<crate::cloud::PointCloud>),
}

/// The loop's rules (defaults are what a user would expect of a lab tool).
#[derive(Debug, Clone)]
pub struct SessionConfig {
    /// The bound on pushes (`--max-pushes`, default 10).
    pub max_pushes: usize,
    /// Execute the first plan without feedback (the paper's experiments).
    pub open_loop: bool,
    /// Observations in a row without a trusted estimate before `perception_failed`.
    pub max_looks: usize,
    /// Re-plans around unreachable push points before `no_plan`.
    pub max_unreachable: usize,
    /// Views of a perceived model the loop may turn the object to when nothing it has seen
    /// gives a plan (look before planning), before `no_plan`, counted since the last executed
    /// push; at most three (a fixed schedule of turns).
    pub max_view_turns: usize,
    /// Pushes in a row whose guarded approach found no object (the pusher is not where the
    /// controller believes) before the loop stops with `no_plan`.
    pub max_missed_pushes: usize,
    /// How many standard deviations of the estimate are taken off the tolerances.
    pub stop_margin_sigmas: f64,
    /// The closed loop slides the contact at most this far per push, metres: a longer planned
    /// translation is executed in steps, each re-planned from a new estimate, so that slip is
    /// caught before it overshoots past what the pusher can correct. Open loop executes the plan
    /// as planned.
    pub max_step_translation_m: f64,
    /// Floor of the position uncertainty (systematic errors the ICP figure does not see), m.
    pub min_position_uncertainty_m: f64,
    /// Floor of the angle uncertainty, rad.
    pub min_angle_uncertainty_rad: f64,
    /// The perception pipeline.
    pub perception: PerceptionConfig,
    /// What the re-plans run on.
    pub planning_model: PlanningModel,
    /// Set (by a Ctrl-C handler) to stop the session cleanly at the next cycle.
    pub interrupted: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Default for SessionConfig {
    fn default() -> Self {
        Self {
            max_pushes: 10,
            open_loop: false,
            max_looks: 3,
            max_unreachable: 6,
            max_view_turns: 3,
            max_missed_pushes: 3,
            stop_margin_sigmas: 3.0,
            max_step_translation_m: 0.025,
            min_position_uncertainty_m: 0.001,
            min_angle_uncertainty_rad: 0.005,
            perception: PerceptionConfig::default(),
            planning_model: PlanningModel::Perceived,
            interrupted: None,
        }
    }
}
