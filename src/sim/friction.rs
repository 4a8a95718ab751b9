//! Coulomb friction at the push contact (issue 16, item 5): what the pusher's motion does to the
//! object held in the hand when it presses at a slant to the border.
//!
//! With friction coefficient μ, the contact force lies in the friction cone of half-angle
//! atan μ about the border's inward normal u. A pusher whose contact point moves at an angle α
//! to u with tan α ≤ μ sticks to the object: the object follows it, as the paper's push model
//! assumes. Beyond the cone the pusher slides along the border (Mason 1986; Lynch and Mason 1996;
//! the motion cone of Chavan-Dafle et al. 2018, the paper's ref. [22]): only the motion along u is
//! passed on, and the friction force along the border, μ times the normal force, drags the push
//! point sideways.
//!
//! In the hand the object is pinned at the grasp contact (the origin of F), so the model here is
//! that of a pinned object with the grasp holding its orientation against the normal force:
//! - the pusher's translation t (contact point velocity v = t) passes on its normal part
//!   (v·u) u, and the border drag μ (v·u) t̂ (t̂ the direction the pusher slides in) turns the object
//!   about the contact by the drag's moment arm: Δθ = μ (v·u) (p × t̂) / |p|²;
//! - the pusher's rotation θ about the contact (the push point's arc velocity w) passes on the
//!   part of the cone-edge velocity (v·u)(u + μ t̂) that lies along the arc:
//!   θ' = θ cos α (cos α + μ sin α).
//!
//! A motion within the cone is returned unchanged, so the planner's η rule (section III-E) holds
//! exactly where the push direction lies within atan μ of the normal.

use super::contact::PusherContact;
use super::push::PlanarMotion;
use nalgebra::{Rotation2, Vector2};

/// Planar normals shorter than this (the contact is on a face parallel to the sliding plane)
/// leave the motion as it is.
const MIN_PLANAR_NORMAL: f64 = 1e-6;

/// The object's motion in F when the pusher, touching it at `contact` (in F), makes `pusher`
/// with friction coefficient `mu` at the contact (`f64::INFINITY`: it never slides).
pub(super) fn frictional_motion(pusher: &PlanarMotion, contact: &PusherContact, mu: f64) -> PlanarMotion {
    let normal = Vector2::new(contact.object_normal.x, contact.object_normal.y);
    let Some(outward) = normal.try_normalize(MIN_PLANAR_NORMAL) else { return *pusher };
    let inward = -outward;
    let p = Vector2::new(contact.point_on_object.x, contact.point_on_object.y);
    let mut motion = *pusher;
    if let Some(slide) = Slide::of(&pusher.translation, &inward, mu) {
        motion.translation = inward * slide.normal;
        let lever = p.norm_squared();
        if lever > 0.0 {
            motion.rotation += mu * slide.normal * cross(&p, &slide.tangent) / lever;
        }
    }
    let arc = (Rotation2::new(pusher.rotation) * p) - p;
    if let Some(slide) = Slide::of(&arc, &inward, mu) {
        let cos_alpha = slide.normal / arc.norm();
        let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
        motion.rotation += pusher.rotation * (cos_alpha * (cos_alpha + mu * sin_alpha) - 1.0);
    }
    motion
}

/// A push point velocity outside the friction cone: its part along the inward normal and the
/// direction along the border it slides in.
struct Slide {
    normal: f64,
    tangent: Vector2<f64>,
}

impl Slide {
    /// `None` when `velocity` does not press (no normal part) or sticks (within the cone).
    fn of(velocity: &Vector2<f64>, inward: &Vector2<f64>, mu: f64) -> Option<Self> {
        let normal = velocity.dot(inward);
        let sideways = velocity - inward * normal;
        let tangent = sideways.try_normalize(1e-15)?;
        (normal > 0.0 && sideways.norm() > mu * normal).then_some(Self { normal, tangent })
    }
}

