//! The simulated lab (issue 3, section V of the paper): an object held by the grasping gripper,
//! a pusher, a table, a depth camera by ray casting, and in-hand slip that does not obey the plan.
//! It is a test bed: deterministic for a seed, and honest about its physics.
//!
//! # Frames
//!
//! - **F**, the grasping fingertip frame (project convention): origin at the fingertip's contact,
//!   z_F = the closing axis z̃ (towards the other fingertip), x_F = the finger direction (towards
//!   the gripper base), y_F = z_F × x_F. F's xy plane is the sliding plane.
//! - **P**, the pusher's fingertip frame, built the same way for the pusher: origin at the tip face
//!   of its closed fingers, x_P towards its base, z_P its closing axis. Its tip box
//!   ([`GripperGeometry::pusher_tip_size`]) is what touches the object.
//! - The world holds `object_in_fingertip` (the grasp), `fingertip_in_world` and
//!   `pusher_in_world`; the object's world pose is `fingertip_in_world · object_in_fingertip`.
//!
//! # Building a world
//!
//! ```
//! use inhand::geometry::Pose;
//! use inhand::nalgebra::{Point3, Translation3, Vector3};
//! use inhand::sim::{object_in_fingertip, CameraConfig, DepthCamera, ObjectModel, ProceduralShape, SimConfig, World};
//!
//! // The plug box (120 × 80 × 25 mm) held from above at the centre of its top face.
//! let object = ObjectModel::procedural(ProceduralShape::PlugBox);
//! let grasp = object_in_fingertip(&Point3::new(0.0, 0.0, 0.0125), &-Vector3::z(), &Vector3::x())?;
//! let fingertip_in_world = Pose::translation(0.4, 0.0, 0.3) * grasp.inverse();
//! // The pusher's tip touching the box's −x face, fingers pointing along +x.
//! let pusher_in_world = Pose::translation(0.4 - 0.06, 0.0, 0.3)
//!     * Pose::rotation(Vector3::z() * std::f64::consts::PI);
//! let mut world = World::new(object, grasp, fingertip_in_world, pusher_in_world, SimConfig::exact())?;
//!
//! // One control step: the pusher moves 1 cm along +x; the object slides with it in the grasp.
//! let report = world.move_pusher(Translation3::new(0.01, 0.0, 0.0) * world.pusher_in_world());
//! assert!(report.pressing);
//! assert!((world.contact_in_object().x + 0.01).abs() < 1e-9);
//!
//! // A depth frame from the default camera, 0.8 m above the grasp looking down.
//! let camera = DepthCamera::new(&CameraConfig::default(), &world)?;
//! let rendered = camera.render(&world, 0, 0.0)?;
//! assert_eq!(rendered.frame.depth.len(), 512 * 424);
//! # Ok::<(), inhand::Error>(())
//! ```
//!
//! # The push model ([`World::move_grippers`], [`World::move_pusher`])
//!
//! Quasi-static (sections IV-B and V): the object moves only while the pusher's tip box touches
//! it (within [`SimConfig::contact_tolerance`], or penetrating) and the pusher's motion presses
//! into it, and then by the pusher's in-contact motion relative to F — found by bisection along
//! the step when the contact starts mid-step — reduced to SE(2) in the sliding plane: a rotation
//! θ about z_F through the contact and an in-plane translation t ([`PlanarMotion`]). The grasp
//! constrains the object to that plane; out-of-plane parts are dropped. Signs follow DESIGN: the
//! object moving by −t relative to the gripper moves the contact by +t on the object, and
//! turning it by −r about z̃ turns α by +r.
//!
//! The errors ([`PushErrors`], standard deviations from [`SimConfig`]) are drawn once per contact
//! episode — from the first pressing step until the pusher lets go — so a push has the same error
//! however finely it is stepped: t·(1 + e_t) with a coupled rotation ∝ |t|, θ·(1 + e_θ) with a
//! coupled translation ∝ |θ|. Within an episode, contact is judged against the object's nominal
//! (error-free) pose, so an object that slips ahead of the pusher or lags behind it does not end
//! the episode; the pusher may therefore penetrate (or leave a gap to) the actual object by the
//! slip, a few millimetres per push. With all errors zero ([`SimConfig::exact`]) the object
//! follows a pusher that presses within the friction cone exactly.
//!
//! Before the errors, Coulomb friction at the push contact ([`SimConfig::push_friction`], the
//! `friction` module) decides what the contact passes on: a pusher moving at more than atan μ
//! from the border's normal slides along the border, and the object moves less and turns.
//!
//! After every move the contact is put back on the object's slice ([`settle_on_surface`]: the
//! surface found along z_F within ±ε of the fingertip), and a slide that would leave the slice
//! stops at the object's border ([`slide_on_surface`]); [`PusherStepReport::stopped_at_border`]
//! says so. A push can never slide the finger off the object.
//!
//! For the guarded approach, [`World::pusher_contact`] and [`World::pusher_distance`] query the
//! tip box against the object (within an episode, against its nominal pose: a pusher pressing an
//! object that slips ahead of it still reads the contact, so the guarded approach stops at the
//! onset instead of driving the object on unseen), and each [`PusherStepReport`] carries the contact (point on the
//! object, outward normal, distance, world frame) where the pusher first touched during the step.
//! A pressing step on the 16k-triangle YCB hammer costs about 0.65 ms in release (`benches/sim.rs`).
//!
//! # The camera ([`DepthCamera`])
//!
//! A pinhole with Kinect v2 intrinsics ([`CameraConfig`]), rendering by ray casting with parry
//! (the object's TriMesh through its BVH, the table half-space, and the robot: every link of
//! both arms, the body and both grippers from the YuMi URDF's meshes at the simulator's joints
//! ([`DepthCamera::render_lab`], [`SimRobot::surfaces`]) or, for a bare world, the grippers'
//! boxes), in parallel over rows with rayon, each body only over the pixels of its projected
//! bounding box.
//! [`DepthNoise`]: σ(z) = 1.5 mm · z², no reading beyond 78° incidence, at depth jumps over 2 cm
//! between 4-neighbours, or outside 0.5-4.5 m. Noise is a pure function of (seed, frame index,
//! pixel). On top of it, the time-of-flight artefacts of [`KinectArtefacts`] (`[camera.artefacts]`):
//! flying pixels mixed across depth edges, a multipath bias in concave corners and a per-frame
//! depth jitter, drawn from a stream of their own. The output is a [`crate::perception::DepthFrame`] plus per-pixel [`SurfaceLabel`]s.
//! Release timing: about 20 ms per 512×424 frame of a hammer on two cores (`benches/sim.rs`).
//!
//! # Faults
//!
//! Deliberate faults (the object leaving the grasp, dropped frames) are not part of this physics;
//! a separate `[faults]` table will act on the world from outside [`World::move_grippers`] and
//! on the frames from outside [`DepthCamera::render`]. [`GripperState`] is recorded for them.

mod artefacts;
mod calibration;
mod camera;
mod config;
mod contact;
mod faults;
mod friction;
mod grasp;
mod grasp_error;
mod gripper;
mod noise;
mod objects;
mod push;
mod robot;
mod robot_surfaces;
mod surface;
mod world;
mod world_faults;

pub use artefacts::KinectArtefacts;
pub use calibration::CalibrationError;
pub use camera::{CameraConfig, DepthCamera, RenderedFrame};
pub use config::{GripperGeometry, SimConfig};
pub use contact::PusherContact;
pub use faults::Faults;
pub use grasp::object_in_fingertip;
pub use grasp_error::InitialGraspError;
pub use gripper::{GripperBox, GripperState, SurfaceLabel};
pub use noise::DepthNoise;
pub use objects::{ObjectModel, Part, ProceduralShape};
pub use push::{PlanarMotion, PushErrors};
pub use robot::{grasp_pose, sim_pusher_in_control_pusher, SimRobot};
pub use robot_surfaces::{robot_surfaces, RobotSurface};
pub use surface::{settle_on_surface, slide_on_surface, surface_offset, Slide};
pub use world::{PusherStepReport, World};
