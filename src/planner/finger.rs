//! The finger in the sliding plane (section III-F): its body as a rectangle from the contact
//! along the finger direction, the body collision at a configuration, and the circle sector swept
//! by a rotation.

use super::slice::SliceMap;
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
    pub fn body_collides(&self, map: &SliceMap, grasp: &PlanarGrasp) -> bool {
        let reach = self.length.hypot(self.width / 2.0);
        let tip = map.cell_size();
        map.obstacles_near(&grasp.contact, reach).iter().any(|q| {
            self.covers(grasp, q) && (q - grasp.contact).dot(&grasp.finger_direction()) > tip
        })
    }

    /// The rotation by `rotation` at `start` sweeps the finger over an obstacle: the circle
    /// sector between the start and end angles (widened by half the finger's width), or either
    /// end configuration, hits the object.
    pub fn sweep_collides(&self, map: &SliceMap, start: &PlanarGrasp, rotation: f64) -> bool {
        let end = PlanarGrasp::new(start.contact, start.angle + rotation);
        if self.body_collides(map, start) || self.body_collides(map, &end) {
            return true;
        }
        let reach = self.length.hypot(self.width / 2.0);
        let tip = map.cell_size();
        map.obstacles_near(&start.contact, reach).iter().any(|q| {
            let rel = q - start.contact;
            let distance = rel.norm();
            if distance <= tip || distance > reach {
                return false;
            }
            let margin = (self.width / 2.0 / distance).min(1.0).asin();
            let from_start = wrap_angle(rel.y.atan2(rel.x) - start.angle);
            // Is the direction of q within the swept interval [0, rotation] (signed), ± margin?
            if rotation >= 0.0 {
                from_start >= -margin && from_start <= rotation + margin
                    || (from_start + 2.0 * std::f64::consts::PI) <= rotation + margin
            } else {
                from_start <= margin && from_start >= rotation - margin
                    || (from_start - 2.0 * std::f64::consts::PI) >= rotation - margin
            }
        })
    }
}
