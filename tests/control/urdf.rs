//! The YuMi model against an independent reading of `yumi.urdf`: a tiny parse of its `<joint>`
//! elements and a chain of 4×4 transforms built from scratch.

use inhand::control::{Arm, ArmJoints, DualArmModel, JOINTS_PER_ARM};
use inhand::nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;


#[derive(Debug, Clone)]
struct UrdfJoint {
    name: String,
    kind: String,
    parent: String,
    child: String,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    limits: Option<[f64; 3]>,
}

fn attribute(element: &str, key: &str) -> Option<String> {
    let start = element.find(&format!("{key}=\""))? + key.len() + 2;
    let end = element[start..].find('"')? + start;
    Some(element[start..end].to_string())
}

fn numbers(text: &str) -> [f64; 3] {
    let v: Vec<f64> = text.split_whitespace().map(|t| t.parse().expect("number")).collect();
    [v[0], v[1], v[2]]
}

fn tag<'a>(block: &'a str, name: &str) -> Option<&'a str> {
    let start = block.find(&format!("<{name} "))?;
    let end = block[start..].find('>')? + start;
    Some(&block[start..=end])
}

fn parse_joints() -> Vec<UrdfJoint> {
    let text = std::fs::read_to_string(crate::support::data_file("yumi/urdf/yumi.urdf")).expect("the YuMi URDF reads");
    let mut joints = Vec::new();
    let mut rest = text.as_str();
    while let Some(start) = rest.find("<joint name=") {
        let end = rest[start..].find("</joint>").map(|e| e + start).unwrap_or(rest.len());
        let block = &rest[start..end];
        rest = &rest[end..];
        // Transmission elements also contain <joint name="..."> without a type: skip them.
        let head = &block[..block.find('>').expect("tag end") + 1];
        let Some(kind) = attribute(head, "type") else { continue };
        let origin = tag(block, "origin");
        let limit = tag(block, "limit");
        joints.push(UrdfJoint {
            name: attribute(head, "name").expect("name"),
            kind,
            parent: attribute(tag(block, "parent").expect("parent"), "link").expect("parent link"),
            child: attribute(tag(block, "child").expect("child"), "link").expect("child link"),
            xyz: origin.and_then(|o| attribute(o, "xyz")).map_or([0.0; 3], |t| numbers(&t)),
            rpy: origin.and_then(|o| attribute(o, "rpy")).map_or([0.0; 3], |t| numbers(&t)),
            axis: tag(block, "axis").and_then(|a| attribute(a, "xyz")).map_or([1.0, 0.0, 0.0], |t| numbers(&t)),
            limits: limit.map(|l| {
                let get = |k| attribute(l, k).expect("limit attribute").parse::<f64>().expect("limit number");
                [get("lower"), get("upper"), get("velocity")]
            }),
        });
    }
    joints
}

/// R = Rz(y) Ry(p) Rx(r), written out.
fn rpy_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rodrigues' formula.
fn axis_angle_matrix(axis: [f64; 3], angle: f64) -> Matrix3<f64> {
    let k = Vector3::from(axis).normalize();
    let skew = Matrix3::new(0.0, -k.z, k.y, k.z, 0.0, -k.x, -k.y, k.x, 0.0);
    Matrix3::identity() + skew * angle.sin() + skew * skew * (1.0 - angle.cos())
}

fn homogeneous(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&rotation);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&translation);
    m
}

/// The transform of `joint` at value `value` (revolute: angle, prismatic: metres).
fn joint_transform(joint: &UrdfJoint, value: f64) -> Matrix4<f64> {
    let origin = homogeneous(rpy_matrix(joint.rpy), Vector3::from(joint.xyz));
    let motion = match joint.kind.as_str() {
        "revolute" => homogeneous(axis_angle_matrix(joint.axis, value), Vector3::zeros()),
        "prismatic" => homogeneous(Matrix3::identity(), Vector3::from(joint.axis) * value),
        _ => Matrix4::identity(),
    };
    origin * motion
}

/// The joints from `yumi_body` to `link`, root first.
fn chain_to(joints: &[UrdfJoint], link: &str) -> Vec<UrdfJoint> {
    let mut chain = Vec::new();
    let mut current = link.to_string();
    while current != "yumi_body" {
        let joint = joints.iter().find(|j| j.child == current).expect("a joint for every link").clone();
        current = joint.parent.clone();
        chain.push(joint);
    }
    chain.reverse();
    chain
}

fn urdf_pose(chain: &[UrdfJoint], arm_q: &ArmJoints, finger: f64) -> Matrix4<f64> {
    let mut revolute = arm_q.iter();
    chain.iter().fold(Matrix4::identity(), |pose, joint| {
        let value = match joint.kind.as_str() {
            "revolute" => *revolute.next().expect("7 revolute joints"),
            "prismatic" => finger,
            _ => 0.0,
        };
        pose * joint_transform(joint, value)
    })
}

