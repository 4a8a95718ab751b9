//! The in-hand push outcome: exact without errors, the configured statistics with them, and the
//! fingertip never leaving the object.

use super::fixtures::*;
use inhand::geometry::wrap_angle;
use inhand::nalgebra::{Point3, Vector2, Vector3};
use inhand::sim::{SimConfig, World};

const TOP_CENTRE: Point3<f64> = Point3::new(0.0, 0.0, HALF_HEIGHT);

/// The pusher touching the −x face at its centre, pointing along +x.
fn pusher_on_minus_x_face() -> inhand::geometry::Pose {
    pusher_at(Point3::new(-HALF_LENGTH, 0.0, 0.0), -Vector3::x())
}

/// The pusher touching the −y face at x = 0.04 (a lever arm for rotations about the contact).
fn pusher_on_minus_y_face() -> inhand::geometry::Pose {
    pusher_at(Point3::new(0.04, -HALF_WIDTH, 0.0), -Vector3::y())
}

#[test]
fn exact_push_of_3cm_along_minus_d_moves_the_contact_3cm_along_d() {
    let mut world = box_world(SimConfig::exact(), pusher_on_minus_x_face());
    let (p0, alpha0) = planar_grasp(&world, TOP_CENTRE);
    assert!(p0.norm() < 1e-12);
    // The pusher moves the object along +x (−d relative to the gripper): d = −x on the object.
    let reports = translate_in_steps(&mut world, Vector3::new(0.03, 0.0, 0.0), 30);
    assert!(reports.iter().all(|r| r.pressing && !r.stopped_at_border));
    assert_eq!(reports.iter().filter(|r| r.new_episode).count(), 1, "one push, one contact episode");
    let (p, alpha) = planar_grasp(&world, TOP_CENTRE);
    assert!((p - Vector2::new(-0.03, 0.0)).norm() < 1e-9, "contact {p}");
    assert!(wrap_angle(alpha - alpha0).abs() < 1e-9);
    assert!((world.contact_in_object().z - HALF_HEIGHT).abs() < 1e-9, "the contact stays on the top face");
}

#[test]
fn exact_orbit_turning_the_object_by_minus_0_3_rad_about_the_closing_axis_turns_alpha_by_plus_0_3() {
    let mut world = box_world(SimConfig::exact(), pusher_on_minus_y_face());
    let (p0, alpha0) = planar_grasp(&world, TOP_CENTRE);
    orbit_in_steps(&mut world, -0.3, 30);
    let (p, alpha) = planar_grasp(&world, TOP_CENTRE);
    assert!((wrap_angle(alpha - alpha0) - 0.3).abs() < 1e-9, "alpha turned by {}", alpha - alpha0);
    assert!((p - p0).norm() < 1e-9, "a rotation about the contact does not move it");
}

#[test]
fn push_towards_the_border_stops_with_the_fingertip_at_the_border() {
    let mut world = box_world(SimConfig::default(), pusher_on_minus_x_face());
    // 10 cm would put the contact 4 cm beyond the −x face.
    let reports = translate_in_steps(&mut world, Vector3::new(0.10, 0.0, 0.0), 100);
    assert!(reports.iter().any(|r| r.stopped_at_border));
    let contact = world.contact_in_object();
    assert!(contact.x >= -HALF_LENGTH - 1e-9, "finger slid off to {contact}");
    assert!(contact.x < -HALF_LENGTH + 1e-3, "stopped short of the border at {contact}");
    assert!((contact.z - HALF_HEIGHT).abs() < 1e-9);
}

#[test]
fn pusher_that_misses_the_object_moves_nothing() {
    let beside = pusher_at(Point3::new(-HALF_LENGTH, -HALF_WIDTH - 0.05, 0.0), -Vector3::x());
    let mut world = box_world(SimConfig::default(), beside);
    let before = world.object_in_fingertip();
    let reports = translate_in_steps(&mut world, Vector3::new(0.03, 0.0, 0.0), 10);
    assert!(reports.iter().all(|r| r.contact.is_none() && !r.pressing));
    assert_eq!(world.object_in_fingertip(), before);
    assert!(world.pusher_distance() > 0.04);
}

