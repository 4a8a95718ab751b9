//! The quasi-static push outcome (sections IV-B and V): the pusher's in-contact motion relative to
//! the grasping fingertip frame F, reduced to the plane of in-hand motion, and the errors that
//! make the object's motion differ from it.

use super::config::SimConfig;
use crate::geometry::Pose;
use nalgebra::{Translation3, UnitQuaternion, Vector2, Vector3};
use rand::Rng;
use rand_distr::StandardNormal;

/// A rigid motion in F's xy plane (the sliding plane): a rotation θ about z_F through F's origin
/// (the contact), then a translation t in the plane. Values in F, metres and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarMotion {
    /// θ, radians, right-handed about z_F.
    pub rotation: f64,
    /// t, metres, in F's xy plane.
    pub translation: Vector2<f64>,
}

impl PlanarMotion {
    /// No motion.
    pub fn zero() -> Self {
        Self { rotation: 0.0, translation: Vector2::zeros() }
    }

    /// The planar part of a displacement expressed in F (maps old F coordinates of a moving body
    /// to new ones): its twist about z_F and the xy part of its translation. The grasp constrains
    /// the object to SE(2) in the plane, so the out-of-plane parts are dropped.
    pub fn from_displacement(displacement_in_fingertip: &Pose) -> Self {
        let q = displacement_in_fingertip.rotation.quaternion();
        let rotation = crate::geometry::wrap_angle(2.0 * q.k.atan2(q.w));
        let t = displacement_in_fingertip.translation.vector;
        Self { rotation, translation: Vector2::new(t.x, t.y) }
    }

    /// The motion as a pose in F.
    pub fn to_pose(&self) -> Pose {
        Pose::from_parts(
            Translation3::new(self.translation.x, self.translation.y, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.rotation),
        )
    }

    /// The fraction `s` of the motion (both parts scaled).
    pub fn scaled(&self, s: f64) -> Self {
        Self { rotation: self.rotation * s, translation: self.translation * s }
    }
}

/// The errors of one push contact episode. They are drawn once when the pusher starts pressing
/// on the object and apply to every step until it lets go, so the error of a push does not depend
/// on how finely the controller steps it (per-step draws would average out as 1/√steps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushErrors {
    /// e_t: the object slides by t·(1 + e_t).
    pub translation_scale: f64,
    /// e_θ: the object turns by θ·(1 + e_θ).
    pub rotation_scale: f64,
    /// Rotation induced per metre of translation (signed), rad/m.
    pub rotation_per_metre: f64,
    /// In-plane translation of the object induced per radian of rotation, m/rad (in F).
    pub translation_per_radian: Vector2<f64>,
}

impl PushErrors {
    /// No error: the object follows the pusher exactly.
    pub fn none() -> Self {
        Self {
            translation_scale: 0.0,
            rotation_scale: 0.0,
            rotation_per_metre: 0.0,
            translation_per_radian: Vector2::zeros(),
        }
    }

    /// Draws the errors of a new episode: Gaussian with the configured standard deviations; the
    /// induced translation is isotropic in the plane with RMS length `coupling_m_per_rad`.
    pub fn draw(config: &SimConfig, rng: &mut impl Rng) -> Self {
        let mut normal = || rng.sample::<f64, _>(StandardNormal);
        let per_axis = config.coupling_m_per_rad / std::f64::consts::SQRT_2;
        Self {
            translation_scale: config.slip * normal(),
            rotation_scale: config.rotation_slip * normal(),
            rotation_per_metre: config.coupling_rad_per_m * normal(),
            translation_per_radian: Vector2::new(per_axis * normal(), per_axis * normal()),
        }
    }

    /// The object's motion in F for the pusher's in-contact motion `pusher`: a translational
    /// part t·(1 + e_t) with a coupled rotation ∝ |t|, a rotational part θ·(1 + e_θ) with a
    /// coupled translation ∝ |θ|.
    pub fn object_motion(&self, pusher: &PlanarMotion) -> PlanarMotion {
        let travel = pusher.translation.norm();
        let turn = pusher.rotation.abs();
        PlanarMotion {
            rotation: pusher.rotation * (1.0 + self.rotation_scale) + self.rotation_per_metre * travel,
            translation: pusher.translation * (1.0 + self.translation_scale) + self.translation_per_radian * turn,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_part_drops_tilt_and_out_of_plane_translation() {
        let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.2);
        let twist = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -0.4);
        let d = Pose::from_parts(Translation3::new(0.01, -0.02, 0.03), twist * tilt);
        let planar = PlanarMotion::from_displacement(&d);
        assert!((planar.rotation + 0.4).abs() < 1e-12);
        assert_eq!(planar.translation, Vector2::new(0.01, -0.02));
        let back = PlanarMotion::from_displacement(&planar.to_pose());
        assert!((back.rotation - planar.rotation).abs() < 1e-12);
    }

    #[test]
    fn no_error_means_the_object_follows_the_pusher() {
        let pusher = PlanarMotion { rotation: 0.3, translation: Vector2::new(-0.03, 0.01) };
        assert_eq!(PushErrors::none().object_motion(&pusher), pusher);
    }
}
