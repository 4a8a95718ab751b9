//! The Extended Cooperative Task Space (section IV-A, eq. 5): a relative twist of the pusher with
//! respect to the grasping fingertip frame and an absolute twist, mapped to the 14 joint
//! velocities.
//!
//! Arm 1 is the grasping arm (its tool frame is the fingertip frame F), arm 2 the pusher (tool
//! frame P, see [`DualArmModel::pusher_in_flange`]). The relative twist ẋ_r is the pusher's
//! twist relative to F (Chiacchio; Park & Lee): v_r = v_2 − v_1 − ω_1 × (p_2 − p_1),
//! ω_r = ω_2 − ω_1, so that ^g ẋ_r = R_1ᵀ ẋ_r is the time derivative of P's pose in F for every
//! coordination a. Eq. 5 is applied to the twist difference ẋ_2 − ẋ_1 that realises it:
//! ẋ_1 = ẋ_a − (1−a)(ẋ_2 − ẋ_1), ẋ_2 = ẋ_a + a(ẋ_2 − ẋ_1), where the difference's linear part is
//! v_r + ω_1 × (p_2 − p_1) and ω_1 = ω_a − (1−a) ω_r is known from the angular rows.
//!
//! Each arm's 6×7 task is then solved by a damped least-squares inverse whose damping is zero
//! unless the smallest singular value falls below a threshold (so tracking is exact elsewhere),
//! plus a null-space motion of the redundant joint away from its limits. Finally the whole q̇ is
//! scaled down by one factor so that no joint exceeds its velocity limit or, over the step dt,
//! its position limit; the factor and the limiting joint are reported.

use super::arm::{Arm, ArmJoints, JOINTS_PER_ARM, JointVector};
use super::kinematics::{ArmChain, ArmJacobian};
use super::twist::Twist;
use super::yumi::DualArmModel;
use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{SMatrix, Vector6};
use serde::Deserialize;

/// Parameters of the ECTS solver.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EctsConfig {
    /// The coordination a ∈ [0, 1] of eq. 5: 1 = only the pusher moves (the paper's
    /// experiments), 0 = only the grasping arm moves (pushing against a fixed contact). Not read
    /// from a file here: it is `[robot] coordination` ([`RobotConfig`](super::RobotConfig)).
    #[serde(skip)]
    pub coordination: f64,
    /// ε: damping starts when an arm's smallest singular value drops below this (default 0.03).
    pub singular_value_threshold: f64,
    /// λ_max: the damping at a singular configuration (default 0.03); λ² = (1 − (σ/ε)²) λ_max².
    pub max_damping: f64,
    /// Gain of the null-space motion away from joint limits, rad/s at a limit (default 0.5).
    /// It acts only in the outer 40 % of each joint's half range, and only on an arm whose task
    /// twist is non-zero (an arm told to stand still does not move at all).
    pub null_space_gain: f64,
}

impl Default for EctsConfig {
    fn default() -> Self {
        Self { coordination: 1.0, singular_value_threshold: 0.03, max_damping: 0.03, null_space_gain: 0.5 }
    }
}

impl EctsConfig {
    /// Checks the ranges: a ∈ [0, 1], positive threshold and damping, non-negative gain.
    pub fn validate(&self) -> Result<()> {
        let ok = (0.0..=1.0).contains(&self.coordination)
            && self.singular_value_threshold > 0.0
            && self.max_damping > 0.0
            && self.null_space_gain >= 0.0
            && self.null_space_gain.is_finite();
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidConfig(format!(
                "ECTS: need coordination a in [0, 1], positive singular_value_threshold and max_damping, non-negative null_space_gain; got {self:?}"
            )))
        }
    }
}

/// Which kind of joint limit scaled a command down.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitKind {
    /// The joint's velocity limit.
    Velocity,
    /// The joint's position limit would have been crossed within the step dt.
    Position,
}

/// The joint limit that scaled a command down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveLimit {
    /// Index of the joint in the [`JointVector`] (0..14).
    pub joint: usize,
    /// URDF joint name.
    pub name: &'static str,
    /// Velocity or position limit.
    pub kind: LimitKind,
}

