//! # Executing pushes with two arms (section IV)
//!
//! The plan of the planner is a list of pushes; this module turns one push into arm motions.
//! It is organised in five layers, each usable alone:
//!
//! 1. **The seam** — [`DualArm`]: the only thing the controller knows about the robot. The
//!    simulator implements it; a real YuMi backend could too. Joint state in, joint velocities
//!    for one time step out, gripper commands, contact events.
//! 2. **The model** — [`DualArmModel::yumi`] (from the URDF's numbers), forward kinematics and
//!    geometric Jacobians per arm ([`ArmChain`]), the fingertip frame F of the grasping finger
//!    ([`DualArmModel::fingertip_in_flange`]) and the pusher's contact frame P
//!    ([`DualArmModel::pusher_in_flange`]).
//! 3. **The relative motion** — [`Ects`] (eq. 5) maps a relative twist of the pusher in F
//!    (eq. 3: [`translation_twist`], eq. 4: [`rotation_twist`]) plus an absolute twist to q̇,
//!    exactly away from singularities, within every joint limit always.
//! 4. **The absolute motion** — [`turn_held_object`] turns the held object in front of the camera
//!    with the absolute twist of eq. 5 and a zero relative twist (the grasp and the pusher's
//!    pose relative to F untouched), for a look from another view.
//! 5. **The motion sequence** — [`execute_push`] runs the four steps of IV-B for a
//!    [`PushCommand`] (approach pose, guarded approach, push, move back) after
//!    [`check_reachable`] has proved on the model that the pusher can follow the whole path.
//!
//! ```no_run
//! use inhand::control::*;
//! # fn run(robot: &mut dyn DualArm) -> inhand::Result<()> {
//! let config = RobotConfig::default();
//! let push = PushCommand::translation(
//!     nalgebra::Point3::new(0.06, 0.0, 0.0),   // push point in F
//!     nalgebra::Vector3::new(-1.0, 0.0, 0.0),  // pusher motion in F
//!     0.02,                                    // metres
//! )?;
//! let report = execute_push(robot, &config, &push)?;
//! println!("{report:?}");
//! # Ok(()) }
//! ```
//!
//! ## Frames, units, signs
//!
//! - **Base frame** = the URDF's `yumi_base_link` (z up, metres); the URDF's `world` link is
//!   0.1 m below it and is not part of the model.
//! - **Joints**: [`JointVector`] = left arm's 7 then right arm's 7, each in chain order
//!   1, 2, 7, 3, 4, 5, 6, radians, zero as in the URDF.
//! - **F** (grasping fingertip frame, the common convention): origin on the pad of the
//!   grasping arm's `gripper_*_finger_r`, 10 mm from its tip; z_F = closing axis towards the
//!   other finger; x_F = along the finger towards the gripper base. Its xy plane is the sliding
//!   plane, and eq. 3 / eq. 4 are written in it.
//! - **P** (pusher frame): on the outer face of the pusher's `gripper_*_finger_l` (fingers
//!   closed), same height; z_P = the face's outward normal = the push direction. During a push
//!   P is held at x_P = −z_F (fingers pointing along z_F), z_P = u.
//! - **Twists** ([`Twist`]) are (v, ω), linear first, v the velocity of the frame's origin.
//! - **From a plan** (DESIGN signs): a fingertip translation t along d is a
//!   [`PushMotion::Translation`] of |t| with the pusher moving along u = −d (the object's
//!   motion); a finger rotation r is a [`PushMotion::Rotation`] of −r about z_F. Push points and
//!   directions in the object frame go through [`PushCommand::from_object_frame`] with the
//!   grasp `object_in_fingertip`.
//!
//! ## Writing a backend
//!
//! Implement the six methods of [`DualArm`]: positions and velocities of the 14 joints, the
//! finger position per arm (it places F), a velocity step of `dt` seconds, the three gripper
//! commands ([`GripperCommand::Loose`] must let the held object slide under a push), and the
//! pusher's contact with the object ([`Contact`], base frame). The controller never commands
//! beyond the limits of [`DualArmModel::yumi`]. The geometry to draw or collide: link frames
//! from [`ArmChain::link_poses`] (the URDF's `yumi_link_*`), finger link frames from
//! [`DualArmModel::finger_poses`].

