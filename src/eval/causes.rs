//! Why a run failed, from its verdict and what it did before: the breakdown `summary.md` gives so
//! that a change's effect on each failure mode can be read off.

use super::runs::RunRecord;
use crate::record::Verdict;

/// The cause of a failed run (the true grasp did not reach the goal), or of a false success.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum FailureCause {
    /// The loop said `reached` while the true grasp was outside the reached test.
    FalseReached,
    /// No plan before any push: on the first view and every look from another view.
    NoPlanAtStart,
    /// No plan part-way, after at least one push (on the fused views and every look).
    NoPlanPartWay,
    /// The registration was not trusted in a row of looks (`perception_failed`).
    Registration,
    /// The estimate left the object (`object_lost`).
    ObjectLost,
    /// The push budget ran out (`max_pushes`: overshoot and correction, or slip outpacing the loop).
    PushBudget,
    /// The goal needs a regrasp.
    RegraspNeeded,
    /// The run could not be made (an error, not a verdict).
    Error,
}

impl FailureCause {
    /// The name in tables and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            FailureCause::FalseReached => "false_reached",
            FailureCause::NoPlanAtStart => "no_plan_at_start",
            FailureCause::NoPlanPartWay => "no_plan_part_way",
            FailureCause::Registration => "registration",
            FailureCause::ObjectLost => "object_lost",
            FailureCause::PushBudget => "push_budget",
            FailureCause::RegraspNeeded => "regrasp_needed",
            FailureCause::Error => "error",
        }
    }

    /// Why `run` failed; `None` for a success.
    pub fn of(run: &RunRecord) -> Option<Self> {
        let Ok(outcome) = &run.outcome else { return Some(FailureCause::Error) };
        if outcome.success {
            return None;
        }
        Some(match outcome.verdict {
            Verdict::Reached => FailureCause::FalseReached,
            Verdict::NoPlan if outcome.pushes_executed == 0 => FailureCause::NoPlanAtStart,
            Verdict::NoPlan => FailureCause::NoPlanPartWay,
            Verdict::PerceptionFailed => FailureCause::Registration,
            Verdict::ObjectLost => FailureCause::ObjectLost,
            Verdict::MaxPushes => FailureCause::PushBudget,
            Verdict::RegraspNeeded => FailureCause::RegraspNeeded,
        })
    }
}