/// One ECTS step: the joint velocities to command and how they came about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EctsCommand {
    /// q̇, rad/s, [`JointVector`] order, after scaling.
    pub joint_velocities: JointVector,
    /// ẋ_1 of eq. 5 (before scaling): the grasping fingertip frame's twist, base frame.
    pub grasping_twist_world: Twist,
    /// ẋ_2 of eq. 5 (before scaling): the pusher frame's twist, base frame.
    pub pusher_twist_world: Twist,
    /// The factor in [0, 1] the whole q̇ was multiplied by to respect the limits (1 = none).
    pub scale: f64,
    /// The limit that set `scale` (None when `scale` = 1).
    pub limit: Option<ActiveLimit>,
    /// Smallest singular value of the grasping and of the pusher arm's Jacobian.
    pub min_singular_values: [f64; 2],
    /// Damping λ used for the grasping and for the pusher arm (0 away from singularities).
    pub damping: [f64; 2],
}

/// The ECTS controller for one grasp: which arm grasps and the two tool frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Ects {
    model: DualArmModel,
    grasping_arm: Arm,
    fingertip_in_flange: Pose,
    pusher_in_flange: Pose,
    config: EctsConfig,
}

impl Ects {
    /// A controller whose arm 1 is `grasping_arm` with tool frame F = `fingertip_in_flange`,
    /// and arm 2 the other arm with tool frame P = `pusher_in_flange`.
    pub fn new(
        model: DualArmModel,
        grasping_arm: Arm,
        fingertip_in_flange: Pose,
        pusher_in_flange: Pose,
        config: EctsConfig,
    ) -> Result<Self> {
        config.validate()?;
        Ok(Self { model, grasping_arm, fingertip_in_flange, pusher_in_flange, config })
    }

    /// The YuMi with the given grasping arm, its fingers at `finger_position` (m) and the
    /// pusher's fingers closed.
    pub fn yumi(grasping_arm: Arm, finger_position: f64, config: EctsConfig) -> Result<Self> {
        let model = DualArmModel::yumi();
        let fingertip = model.fingertip_in_flange(finger_position);
        let pusher = model.pusher_in_flange(0.0);
        Self::new(model, grasping_arm, fingertip, pusher, config)
    }

    /// The robot model.
    pub fn model(&self) -> &DualArmModel {
        &self.model
    }

    /// The grasping arm (arm 1).
    pub fn grasping_arm(&self) -> Arm {
        self.grasping_arm
    }

    /// The pushing arm (arm 2).
    pub fn pusher_arm(&self) -> Arm {
        self.grasping_arm.other()
    }

    /// The solver parameters.
    pub fn config(&self) -> &EctsConfig {
        &self.config
    }

    /// The same controller with another coordination a.
    pub fn with_coordination(&self, coordination: f64) -> Result<Self> {
        let config = EctsConfig { coordination, ..self.config };
        config.validate()?;
        Ok(Self { config, ..self.clone() })
    }

    /// The grasping fingertip frame F, base frame.
    pub fn fingertip_world(&self, q: &JointVector) -> Pose {
        let arm = self.grasping_arm;
        self.model.arm(arm).tool_pose(&arm.joints(q), &self.fingertip_in_flange)
    }

    /// The pusher frame P, base frame.
    pub fn pusher_world(&self, q: &JointVector) -> Pose {
        let arm = self.pusher_arm();
        self.model.arm(arm).tool_pose(&arm.joints(q), &self.pusher_in_flange)
    }

    /// The pusher frame P in the grasping fingertip frame F.
    pub fn pusher_in_fingertip(&self, q: &JointVector) -> Pose {
        self.fingertip_world(q).inverse() * self.pusher_world(q)
    }

    /// The 6×7 Jacobians of the grasping arm at F and of the pusher at P, base frame.
    pub fn jacobians(&self, q: &JointVector) -> [ArmJacobian; 2] {
        let (g, p) = (self.grasping_arm, self.pusher_arm());
        [
            self.model.arm(g).jacobian(&g.joints(q), &self.fingertip_in_flange),
            self.model.arm(p).jacobian(&p.joints(q), &self.pusher_in_flange),
        ]
    }

