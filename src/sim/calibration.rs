//! A miscalibrated camera (issue 16, item 3): the camera's true pose differs from the calibrated
//! pose that perception is told by a seeded error of fixed size, as after a real hand-eye
//! calibration. Nothing but the frame itself can reveal it: perception refines the pose on the
//! robot it sees ([`crate::perception::refine_camera_pose`]).

use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Mixed into the world's seed so that the calibration error does not repeat the noise's draws.
const CALIBRATION_STREAM: u64 = 0xca11_b4a7_e000_0001;

/// The size of the calibration error; its directions are drawn from the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationError {
    /// Distance between the true and the calibrated camera position, metres.
    pub translation_m: f64,
    /// Angle between the true and the calibrated camera orientation, degrees.
    pub rotation_deg: f64,
}

impl CalibrationError {
    /// Both sizes finite and ≥ 0.
    pub fn validate(&self) -> Result<()> {
        for (key, value) in [("calibration_error_m", self.translation_m), ("calibration_error_deg", self.rotation_deg)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidConfig(format!("[camera] {key} = {value} must be finite and >= 0")));
            }
        }
        Ok(())
    }

    /// The camera's true pose for the calibrated pose `calibrated_in_world`: offset in the
    /// camera's own frame by `translation_m` along, and turned by `rotation_deg` about, two unit
    /// directions drawn from `seed`.
    pub fn true_pose(&self, calibrated_in_world: &Pose, seed: u64) -> Pose {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ CALIBRATION_STREAM);
        let mut direction = || loop {
            let v = Vector3::new(StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng));
            if let Some(unit) = v.try_normalize(1e-9) {
                break unit;
            }
        };
        let offset = direction() * self.translation_m;
        let turn = UnitQuaternion::from_scaled_axis(direction() * self.rotation_deg.to_radians());
        calibrated_in_world * Pose::from_parts(Translation3::from(offset), turn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_true_pose_is_off_by_exactly_the_configured_sizes_and_repeats_with_its_seed() {
        let calibrated = Pose::from_parts(Translation3::new(0.3, -0.2, 0.9), UnitQuaternion::from_euler_angles(2.5, 0.1, -0.4));
        let error = CalibrationError { translation_m: 0.002, rotation_deg: 0.3 };
        let mut directions = Vec::new();
        for seed in 0..20 {
            let truth = error.true_pose(&calibrated, seed);
            let off = calibrated.inverse() * truth;
            assert!((off.translation.vector.norm() - 0.002).abs() < 1e-12, "seed {seed}");
            assert!((off.rotation.angle().to_degrees() - 0.3).abs() < 1e-9, "seed {seed}");
            assert_eq!(truth, error.true_pose(&calibrated, seed));
            directions.push(off.translation.vector);
        }
        assert!(directions.windows(2).all(|w| (w[0] - w[1]).norm() > 1e-6), "each seed draws its own direction");
        let none = CalibrationError { translation_m: 0.0, rotation_deg: 0.0 };
        assert_eq!(none.true_pose(&calibrated, 3), calibrated);
        assert!(CalibrationError { translation_m: -1.0, rotation_deg: 0.0 }.validate().is_err());
        assert!(CalibrationError { translation_m: 0.0, rotation_deg: f64::NAN }.validate().is_err());
    }
}
