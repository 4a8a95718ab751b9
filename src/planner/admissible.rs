//! The caller's say on a push: the planner knows no robot, but its caller does (the pushing
//! arm's reach, push points found unreachable before). Section III-E prefers push points that
//! are "easier to reach"; this predicate makes reach a rule of the search, so an unreachable push
//! is a rejected edge with its reason rather than a failure discovered after planning.

use super::{PushMotion, PushPoint};
use crate::geometry::{PlanarGrasp, SlidingPlane};

/// A push the planner is about to accept.
#[derive(Debug, Clone, Copy)]
pub struct CandidatePush<'a> {
    /// The sliding-plane frame the push is expressed in.
    pub plane: &'a SlidingPlane,
    /// The planned grasp before the push (the object has slid and turned in the hand by then).
    pub before: PlanarGrasp,
    /// Where and along which direction the pusher pushes.
    pub point: &'a PushPoint,
    /// What the push does to the grasp.
    pub motion: PushMotion,
}

/// Whether the caller can execute a push: `Ok(())`, or the reason it cannot.
pub trait PushAdmissibility {
    /// Checks one push.
    fn check(&self, push: &CandidatePush<'_>) -> Result<(), String>;
}

impl<F: Fn(&CandidatePush<'_>) -> Result<(), String>> PushAdmissibility for F {
    fn check(&self, push: &CandidatePush<'_>) -> Result<(), String> {
        self(push)
    }
}
