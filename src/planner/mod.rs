//! The in-hand path planner of section III: from a point cloud P of the object, an initial grasp
//! c0 = <p0, α0> and a desired grasp cd, the rotations R, translations T and push points P_cr,
//! P_ct of Algorithm 3, and the executable push list of section III-G.
//!
//! | file | paper |
//! |---|---|
//! | `grid`, `index` | the kept index of a model per closing axis: cells, footprint, border lines |
//! | `surface` | III-E: the surface a pusher meets at a border cell (normal, height) |
//! | [`slice`] | eq. 1 (P_s), eq. 2 (A_d, P_d), the regrasp test, the slice at one contact |
//! | `push` | III-E: push feasibility with η, translational and rotational push points |
//! | [`finger`] | III-F: the finger body, its collisions, the swept sector of a rotation |
//! | `reconfigure` | Algorithms 1 and 2 |
//! | `path` | Algorithm 3 (greedy) |
//! | `search` | the lattice search when the greedy fails (complete at t_Δ and r_Δ) |
//! | `continuation` | a closed loop's previous plan, re-anchored on the new estimate and checked again |
//! | `explain` | why no plan: each candidate at the end of the search and the rule that rejected it |
//! | `admissible` | the caller's predicate on a push (the pushing arm's reach) |
//! | `observed` | what the camera saw of the space around a partial view (III-D's unseen space) |
//! | `spacing` | the cell size from how densely the cloud samples its surface |
//! | `plan` | the [`Planner`] that keeps its indices between plans, and [`in_hand_path`] |
//! | `merge` | III-G: merging into N ≤ 2K − 1 pushes |
//!
//! Signs follow the DESIGN conventions: T and R are the **fingertip's** motion on the object in
//! the sliding-plane frame; a push's direction is the pusher's motion relative to the grasping
//! gripper (−d for a translation along d).

mod admissible;
mod cell_normals;
mod config;
mod context;
mod continuation;
mod explain;
pub mod finger;
mod grid;
mod index;
mod merge;
mod observed;
mod path;
mod plan;
mod push;
mod reconfigure;
mod search;
pub mod slice;
mod spacing;
mod surface;

pub use admissible::{CandidatePush, PushAdmissibility};
pub use config::PlannerConfig;
pub use context::PlanningContext;
pub use continuation::Continuation;
pub use observed::ObservedSpace;
pub use explain::{CandidateMotion, Explanation, RejectedCandidate, Rejection, Rule, RuleCounts, SearchKind};
pub use plan::{in_hand_path, IndexCounters, Planner};
pub use push::PushPoint;

use crate::cloud::PointCloud;
use crate::geometry::{ObjectGrasp, PlanarGrasp, SlidingPlane, Tolerance};
use crate::{Error, Result};
use nalgebra::{Point3, Vector2, Vector3};

/// How much of the object the cloud shows, which decides what "no data here" means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Coverage {
    /// The whole surface (a mesh): where there is no point there is no object.
    Full,
    /// A partial view (a depth frame): where there is no point nothing is known, and the planner
    /// assumes the plane free of obstacles (section III-D).
    Partial,
}

/// The desired contact p_d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GoalContact {
    /// p_d − p0 in the sliding plane (x, y), metres.
    Offset(Vector2<f64>),
    /// p̃_d in the object frame, metres; it may lie off the plane (the regrasp case).
    Contact(Point3<f64>),
}

/// The desired grasp cd = <p_d, α_d>.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    /// p_d.
    pub contact: GoalContact,
    /// α_d, radians.
    pub angle: f64,
}

/// One planning task on a cloud, planned by [`in_hand_path`] (a planner that keeps nothing).
#[derive(Clone, Copy)]
pub struct PlanRequest<'a> {
    /// P, in the object frame.
    pub cloud: &'a PointCloud,
    /// Whether P is the whole object or a partial view.
    pub coverage: Coverage,
    /// c0, with p̃0 and z̃ in the object frame.
    pub initial: ObjectGrasp,
    /// cd.
    pub goal: Goal,
    /// The caller's say on each push (the pushing arm's reach); `None` admits every push.
    pub admissibility: Option<&'a dyn PushAdmissibility>,
}

impl std::fmt::Debug for PlanRequest<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlanRequest")
            .field("points", &self.cloud.len())
            .field("coverage", &self.coverage)
            .field("initial", &self.initial)
            .field("goal", &self.goal)
            .finish_non_exhaustive()
    }
}

impl<'a> PlanRequest<'a> {
    /// The task part of the request.
    pub fn task(&self) -> PlanTask<'a> {
        PlanTask { initial: self.initial, goal: self.goal, tolerance: None, pusher_side: None, admissibility: self.admissibility }
    }
}