mod arm;
mod config;
mod ects;
mod ik;
mod kinematics;
mod motion;
mod park;
mod path;
mod primitive;
mod push_command;
mod reach;
mod robot_parts;
mod tracking;
mod twist;
mod view_turn;
pub mod yumi;
mod yumi_meshes;

pub use arm::{Arm, ArmJoints, Contact, GripperCommand, JOINTS_PER_ARM, JointVector};
pub use config::RobotConfig;
pub use ects::{ActiveLimit, Ects, EctsCommand, EctsConfig, LimitKind};
pub use ik::{IkConfig, IkOutcome, solve_pose};
pub use kinematics::{ArmChain, ArmJacobian, ChainPoses, RevoluteJoint, urdf_origin};
pub use motion::{rotation_twist, translation_twist};
pub use park::park_pusher;
pub use primitive::{PushConfig, PushReport, PushStep, StepOutcome, StepReport, execute_push};
pub use push_command::{PushCommand, PushMotion};
pub use robot_parts::{PartKind, PlacedPart};
pub use reach::{Reachability, WAYPOINT_SPACING_M, WAYPOINT_SPACING_RAD, approach_waypoints, check_reachable, push_waypoints};
pub use twist::Twist;
pub use view_turn::{turn_held_object, ViewTurnReport};
pub use yumi::DualArmModel;

use crate::Result;

/// The one interface between the controller and whatever moves the arms (a simulator now, a
/// robot later). Object-safe; the controller uses it as `&mut dyn DualArm`.
///
/// **Joints**: 14 values, the left arm's 7 then the right arm's 7, each in the YuMi chain order
/// 1, 2, 7, 3, 4, 5, 6 (as in the URDF's kinematic chain), radians and rad/s, zero as in the
/// URDF. **Frames**: base frame = the URDF's `yumi_base_link`, metres. **Time**: the backend's
/// clock advances only in [`DualArm::command_joint_velocities`].
pub trait DualArm {
    /// The current joint positions, rad.
    fn joint_positions(&self) -> JointVector;

    /// The current joint velocities, rad/s (those of the last step; zero before the first).
    fn joint_velocities(&self) -> JointVector;

    /// The position of each finger of `arm`'s gripper, metres, 0 (closed, the pads meet) to
    /// 0.025 (open): the URDF's prismatic `gripper_*_joint` value. While holding an object it is
    /// about half the object's width between the pads.
    fn finger_position(&self, arm: Arm) -> f64;

    /// Holds the joint velocities `joint_velocities` (rad/s) for `dt` seconds, then returns:
    /// afterwards the positions have advanced by about `joint_velocities · dt`, the world (the
    /// held object, contacts) has been updated, and the clock has advanced by `dt`. The
    /// controller never commands beyond the joint position and velocity limits of the
    /// [`DualArmModel`]; a backend may still clamp. An error (e.g. non-finite input, the robot
    /// stopped) aborts the push.
    fn command_joint_velocities(&mut self, joint_velocities: &JointVector, dt: f64) -> Result<()>;

    /// Sets `arm`'s gripper state (open, close, loose) and returns when it is in effect; a
    /// backend that needs time for it advances its own clock.
    fn command_gripper(&mut self, arm: Arm, command: GripperCommand) -> Result<()>;

    /// The contact of `arm`'s gripper (fingers or body) with anything but its own grasp — for
    /// the pusher, the held object — after the last step: the deepest one, or None when not
    /// touching. The guarded approach (IV-B step 2) stops at the first `Some`.
    fn contact(&self, arm: Arm) -> Option<Contact>;
}
