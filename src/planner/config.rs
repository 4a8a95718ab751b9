//! The planner's parameters: the paper's ε, δ, η, r_Δ, t_Δ, max_it, and the finger model.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Parameters of Algorithms 1-3. Defaults are the paper's values (section V) and the YuMi
/// finger (`data/yumi`: the coarse finger mesh is 10.9 × 21.2 × 52.2 mm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// ε: half-thickness of the sliding area P_s around the plane π (eq. 1), metres.
    pub epsilon: f64,
    /// δ: radius of the goal area A_d (eq. 2), metres.
    pub delta: f64,
    /// η: translational push tolerance, |n⊥·d| / (‖n⊥‖‖d‖) ≤ η (section III-E).
    pub eta: f64,
    /// The looser tolerance of rotational pushes (section III-E-2), same measure as η: of the push
    /// direction and of the push point's arc against the border's normal
    /// ([`super::PlanningContext::rotation_push_points`]).
    pub eta_rotation: f64,
    /// r_Δ: angle resolution, radians.
    pub r_delta: f64,
    /// t_Δ: sliding distance of one translation step, metres.
    pub t_delta: f64,
    /// max_it of Algorithm 3 (and the longest run of t_Δ steps one push of the lattice search
    /// makes).
    pub max_iterations: usize,
    /// Configurations the lattice search may expand when the greedy Algorithm 3 fails (0: no
    /// lattice search, the paper's planner alone).
    pub max_graph_expansions: usize,
    /// The initial contact p̃0 is refused when no cloud point lies this close to it, metres.
    pub max_contact_distance: f64,
    /// Finger body length from the contact towards the gripper base, metres (section III-F).
    pub finger_length: f64,
    /// Finger body width in the sliding plane, metres.
    pub finger_width: f64,
    /// Push points closer than this to the grasping gripper (its finger and body, in the plane)
    /// are invalid (section III-E), metres.
    pub gripper_clearance: f64,
    /// Unit vector in the object frame towards the pushing arm; push points on the side facing
    /// it are preferred (section III-E). `None`: no preference.
    pub pusher_side: Option<[f64; 3]>,
    /// Cell size of the planar maps of the slice and the object's footprint, metres (coarsened
    /// automatically for sparse clouds).
    pub grid_resolution: f64,
    /// How far beyond the object's top surface (into the object, along z̃) the pusher's tip meets
    /// a face that is known only from the footprint's border (no face points with normals seen
    /// there, as from a camera above a thin tool), metres. The top surface seen at that border
    /// is where the face starts, but nothing says how far it goes on: a push at the top's own
    /// height only grazes its edge, a tip face a few millimetres beyond it meets the face
    /// whatever the object's thickness.
    pub footprint_push_depth: f64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            epsilon: 0.008,
            delta: 0.02,
            eta: 0.06,
            eta_rotation: 0.5,
            r_delta: 0.17,
            t_delta: 0.01,
            max_iterations: 100,
            max_graph_expansions: 10_000,
            max_contact_distance: 0.05,
            finger_length: 0.0522,
            finger_width: 0.0212,
            gripper_clearance: 0.015,
            pusher_side: None,
            grid_resolution: 0.002,
            footprint_push_depth: 0.004,
        }
    }
}

impl PlannerConfig {
    /// Checks that every parameter is in its meaningful range.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("epsilon", self.epsilon),
            ("delta", self.delta),
            ("r_delta", self.r_delta),
            ("t_delta", self.t_delta),
            ("max_contact_distance", self.max_contact_distance),
            ("finger_length", self.finger_length),
            ("finger_width", self.finger_width),
            ("grid_resolution", self.grid_resolution),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidConfig(format!("planner.{name} = {value} must be positive")));
            }
        }
        for (name, value) in [("eta", self.eta), ("eta_rotation", self.eta_rotation)] {
            if !(value.is_finite() && (0.0..=1.0).contains(&value)) {
                return Err(Error::InvalidConfig(format!("planner.{name} = {value} must be in [0, 1]")));
            }
        }
        for (name, value) in [("gripper_clearance", self.gripper_clearance), ("footprint_push_depth", self.footprint_push_depth)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidConfig(format!("planner.{name} = {value} must be ≥ 0")));
            }
        }
        if self.r_delta > std::f64::consts::PI {
            return Err(Error::InvalidConfig("planner.r_delta must be at most π".into()));
        }
        if self.max_iterations == 0 {
            return Err(Error::InvalidConfig("planner.max_iterations must be at least 1".into()));
        }
        if let Some(side) = self.pusher_side {
            if !side.iter().all(|c| c.is_finite()) {
                return Err(Error::InvalidConfig("planner.pusher_side must be finite".into()));
            }
        }
        Ok(())
    }
}
