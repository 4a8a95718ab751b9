//! The simulator's [`DualArm`] backend (issues 3 and 5): the YuMi model's joints drive the
//! grippers of a [`World`], so the real controller ([`crate::control::execute_push`], ECTS eq. 5,
//! the push sequence of section IV-B) moves the simulated object — only by what the pusher's tip
//! actually does while touching it (a pusher that misses moves nothing).
//!
//! # Frames
//!
//! - The grasping fingertip frame F is the same in both modules:
//!   F_world = FK(grasping arm) · [`DualArmModel::fingertip_in_flange`]`(finger position)`.
//! - The pusher frames differ. The controller's **P** sits on the outer face of the pusher's
//!   `finger_l` (fingers closed), [`CONTACT_FROM_TIP`] from the tip, z_P = the face's outward
//!   normal (the push direction), x_P towards the gripper base. The simulator's pusher frame
//!   **P_sim** sits at the tip face between the closed fingers, x towards the base, z along the
//!   closing axis, and its tip box ([`GripperGeometry::pusher_tip_size`] = [l, w, h]) spans
//!   x ∈ [0, l], y ∈ ±w/2, z ∈ ±h/2. The axes agree (x_P = −z of the gripper base, z_P = +x of
//!   it), so the fixed transform is a translation ([`sim_pusher_in_control_pusher`]):
//!   P_sim = P · T(−[`CONTACT_FROM_TIP`], 0, −h/2). Then the box's +z face lies in P's xy plane
//!   with outward normal z_P, its tip face [`CONTACT_FROM_TIP`] beyond P's origin, and P's
//!   origin is on that face's centre line — the sim's tip box pushes where the real finger does.
//!   With the YuMi defaults (h = 22 mm, fingers 2 × 10.9 mm) the box's centre is 0.1 mm off the
//!   gripper's mid-plane.
//!
//! # What the backend models
//!
//! Joint positions are integrated exactly and clamped to the model's limits (velocities too);
//! time advances only in [`DualArm::command_joint_velocities`]. Gripper commands are recorded in
//! the world ([`World::set_grasping_gripper`], [`World::set_pusher_gripper`]); the push model
//! always treats the object as held (a loose grasp is what a translation uses, and the sim's
//! slide needs nothing more), and always places the pusher's tip box for closed fingers.
//! Contacts are the pusher tip box's with the object ([`World::pusher_contact`] within the sim's
//! contact tolerance and a micrometre more, since a pressing pusher is held exactly at the
//! tolerance); the grasping arm reports none.

use super::config::{GripperGeometry, SimConfig};
use super::grasp::object_in_fingertip;
use super::gripper::GripperState;
use super::objects::ObjectModel;
use super::world::{PusherStepReport, World};
use crate::control::yumi::{CONTACT_FROM_TIP, FINGER_STROKE};
use crate::control::{Arm, Contact, DualArm, DualArmModel, GripperCommand, JointVector, RobotConfig};
use crate::geometry::{unit_at, ObjectGrasp, Pose, SlidingPlane};
use crate::{Error, Result};

/// Added to the sim's contact tolerance when reporting contacts, metres: the push model stops a
/// pressing pusher exactly at the tolerance (the onset found by bisection), so without a margin
/// rounding alone decides whether a pusher that is pushing the object "touches" it.
const CONTACT_REPORT_MARGIN: f64 = 1e-6;

/// The finger position used to place F before the grasp width is known, metres.
const PROVISIONAL_FINGER_POSITION: f64 = 0.01;

/// The pose of the simulator's pusher frame P_sim in the controller's pusher frame P for the
/// gripper geometry `geometry` (module guide): T(−[`CONTACT_FROM_TIP`], 0, −h/2), h the tip box's
/// extent along the closing axis.
pub fn sim_pusher_in_control_pusher(geometry: &GripperGeometry) -> Pose {
    Pose::translation(-CONTACT_FROM_TIP, 0.0, -geometry.pusher_tip_size[2] / 2.0)
}

/// The grasp `object_in_fingertip` of an object-frame grasp c0 = <p̃0, z̃, α0> (a scenario's
/// `[grasp]`): F's origin at p̃0, z_F = z̃, x_F = the finger direction of α0 in the sliding plane
/// through p̃0 (DESIGN conventions).
pub fn grasp_pose(grasp: &ObjectGrasp) -> Result<Pose> {
    let plane = SlidingPlane::new(grasp.contact, &grasp.closing_axis)?;
    let finger_object = plane.direction_to_object(&unit_at(grasp.angle));
    object_in_fingertip(&grasp.contact, &grasp.closing_axis, &finger_object)
}

