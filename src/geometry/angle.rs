//! Angles in the sliding plane: wrapping to (−π, π] and conversions to and from unit vectors.

use nalgebra::Vector2;
use std::f64::consts::PI;

/// Wraps an angle to (−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    let wrapped = (angle + PI).rem_euclid(2.0 * PI) - PI;
    // rem_euclid maps to [−π, π); the convention is (−π, π].
    if wrapped <= -PI { wrapped + 2.0 * PI } else { wrapped }
}

/// The unit vector at `angle` from the plane's x axis.
pub fn unit_at(angle: f64) -> Vector2<f64> {
    Vector2::new(angle.cos(), angle.sin())
}

/// The angle of a (non-zero) vector from the plane's x axis, in (−π, π].
pub fn angle_of(v: &Vector2<f64>) -> f64 {
    wrap_angle(v.y.atan2(v.x))
}

/// The unsigned angle between two non-zero vectors, in [0, π].
pub fn angle_between(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    super::cross2(a, b).atan2(a.dot(b)).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_maps_into_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(-5.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(0.3) - 0.3).abs() < 1e-15);
    }

    #[test]
    fn angle_between_is_symmetric_and_unsigned() {
        let a = unit_at(0.2);
        let b = unit_at(-0.5);
        assert!((angle_between(&a, &b) - 0.7).abs() < 1e-12);
        assert!((angle_between(&b, &a) - 0.7).abs() < 1e-12);
        assert!((angle_of(&unit_at(2.0)) - 2.0).abs() < 1e-12);
    }
}
