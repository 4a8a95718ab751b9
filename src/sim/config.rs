//! The simulator's parameters: the `[sim]` table of a scenario (in-hand slip magnitudes, the seed,
//! contact and surface tolerances, the table) and the grippers' geometry.
//!
//! Deliberate faults (the object leaving the grasp, dropped frames) are not parameters of the
//! physics: they will come from a separate `[faults]` table and act on [`super::World`] from
//! outside its push model.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The `[sim]` table. Error magnitudes are standard deviations of zero-mean Gaussian errors, drawn
/// once per push contact episode (see [`super::World::move_pusher`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Relative translation error of a push: the object slides by t·(1 + e), e ~ N(0, slip²).
    pub slip: f64,
    /// Relative rotation error of a push: the object turns by θ·(1 + e), e ~ N(0, rotation_slip²).
    pub rotation_slip: f64,
    /// Rotation about z̃ induced per metre of translation (standard deviation), rad/m.
    pub coupling_rad_per_m: f64,
    /// Contact translation induced per radian of rotation (RMS length of the in-plane vector),
    /// m/rad.
    pub coupling_m_per_rad: f64,
    /// Coulomb friction coefficient at the push contact ([`super::friction`]): a pusher moving at
    /// more than atan μ from the border's normal slides along it, and the object moves less and
    /// turns. Default 0.3, a rubber fingertip on the shipped objects' plastic and wood; `inf`
    /// never slides.
    pub push_friction: f64,
    /// How far the object's true contact starts from the scenario's grasp, in the sliding plane
    /// ([`super::InitialGraspError`]: a direction drawn from the seed), metres; default 0.
    pub initial_grasp_error_m: f64,
    /// How far the object's true grasp angle starts from the scenario's, either way, degrees;
    /// default 0.
    pub initial_grasp_error_deg: f64,
    /// Seed of the push errors and of the camera noise (`--seed` overrides it).
    pub seed: u64,
    /// The pusher touches the object when closer than this (or penetrating), metres.
    pub contact_tolerance: f64,
    /// Half-thickness of the object's slice along z̃ around the fingertip: after a slide the
    /// contact is put back on the surface found within this distance, and a slide stops where
    /// there is none (the object's border), metres (the planner's ε).
    pub slice_half_thickness: f64,
    /// Height of the table plane in the world frame, metres; `None`: `table_clearance` below the
    /// object's lowest point in the initial grasp.
    pub table_height: Option<f64>,
    /// Gap between the object's lowest point and the table when `table_height` is not given, m.
    pub table_clearance: f64,
    /// The grippers' geometry.
    pub gripper: GripperGeometry,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            slip: 0.15,
            rotation_slip: 0.10,
            coupling_rad_per_m: 0.3,
            coupling_m_per_rad: 0.003,
            push_friction: 0.3,
            initial_grasp_error_m: 0.0,
            initial_grasp_error_deg: 0.0,
            seed: 1,
            contact_tolerance: 1e-4,
            slice_half_thickness: 0.008,
            table_height: None,
            table_clearance: 0.04,
            gripper: GripperGeometry::default(),
        }
    }
}

impl SimConfig {
    /// The same configuration with every push error zero and a push contact that never slides
    /// (the object follows the pusher exactly).
    pub fn exact() -> Self {
        Self {
            slip: 0.0,
            rotation_slip: 0.0,
            coupling_rad_per_m: 0.0,
            coupling_m_per_rad: 0.0,
            push_friction: f64::INFINITY,
            ..Self::default()
        }
    }

