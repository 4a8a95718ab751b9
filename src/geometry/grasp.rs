//! Grasp configurations: the planar c = <p, α> of section III-C and the 3-D grasp it comes from.

use super::wrap_angle;
use nalgebra::{Point3, Unit, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// A planar grasp configuration c = <p, α> (section III-C), in the sliding-plane frame:
/// `contact` is the fingertip contact p relative to p0, `angle` is α, from plane x to the finger
/// direction (contact → gripper base), wrapped to (−π, π].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlanarGrasp {
    /// p, metres, sliding-plane frame (origin p0).
    pub contact: Vector2<f64>,
    /// α, radians.
    pub angle: f64,
}

impl PlanarGrasp {
    /// A planar grasp with its angle wrapped.
    pub fn new(contact: Vector2<f64>, angle: f64) -> Self {
        Self { contact, angle: wrap_angle(angle) }
    }

    /// The finger direction: the in-plane unit vector from the contact along the finger body.
    pub fn finger_direction(&self) -> Vector2<f64> {
        super::unit_at(self.angle)
    }
}

/// The tolerances of the "reached" test (DESIGN conventions): δ for the contact, r_Δ / 2 for α.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// δ: radius of the goal area A_d (eq. 2), metres.
    pub position: f64,
    /// Allowed |wrap(α − α_d)|, radians (r_Δ / 2 by the convention).
    pub angle: f64,
}

impl Tolerance {
    /// The convention's tolerance: ‖p − p_d‖ ≤ δ and |wrap(α − α_d)| ≤ r_Δ / 2.
    pub fn from_paper(delta: f64, r_delta: f64) -> Self {
        Self { position: delta, angle: r_delta / 2.0 }
    }

    /// The one "reached" test of the project (Algorithm 3's loop and the session both call it).
    pub fn reached(&self, current: &PlanarGrasp, goal: &PlanarGrasp) -> bool {
        self.position_reached(current, goal) && self.angle_reached(current.angle, goal.angle)
    }

    /// ‖p − p_d‖ ≤ δ.
    pub fn position_reached(&self, current: &PlanarGrasp, goal: &PlanarGrasp) -> bool {
        (current.contact - goal.contact).norm() <= self.position
    }

    /// |wrap(α − α_d)| ≤ r_Δ / 2 (Algorithm 3's "α = α_d").
    pub fn angle_reached(&self, angle: f64, goal_angle: f64) -> bool {
        wrap_angle(angle - goal_angle).abs() <= self.angle
    }
}

/// A grasp in the object frame: the fingertip contact p̃, the closing axis z̃ (from this
/// fingertip towards the other one) and the finger angle α in the sliding plane it defines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectGrasp {
    /// p̃: the fingertip contact, object frame, metres.
    pub contact: Point3<f64>,
    /// z̃: unit closing axis, object frame.
    pub closing_axis: Unit<Vector3<f64>>,
    /// α, radians.
    pub angle: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reached_uses_delta_and_half_r_delta() {
        let tol = Tolerance::from_paper(0.02, 0.17);
        let goal = PlanarGrasp::new(Vector2::new(0.1, 0.0), 3.1);
        assert!(tol.reached(&PlanarGrasp::new(Vector2::new(0.119, 0.0), 3.1 + 0.08), &goal));
        assert!(!tol.reached(&PlanarGrasp::new(Vector2::new(0.121, 0.0), 3.1), &goal));
        assert!(!tol.reached(&PlanarGrasp::new(Vector2::new(0.1, 0.0), 3.1 - 0.09), &goal));
        // Wrapping: 3.1 + 0.08 crosses π and is still within r_Δ / 2.
        assert!(tol.angle_reached(-3.1, 3.1));
    }
}