fn random_arm(rng: &mut ChaCha8Rng, model: &DualArmModel, arm: Arm) -> ArmJoints {
    let chain = model.arm(arm);
    ArmJoints::from_fn(|i, _| {
        let j = &chain.joints[i];
        j.lower + (j.upper - j.lower) * rng.random::<f64>()
    })
}

fn assert_close(a: &Matrix4<f64>, b: &Matrix4<f64>, tol: f64, what: &str) {
    let diff = (a - b).abs().max();
    assert!(diff <= tol, "{what}: max difference {diff:e}\n{a}\n{b}");
}

#[test]
fn urdf_chain_order_names_and_limits_match_the_model() {
    let joints = parse_joints();
    let model = DualArmModel::yumi();
    for (arm, side) in [(Arm::Left, "l"), (Arm::Right, "r")] {
        let chain = chain_to(&joints, &format!("yumi_link_7_{side}"));
        let revolute: Vec<_> = chain.iter().filter(|j| j.kind == "revolute").collect();
        assert_eq!(revolute.len(), JOINTS_PER_ARM);
        let order: Vec<String> = [1, 2, 7, 3, 4, 5, 6].iter().map(|n| format!("yumi_joint_{n}_{side}")).collect();
        for (i, urdf_joint) in revolute.iter().enumerate() {
            let joint = &model.arm(arm).joints[i];
            assert_eq!(urdf_joint.name, order[i]);
            assert_eq!(joint.name, urdf_joint.name);
            let [lower, upper, velocity] = urdf_joint.limits.expect("limits");
            assert!((joint.lower - lower).abs() < 1e-12 && (joint.upper - upper).abs() < 1e-12, "{}", joint.name);
            assert!((joint.max_velocity - velocity).abs() < 1e-12, "{}", joint.name);
        }
    }
}

#[test]
fn urdf_velocity_limits_are_pi_for_joints_1_2_7_3_and_6_98_for_4_5_6() {
    let model = DualArmModel::yumi();
    let v = model.velocity_limits();
    for arm in [Arm::Left, Arm::Right] {
        let o = arm.joint_offset();
        for i in 0..4 {
            assert!((v[o + i] - std::f64::consts::PI).abs() < 1e-9);
        }
        for i in 4..7 {
            assert!((v[o + i] - 6.98).abs() < 0.005);
        }
    }
}

#[test]
fn urdf_forward_kinematics_matches_the_model_at_random_configurations() {
    let joints = parse_joints();
    let model = DualArmModel::yumi();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for (arm, side) in [(Arm::Left, "l"), (Arm::Right, "r")] {
        let flange_chain = chain_to(&joints, &format!("yumi_link_7_{side}"));
        let gripper_chain = chain_to(&joints, &format!("gripper_{side}_base"));
        let finger_chain = chain_to(&joints, &format!("gripper_{side}_finger_r"));
        for _ in 0..200 {
            let q = random_arm(&mut rng, &model, arm);
            let finger = 0.025 * rng.random::<f64>();
            let chain = model.arm(arm);
            let flange = chain.flange_pose(&q).to_homogeneous();
            assert_close(&flange, &urdf_pose(&flange_chain, &q, 0.0), 1e-9, "flange");
            let gripper = (chain.flange_pose(&q) * model.gripper_in_flange).to_homogeneous();
            assert_close(&gripper, &urdf_pose(&gripper_chain, &q, 0.0), 1e-9, "gripper base");
            let [finger_r, finger_l] = model.finger_poses(arm, &q, finger);
            assert_close(&finger_r.to_homogeneous(), &urdf_pose(&finger_chain, &q, finger), 1e-9, "finger_r");
            let finger_l_chain = chain_to(&joints, &format!("gripper_{side}_finger_l"));
            assert_close(&finger_l.to_homogeneous(), &urdf_pose(&finger_l_chain, &q, finger), 1e-9, "finger_l");
            // F's origin: on the grasping finger's (finger_r's) pad, 10 mm below its 52.2 mm tip,
            // on the finger's centre line (finger-frame y = 0.0065, i.e. gripper-base y = 0).
            let fingertip = chain.tool_pose(&q, &model.fingertip_in_flange(finger));
            let pad = urdf_pose(&finger_chain, &q, finger) * Vector4::new(0.0, 0.0065, 0.0522 - 0.010, 1.0);
            let origin = fingertip.translation.vector;
            assert!((origin - pad.xyz()).norm() < 1e-9, "fingertip origin {origin} vs URDF pad {}", pad.xyz());
            // z_F: from this finger towards the other finger (finger_l) along their motion.
            let other = urdf_pose(&chain_to(&joints, &format!("gripper_{side}_finger_l")), &q, finger)
                * Vector4::new(0.0, 0.0065, 0.0422, 1.0);
            let closing = (other.xyz() - pad.xyz()).normalize();
            assert!((fingertip.rotation * Vector3::z() - closing).norm() < 1e-9 || finger < 1e-6);
            // x_F: along the finger towards the gripper base.
            let gripper_z = gripper.fixed_view::<3, 1>(0, 2).into_owned();
            assert!((fingertip.rotation * Vector3::x() + gripper_z).norm() < 1e-9);
        }
    }
}
