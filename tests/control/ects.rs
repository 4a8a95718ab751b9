//! Eq. 5 (ECTS), eq. 3 and eq. 4 on the YuMi model.

use inhand::control::yumi::default_grasp_configuration;
use inhand::control::{Arm, Ects, EctsConfig, JointVector, LimitKind, Twist, rotation_twist, translation_twist};
use inhand::geometry::Pose;
use inhand::nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

const FINGER: f64 = 0.01;

fn ects(a: f64) -> Ects {
    Ects::yumi(Arm::Left, FINGER, EctsConfig { coordination: a, ..EctsConfig::default() }).expect("valid config")
}

fn relative_error(actual: &Twist, expected: &Twist) -> f64 {
    (actual.to_vector() - expected.to_vector()).norm() / expected.to_vector().norm().max(1e-12)
}

/// A relative twist with every component non-zero, in F.
fn mixed_relative_twist() -> Twist {
    Twist::new(Vector3::new(0.012, -0.007, 0.004), Vector3::new(0.03, -0.02, 0.05))
}

fn absolute_twist() -> Twist {
    Twist::new(Vector3::new(0.003, 0.002, -0.001), Vector3::new(0.0, 0.01, -0.01))
}

fn integrate(q: &JointVector, joint_velocities: &JointVector, dt: f64) -> JointVector {
    q + joint_velocities * dt
}

#[test]
fn joint_velocities_reproduce_the_commanded_arm_twists_for_a_0_half_and_1() {
    let q = default_grasp_configuration();
    for a in [0.0, 0.5, 1.0] {
        let e = ects(a);
        let command = e.step(&q, &absolute_twist(), &mixed_relative_twist(), 0.004).expect("step");
        assert_eq!(command.scale, 1.0, "a = {a}: no limit should be active");
        assert_eq!(command.damping, [0.0, 0.0], "a = {a}: away from singularities, no damping");
        let [jg, jp] = e.jacobians(&q);
        let grasping = Twist::from_vector(&(jg * Arm::Left.joints(&command.joint_velocities)));
        let pusher = Twist::from_vector(&(jp * Arm::Right.joints(&command.joint_velocities)));
        assert!(relative_error(&grasping, &command.grasping_twist_world) < 1e-6, "a = {a}: ẋ_1");
        assert!(relative_error(&pusher, &command.pusher_twist_world) < 1e-6, "a = {a}: ẋ_2");
        // And the relative twist in F that these produce is the commanded one, for every a.
        let relative = e.relative_twist(&q, &command.joint_velocities);
        assert!(relative_error(&relative, &mixed_relative_twist()) < 1e-6, "a = {a}: ^g ẋ_r");
    }
}

#[test]
fn eq5_splits_the_relative_twist_by_the_coordination_parameter() {
    let q = default_grasp_configuration();
    let zero = Twist::zero();
    // a = 1: the grasping gripper's twist is exactly the (zero) absolute twist.
    let (grasping, pusher) = ects(1.0).arm_twists(&q, &zero, &mixed_relative_twist());
    assert!(grasping.to_vector().norm() < 1e-15);
    assert!(pusher.to_vector().norm() > 1e-3);
    // a = 0: the pusher's twist is the absolute twist.
    let (grasping, pusher) = ects(0.0).arm_twists(&q, &zero, &mixed_relative_twist());
    assert!(pusher.to_vector().norm() < 1e-15);
    assert!(grasping.to_vector().norm() > 1e-3);
    // a = 0.5: the angular velocities split evenly.
    let (grasping, pusher) = ects(0.5).arm_twists(&q, &zero, &mixed_relative_twist());
    assert!((grasping.angular + pusher.angular).norm() < 1e-15);
}

fn pusher_motion_over_a_short_step(e: &Ects, relative: &Twist) -> (Twist, Pose, Pose) {
    let q = default_grasp_configuration();
    let dt = 1e-4;
    let command = e.step(&q, &Twist::zero(), relative, dt).expect("step");
    let q1 = integrate(&q, &command.joint_velocities, dt);
    let (before, after) = (e.pusher_in_fingertip(&q), e.pusher_in_fingertip(&q1));
    // The twist of P relative to F, components in F, by finite differences.
    let linear = (after.translation.vector - before.translation.vector) / dt;
    let angular = (after.rotation * before.rotation.inverse()).scaled_axis() / dt;
    let moved = Twist::new(linear, angular);
    (
        moved,
        e.fingertip_world(&q).inverse() * e.fingertip_world(&q1),
        e.pusher_world(&q).inverse() * e.pusher_world(&q1),
    )
}