/// A simulated YuMi holding an object in a [`World`]: joint state, finger positions, gripper
/// states and the clock, with the world's grippers placed by forward kinematics after every step.
#[derive(Debug, Clone)]
pub struct SimRobot {
    world: World,
    model: DualArmModel,
    grasping_arm: Arm,
    q: JointVector,
    joint_velocities: JointVector,
    /// Finger position per arm (index: left 0, right 1), metres.
    finger_positions: [f64; 2],
    sim_pusher_in_control_pusher: Pose,
    time: f64,
    last_step: Option<PusherStepReport>,
    border_stops: usize,
}

fn arm_index(arm: Arm) -> usize {
    match arm {
        Arm::Left => 0,
        Arm::Right => 1,
    }
}

impl SimRobot {
    /// The robot of `robot` (grasping arm, initial joints) holding `object` in the grasp
    /// `object_in_fingertip` (see [`grasp_pose`]), off by `[sim]`'s initial grasp error
    /// ([`super::InitialGraspError`], none by default). The grasp is settled onto the object's surface
    /// (as [`World::new`] does), the grasping fingers are set to half the grasp width, F follows
    /// from forward kinematics and the object from F. Errors: invalid configurations, a grasp off
    /// the object, or an object wider than the gripper's stroke (2 × 25 mm) at the grasp.
    pub fn new(object: ObjectModel, object_in_fingertip: Pose, robot: &RobotConfig, sim: SimConfig) -> Result<Self> {
        robot.validate()?;
        sim.validate()?;
        let model = DualArmModel::yumi();
        let q = robot.initial_joint_positions();
        let grasping_arm = robot.grasping_arm;
        let sim_pusher = sim_pusher_in_control_pusher(&sim.gripper);
        let place = |finger_position: f64| {
            let fingertip = fingertip_world(&model, grasping_arm, &q, finger_position);
            let pusher = pusher_world(&model, grasping_arm.other(), &q, &sim_pusher);
            (fingertip, pusher)
        };
        // A first world settles the grasp and measures the width between the fingertips; the
        // second one has F where the fingers at half that width put it.
        let (fingertip, pusher) = place(PROVISIONAL_FINGER_POSITION);
        let object_in_fingertip = sim.initial_grasp_error().true_object_in_fingertip(&object_in_fingertip, sim.seed);
        let probe = World::new(object.clone(), object_in_fingertip, fingertip, pusher, sim.clone())?;
        let width = probe.grasp_width();
        if width > 2.0 * FINGER_STROKE {
            return Err(Error::InvalidGrasp(format!(
                "the object is {width:.4} m wide at the grasp; the gripper opens to {} m",
                2.0 * FINGER_STROKE
            )));
        }
        let finger_position = (width / 2.0).clamp(0.0, FINGER_STROKE);
        let (fingertip, pusher) = place(finger_position);
        let world = World::new(object, probe.object_in_fingertip(), fingertip, pusher, sim)?;
        let mut finger_positions = [0.0; 2];
        finger_positions[arm_index(grasping_arm)] = finger_position;
        Ok(Self {
            world,
            model,
            grasping_arm,
            q,
            joint_velocities: JointVector::zeros(),
            finger_positions,
            sim_pusher_in_control_pusher: sim_pusher,
            time: 0.0,
            last_step: None,
            border_stops: 0,
        })
    }

    /// [`SimRobot::new`] for an object-frame grasp c0 (a scenario's `[grasp]`), via [`grasp_pose`].
    pub fn from_object_grasp(object: ObjectModel, grasp: &ObjectGrasp, robot: &RobotConfig, sim: SimConfig) -> Result<Self> {
        Self::new(object, grasp_pose(grasp)?, robot, sim)
    }

    /// The world (the truth: the grasp, the object's pose; render frames from it).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, mutable (for faults acting from outside the push model). Moving its grippers
    /// directly is overwritten by the next step's forward kinematics.
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The kinematic model.
    pub fn model(&self) -> &DualArmModel {
        &self.model
    }

    /// The arm that holds the object.
    pub fn grasping_arm(&self) -> Arm {
        self.grasping_arm
    }

    /// The arm that pushes.
    pub fn pusher_arm(&self) -> Arm {
        self.grasping_arm.other()
    }

    /// Simulated time, seconds since construction.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The world's report of the last control step (None before the first).
    pub fn last_step(&self) -> Option<&PusherStepReport> {
        self.last_step.as_ref()
    }

