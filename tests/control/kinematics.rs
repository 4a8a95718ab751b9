//! Jacobians against finite differences, the default grasp configuration, the robot config.

use inhand::control::yumi::default_grasp_configuration;
use inhand::control::{Arm, ArmJoints, DualArmModel, RobotConfig};
use inhand::nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn geometric_jacobian_matches_central_finite_differences_at_the_tool_origin() {
    let model = DualArmModel::yumi();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let h = 1e-6;
    for arm in [Arm::Left, Arm::Right] {
        let chain = model.arm(arm);
        for tool in [model.fingertip_in_flange(0.012), model.pusher_in_flange(0.0)] {
            for _ in 0..50 {
                let q = ArmJoints::from_fn(|i, _| {
                    let j = &chain.joints[i];
                    j.lower + (j.upper - j.lower) * rng.random::<f64>()
                });
                let jacobian = chain.jacobian(&q, &tool);
                for i in 0..7 {
                    let mut plus = q;
                    let mut minus = q;
                    plus[i] += h;
                    minus[i] -= h;
                    let (a, b) = (chain.tool_pose(&plus, &tool), chain.tool_pose(&minus, &tool));
                    let linear = (a.translation.vector - b.translation.vector) / (2.0 * h);
                    let angular = (a.rotation * b.rotation.inverse()).scaled_axis() / (2.0 * h);
                    let column = jacobian.column(i);
                    assert!((column.fixed_rows::<3>(0) - linear).norm() < 1e-6, "linear column {i}");
                    assert!((column.fixed_rows::<3>(3) - angular).norm() < 1e-6, "angular column {i}");
                }
            }
        }
    }
}

#[test]
fn default_grasp_configuration_is_within_limits_well_conditioned_and_holds_the_closing_axis_down() {
    let model = DualArmModel::yumi();
    let q = default_grasp_configuration();
    assert!(model.within_limits(&q));
    for arm in [Arm::Left, Arm::Right] {
        let chain = model.arm(arm);
        let arm_q = arm.joints(&q);
        for (i, joint) in chain.joints.iter().enumerate() {
            let half_range = 0.5 * (joint.upper - joint.lower);
            let margin = (joint.upper - arm_q[i]).min(arm_q[i] - joint.lower) / half_range;
            assert!(margin > 0.25, "{} is within 25 % of a limit (margin {margin})", joint.name);
        }
        let tool = if arm == Arm::Left { model.fingertip_in_flange(0.01) } else { model.pusher_in_flange(0.0) };
        let sigma_min = chain.jacobian(&arm_q, &tool).svd(false, false).singular_values.min();
        assert!(sigma_min > 0.1, "{arm:?} arm smallest singular value {sigma_min}");
    }
    let fingertip = model.left.tool_pose(&Arm::Left.joints(&q), &model.fingertip_in_flange(0.01));
    assert!((fingertip.rotation * Vector3::z() - (-Vector3::z())).norm() < 1e-6, "closing axis vertical, down");
    assert!((fingertip.translation.vector - Vector3::new(0.40, 0.10, 0.20)).norm() < 1e-6);
    let pusher = model.right.tool_pose(&Arm::Right.joints(&q), &model.pusher_in_flange(0.0));
    assert!((pusher.rotation * Vector3::x() - Vector3::z()).norm() < 1e-6, "pusher fingers point down");
}

#[test]
fn robot_config_defaults_fill_an_empty_table_and_bad_values_are_rejected() {
    let config: RobotConfig = toml::from_str("").expect("empty table");
    assert_eq!(config.grasping_arm, Arm::Left);
    assert_eq!(config.ects_config().coordination, 1.0);
    assert_eq!(config.initial_joint_positions(), default_grasp_configuration());
    config.validate().expect("defaults are valid");

    let right: RobotConfig =
        toml::from_str("grasping_arm = \"right\"\ncoordination = 0.5\n[ects]\nmax_damping = 0.05\n").expect("parse");
    assert_eq!(right.grasping_arm, Arm::Right);
    assert_eq!(right.ects_config().coordination, 0.5);
    assert_eq!(right.ects_config().max_damping, 0.05);

    let bad_a: RobotConfig = toml::from_str("coordination = 1.5\n").expect("parse");
    assert!(bad_a.validate().is_err());
    let beyond = RobotConfig { initial_joints: Some([3.0; 14]), ..RobotConfig::default() };
    assert!(beyond.validate().is_err());
    assert!(toml::from_str::<RobotConfig>("grasping_arm = \"middle\"").is_err());
    assert!(
        toml::from_str::<RobotConfig>("[ects]\ncoordination = 0.5").is_err(),
        "a lives in [robot], not [robot.ects]"
    );
}