/// The z component of a × b.
fn cross(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Unit, Vector3};

    /// A contact 5 cm along −y from the grasp, on a border whose outward normal is −y.
    fn contact() -> PusherContact {
        PusherContact {
            point_on_object: Point3::new(0.0, -0.05, 0.0),
            point_on_pusher: Point3::new(0.0, -0.05, 0.0),
            object_normal: Unit::new_normalize(Vector3::new(0.0, -1.0, 0.0)),
            distance: 0.0,
        }
    }

    #[test]
    fn a_push_along_the_normal_or_within_the_cone_moves_the_object_as_the_pusher_does() {
        let along = PlanarMotion { rotation: 0.0, translation: Vector2::new(0.0, 0.01) };
        assert_eq!(frictional_motion(&along, &contact(), 0.3), along);
        let within = PlanarMotion { rotation: 0.0, translation: Vector2::new(0.01 * 0.25, 0.01) };
        assert_eq!(frictional_motion(&within, &contact(), 0.3), within);
    }

    #[test]
    fn a_push_outside_the_cone_moves_the_object_less_and_turns_it() {
        let angle = 60f64.to_radians();
        let push = PlanarMotion { rotation: 0.0, translation: Vector2::new(angle.sin(), angle.cos()) * 0.01 };
        let moved = frictional_motion(&push, &contact(), 0.3);
        assert!((moved.translation - Vector2::new(0.0, 0.005)).norm() < 1e-12, "{:?}", moved.translation);
        // The drag along +x at (0, −0.05) turns the object counter-clockwise: 0.3 · 5 mm / 5 cm.
        assert!((moved.rotation - 0.03).abs() < 1e-12, "{}", moved.rotation);
        // With no friction the pusher slides freely: only the normal part is passed on.
        assert_eq!(frictional_motion(&push, &contact(), 0.0).rotation, 0.0);
        assert_eq!(frictional_motion(&push, &contact(), f64::INFINITY), push);
    }

    #[test]
    fn pushes_the_planner_accepts_move_the_object_as_planned_within_the_slip_models_spread() {
        let (planner, sim) = (crate::planner::PlannerConfig::default(), super::super::SimConfig::default());
        let mu = 0.3;
        // A translation at the η limit (|n⊥·d| = η) sticks: the object follows exactly.
        let slant = planner.eta.asin();
        let push = PlanarMotion { rotation: 0.0, translation: Vector2::new(slant.sin(), slant.cos()) * 0.01 };
        assert_eq!(frictional_motion(&push, &contact(), mu), push);
        // A rotation push at the looser η_rotation limit slides: it turns the object less than
        // planned, but by less than twice the rotation slip's σ (measured: 12 % at 30°).
        let mut border = contact();
        let slant = planner.eta_rotation.asin();
        border.object_normal = Unit::new_normalize(Vector3::new(-slant.cos(), -slant.sin(), 0.0));
        let turn = PlanarMotion { rotation: 1e-4, translation: Vector2::zeros() };
        let ratio = frictional_motion(&turn, &border, mu).rotation / turn.rotation;
        assert!(ratio < 1.0 && ratio >= 1.0 - 2.0 * sim.rotation_slip, "turned {ratio} of the plan");
    }

    #[test]
    fn a_rotation_push_at_a_slant_turns_the_object_less() {
        // The arc at (0, −0.05) runs along +x; a border with its normal at 45° to it slides.
        let mut slanted = contact();
        slanted.object_normal = Unit::new_normalize(Vector3::new(-1.0, -1.0, 0.0));
        let push = PlanarMotion { rotation: 0.01, translation: Vector2::zeros() };
        let turned = frictional_motion(&push, &slanted, 0.3);
        let cos = std::f64::consts::FRAC_1_SQRT_2;
        // (The arc's chord is 0.005 rad off the x axis: the bound allows for it.)
        assert!((turned.rotation - 0.01 * cos * (cos + 0.3 * cos)).abs() < 1e-4, "{}", turned.rotation);
        let mut facing = contact();
        facing.object_normal = Unit::new_normalize(Vector3::new(-1.0, 0.0, 0.0));
        assert_eq!(frictional_motion(&push, &facing, 0.3), push);
    }
}
