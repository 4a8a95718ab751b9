//! The grasp estimate c = <p, α> of section III-C from the registered object pose: where the
//! fingertip now touches the object and at what angle, with an uncertainty from the ICP result.
//!
//! With F the grasping fingertip's frame (common conventions: origin at the contact, z_F the
//! closing axis, x_F along the finger towards the gripper base), `object_in_fingertip` =
//! `fingertip_in_world⁻¹ · object_in_world`; the contact in the object frame is
//! p̃ = object_in_fingertip⁻¹ · 0 and the finger direction R⁻¹ e_x, and the sliding plane gives
//! p = plane.project(p̃), α = angle_of(plane.project_direction(R⁻¹ e_x)).

use super::IcpResult;
use crate::geometry::{PlanarGrasp, Pose, SlidingPlane, angle_of};
use nalgebra::{Point3, Vector3};

/// The current grasp as measured, with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspEstimate {
    /// c = <p, α> in the sliding-plane frame.
    pub grasp: PlanarGrasp,
    /// The fingertip's contact p̃ in the object frame.
    pub contact_object: Point3<f64>,
    /// The object's pose in the fingertip frame F.
    pub object_in_fingertip: Pose,
    /// One-sigma uncertainty of p, metres: the ICP's RMSE over √inliers, inflated by
    /// 1 / √conditioning (infinite for a degenerate registration).
    pub position_sigma_m: f64,
    /// One-sigma uncertainty of α, radians: `position_sigma_m` over the view's span.
    pub angle_sigma_rad: f64,
    /// Whether the registration behind it converged (otherwise re-observe before trusting it).
    pub trusted: bool,
}

/// The planar grasp <p, α> of an `object_in_fingertip` pose in `plane`.
pub fn planar_grasp(object_in_fingertip: &Pose, plane: &SlidingPlane) -> (PlanarGrasp, Point3<f64>) {
    let fingertip_in_object = object_in_fingertip.inverse();
    let contact_object = fingertip_in_object * Point3::origin();
    let finger_direction_object = fingertip_in_object.rotation * Vector3::x();
    let angle = angle_of(&plane.project_direction(&finger_direction_object));
    (PlanarGrasp::new(plane.project(&contact_object), angle), contact_object)
}

/// The grasp estimate from the registered object pose and the fingertip pose (forward
/// kinematics), both in the world frame, and the registration that produced the object pose.
pub fn estimate_grasp(
    object_in_world: &Pose,
    fingertip_in_world: &Pose,
    plane: &SlidingPlane,
    registration: &IcpResult,
) -> GraspEstimate {
    let object_in_fingertip = fingertip_in_world.inverse() * object_in_world;
    let (grasp, contact_object) = planar_grasp(&object_in_fingertip, plane);
    let position_sigma_m = if registration.inliers == 0 || registration.conditioning <= 0.0 {
        f64::INFINITY
    } else {
        registration.rmse / (registration.inliers as f64).sqrt() / registration.conditioning.sqrt()
    };
    let angle_sigma_rad = position_sigma_m / registration.span_m.max(1e-6);
    GraspEstimate {
        grasp,
        contact_object,
        object_in_fingertip,
        position_sigma_m,
        angle_sigma_rad,
        trusted: registration.converged,
    }
}