/// One planning task for a [`Planner`] (which holds the cloud).
#[derive(Clone, Copy)]
pub struct PlanTask<'a> {
    /// c0, with p̃0 and z̃ in the object frame.
    pub initial: ObjectGrasp,
    /// cd.
    pub goal: Goal,
    /// The reached test the plan must pass; `None`: δ and r_Δ / 2 of the configuration. The loop
    /// passes its own, reduced by the estimate's uncertainty, so that a plan ends where the loop
    /// will call the grasp reached.
    pub tolerance: Option<Tolerance>,
    /// Unit vector in the object frame towards the pushing arm (overrides the configuration's).
    pub pusher_side: Option<[f64; 3]>,
    /// The caller's say on each push; `None` admits every push.
    pub admissibility: Option<&'a dyn PushAdmissibility>,
}

impl std::fmt::Debug for PlanTask<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlanTask")
            .field("initial", &self.initial)
            .field("goal", &self.goal)
            .field("tolerance", &self.tolerance)
            .field("admissibility", &self.admissibility.is_some())
            .finish_non_exhaustive()
    }
}

impl PlanTask<'_> {
    fn validate(&self) -> Result<()> {
        if !self.initial.angle.is_finite() {
            return Err(Error::InvalidGrasp("the initial angle is not finite".into()));
        }
        let finite = match self.goal.contact {
            GoalContact::Offset(v) => v.iter().all(|c| c.is_finite()),
            GoalContact::Contact(p) => p.iter().all(|c| c.is_finite()),
        };
        if !finite || !self.goal.angle.is_finite() {
            return Err(Error::InvalidGoal("the desired contact or angle is not finite".into()));
        }
        if let Some(t) = self.tolerance {
            if !(t.position.is_finite() && t.position >= 0.0 && t.angle.is_finite() && t.angle >= 0.0) {
                return Err(Error::InvalidConfig(format!("the plan's tolerance {t:?} must be finite and ≥ 0")));
            }
        }
        Ok(())
    }
}

/// The motion a push produces, as the fingertip's motion on the object (sliding-plane frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PushMotion {
    /// A rotation r of the finger about z̃ at the contact, radians.
    Rotation(f64),
    /// A translation t of the contact, metres.
    Translation(Vector2<f64>),
}

/// One executable push.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// What the push does to the grasp.
    pub motion: PushMotion,
    /// Where and along which direction the pusher pushes.
    pub point: PushPoint,
    /// The planned grasp before this push.
    pub before: PlanarGrasp,
}

impl Push {
    /// The pusher's unit motion relative to the grasping gripper, in object axes.
    pub fn direction_object(&self, plane: &SlidingPlane) -> Vector3<f64> {
        plane.direction_to_object(&self.point.direction_plane)
    }
}

/// The in-hand manipulation solution of section III-G.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The sliding-plane frame at p̃0 in which every 2-D value is expressed.
    pub plane: SlidingPlane,
    /// c0 (contact at the origin).
    pub initial: PlanarGrasp,
    /// cd.
    pub goal: PlanarGrasp,
    /// T = t⁰ … t^{K−1}.
    pub translations: Vec<Vector2<f64>>,
    /// R = r⁰ … r^K (zeros kept).
    pub rotations: Vec<f64>,
    /// P_ct, one per translation.
    pub translation_pushes: Vec<PushPoint>,
    /// P_cr, one per rotation (`None` for a zero rotation).
    pub rotation_pushes: Vec<Option<PushPoint>>,
    /// The merged executable pushes, in order.
    pub pushes: Vec<Push>,
    /// The grasp the plan ends at.
    pub final_grasp: PlanarGrasp,
    /// Iterations of Algorithm 3's loop, or configurations the lattice search kept.
    pub iterations: usize,
    /// Which search produced the plan.
    pub search: SearchKind,
}

/// The sequences T, R, P_ct, P_cr as a search builds them (R has one more entry than T).
#[derive(Debug, Clone, Default)]
struct Sequences {
    translations: Vec<Vector2<f64>>,
    rotations: Vec<f64>,
    translation_pushes: Vec<PushPoint>,
    rotation_pushes: Vec<Option<PushPoint>>,
    iterations: usize,
}

impl Sequences {
    /// Where T and R take `initial`.
    fn end(&self, initial: &PlanarGrasp) -> PlanarGrasp {
        PlanarGrasp::new(
            initial.contact + self.translations.iter().sum::<Vector2<f64>>(),
            initial.angle + self.rotations.iter().sum::<f64>(),
        )
    }
}
