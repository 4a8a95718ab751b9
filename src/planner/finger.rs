//! The finger in the sliding plane (section III-F): its body as a rectangle from the contact
//! along the finger direction, the body collision at a configuration, and the circle sector swept
//! by a rotation.

use super::slice::Slice;
use crate::geometry::{cross2, wrap_angle, PlanarGrasp};
use nalgebra::Vector2;

/// The finger body projected on the sliding plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerModel {
    /// Length from the contact towards the gripper base, metres.
    pub length: f64,
    /// Width across the finger direction, metres.
    pub width: f64,
}

impl FingerModel {
    /// Whether `point` lies on the finger body at `grasp`: within the rectangle that starts at
    /// the contact and extends `length` along the finger direction, `width` wide.
    pub fn covers(&self, grasp: &PlanarGrasp, point: &Vector2<f64>) -> bool {
        let f = grasp.finger_direction();
        let rel = point - grasp.contact;
        let along = rel.dot(&f);
        let across = cross2(&f, &rel).abs();
        (0.0..=self.length).contains(&along) && across <= self.width / 2.0
    }

    /// The finger body at `grasp` hits the object: an obstacle (object standing above the
    /// sliding area) lies under the body. The cells at the fingertip itself are the fingertip
    /// test's business, so the body starts one cell from the contact.
    pub fn body_collides(&self, slice: &Slice<'_>, grasp: &PlanarGrasp) -> bool {
        let tip = slice.cell_size();
        let f = grasp.finger_direction();
        let across = crate::geometry::perp(&f) * (self.width / 2.0);
        let corners = [grasp.contact + across, grasp.contact - across, grasp.contact + f * self.length + across, grasp.contact + f * self.length - across];
        let lo = corners.iter().fold(corners[0], |a, c| a.inf(c));
        let hi = corners.iter().fold(corners[0], |a, c| a.sup(c));
        slice.obstacles_in(&lo, &hi).any(|q| self.covers(grasp, &q) && (q - grasp.contact).dot(&f) > tip)
    }

    /// The rotation by `rotation` at `start` sweeps the finger over an obstacle: the circle
    /// sector between the start and end angles (widened by half the finger's width), or either
    /// end configuration, hits the object.
    pub fn sweep_collides(&self, slice: &Slice<'_>, start: &PlanarGrasp, rotation: f64) -> bool {
        !self.free_rotations(slice, start).allows(rotation)
    }

    /// How far the finger at `start` can turn either way before its swept sector (widened by
    /// half the finger's width) meets an obstacle. An obstacle at distance ρ from the contact and
    /// direction θ from the finger is touched by every finger direction within asin(w / 2ρ) of
    /// θ; the body at either end lies inside that widened sector.
    pub fn free_rotations(&self, slice: &Slice<'_>, start: &PlanarGrasp) -> FreeRotations {
        let reach = self.length.hypot(self.width / 2.0);
        let tip = slice.cell_size();
        let tau = 2.0 * std::f64::consts::PI;
        let mut free = FreeRotations { counter_clockwise: f64::INFINITY, clockwise: f64::INFINITY };
        let corner = Vector2::repeat(reach);
        for q in slice.obstacles_in(&(start.contact - corner), &(start.contact + corner)) {
            let rel = q - start.contact;
            let distance = rel.norm();
            if distance <= tip || distance > reach {
                continue;
            }
            let margin = (self.width / 2.0 / distance).min(1.0).asin();
            let from_start = wrap_angle(rel.y.atan2(rel.x) - start.angle);
            if from_start - margin <= 0.0 && from_start + margin >= 0.0 {
                return FreeRotations { counter_clockwise: 0.0, clockwise: 0.0 };
            }
            free.counter_clockwise = free.counter_clockwise.min((from_start - margin).rem_euclid(tau));
            free.clockwise = free.clockwise.min((-(from_start + margin)).rem_euclid(tau));
        }
        free
    }
}

/// The rotations free of collisions from one configuration: any turn counter-clockwise (positive)
/// short of `counter_clockwise`, any clockwise short of `clockwise`, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeRotations {
    /// The first counter-clockwise turn that meets an obstacle.
    pub counter_clockwise: f64,
    /// The first clockwise turn (as a positive angle) that meets an obstacle.
    pub clockwise: f64,
}

impl FreeRotations {
    /// Whether a rotation by `rotation` (signed) sweeps a free sector.
    pub fn allows(&self, rotation: f64) -> bool {
        if rotation >= 0.0 { rotation < self.counter_clockwise } else { -rotation < self.clockwise }
    }
}