    /// Eq. 5: the twists ẋ_1 (grasping, at F) and ẋ_2 (pusher, at P), base frame, that realise
    /// the absolute twist `absolute_world` and the relative twist `relative_in_fingertip`
    /// (^g ẋ_r: the pusher's twist relative to F, components in F).
    pub fn arm_twists(&self, q: &JointVector, absolute_world: &Twist, relative_in_fingertip: &Twist) -> (Twist, Twist) {
        self.split(&self.fingertip_world(q), &self.pusher_world(q), absolute_world, relative_in_fingertip)
    }

    /// Eq. 5 for the frames F and P (base frame).
    fn split(
        &self,
        fingertip_world: &Pose,
        pusher_world: &Pose,
        absolute_world: &Twist,
        relative_in_fingertip: &Twist,
    ) -> (Twist, Twist) {
        let a = self.config.coordination;
        let relative_world = relative_in_fingertip.rotated_by(fingertip_world);
        let grasping_angular = absolute_world.angular - (1.0 - a) * relative_world.angular;
        let lever = pusher_world.translation.vector - fingertip_world.translation.vector;
        let difference = Twist::new(relative_world.linear + grasping_angular.cross(&lever), relative_world.angular);
        let grasping = Twist::from_vector(&(absolute_world.to_vector() - (1.0 - a) * difference.to_vector()));
        let pusher = Twist::from_vector(&(absolute_world.to_vector() + a * difference.to_vector()));
        (grasping, pusher)
    }

    /// The pusher's twist relative to F, components in F (^g ẋ_r), produced by joint velocities
    /// `joint_velocities` at `q`: the inverse of [`Ects::arm_twists`]'s relative part.
    pub fn relative_twist(&self, q: &JointVector, joint_velocities: &JointVector) -> Twist {
        let [jg, jp] = self.jacobians(q);
        let grasping = Twist::from_vector(&(jg * self.grasping_arm.joints(joint_velocities)));
        let pusher = Twist::from_vector(&(jp * self.pusher_arm().joints(joint_velocities)));
        let fingertip_world = self.fingertip_world(q);
        let lever = self.pusher_world(q).translation.vector - fingertip_world.translation.vector;
        let linear = pusher.linear - grasping.linear - grasping.angular.cross(&lever);
        let inverse = fingertip_world.rotation.inverse();
        Twist::new(inverse * linear, inverse * (pusher.angular - grasping.angular))
    }

    /// One control step: q̇ for the state `q` that realises `absolute_world` and
    /// `relative_in_fingertip` through eq. 5, within every joint limit over `dt` seconds.
    pub fn step(
        &self,
        q: &JointVector,
        absolute_world: &Twist,
        relative_in_fingertip: &Twist,
        dt: f64,
    ) -> Result<EctsCommand> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::InvalidConfig(format!("ECTS step: dt must be positive and finite, got {dt}")));
        }
        if !q.iter().all(|v| v.is_finite()) || !absolute_world.is_finite() || !relative_in_fingertip.is_finite() {
            return Err(Error::InvalidConfig("ECTS step: joint state and twists must be finite".into()));
        }
        let (g, p) = (self.grasping_arm, self.pusher_arm());
        let (fingertip_world, jg) = self.model.arm(g).tool_pose_and_jacobian(&g.joints(q), &self.fingertip_in_flange);
        let (pusher_world, jp) = self.model.arm(p).tool_pose_and_jacobian(&p.joints(q), &self.pusher_in_flange);
        let (grasping_twist, pusher_twist) =
            self.split(&fingertip_world, &pusher_world, absolute_world, relative_in_fingertip);
        let grasping = solve_arm(&jg, &grasping_twist.to_vector(), &g.joints(q), self.model.arm(g), &self.config);
        let pusher = solve_arm(&jp, &pusher_twist.to_vector(), &p.joints(q), self.model.arm(p), &self.config);
        let mut joint_velocities = JointVector::zeros();
        g.set_joints(&mut joint_velocities, &grasping.joint_velocities);
        p.set_joints(&mut joint_velocities, &pusher.joint_velocities);
        let (scale, limit) = self.limit_scale(q, &joint_velocities, dt);
        Ok(EctsCommand {
            joint_velocities: joint_velocities * scale,
            grasping_twist_world: grasping_twist,
            pusher_twist_world: pusher_twist,
            scale,
            limit,
            min_singular_values: [grasping.min_singular_value, pusher.min_singular_value],
            damping: [grasping.damping, pusher.damping],
        })
    }

    /// The largest factor s ∈ [0, 1] such that s·q̇ respects every velocity limit and keeps every
    /// joint within its position limits over `dt`, and the joint that sets it.
    fn limit_scale(&self, q: &JointVector, joint_velocities: &JointVector, dt: f64) -> (f64, Option<ActiveLimit>) {
        let (lower, upper, vmax) = (self.model.lower_limits(), self.model.upper_limits(), self.model.velocity_limits());
        let mut scale = 1.0;
        let mut limit = None;
        for j in 0..14 {
            let qd = joint_velocities[j];
            let to_upper = ((upper[j] - q[j]) / dt).max(0.0);
            let to_lower = ((lower[j] - q[j]) / dt).min(0.0);
            let (bound, kind) = if qd > 0.0 {
                if vmax[j] <= to_upper { (vmax[j], LimitKind::Velocity) } else { (to_upper, LimitKind::Position) }
            } else {
                if -vmax[j] >= to_lower { (-vmax[j], LimitKind::Velocity) } else { (to_lower, LimitKind::Position) }
            };
            if qd.abs() > bound.abs() {
                // Round down so that s·q̇ never lands beyond the bound by floating-point error.
                let s = ((bound / qd) * (1.0 - 1e-12)).max(0.0);
                if s < scale {
                    scale = s;
                    let arm = if j < JOINTS_PER_ARM { Arm::Left } else { Arm::Right };
                    let name = self.model.arm(arm).joints[j - arm.joint_offset()].name;
                    limit = Some(ActiveLimit { joint: j, name, kind });
                }
            }
        }
        (scale, limit)
    }
}

