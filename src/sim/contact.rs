//! The pusher's contact with the object: where its tip box touches (or penetrates) the object
//! mesh, with the object's outward normal there, and whether a motion presses into it.

use super::push::PlanarMotion;
use crate::geometry::Pose;
use nalgebra::{Point3, Unit, Vector3};
use parry3d_f64::query;
use parry3d_f64::shape::{Cuboid, TriMesh};

/// A contact between the pusher and the object, in one frame (named by whoever holds it: the
/// world for [`super::World::pusher_contact`] and the step report).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PusherContact {
    /// The closest (or deepest) point on the object's surface.
    pub point_on_object: Point3<f64>,
    /// The closest (or deepest) point on the pusher's tip box.
    pub point_on_pusher: Point3<f64>,
    /// The object's outward surface normal at the contact (pointing towards the pusher).
    pub object_normal: Unit<Vector3<f64>>,
    /// Separation, metres; negative when penetrating.
    pub distance: f64,
}

impl PusherContact {
    /// The contact expressed in another frame: `target_from_source` maps these coordinates.
    pub fn transformed(&self, target_from_source: &Pose) -> Self {
        Self {
            point_on_object: target_from_source * self.point_on_object,
            point_on_pusher: target_from_source * self.point_on_pusher,
            object_normal: target_from_source.rotation * self.object_normal,
            distance: self.distance,
        }
    }

    /// Whether the pusher's point moves into the object under `pusher_motion` (a motion in the
    /// frame of this contact, about its origin): its velocity has a component against the
    /// object's outward normal.
    pub fn is_pressed_by(&self, pusher_motion: &PlanarMotion) -> bool {
        let moved = pusher_motion.to_pose() * self.point_on_pusher;
        (moved - self.point_on_pusher).dot(&self.object_normal) < -PRESS_THRESHOLD
    }
}

/// Motion into the object smaller than this (metres) is not a press (numerical noise).
const PRESS_THRESHOLD: f64 = 1e-12;

/// The contact between the pusher tip box `tip` at `tip_pose` and `mesh` at `object_pose` (both
/// in one frame) when they are closer than `prediction`, in that frame.
pub(super) fn tip_contact(tip: &Cuboid, tip_pose: &Pose, mesh: &TriMesh, object_pose: &Pose, prediction: f64) -> Option<PusherContact> {
    let contact = query::contact(tip_pose, tip, object_pose, mesh, prediction).ok().flatten()?;
    Some(PusherContact {
        point_on_object: contact.point2,
        point_on_pusher: contact.point1,
        object_normal: -contact.normal1,
        distance: contact.dist,
    })
}

/// Whether `point` (object coordinates) is inside the closed surface `mesh`: the parity of the
/// crossings of a ray from it (a direction off the axes, so it does not graze box edges).
pub(super) fn is_inside(mesh: &TriMesh, point: &Point3<f64>) -> bool {
    use parry3d_f64::query::{Ray, RayCast};
    let direction = Vector3::new(0.5773, 0.5774, 0.5775).normalize();
    let mut origin = *point;
    let mut crossings = 0;
    for _ in 0..MAX_CROSSINGS {
        match mesh.cast_local_ray(&Ray::new(origin, direction), f64::MAX, false) {
            Some(toi) => {
                crossings += 1;
                origin += direction * (toi + RAY_STEP_M);
            }
            None => break,
        }
    }
    crossings % 2 == 1
}

/// Crossings counted at most (a closed mesh has few along one ray).
const MAX_CROSSINGS: usize = 64;
/// How far past a crossing the next ray starts, metres.
const RAY_STEP_M: f64 = 1e-7;
