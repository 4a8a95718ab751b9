//! The grasp estimate c = <p, α> of section III-C from the registered object pose: where the
//! fingertip now touches the object and at what angle, with an uncertainty from the ICP result.
//!
//! With F the grasping fingertip's frame (common conventions: origin at the contact, z_F the
//! closing axis, x_F along the finger towards the gripper base), `object_in_fingertip` =
//! `fingertip_in_world⁻¹ · object_in_world`; the contact in the object frame is
//! p̃ = object_in_fingertip⁻¹ · 0 and the finger direction R⁻¹ e_x, and the sliding plane gives
//! p = plane.project(p̃), α = angle_of(plane.project_direction(R⁻¹ e_x)).
//!
//! The uncertainty is the registration's covariance carried to c: an error (ω, t) of the object
//! pose, rotation about the registered view's centroid q, moves the contact in the object frame
//! by ω × (p̃ − q) + t (the lever arm from the centroid counts) and the angle by ω · n (n the
//! sliding plane's normal), so Σ_c = J Σ Jᵀ with J = [[E ᵀ(−[p̃ − q]×), Eᵀ], [nᵀ, 0]] for the
//! plane's axes E.

use super::IcpResult;
use crate::geometry::{PlanarGrasp, Pose, SlidingPlane, angle_of, wrap_angle};
use nalgebra::{Matrix3, Matrix3x6, Point3, Vector3};

/// The current grasp as measured, with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspEstimate {
    /// c = <p, α> in the sliding-plane frame.
    pub grasp: PlanarGrasp,
    /// The fingertip's contact p̃ in the object frame.
    pub contact_object: Point3<f64>,
    /// The object's pose in the fingertip frame F.
    pub object_in_fingertip: Pose,
    /// One-sigma uncertainty of p, metres: the square root of the largest eigenvalue of p's
    /// block of `covariance` (infinite when the registration left a freedom unconstrained).
    pub position_sigma_m: f64,
    /// One-sigma uncertainty of α, radians (infinite likewise).
    pub angle_sigma_rad: f64,
    /// Covariance of (p_x, p_y, α), m² and rad² (see the module docs); `None` when unbounded.
    pub covariance: Option<Matrix3<f64>>,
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
    let covariance = registration.covariance.map(|pose_covariance| {
        let jacobian = grasp_jacobian(plane, &contact_object, &registration.centroid);
        jacobian * pose_covariance * jacobian.transpose()
    });
    let (position_sigma_m, angle_sigma_rad) = match covariance {
        Some(c) => (c.fixed_view::<2, 2>(0, 0).symmetric_eigenvalues().max().max(0.0).sqrt(), c[(2, 2)].max(0.0).sqrt()),
        None => (f64::INFINITY, f64::INFINITY),
    };
    GraspEstimate {
        grasp,
        contact_object,
        object_in_fingertip,
        position_sigma_m,
        angle_sigma_rad,
        covariance,
        trusted: registration.converged,
    }
}

/// ∂(p_x, p_y, α) / ∂(ω, t) for a small motion of the object frame about `centre` (module docs).
fn grasp_jacobian(plane: &SlidingPlane, contact_object: &Point3<f64>, centre: &Point3<f64>) -> Matrix3x6<f64> {
    let (ex, ey) = plane.axes();
    let n = plane.normal();
    let lever = contact_object - centre;
    let mut j = Matrix3x6::zeros();
    for (row, axis) in [ex, ey].iter().enumerate() {
        // ∂(axis · (ω × lever)) / ∂ω = lever × axis.
        let rotation = lever.cross(axis);
        for k in 0..3 {
            j[(row, k)] = rotation[k];
            j[(row, 3 + k)] = axis[k];
        }
    }
    for k in 0..3 {
        j[(2, k)] = n[k];
    }
    j
}

/// The χ² quantile of 99 % for 3 degrees of freedom (p_x, p_y, α): a true grasp outside it is
/// an estimate overconfident at its stated covariance.
pub const CHI2_3DOF_99: f64 = 11.34;

impl GraspEstimate {
    /// Whether `truth` lies inside the 99 % bound of this estimate's covariance
    /// ([`CHI2_3DOF_99`]); `None` when it has no usable covariance.
    pub fn covers(&self, truth: &PlanarGrasp) -> Option<bool> {
        self.mahalanobis_squared(truth).map(|d2| d2 < CHI2_3DOF_99)
    }

    /// The squared Mahalanobis distance of `truth` from this estimate under its covariance (the
    /// angle difference wrapped); `None` when the covariance is unbounded or singular (a first
    /// view defines the grasp exactly).
    pub fn mahalanobis_squared(&self, truth: &PlanarGrasp) -> Option<f64> {
        let error = Vector3::new(
            truth.contact.x - self.grasp.contact.x,
            truth.contact.y - self.grasp.contact.y,
            wrap_angle(truth.angle - self.grasp.angle),
        );
        let inverse = self.covariance?.try_inverse()?;
        let d2 = error.dot(&(inverse * error));
        d2.is_finite().then_some(d2.max(0.0))
    }
}
