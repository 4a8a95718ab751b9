//! The world's side of the deliberate faults (`[faults]`, see [`super::Faults`]): a sudden slide
//! in the hand, a pusher offset from where the controller believes it is, and the object falling
//! out of the grasp. Each happens once, after a given number of completed pushes.

use super::faults::Faults;
use super::push::PlanarMotion;
use super::surface::slide_on_surface;
use super::world::World;
use crate::geometry::Pose;
use nalgebra::{Translation3, Vector2};

/// The faults in effect.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct FaultState {
    /// The object's pose in the world once it fell out of the grasp.
    pub(super) released: Option<Pose>,
    /// Where the pusher really is relative to where it is commanded, world frame.
    pusher_offset: Option<Translation3<f64>>,
    jumped: bool,
}

impl FaultState {
    /// The pusher's real pose for a commanded one.
    pub(super) fn actual_pusher(&self, commanded: &Pose) -> Pose {
        self.pusher_offset.map_or(*commanded, |offset| offset * commanded)
    }
}

impl World {
    /// Applies the faults due after [`World::pushes_completed`] pushes (each once).
    pub fn apply_faults(&mut self, faults: &Faults) {
        let done = Some(self.pushes_completed());
        if faults.jump_after_pushes == done && !self.faults.jumped && self.faults.released.is_none() {
            self.faults.jumped = true;
            let motion = PlanarMotion { rotation: 0.0, translation: Vector2::new(faults.jump_m, 0.0) };
            let slide = slide_on_surface(self.object().mesh(), &self.object_in_fingertip(), &motion, self.config().slice_half_thickness);
            self.set_object_in_fingertip(slide.object_in_fingertip);
        }
        if faults.pusher_offset_after_pushes == done && self.faults.pusher_offset.is_none() {
            self.faults.pusher_offset = Some(Translation3::new(0.0, 0.0, faults.pusher_offset_m));
        }
        if faults.release_after_pushes == done && self.faults.released.is_none() {
            // It falls straight down onto the table.
            let object_in_world = self.object_in_world();
            let lowest = self.object().mesh().aabb(&object_in_world).mins.z;
            self.faults.released = Some(Translation3::new(0.0, 0.0, self.table_height() - lowest) * object_in_world);
            let fingertip = self.fingertip_in_world();
            self.set_object_in_fingertip(fingertip.inv_mul(&self.faults.released.unwrap_or(object_in_world)));
        }
    }

    /// Whether the object has fallen out of the grasp.
    pub fn object_released(&self) -> bool {
        self.faults.released.is_some()
    }
}
