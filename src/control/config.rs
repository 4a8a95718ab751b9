//! The robot's configuration, the `[robot]` table of a scenario file.

use super::arm::{Arm, JointVector};
use super::ects::EctsConfig;
use super::primitive::PushConfig;
use super::yumi::{DualArmModel, default_grasp_configuration};
use crate::{Error, Result};
use serde::Deserialize;

/// Which arm grasps, where the robot starts and how it moves. Every field has a default, so an
/// empty `[robot]` table is the YuMi of the paper's figures:
///
/// ```toml
/// [robot]
/// grasping_arm = "left"        # default "left"; the other arm pushes
/// # initial_joints = [ ... 14 values, rad: left 1,2,7,3,4,5,6 then right ... ]
/// #                            # default: yumi::default_grasp_configuration()
/// coordination = 1.0           # a of eq. 5 (default 1: only the pusher moves)
/// control_period = 0.004       # s, one DualArm step (default 4 ms, YuMi EGM rate)
/// [robot.ects]
/// singular_value_threshold = 0.03   # see EctsConfig (damping, null space)
/// [robot.push]
/// approach_distance = 0.03     # see PushConfig for all fields and defaults
/// ```
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// The arm that holds the object (default left); the other one pushes.
    pub grasping_arm: Arm,
    /// The 14 initial joint positions, rad ([`JointVector`] order); None = the default grasp
    /// configuration.
    pub initial_joints: Option<[f64; 14]>,
    /// a ∈ [0, 1] of eq. 5 (default 1: only the pusher moves, as in the paper's experiments;
    /// 0: only the grasping arm moves).
    pub coordination: f64,
    /// Duration of one control step, seconds (default 0.004).
    pub control_period: f64,
    /// ECTS solver parameters (damping, null space); its `coordination` is set from
    /// `coordination` above by [`RobotConfig::ects_config`].
    pub ects: EctsConfig,
    /// Push primitive parameters (section IV-B).
    pub push: PushConfig,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            grasping_arm: Arm::Left,
            initial_joints: None,
            coordination: 1.0,
            control_period: 0.004,
            ects: EctsConfig::default(),
            push: PushConfig::default(),
        }
    }
}

impl RobotConfig {
    /// The initial joint positions: `initial_joints` or the default grasp configuration.
    pub fn initial_joint_positions(&self) -> JointVector {
        match self.initial_joints {
            Some(q) => JointVector::from_column_slice(&q),
            None => default_grasp_configuration(),
        }
    }

    /// The ECTS parameters with the coordination a of this configuration.
    pub fn ects_config(&self) -> EctsConfig {
        EctsConfig { coordination: self.coordination, ..self.ects }
    }

    /// Checks every range: ECTS and push parameters, a positive control period, and initial
    /// joints within the YuMi's limits.
    pub fn validate(&self) -> Result<()> {
        self.ects_config().validate()?;
        self.push.validate()?;
        if !(self.control_period > 0.0 && self.control_period.is_finite()) {
            return Err(Error::InvalidConfig(format!(
                "robot.control_period must be positive, got {}",
                self.control_period
            )));
        }
        let q = self.initial_joint_positions();
        if !DualArmModel::yumi().within_limits(&q) {
            return Err(Error::InvalidConfig("robot.initial_joints: outside the YuMi joint limits".into()));
        }
        Ok(())
    }
}