#[test]
fn a_short_integrated_step_moves_the_pusher_in_the_fingertip_frame_as_eq3_and_eq4() {
    let q = default_grasp_configuration();
    for a in [0.0, 0.5, 1.0] {
        let e = ects(a);
        let eq3 = translation_twist(&Vector2::new(0.6, -0.8), 0.02);
        let (moved, _, _) = pusher_motion_over_a_short_step(&e, &eq3);
        assert!(relative_error(&moved, &eq3) < 1e-3, "a = {a}: eq. 3 gave {moved:?}");
        let p = e.pusher_in_fingertip(&q).translation.vector;
        let eq4 = rotation_twist(p.xy().norm(), p.y.atan2(p.x), 0.0, 0.3);
        let (moved, _, _) = pusher_motion_over_a_short_step(&e, &eq4);
        assert!(relative_error(&moved, &eq4) < 1e-3, "a = {a}: eq. 4 gave {moved:?}");
    }
}

#[test]
fn with_a_1_the_grasping_gripper_stays_still_and_with_a_0_the_pusher_does() {
    let relative = mixed_relative_twist();
    let (_, grasping_motion, pusher_motion) = pusher_motion_over_a_short_step(&ects(1.0), &relative);
    assert!(grasping_motion.translation.vector.norm() < 1e-9 && grasping_motion.rotation.angle() < 1e-9);
    assert!(pusher_motion.translation.vector.norm() > 1e-7, "the pusher does move");
    // Not even by self-motion: its joints stand still, also with a joint (4) near its limit,
    // where a moving arm gets null-space motion.
    let mut q = default_grasp_configuration();
    q[4] = 4.5;
    q[7 + 4] = 4.5;
    let command = ects(1.0).step(&q, &Twist::zero(), &relative, 0.004).expect("step");
    assert_eq!(Arm::Left.joints(&command.joint_velocities), inhand::control::ArmJoints::zeros());
    let command = ects(0.0).step(&q, &Twist::zero(), &relative, 0.004).expect("step");
    assert_eq!(Arm::Right.joints(&command.joint_velocities), inhand::control::ArmJoints::zeros());
    let (_, grasping_motion, pusher_motion) = pusher_motion_over_a_short_step(&ects(0.0), &relative);
    assert!(pusher_motion.translation.vector.norm() < 1e-9 && pusher_motion.rotation.angle() < 1e-9);
    assert!(grasping_motion.translation.vector.norm() > 1e-7, "the grasping gripper does move");
}

#[test]
fn null_space_motion_moves_a_joint_near_its_limit_away_without_changing_the_tool_twist() {
    let mut q = default_grasp_configuration();
    let j = 7 + 4; // the pusher's joint 4, 4.5 of ±5.06 rad
    q[j] = 4.5;
    let relative = mixed_relative_twist();
    let with = ects(1.0).step(&q, &Twist::zero(), &relative, 0.004).expect("step");
    let without_e =
        Ects::yumi(Arm::Left, FINGER, EctsConfig { null_space_gain: 0.0, ..EctsConfig::default() }).expect("config");
    let without = without_e.step(&q, &Twist::zero(), &relative, 0.004).expect("step");
    let driven = without.joint_velocities[j] - with.joint_velocities[j];
    assert!(driven > 0.01, "joint 4 is driven down, away from its upper limit (by {driven} rad/s)");
    let [_, jp] = without_e.jacobians(&q);
    let twist_with = jp * Arm::Right.joints(&with.joint_velocities);
    let twist_without = jp * Arm::Right.joints(&without.joint_velocities);
    assert!((twist_with - twist_without).norm() < 1e-9 * twist_without.norm());
}

