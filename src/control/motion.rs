//! The relative arm motions of section IV-A, in the grasping fingertip frame F (its xy plane is
//! the sliding plane): eq. 3 for a translation, eq. 4 for a rotation about the contact axis z_F.

use super::twist::Twist;
use nalgebra::{Vector2, Vector3};

/// Eq. 3: ^g ẋ_r = (v_t t̂_x, v_t t̂_y, 0, 0, 0, 0) — the pusher moves relative to the grasping
/// fingertip at `speed` v_t (m/s) along the planar direction `direction` t̂ (F's xy plane; it is
/// normalised here, a zero direction gives the zero twist). t̂ is the object's motion, i.e. the
/// opposite of the fingertip's translation on the object.
pub fn translation_twist(direction: &Vector2<f64>, speed: f64) -> Twist {
    let unit = direction.try_normalize(f64::EPSILON).unwrap_or_else(Vector2::zeros);
    Twist::new(Vector3::new(speed * unit.x, speed * unit.y, 0.0), Vector3::zeros())
}

/// Eq. 4: ^g ẋ_r = (−v_r sin(ϕ+ϕ_r) ϕ̇_r, v_r cos(ϕ+ϕ_r) ϕ̇_r, 0, 0, 0, ϕ̇_r) — the pusher
/// orbits F's z axis (the axis through both fingertips) at radius `radius` v_r (m); `initial_angle`
/// ϕ is the angle of the pushing contact about z_F at T_s (from x_F), `angle` ϕ_r its variation
/// so far (ϕ_r(T_s) = 0, ϕ_r(T_e) = r) and `angular_rate` ϕ̇_r (rad/s). The linear part is the
/// velocity of the point at (v_r cos(ϕ+ϕ_r), v_r sin(ϕ+ϕ_r)) of a body turning at ϕ̇_r about
/// z_F, so a frame whose origin is that point stays on the circle.
pub fn rotation_twist(radius: f64, initial_angle: f64, angle: f64, angular_rate: f64) -> Twist {
    let current = initial_angle + angle;
    Twist::new(
        Vector3::new(-radius * current.sin() * angular_rate, radius * current.cos() * angular_rate, 0.0),
        Vector3::new(0.0, 0.0, angular_rate),
    )
}