/// One arm's solution.
struct ArmSolution {
    joint_velocities: ArmJoints,
    min_singular_value: f64,
    damping: f64,
}

/// Damped least squares (damping only below the singular value threshold) plus null-space
/// motion away from joint limits (only for an arm with a non-zero task twist).
fn solve_arm(
    jacobian: &ArmJacobian,
    twist: &Vector6<f64>,
    q: &ArmJoints,
    chain: &ArmChain,
    config: &EctsConfig,
) -> ArmSolution {
    let svd = jacobian.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return ArmSolution {
            joint_velocities: ArmJoints::zeros(),
            min_singular_value: 0.0,
            damping: config.max_damping,
        };
    };
    let sigma = svd.singular_values;
    let min_singular_value = sigma.min();
    let eps = config.singular_value_threshold;
    let damping_sq = if min_singular_value < eps {
        (1.0 - (min_singular_value / eps).powi(2)) * config.max_damping.powi(2)
    } else {
        0.0
    };
    let projected = u.transpose() * twist;
    let weighted = Vector6::from_fn(|i, _| {
        let s = sigma[i];
        let denominator = s * s + damping_sq;
        if denominator > 0.0 { projected[i] * s / denominator } else { 0.0 }
    });
    let task = v_t.transpose() * weighted;
    // Null-space projector I − Vᵣ Vᵣᵀ over the right singular vectors of non-zero singular values.
    let mut projector = SMatrix::<f64, 7, 7>::identity();
    for i in 0..6 {
        if sigma[i] > 1e-9 {
            let row = v_t.row(i);
            projector -= row.transpose() * row;
        }
    }
    let away_from_limits = ArmJoints::from_fn(|i, _| {
        let joint = &chain.joints[i];
        let middle = 0.5 * (joint.upper + joint.lower);
        let half_range = 0.5 * (joint.upper - joint.lower);
        let x = (q[i] - middle) / half_range;
        let excess = ((x.abs() - 0.6) / 0.4).max(0.0);
        -x.signum() * excess * config.null_space_gain
    });
    // An arm told to stand still (e.g. the grasping arm for a = 1) stands still: no self-motion.
    let null_space = if twist.iter().all(|&c| c == 0.0) { ArmJoints::zeros() } else { projector * away_from_limits };
    ArmSolution { joint_velocities: task + null_space, min_singular_value, damping: damping_sq.sqrt() }
}