    /// Checks that every value is usable.
    pub fn validate(&self) -> Result<()> {
        let non_negative = [
            ("slip", self.slip),
            ("rotation_slip", self.rotation_slip),
            ("coupling_rad_per_m", self.coupling_rad_per_m),
            ("coupling_m_per_rad", self.coupling_m_per_rad),
            ("contact_tolerance", self.contact_tolerance),
            ("table_clearance", self.table_clearance),
            ("initial_grasp_error_m", self.initial_grasp_error_m),
            ("initial_grasp_error_deg", self.initial_grasp_error_deg),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidConfig(format!("sim.{name} = {value} must be finite and >= 0")));
            }
        }
        if !(self.push_friction >= 0.0) {
            return Err(Error::InvalidConfig(format!("sim.push_friction = {} must be >= 0 (inf: never slides)", self.push_friction)));
        }
        if !(self.slice_half_thickness.is_finite() && self.slice_half_thickness > 0.0) {
            return Err(Error::InvalidConfig(format!(
                "sim.slice_half_thickness = {} must be positive",
                self.slice_half_thickness
            )));
        }
        if let Some(height) = self.table_height.filter(|h| !h.is_finite()) {
            return Err(Error::InvalidConfig(format!("sim.table_height = {height} must be finite")));
        }
        self.gripper.validate()
    }

    /// The size of the object's initial grasp error.
    pub fn initial_grasp_error(&self) -> super::InitialGraspError {
        super::InitialGraspError { translation_m: self.initial_grasp_error_m, rotation_deg: self.initial_grasp_error_deg }
    }
}

/// Box sizes of the grippers (full extents, metres), in the fingertip frames: x along the finger
/// towards the gripper base, y across the finger, z along the closing axis. Defaults are the
/// YuMi's (`data/README.md`: finger 10.9 × 21.2 × 52.2 mm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GripperGeometry {
    /// One finger: [length along x, width along y, thickness along z].
    pub finger_size: [f64; 3],
    /// How far the finger extends beyond its contact point, away from the base (along −x).
    pub finger_tip_overhang: f64,
    /// The gripper body behind the fingers: [depth along x, width along y, width along z].
    pub base_size: [f64; 3],
    /// The pusher's closed fingers where they touch the object: a box at the pusher's fingertip
    /// frame, from its tip face (x = 0) towards the base: [length along x, y, z].
    pub pusher_tip_size: [f64; 3],
}

impl Default for GripperGeometry {
    fn default() -> Self {
        Self {
            finger_size: [0.0522, 0.0212, 0.0109],
            finger_tip_overhang: 0.005,
            base_size: [0.08, 0.035, 0.07],
            pusher_tip_size: [0.020, 0.011, 0.022],
        }
    }
}

impl GripperGeometry {
    /// Checks that every size is positive.
    pub fn validate(&self) -> Result<()> {
        let sizes = self.finger_size.iter().chain(&self.base_size).chain(&self.pusher_tip_size);
        if sizes.into_iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(Error::InvalidConfig(format!("sim.gripper sizes must be positive: {self:?}")));
        }
        if !(self.finger_tip_overhang.is_finite() && self.finger_tip_overhang >= 0.0) {
            return Err(Error::InvalidConfig("sim.gripper.finger_tip_overhang must be >= 0".into()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sim_table_uses_issue_defaults_and_refuses_unknown_keys() {
        let config: SimConfig = toml::from_str("seed = 7").unwrap();
        assert_eq!(config.seed, 7);
        assert_eq!((config.slip, config.rotation_slip), (0.15, 0.10));
        assert_eq!((config.coupling_rad_per_m, config.coupling_m_per_rad), (0.3, 0.003));
        assert!(toml::from_str::<SimConfig>("slipp = 0.1").is_err());
        let negative: SimConfig = toml::from_str("slip = -0.1").unwrap();
        assert!(negative.validate().is_err());
        assert_eq!(config.push_friction, 0.3);
        let frictionless: SimConfig = toml::from_str("push_friction = inf").unwrap();
        assert_eq!(frictionless.push_friction, f64::INFINITY);
        assert!(frictionless.validate().is_ok());
        assert!(toml::from_str::<SimConfig>("push_friction = nan").unwrap().validate().is_err());
        assert!(SimConfig::default().validate().is_ok());
    }
}
