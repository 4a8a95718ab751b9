//! Why a run failed, from its verdict, what it did before and its last decision: the breakdown
//! `summary.md` gives so that a change's effect on each failure mode can be read off.

use super::runs::RunRecord;
use crate::record::Verdict;
use crate::session::{MISSED_CONTACTS, UNREACHABLE_PUSHES};

/// The cause of a failed run (the true grasp did not reach the goal), or of a false success.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum FailureCause {
    /// The loop said `reached` while the true grasp was outside the reached test.
    FalseReached,
    /// No plan before any push: on the first view and every look from another view.
    NoPlanAtStart,
    /// No plan part-way, after at least one push (on the fused views and every look).
    NoPlanPartWay,
    /// The pushing arm reached none of the push points planned one after the other.
    UnreachablePush,
    /// The guarded approach found no object in several pushes in a row (the pusher is not where
    /// the model says the border is).
    MissedContact,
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
            FailureCause::UnreachablePush => "unreachable_push",
            FailureCause::MissedContact => "missed_contact",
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
        Self::of_outcome(outcome.success, outcome.verdict, outcome.pushes_executed, run.why.as_deref().unwrap_or(""))
    }

    /// Why a run that ended with `verdict` after `pushes_executed` pushes, its last decision
    /// `why`, failed (`runs.json` has these fields); `None` for a success.
    pub fn of_outcome(success: bool, verdict: Verdict, pushes_executed: usize, why: &str) -> Option<Self> {
        if success {
            return None;
        }
        Some(match verdict {
            Verdict::Reached => FailureCause::FalseReached,
            Verdict::NoPlan if why.starts_with(UNREACHABLE_PUSHES) => FailureCause::UnreachablePush,
            Verdict::NoPlan if why.starts_with(MISSED_CONTACTS) => FailureCause::MissedContact,
            Verdict::NoPlan if pushes_executed == 0 => FailureCause::NoPlanAtStart,
            Verdict::NoPlan => FailureCause::NoPlanPartWay,
            Verdict::PerceptionFailed => FailureCause::Registration,
            Verdict::ObjectLost => FailureCause::ObjectLost,
            Verdict::MaxPushes => FailureCause::PushBudget,
            Verdict::RegraspNeeded => FailureCause::RegraspNeeded,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{Mode, RunSpec};
    use crate::record::{EstimateCalibration, SessionOutcome};

    fn failed(verdict: Verdict, pushes: usize, why: &str) -> RunRecord {
        let spec = RunSpec { object: 0, task: 0, slip: 0.0, seed: 0, mode: Mode::ClosedLoop, scenario_file: "t.toml".into(), scenario_toml: String::new() };
        let outcome = SessionOutcome {
            success: false,
            seed: 0,
            pushes_executed: pushes,
            replans: 1,
            position_error_m: 0.03,
            angle_error_rad: 0.0,
            estimate_error_m: 0.0,
            estimate_error_rad: 0.0,
            verdict,
            calibration: EstimateCalibration::default(),
            robot_point_fractions: Vec::new(),
            registered_errors_m: Vec::new(),
            registered_errors_rad: Vec::new(),
        };
        RunRecord { spec, outcome: Ok(outcome), why: Some(why.to_string()) }
    }

    #[test]
    fn a_no_plan_is_told_apart_by_its_last_decision() {
        let cause = |verdict, pushes, why| FailureCause::of(&failed(verdict, pushes, why));
        let planner = "no_plan: graph search exhausted after 12 configurations; closest configuration (0.0000, 0.0000) m, 0.100 rad";
        assert_eq!(cause(Verdict::NoPlan, 0, planner), Some(FailureCause::NoPlanAtStart));
        assert_eq!(cause(Verdict::NoPlan, 2, planner), Some(FailureCause::NoPlanPartWay));
        let unreachable = format!("{UNREACHABLE_PUSHES} the 3 push points planned in turn");
        assert_eq!(cause(Verdict::NoPlan, 1, &unreachable), Some(FailureCause::UnreachablePush));
        let missed = format!("{MISSED_CONTACTS} in 3 pushes in a row");
        assert_eq!(cause(Verdict::NoPlan, 3, &missed), Some(FailureCause::MissedContact));
        assert_eq!(cause(Verdict::MaxPushes, 10, "push"), Some(FailureCause::PushBudget));
    }
}
