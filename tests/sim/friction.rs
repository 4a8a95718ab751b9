//! Pushes that obey friction (issue 16, item 5), through the world's push model: a pusher along
//! the border's normal moves the object as planned; one at 60° to it (outside the friction cone
//! of μ = 0.3, atan 0.3 ≈ 16.7°) slides along the border, and the object moves less and turns.

use super::fixtures::*;
use inhand::geometry::wrap_angle;
use inhand::nalgebra::{Point3, Vector2, Vector3};
use inhand::sim::SimConfig;

const TOP_CENTRE: Point3<f64> = Point3::new(0.0, 0.0, HALF_HEIGHT);

/// No slip, friction 0.3 at the push contact.
fn with_friction() -> SimConfig {
    SimConfig { push_friction: 0.3, ..SimConfig::exact() }
}

/// The contact's motion and the turn of the grasp after a 2 cm push against the −x face's centre
/// at `angle` to its inward normal (+x), in 40 steps.
fn push_at(angle_deg: f64, config: SimConfig) -> (Vector2<f64>, f64) {
    let mut world = box_world(config, pusher_at(Point3::new(-HALF_LENGTH, 0.0, 0.0), -Vector3::x()));
    let (p0, alpha0) = planar_grasp(&world, TOP_CENTRE);
    let angle = angle_deg.to_radians();
    let reports = translate_in_steps(&mut world, Vector3::new(angle.cos(), angle.sin(), 0.0) * 0.02, 40);
    assert!(reports.iter().all(|r| r.pressing), "the pusher lost the face");
    let (p, alpha) = planar_grasp(&world, TOP_CENTRE);
    (p - p0, wrap_angle(alpha - alpha0))
}

#[test]
fn a_push_along_the_normal_moves_the_object_as_planned() {
    let (moved, turned) = push_at(0.0, with_friction());
    assert!((moved - Vector2::new(-0.02, 0.0)).norm() < 1e-9, "contact moved {moved}");
    assert!(turned.abs() < 1e-9, "turned {turned}");
}

#[test]
fn a_push_at_60_degrees_to_the_normal_moves_the_object_less_than_planned_and_turns_it() {
    let (moved, turned) = push_at(60.0, with_friction());
    // Planned: 2 cm. Passed on: about the normal part, 1 cm along x; none along the border.
    assert!(moved.norm() < 0.6 * 0.02, "contact moved {moved}");
    assert!((moved.x + 0.01).abs() < 1e-3 && moved.y.abs() < 2e-3, "contact moved {moved}");
    // The border drag, μ · 1 cm at a 6 cm lever about the grasp, turns it by about 0.05 rad.
    assert!((0.02..0.1).contains(&turned.abs()), "turned {turned}");
    // Without friction at the contact (it never slides) the object follows the pusher.
    let (followed, _) = push_at(60.0, SimConfig::exact());
    assert!((followed.norm() - 0.02).abs() < 1e-9, "{followed}");
}
