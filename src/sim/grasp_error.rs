//! An object never sits in the hand exactly where the task says (issue 15, item 5): a person
//! hands it over, or an earlier grasp left it off by a few millimetres and degrees. The simulated
//! object starts off the scenario's grasp by a seeded error of fixed size in the sliding plane
//! (a slide of the contact and a turn about the closing axis, the freedoms a grasp has, section
//! III-C), while the loop is told the scenario's grasp.

use crate::geometry::Pose;
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Mixed into the world's seed so that the grasp error does not repeat the slip's draws.
const GRASP_ERROR_STREAM: u64 = 0x9a5b_e440_0000_0002;

/// The size of the initial grasp error; its direction and the turn's sign come from the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialGraspError {
    /// How far the true contact lies from the stated one, in the sliding plane, metres.
    pub translation_m: f64,
    /// The true grasp's turn about the closing axis from the stated one, degrees.
    pub rotation_deg: f64,
}

impl InitialGraspError {
    /// The object's true pose in the fingertip frame F for the stated `object_in_fingertip`:
    /// slid across the closing axis (F's z) by `translation_m` in a direction drawn from `seed`,
    /// and turned about it, through the contact (F's origin), by `rotation_deg` either way.
    pub fn true_object_in_fingertip(&self, object_in_fingertip: &Pose, seed: u64) -> Pose {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ GRASP_ERROR_STREAM);
        let heading: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let slide = Vector3::new(heading.cos(), heading.sin(), 0.0) * self.translation_m;
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), sign * self.rotation_deg.to_radians());
        Pose::from_parts(Translation3::from(slide), turn) * object_in_fingertip
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_true_grasp_is_off_by_exactly_the_configured_sizes_in_the_plane_and_repeats_with_its_seed() {
        let stated = Pose::from_parts(Translation3::new(0.02, -0.01, 0.005), UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1));
        let error = InitialGraspError { translation_m: 0.004, rotation_deg: 3.0 };
        let mut headings = Vec::new();
        for seed in 0..8 {
            let truth = error.true_object_in_fingertip(&stated, seed);
            assert_eq!(truth, error.true_object_in_fingertip(&stated, seed));
            // The object moved in F by a planar motion: the closing axis (z) is kept, the
            // contact (F's origin) moved 4 mm in F's xy plane, the turn is 3° about z.
            let motion = truth * stated.inverse();
            let slide = motion.translation.vector;
            assert!(slide.z.abs() < 1e-12 && (slide.norm() - 0.004).abs() < 1e-12, "{slide}");
            let axis = motion.rotation.axis().unwrap();
            assert!(axis.z.abs() > 1.0 - 1e-9, "turned about {axis:?}");
            assert!((motion.rotation.angle() - 3f64.to_radians()).abs() < 1e-12);
            headings.push(slide.y.atan2(slide.x));
        }
        headings.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        assert!(headings.len() > 4, "the directions come from the seed");
        let none = InitialGraspError { translation_m: 0.0, rotation_deg: 0.0 };
        assert_eq!(none.true_object_in_fingertip(&stated, 3), stated);
    }
}
