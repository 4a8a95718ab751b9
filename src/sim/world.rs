//! The world: an object held by the grasping gripper, the pusher, the table, and the quasi-static
//! in-hand push outcome (sections IV-B and V) driven by what the pusher actually does.

use super::config::SimConfig;
use super::contact::{is_inside, tip_contact, PusherContact};
use super::gripper::{GripperBox, GripperState};
use super::objects::ObjectModel;
use super::friction::frictional_motion;
use super::push::{PlanarMotion, PushErrors};
use super::surface::{settle_on_surface, slide_on_surface};
use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use parry3d_f64::query::{self, Ray, RayCast};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Bisection steps locating where along a step the pusher first touches the object.
const ONSET_BISECTIONS: usize = 30;
/// Penetration (metres) beyond which a pusher starting a step inside the object is taken to be
/// left there by an undershooting push, not to be pressing on it.
const STALE_PENETRATION_M: f64 = 1e-3;

/// Longest grasp the gripper can close on (the YuMi's stroke is 50 mm; a margin for meshes), m.
const MAX_GRASP_WIDTH: f64 = 0.2;

/// The simulated lab's state. See the module guide for the frames.
#[derive(Debug, Clone)]
pub struct World {
    config: SimConfig,
    object: ObjectModel,
    object_in_fingertip: Pose,
    fingertip_in_world: Pose,
    pusher_in_world: Pose,
    grasping_gripper: GripperState,
    pusher_gripper: GripperState,
    table_height: f64,
    rng: ChaCha8Rng,
    episode: Option<Episode>,
    /// Push contact episodes that have ended.
    pushes_completed: usize,
    /// Deliberate faults in effect (see `world_faults.rs`).
    pub(super) faults: super::world_faults::FaultState,
}

/// A push contact episode: its errors, and where the object would be without them (the pusher's
/// contact is judged against that nominal pose, so an object that slips ahead of the pusher or
/// lags behind it does not end or restart the episode).
#[derive(Debug, Clone, Copy)]
struct Episode {
    errors: PushErrors,
    nominal_object_in_fingertip: Pose,
}

/// What one step of the pusher did to the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PusherStepReport {
    /// The contact (world frame) where the pusher first came within the contact tolerance of the
    /// object during the step, `None` when it never did.
    pub contact: Option<PusherContact>,
    /// Whether the in-contact motion pressed into the object (only then does the object move).
    pub pressing: bool,
    /// Whether this step started a new contact episode (new errors were drawn).
    pub new_episode: bool,
    /// The pusher's in-contact motion relative to F, reduced to the sliding plane.
    pub pusher_motion: PlanarMotion,
    /// The motion applied to the object in F (with errors, and cut at the object's border).
    pub object_motion: PlanarMotion,
    /// Whether the slide was stopped at the object's border.
    pub stopped_at_border: bool,
}

impl PusherStepReport {
    fn untouched(contact: Option<PusherContact>) -> Self {
        Self {
            contact,
            pressing: false,
            new_episode: false,
            pusher_motion: PlanarMotion::zero(),
            object_motion: PlanarMotion::zero(),
            stopped_at_border: false,
        }
    }
}

impl World {
    /// A world with `object` held in the grasp `object_in_fingertip` by the grasping fingertip
    /// frame F at `fingertip_in_world`, and the pusher's fingertip frame at `pusher_in_world`.
    /// The grasp is moved along z_F onto the object's surface; it is an error when there is no
    /// surface within the slice half-thickness of F's origin along z_F.
    pub fn new(
        object: ObjectModel,
        object_in_fingertip: Pose,
        fingertip_in_world: Pose,
        pusher_in_world: Pose,
        config: SimConfig,
    ) -> Result<Self> {
        config.validate()?;
        let object_in_fingertip = settle_on_surface(object.mesh(), &object_in_fingertip, config.slice_half_thickness)
            .ok_or_else(|| {
                Error::InvalidGrasp(format!(
                    "the fingertip is not on the object: no surface within {} m of it along the closing axis",
                    config.slice_half_thickness
                ))
            })?;
        let object_in_world = fingertip_in_world * object_in_fingertip;
        let lowest = object.mesh().aabb(&object_in_world).mins.z;
        let table_height = config.table_height.unwrap_or(lowest - config.table_clearance);
        Ok(Self {
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            config,
            object,
            object_in_fingertip,
            fingertip_in_world,
            pusher_in_world,
            grasping_gripper: GripperState::Closed,
            pusher_gripper: GripperState::Closed,
            table_height,
            episode: None,
            pushes_completed: 0,
            faults: Default::default(),
        })
    }