#[test]
fn eq4_moves_the_pusher_on_a_circle_of_the_expected_radius_about_the_contact_axis() {
    let e = ects(0.5);
    let mut q = default_grasp_configuration();
    let start = e.pusher_in_fingertip(&q).translation.vector;
    let (radius, phi) = (start.xy().norm(), start.y.atan2(start.x));
    let (dt, rate) = (1e-3, 0.3);
    let mut worst_radius_error: f64 = 0.0;
    for k in 0..1000 {
        let twist = rotation_twist(radius, phi, rate * k as f64 * dt, rate);
        let command = e.step(&q, &Twist::zero(), &twist, dt).expect("step");
        assert_eq!(command.scale, 1.0);
        q = integrate(&q, &command.joint_velocities, dt);
        let p = e.pusher_in_fingertip(&q).translation.vector;
        worst_radius_error = worst_radius_error.max((p.xy().norm() - radius).abs());
        assert!((p.z - start.z).abs() < 1e-5, "the orbit stays in its plane");
    }
    let end = e.pusher_in_fingertip(&q);
    let turned = end.translation.vector.y.atan2(end.translation.vector.x) - phi;
    assert!(worst_radius_error < 1e-4 * radius.max(0.01), "radius drift {worst_radius_error}");
    assert!((turned - 0.3).abs() < 1e-3, "turned {turned}");
    // The pusher turns with the orbit: its orientation rotated by 0.3 rad about z_F.
    let start_rotation = ects(0.5).pusher_in_fingertip(&default_grasp_configuration()).rotation;
    let turn = end.rotation * start_rotation.inverse();
    assert!((turn.scaled_axis() - Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-3);
}

/// A left arm configuration near a singularity (found by minimising the smallest singular
/// value from random starts; the wrist joint 5 is near 0.02 rad).
fn near_singular_configuration() -> JointVector {
    let mut q = default_grasp_configuration();
    let left = [0.9545, 0.7533, -0.5579, -1.2373, 0.6212, 0.0207, 0.0];
    for (i, value) in left.iter().enumerate() {
        q[i] = *value;
    }
    q
}

#[test]
fn near_a_singular_configuration_the_command_stays_bounded() {
    let e = ects(0.0); // only the grasping (left) arm moves
    let q = near_singular_configuration();
    let [jg, _] = e.jacobians(&q);
    let sigma = jg.svd(false, false).singular_values.min();
    assert!(sigma < 1e-3, "the test configuration must be near singular (σ_min = {sigma})");
    // Every direction, including the singular one, gets a bounded joint velocity.
    for direction in 0..6 {
        let mut v = [0.0; 6];
        v[direction] = if direction < 3 { 0.05 } else { 0.2 };
        let relative = Twist::from_vector(&v.into());
        let command = e.step(&q, &Twist::zero(), &relative, 0.004).expect("step");
        assert!(command.damping[0] > 0.0, "damping active near the singularity");
        let norm = Arm::Left.joints(&command.joint_velocities).norm();
        assert!(norm.is_finite() && norm < 10.0, "direction {direction}: |q̇| = {norm}");
    }
    // Along the singular direction itself an undamped inverse would need 0.05 / σ_min rad/s.
    let svd = jg.svd(true, false);
    let weakest = (0..6).min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b])).expect("6 values");
    let singular_direction = svd.u.expect("u").column(weakest) * 0.05;
    assert!(0.05 / svd.singular_values[weakest] > 1e3);
    let relative = Twist::from_vector(&singular_direction.into_owned());
    let command = e.step(&q, &Twist::zero(), &relative, 0.004).expect("step");
    let norm = Arm::Left.joints(&command.joint_velocities).norm();
    assert!(norm < 10.0, "singular direction: |q̇| = {norm}");
}

#[test]
fn a_too_fast_twist_is_scaled_down_as_a_whole_keeping_its_direction() {
    let e = ects(1.0);
    let q = default_grasp_configuration();
    let fast = Twist::new(Vector3::new(2.0, -1.0, 0.5), Vector3::new(0.0, 0.0, 3.0));
    let command = e.step(&q, &Twist::zero(), &fast, 0.004).expect("step");
    assert!(command.scale < 1.0);
    let limit = command.limit.expect("the limiting joint is reported");
    assert_eq!(limit.kind, LimitKind::Velocity);
    let v = e.model().velocity_limits();
    assert!((command.joint_velocities[limit.joint].abs() - v[limit.joint]).abs() < 1e-9 * v[limit.joint]);
    let produced = e.relative_twist(&q, &command.joint_velocities);
    assert!(relative_error(&produced, &fast.scaled(command.scale)) < 1e-6);
}