#[test]
fn pusher_retreating_from_the_object_moves_nothing_but_reports_the_contact() {
    let mut world = box_world(SimConfig::default(), pusher_on_minus_x_face());
    let before = world.object_in_fingertip();
    let report = world.move_pusher(inhand::nalgebra::Translation3::new(-0.001, 0.0, 0.0) * world.pusher_in_world());
    let contact = report.contact.expect("it touched at the start of the step");
    assert!(!report.pressing);
    assert_eq!(world.object_in_fingertip(), before);
    // The object's normal on the −x face, in the world (object aligned with the world).
    assert!((contact.object_normal.into_inner() + Vector3::x()).norm() < 1e-6);
    assert!((contact.point_on_object.x - (0.4 - HALF_LENGTH)).abs() < 1e-6);
}

#[test]
fn retreating_after_an_undershooting_push_leaves_the_object_where_the_push_left_it() {
    // A large slip: the first seeds give pushes that move the object far less than the pusher,
    // which leaves the pusher's tip inside the object; backing out of it must not drag it back.
    let config = SimConfig { slip: 0.6, coupling_rad_per_m: 0.0, coupling_m_per_rad: 0.0, ..SimConfig::default() };
    let mut undershoots = 0;
    for seed in 0..40 {
        let mut world = translational_push_outcome(seed, 10, &config);
        let pushed = world.object_in_fingertip();
        if -world.contact_in_object().x > 0.02 {
            continue; // the object kept up with the pusher: nothing left inside it
        }
        undershoots += 1;
        let reports = translate_in_steps(&mut world, Vector3::new(-0.05, 0.0, 0.0), 25);
        assert!(reports.iter().all(|r| !r.pressing), "seed {seed}: the retreat pressed on the object");
        assert_eq!(world.object_in_fingertip(), pushed, "seed {seed}: the retreat moved the object");
    }
    assert!(undershoots >= 5, "only {undershoots} undershooting pushes in 40 seeds");
}

#[test]
fn approach_from_a_distance_moves_the_object_only_by_the_in_contact_part() {
    let gap = 0.004;
    let start = pusher_at(Point3::new(-HALF_LENGTH - gap, 0.0, 0.0), -Vector3::x());
    let mut world = box_world(SimConfig::exact(), start);
    assert!((world.pusher_distance() - gap).abs() < 1e-9);
    let report = world.move_pusher(inhand::nalgebra::Translation3::new(0.01, 0.0, 0.0) * start);
    let contact = report.contact.expect("touched during the step");
    assert!(contact.distance.abs() <= world.config().contact_tolerance + 1e-9);
    let (p, _) = planar_grasp(&world, TOP_CENTRE);
    let expected = 0.01 - gap + world.config().contact_tolerance;
    assert!((p.x + expected).abs() < 1e-6, "contact moved {} instead of {expected}", -p.x);
}

#[test]
fn a_pusher_pressing_an_object_that_slips_ahead_of_it_still_reads_the_contact() {
    // A large slip: some seeds give pushes that carry the object further than the pusher. The
    // pusher is still pushing it, so the guarded approach's contact sensor must say so at every
    // pressing step; otherwise the approach would drive the object on without knowing.
    let config = SimConfig { slip: 0.6, coupling_rad_per_m: 0.0, coupling_m_per_rad: 0.0, ..SimConfig::default() };
    let sensed = config.contact_tolerance + 1e-6;
    let mut overshoots = 0;
    for seed in 0..40 {
        let mut world = box_world(SimConfig { seed, ..config.clone() }, pusher_on_minus_x_face());
        let start = world.pusher_in_world();
        let mut read_every_step = true;
        for i in 1..=10 {
            let report = world.move_pusher(inhand::nalgebra::Translation3::new(0.003 * i as f64, 0.0, 0.0) * start);
            read_every_step &= report.pressing && world.pusher_contact(sensed).is_some();
        }
        if -world.contact_in_object().x < 0.033 {
            continue; // the object did not outrun the pusher by a millimetre
        }
        overshoots += 1;
        assert!(read_every_step, "seed {seed}: the pusher pushed the object without reading a contact");
    }
    assert!(overshoots >= 5, "only {overshoots} overshooting pushes in 40 seeds");
}

fn translational_push_outcome(seed: u64, steps: usize, config: &SimConfig) -> World {
    let mut world = box_world(SimConfig { seed, ..config.clone() }, pusher_on_minus_x_face());
    translate_in_steps(&mut world, Vector3::new(0.03, 0.0, 0.0), steps);
    world
}

#[test]
fn same_seed_gives_the_same_outcome_and_another_seed_another() {
    let config = SimConfig::default();
    let a = translational_push_outcome(5, 10, &config);
    let b = translational_push_outcome(5, 10, &config);
    let c = translational_push_outcome(6, 10, &config);
    assert_eq!(a.object_in_fingertip(), b.object_in_fingertip());
    assert_ne!(a.object_in_fingertip(), c.object_in_fingertip());
}