    /// Replaces the grasp (deliberate faults only; pushes go through the push model).
    pub(super) fn set_object_in_fingertip(&mut self, object_in_fingertip: Pose) {
        self.object_in_fingertip = object_in_fingertip;
        self.episode = None;
    }

    /// Push contact episodes that have ended so far.
    pub fn pushes_completed(&self) -> usize {
        self.pushes_completed
    }

    /// The parameters.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The object.
    pub fn object(&self) -> &ObjectModel {
        &self.object
    }

    /// The grasp: object coordinates to fingertip frame F.
    pub fn object_in_fingertip(&self) -> Pose {
        self.object_in_fingertip
    }

    /// The grasping fingertip frame F in the world.
    pub fn fingertip_in_world(&self) -> Pose {
        self.fingertip_in_world
    }

    /// The pusher's fingertip frame in the world.
    pub fn pusher_in_world(&self) -> Pose {
        self.pusher_in_world
    }

    /// The object's pose in the world: fingertip_in_world · object_in_fingertip.
    pub fn object_in_world(&self) -> Pose {
        self.fingertip_in_world * self.object_in_fingertip
    }

    /// p̃: the fingertip contact in the object frame (object_in_fingertip⁻¹ · 0).
    pub fn contact_in_object(&self) -> Point3<f64> {
        self.object_in_fingertip.inverse_transform_point(&Point3::origin())
    }

    /// The table plane's height in the world, metres (normal +z).
    pub fn table_height(&self) -> f64 {
        self.table_height
    }

    /// The grasping gripper's state.
    pub fn grasping_gripper(&self) -> GripperState {
        self.grasping_gripper
    }

    /// The pusher gripper's state.
    pub fn pusher_gripper(&self) -> GripperState {
        self.pusher_gripper
    }

    /// Records the grasping gripper's state (data only; see [`GripperState`]).
    pub fn set_grasping_gripper(&mut self, state: GripperState) {
        self.grasping_gripper = state;
    }

    /// Records the pusher gripper's state (data only; see [`GripperState`]).
    pub fn set_pusher_gripper(&mut self, state: GripperState) {
        self.pusher_gripper = state;
    }

    /// The distance from this fingertip to the other one along z_F: where the line from F's
    /// origin along z_F leaves the object (0 when it does not, e.g. an open mesh).
    pub fn grasp_width(&self) -> f64 {
        let ray = Ray::new(Point3::new(0.0, 0.0, 1e-6), Vector3::z());
        self.object
            .mesh()
            .cast_ray(&self.object_in_fingertip, &ray, MAX_GRASP_WIDTH, false)
            .map_or(0.0, |toi| toi + 1e-6)
    }

    /// Both grippers' boxes in the world (for rendering and occlusion).
    pub fn gripper_boxes(&self) -> Vec<GripperBox> {
        let geometry = &self.config.gripper;
        let mut boxes = geometry.grasping_boxes(&self.fingertip_in_world, self.grasp_width());
        boxes.extend(geometry.pusher_boxes(&self.pusher_in_world));
        boxes
    }