#[test]
fn a_joint_at_its_position_limit_is_not_pushed_beyond_it() {
    let e = ects(1.0);
    let mut q = default_grasp_configuration();
    let j = 7 + 4; // right arm joint 5
    q[j] = e.model().upper_limits()[j];
    for sign in [1.0, -1.0] {
        let relative = Twist::new(Vector3::new(0.05 * sign, 0.03, -0.02 * sign), Vector3::new(0.4 * sign, 0.0, 0.2));
        let command = e.step(&q, &Twist::zero(), &relative, 0.004).expect("step");
        assert!(q[j] + command.joint_velocities[j] * 0.004 <= e.model().upper_limits()[j]);
    }
}

#[test]
fn invalid_inputs_are_errors_not_panics() {
    let q = default_grasp_configuration();
    let e = ects(1.0);
    let nan = Twist::new(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros());
    assert!(e.step(&q, &Twist::zero(), &nan, 0.004).is_err());
    assert!(e.step(&q, &Twist::zero(), &Twist::zero(), 0.0).is_err());
    assert!(e.step(&(q * f64::INFINITY), &Twist::zero(), &Twist::zero(), 0.004).is_err());
    assert!(Ects::yumi(Arm::Left, FINGER, EctsConfig { coordination: 1.5, ..EctsConfig::default() }).is_err());
    assert!(e.with_coordination(-0.1).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    #[test]
    fn commands_never_exceed_joint_position_or_velocity_limits(
        unit_q in proptest::collection::vec(0.0..=1.0f64, 14),
        twist in proptest::collection::vec(-1.0..1.0f64, 12),
        speed in prop_oneof![Just(0.01), Just(0.3), Just(5.0)],
        a in 0.0..=1.0f64,
        dt in 0.001..0.05f64,
        left_grasps in any::<bool>(),
    ) {
        let grasping = if left_grasps { Arm::Left } else { Arm::Right };
        let e = Ects::yumi(grasping, FINGER, EctsConfig { coordination: a, ..EctsConfig::default() }).expect("config");
        let (lower, upper, vmax) = (e.model().lower_limits(), e.model().upper_limits(), e.model().velocity_limits());
        let q = JointVector::from_fn(|i, _| lower[i] + (upper[i] - lower[i]) * unit_q[i]);
        let absolute = Twist::new(Vector3::new(twist[0], twist[1], twist[2]) * speed, Vector3::new(twist[3], twist[4], twist[5]) * speed);
        let relative = Twist::new(Vector3::new(twist[6], twist[7], twist[8]) * speed, Vector3::new(twist[9], twist[10], twist[11]) * speed);
        let command = e.step(&q, &absolute, &relative, dt).expect("finite input");
        prop_assert!((0.0..=1.0).contains(&command.scale));
        for j in 0..14 {
            let qd = command.joint_velocities[j];
            prop_assert!(qd.is_finite());
            prop_assert!(qd.abs() <= vmax[j], "joint {} velocity {} > {}", j, qd, vmax[j]);
            let next = q[j] + qd * dt;
            prop_assert!(next >= lower[j] && next <= upper[j], "joint {} would reach {} outside [{}, {}]", j, next, lower[j], upper[j]);
        }
    }
}

#[test]
fn a_joint_already_beyond_its_limit_is_never_driven_further_out() {
    let e = ects(1.0);
    let mut q = default_grasp_configuration();
    let j = 7 + 4;
    q[j] = e.model().upper_limits()[j] + 0.01;
    let mut driven_out = 0;
    for k in 0..50 {
        let angle = k as f64 * 0.7;
        let relative =
            Twist::new(Vector3::new(angle.cos(), angle.sin(), 0.3) * 0.05, Vector3::new(0.0, 0.3 * angle.sin(), 0.3));
        let command = e.step(&q, &Twist::zero(), &relative, 0.004).expect("step");
        assert!(command.joint_velocities[j] <= 0.0, "joint {j} commanded further beyond its limit");
        if command.scale == 0.0 {
            driven_out += 1;
        }
    }
    assert!(driven_out > 0, "some of these twists need the joint to go further out, and are stopped");
}