#[test]
fn slip_is_drawn_once_per_push_so_step_size_does_not_change_it() {
    let config = SimConfig { coupling_rad_per_m: 0.0, coupling_m_per_rad: 0.0, ..SimConfig::default() };
    let one_step = translational_push_outcome(11, 1, &config);
    let many_steps = translational_push_outcome(11, 30, &config);
    let moved_once = one_step.contact_in_object().x;
    assert!((moved_once + 0.03).abs() > 1e-4, "slip is on");
    assert!((moved_once - many_steps.contact_in_object().x).abs() < 1e-9);
}

const PUSHES: u64 = 400;

#[test]
fn translational_slip_and_coupled_rotation_match_the_configured_magnitudes() {
    let config = SimConfig::default();
    let mut slips = Vec::new();
    let mut turns = Vec::new();
    for seed in 0..PUSHES {
        let world = translational_push_outcome(seed, 3, &config);
        let (p, alpha) = planar_grasp(&world, TOP_CENTRE);
        slips.push(-p.x / 0.03 - 1.0);
        turns.push(wrap_angle(alpha));
    }
    let (slip_mean, slip_std) = mean_std(&slips);
    assert!(slip_mean.abs() < 3.0 * config.slip / (PUSHES as f64).sqrt(), "slip mean {slip_mean}");
    assert!((slip_std / config.slip - 1.0).abs() < 0.15, "slip std {slip_std}");
    let (turn_mean, turn_std) = mean_std(&turns);
    let expected_turn_std = config.coupling_rad_per_m * 0.03;
    assert!(turn_mean.abs() < 3.0 * expected_turn_std / (PUSHES as f64).sqrt(), "turn mean {turn_mean}");
    assert!((turn_std / expected_turn_std - 1.0).abs() < 0.15, "turn std {turn_std}");
}

#[test]
fn rotational_slip_and_coupled_translation_match_the_configured_magnitudes() {
    let config = SimConfig::default();
    let mut slips = Vec::new();
    let mut shifts_squared = Vec::new();
    for seed in 0..PUSHES {
        // The orbit meets the −y face at 45°: a contact that never slides (`friction.rs` is the
        // test of friction), so only the slip model turns it off the plan.
        let frictionless = SimConfig { seed, push_friction: f64::INFINITY, ..config.clone() };
        let mut world = box_world(frictionless, pusher_on_minus_y_face());
        orbit_in_steps(&mut world, -0.3, 3);
        let (p, alpha) = planar_grasp(&world, TOP_CENTRE);
        slips.push(wrap_angle(alpha) / 0.3 - 1.0);
        shifts_squared.push(p.norm_squared());
    }
    let (slip_mean, slip_std) = mean_std(&slips);
    assert!(slip_mean.abs() < 3.0 * config.rotation_slip / (PUSHES as f64).sqrt(), "mean {slip_mean}");
    assert!((slip_std / config.rotation_slip - 1.0).abs() < 0.15, "std {slip_std}");
    let (mean_square, _) = mean_std(&shifts_squared);
    let expected = (config.coupling_m_per_rad * 0.3).powi(2);
    assert!((mean_square / expected - 1.0).abs() < 0.2, "RMS shift {} m", mean_square.sqrt());
}

#[test]
fn contact_follows_the_surface_down_a_step_within_the_slice() {
    // The spatula (centred on its bounding box): handle top at z = 4 mm for x < 0.06, blade top
    // at z = −1 mm beyond. Held on the handle at x = 0.04, finger along −x.
    let object = inhand::sim::ObjectModel::procedural(inhand::sim::ProceduralShape::Spatula);
    let grasp = inhand::sim::object_in_fingertip(&Point3::new(0.04, 0.0, 0.004), &-Vector3::z(), &-Vector3::x()).unwrap();
    let fingertip_in_world = object_in_world() * grasp.inverse();
    let pusher = pusher_at(Point3::new(0.14, 0.0, -0.0025), Vector3::x());
    let mut world = World::new(object, grasp, fingertip_in_world, pusher, SimConfig::exact()).unwrap();
    assert!((world.contact_in_object().z - 0.004).abs() < 1e-9);
    translate_in_steps(&mut world, Vector3::new(-0.04, 0.0, 0.0), 40);
    let contact = world.contact_in_object();
    assert!((contact - Point3::new(0.08, 0.0, -0.001)).norm() < 1e-6, "contact at {contact}");
}