    /// The pusher's contact with the object (world frame) when the tip box is within `prediction`
    /// metres of it (or penetrating), for the guarded approach: what a contact sensor on the
    /// pusher reads. While a push episode lasts it is judged against the object the push model
    /// presses ([`Self::pressed_object_in_world`]): the pusher is pushing it, so it is in contact,
    /// even when the slip has carried the actual object a little ahead of the pusher.
    pub fn pusher_contact(&self, prediction: f64) -> Option<PusherContact> {
        let (tip, tip_in_pusher) = self.config.gripper.pusher_tip();
        let object = self.pressed_object_in_world();
        tip_contact(&tip, &(self.pusher_in_world * tip_in_pusher), self.object.mesh(), &object, prediction)
    }

    /// The distance from the pusher's tip box to the object, metres (0 when they intersect),
    /// judged like [`Self::pusher_contact`].
    pub fn pusher_distance(&self) -> f64 {
        let (tip, tip_in_pusher) = self.config.gripper.pusher_tip();
        query::distance(&(self.pusher_in_world * tip_in_pusher), &tip, &self.pressed_object_in_world(), self.object.mesh())
            .unwrap_or(f64::INFINITY)
    }

    /// The object as the pusher meets it: during a push episode its nominal (error-free) pose,
    /// which the push model keeps against the pusher; otherwise the object itself.
    fn pressed_object_in_world(&self) -> Pose {
        match (&self.episode, self.faults.released) {
            (Some(episode), None) => self.fingertip_in_world * episode.nominal_object_in_fingertip,
            _ => self.object_in_world(),
        }
    }

    /// Moves the pusher to `new_pusher_in_world`, the grasping gripper staying where it is. See
    /// [`World::move_grippers`].
    pub fn move_pusher(&mut self, new_pusher_in_world: Pose) -> PusherStepReport {
        self.move_grippers(self.fingertip_in_world, new_pusher_in_world)
    }

    /// Moves both grippers (one control step; steps must be small against the object's size).
    /// The object moves with F, and in F only while the pusher presses on it: by the pusher's
    /// in-contact motion relative to F reduced to the sliding plane (a rotation about z_F
    /// through the contact and an in-plane translation), with this episode's errors, keeping
    /// the fingertip on the object's slice and stopping at its border.
    pub fn move_grippers(&mut self, new_fingertip_in_world: Pose, new_pusher_in_world: Pose) -> PusherStepReport {
        let new_pusher_in_world = self.faults.actual_pusher(&new_pusher_in_world);
        let old_pusher_in_fingertip = self.fingertip_in_world.inv_mul(&self.pusher_in_world);
        let new_pusher_in_fingertip = new_fingertip_in_world.inv_mul(&new_pusher_in_world);
        self.fingertip_in_world = new_fingertip_in_world;
        self.pusher_in_world = new_pusher_in_world;
        if let Some(object_in_world) = self.faults.released {
            // Out of the hand: it lies where it fell, whatever the grippers do.
            self.object_in_fingertip = new_fingertip_in_world.inv_mul(&object_in_world);
            return PusherStepReport::untouched(None);
        }
        let report = self.push_in_fingertip(&old_pusher_in_fingertip, &new_pusher_in_fingertip);
        let still_touching = self.episode.is_some_and(|e| {
            self.contact_in_fingertip(&new_pusher_in_fingertip, &e.nominal_object_in_fingertip).is_some()
        });
        if !still_touching && self.episode.take().is_some() {
            self.pushes_completed += 1;
        }
        report
    }