    /// How many control steps so far had a slide stopped at the object's border
    /// ([`PusherStepReport::stopped_at_border`]); compare before and after a push.
    pub fn border_stops(&self) -> usize {
        self.border_stops
    }

    /// The robot's parts as the camera sees them, at the current joints (the world frame is the
    /// robot base frame).
    pub fn surfaces(&self) -> Result<Vec<super::RobotSurface>> {
        super::robot_surfaces(&self.model, &self.q, self.finger_positions, self.grasping_arm)
    }

    /// The controller's pusher frame P in the world (FK of the pusher arm, fingers closed).
    pub fn control_pusher_in_world(&self) -> Pose {
        pusher_world(&self.model, self.pusher_arm(), &self.q, &Pose::identity())
    }

    fn place_grippers(&mut self) -> PusherStepReport {
        let fingertip =
            fingertip_world(&self.model, self.grasping_arm, &self.q, self.finger_positions[arm_index(self.grasping_arm)]);
        let pusher = pusher_world(&self.model, self.pusher_arm(), &self.q, &self.sim_pusher_in_control_pusher);
        self.world.move_grippers(fingertip, pusher)
    }
}

/// F in the world for `arm`'s joints in `q` and its finger position.
fn fingertip_world(model: &DualArmModel, arm: Arm, q: &JointVector, finger_position: f64) -> Pose {
    model.arm(arm).tool_pose(&arm.joints(q), &model.fingertip_in_flange(finger_position))
}

/// The pusher's P (closed fingers) in the world, times `frame_in_pusher`.
fn pusher_world(model: &DualArmModel, arm: Arm, q: &JointVector, frame_in_pusher: &Pose) -> Pose {
    model.arm(arm).tool_pose(&arm.joints(q), &(model.pusher_in_flange(0.0) * frame_in_pusher))
}

impl DualArm for SimRobot {
    fn joint_positions(&self) -> JointVector {
        self.q
    }

    fn joint_velocities(&self) -> JointVector {
        self.joint_velocities
    }

    fn finger_position(&self, arm: Arm) -> f64 {
        self.finger_positions[arm_index(arm)]
    }

    /// Integrates q̇ over `dt` (velocity and position limits clamped), then moves the world's
    /// grippers to their new FK poses; the object moves only where the pusher presses on it.
    fn command_joint_velocities(&mut self, joint_velocities: &JointVector, dt: f64) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0 && joint_velocities.iter().all(|v| v.is_finite())) {
            return Err(Error::InvalidConfig(format!(
                "sim robot: need finite joint velocities and a positive step, got dt = {dt}, q̇ = {:?}",
                joint_velocities.as_slice()
            )));
        }
        let limit = self.model.velocity_limits();
        let velocities = joint_velocities.zip_map(&limit, |v, l| v.clamp(-l, l));
        let moved = (self.q + velocities * dt)
            .zip_map(&self.model.lower_limits(), f64::max)
            .zip_map(&self.model.upper_limits(), f64::min);
        self.joint_velocities = (moved - self.q) / dt;
        self.q = moved;
        self.time += dt;
        let report = self.place_grippers();
        if report.stopped_at_border {
            self.border_stops += 1;
        }
        self.last_step = Some(report);
        Ok(())
    }

    /// Records the state in the world. The pusher's fingers go to the stroke when opened and to
    /// 0 otherwise (its tip box stays that of closed fingers); the grasping fingers stay on the
    /// object (the sim has no drop physics).
    fn command_gripper(&mut self, arm: Arm, command: GripperCommand) -> Result<()> {
        let state = match command {
            GripperCommand::Open => GripperState::Open,
            GripperCommand::Close => GripperState::Closed,
            GripperCommand::Loose => GripperState::Loose,
        };
        if arm == self.grasping_arm {
            self.world.set_grasping_gripper(state);
        } else {
            self.world.set_pusher_gripper(state);
            self.finger_positions[arm_index(arm)] = if state == GripperState::Open { FINGER_STROKE } else { 0.0 };
        }
        Ok(())
    }

    /// The pusher tip box's contact with the object (point on the pusher, the object's outward
    /// normal, separation), within the sim's contact tolerance (plus [`CONTACT_REPORT_MARGIN`]);
    /// None for the grasping arm.
    fn contact(&self, arm: Arm) -> Option<Contact> {
        if arm == self.grasping_arm {
            return None;
        }
        let contact = self.world.pusher_contact(self.world.config().contact_tolerance + CONTACT_REPORT_MARGIN)?;
        Some(Contact {
            point_world: contact.point_on_pusher,
            normal_world: contact.object_normal,
            separation: contact.distance,
        })
    }
}