    /// The push model proper, in F.
    fn push_in_fingertip(&mut self, old_pusher: &Pose, new_pusher: &Pose) -> PusherStepReport {
        let nominal = self.episode.map_or(self.object_in_fingertip, |e| e.nominal_object_in_fingertip);
        let Some((onset, contact)) = self.contact_onset(old_pusher, new_pusher, &nominal) else {
            return PusherStepReport::untouched(None);
        };
        let contact_in_world = Some(contact.transformed(&self.fingertip_in_world));
        // A pusher that starts a step inside the object (deeper than contact, or its tip inside
        // the solid) is only there because the last push undershot (e_t < 0 leaves the object
        // lagging the pusher): moving out of it is not a push.
        if self.episode.is_none() && (contact.distance < -STALE_PENETRATION_M || self.tip_inside(old_pusher, &nominal)) {
            return PusherStepReport::untouched(contact_in_world);
        }
        let pusher_motion = PlanarMotion::from_displacement(&(new_pusher * onset.inverse()));
        if !contact.is_pressed_by(&pusher_motion) {
            return PusherStepReport::untouched(contact_in_world);
        }
        let new_episode = self.episode.is_none();
        let mut episode = match self.episode {
            Some(episode) => episode,
            None => Episode {
                errors: PushErrors::draw(&self.config, &mut self.rng),
                nominal_object_in_fingertip: self.object_in_fingertip,
            },
        };
        let mesh = self.object.mesh();
        let epsilon = self.config.slice_half_thickness;
        // What the contact passes on: the pusher's motion, or less where it slides (friction).
        let passed = frictional_motion(&pusher_motion, &contact, self.config.push_friction);
        episode.nominal_object_in_fingertip =
            slide_on_surface(mesh, &episode.nominal_object_in_fingertip, &passed, epsilon).object_in_fingertip;
        let slide = slide_on_surface(mesh, &self.object_in_fingertip, &episode.errors.object_motion(&passed), epsilon);
        self.object_in_fingertip = slide.object_in_fingertip;
        self.episode = Some(episode);
        PusherStepReport {
            contact: contact_in_world,
            pressing: true,
            new_episode,
            pusher_motion,
            object_motion: slide.applied,
            stopped_at_border: slide.stopped_at_border,
        }
    }

    /// Whether the centre of the pusher's tip box at `pusher_in_fingertip` is inside the object
    /// at `object_in_fingertip`.
    fn tip_inside(&self, pusher_in_fingertip: &Pose, object_in_fingertip: &Pose) -> bool {
        let (_, tip_in_pusher) = self.config.gripper.pusher_tip();
        let centre = (pusher_in_fingertip * tip_in_pusher) * Point3::origin();
        is_inside(self.object.mesh(), &object_in_fingertip.inverse_transform_point(&centre))
    }

    /// The pusher's contact (in F) at `pusher_in_fingertip` with the object at `object_in_fingertip`.
    fn contact_in_fingertip(&self, pusher_in_fingertip: &Pose, object_in_fingertip: &Pose) -> Option<PusherContact> {
        let (tip, tip_in_pusher) = self.config.gripper.pusher_tip();
        let tip_pose = pusher_in_fingertip * tip_in_pusher;
        tip_contact(&tip, &tip_pose, self.object.mesh(), object_in_fingertip, self.config.contact_tolerance)
    }

    /// Where along the step from `old` to `new` (pusher in F) the pusher first touches the object
    /// at `object_in_fingertip`: that pusher pose and the contact there (in F), `None` when it
    /// does not touch at the start or the end of the step.
    fn contact_onset(&self, old: &Pose, new: &Pose, object_in_fingertip: &Pose) -> Option<(Pose, PusherContact)> {
        if let Some(contact) = self.contact_in_fingertip(old, object_in_fingertip) {
            return Some((*old, contact));
        }
        let mut touching = (*new, self.contact_in_fingertip(new, object_in_fingertip)?);
        let (mut free, mut touch) = (0.0, 1.0);
        for _ in 0..ONSET_BISECTIONS {
            let mid = 0.5 * (free + touch);
            let pose = old.try_lerp_slerp(new, mid, 1e-12).unwrap_or(*new);
            match self.contact_in_fingertip(&pose, object_in_fingertip) {
                Some(contact) => {
                    touch = mid;
                    touching = (pose, contact);
                }
                None => free = mid,
            }
        }
        Some(touching)
    }
}
