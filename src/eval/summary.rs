//! What the runs add up to: per object and mode, the success rate, the median and 95th
//! percentile of the final position and angle errors, and the mean pushes and re-plans; and the
//! success rate at each slip level.

use super::causes::FailureCause;
use super::runs::{Mode, RunRecord};
use crate::record::EstimateCalibration;
use serde::Serialize;
use std::collections::BTreeMap;

/// The figures of a set of runs of one mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeStats {
    /// Runs made.
    pub runs: usize,
    /// Runs whose true grasp reached the goal.
    pub successes: usize,
    /// `successes / runs` (0 when there are no runs).
    pub success_rate: f64,
    /// Runs that could not be made (an error, not a verdict); they count as failures.
    pub errors: usize,
    /// Median final in-plane distance of the true contact to p_d, metres (`None` without runs).
    pub median_position_error_m: Option<f64>,
    /// Its 95th percentile (nearest rank), metres.
    pub p95_position_error_m: Option<f64>,
    /// Median final |α − α_d| of the true grasp, radians.
    pub median_angle_error_rad: Option<f64>,
    /// Its 95th percentile, radians.
    pub p95_angle_error_rad: Option<f64>,
    /// Mean pushes executed.
    pub mean_pushes: Option<f64>,
    /// Mean re-plans.
    pub mean_replans: Option<f64>,
    /// How the runs ended: each verdict (and `error`) with its count.
    pub verdicts: BTreeMap<String, usize>,
    /// Why the failed runs failed ([`FailureCause`] names) with their counts.
    pub failures: BTreeMap<String, usize>,
    /// Runs the loop called reached while the true grasp was not (the target is zero).
    pub false_reached: usize,
    /// Registered estimates compared with the truth, and how many had it inside their
    /// covariance's χ²(3) 99 % bound (summed over the runs).
    pub calibration: EstimateCalibration,
    /// Frames with an object view (over the runs), and the median and 95th percentile of the
    /// fraction of a view's points that showed the robot (the simulator's labels).
    pub robot_points: RobotPointStats,
    /// How far the registered estimates were from the truth, over the runs.
    pub estimate_errors: EstimateErrorStats,
}

/// The registered estimates' errors against the simulator's truth, over a set of runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EstimateErrorStats {
    /// Estimates counted.
    pub estimates: usize,
    /// Median contact error, metres (`None` without estimates) ...
    pub median_m: Option<f64>,
    /// ... and its 95th percentile.
    pub p95_m: Option<f64>,
    /// Median angle error, radians ...
    pub median_rad: Option<f64>,
    /// ... and its 95th percentile.
    pub p95_rad: Option<f64>,
}

/// How much of the robot the object's views kept, over the frames of a set of runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct RobotPointStats {
    /// Frames counted.
    pub frames: usize,
    /// The median frame's fraction of robot points (`None` without frames).
    pub median: Option<f64>,
    /// The 95th percentile's.
    pub p95: Option<f64>,
}

impl ModeStats {
    /// The figures of `runs` (all of one mode).
    pub fn of<'a>(runs: impl IntoIterator<Item = &'a RunRecord>) -> Self {
        let runs: Vec<&RunRecord> = runs.into_iter().collect();
        let outcomes: Vec<_> = runs.iter().filter_map(|r| r.outcome.as_ref().ok()).collect();
        let successes = runs.iter().filter(|r| r.success()).count();
        let finite = |values: Vec<f64>| -> Vec<f64> { values.into_iter().filter(|v| v.is_finite()).collect() };
        let position = finite(outcomes.iter().map(|o| o.position_error_m).collect());
        let angle = finite(outcomes.iter().map(|o| o.angle_error_rad).collect());
        let mut verdicts = BTreeMap::new();
        for run in &runs {
            let verdict = run.outcome.as_ref().map_or("error", |o| o.verdict.as_str());
            *verdicts.entry(verdict.to_string()).or_insert(0) += 1;
        }
        let mut failures = BTreeMap::new();
        for cause in runs.iter().filter_map(|r| FailureCause::of(r)) {
            *failures.entry(cause.as_str().to_string()).or_insert(0) += 1;
        }
        let false_reached = failures.get(FailureCause::FalseReached.as_str()).copied().unwrap_or(0);
        let mean = |values: Vec<f64>| (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64);
        Self {
            runs: runs.len(),
            successes,
            success_rate: if runs.is_empty() { 0.0 } else { successes as f64 / runs.len() as f64 },
            errors: runs.len() - outcomes.len(),
            median_position_error_m: percentile(&position, 0.5),
            p95_position_error_m: percentile(&position, 0.95),
            median_angle_error_rad: percentile(&angle, 0.5),
            p95_angle_error_rad: percentile(&angle, 0.95),
            mean_pushes: mean(outcomes.iter().map(|o| o.pushes_executed as f64).collect()),
            mean_replans: mean(outcomes.iter().map(|o| o.replans as f64).collect()),
            verdicts,
            failures,
            false_reached,
            calibration: EstimateCalibration {
                checked: outcomes.iter().map(|o| o.calibration.checked).sum(),
                covered: outcomes.iter().map(|o| o.calibration.covered).sum(),
            },
            robot_points: {
                let fractions: Vec<f64> = outcomes.iter().flat_map(|o| o.robot_point_fractions.iter().copied()).collect();
                RobotPointStats { frames: fractions.len(), median: percentile(&fractions, 0.5), p95: percentile(&fractions, 0.95) }
            },
            estimate_errors: {
                let position: Vec<f64> = outcomes.iter().flat_map(|o| o.registered_errors_m.iter().copied()).collect();
                let angle: Vec<f64> = outcomes.iter().flat_map(|o| o.registered_errors_rad.iter().copied()).collect();
                EstimateErrorStats {
                    estimates: position.len(),
                    median_m: percentile(&position, 0.5),
                    p95_m: percentile(&position, 0.95),
                    median_rad: percentile(&angle, 0.5),
                    p95_rad: percentile(&angle, 0.95),
                }
            },
        }
    }
}

/// The nearest-rank percentile: the smallest value with at least `q` of the values at or below
/// it (`None` for no values).
pub fn percentile(values: &[f64], q: f64) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted.get(rank.clamp(1, sorted.len().max(1)) - 1).copied()
}

/// One object's figures in both modes.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSummary {
    /// The object's scenario name.
    pub name: String,
    /// Closed loop, then open loop.
    pub modes: [ModeStats; 2],
}

/// The success rates at one slip level, over every object.
#[derive(Debug, Clone, PartialEq)]
pub struct SlipSummary {
    /// The slip level.
    pub slip: f64,
    /// Closed loop, then open loop.
    pub modes: [ModeStats; 2],
}

/// The whole evaluation's figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Every run, closed loop then open loop.
    pub overall: [ModeStats; 2],
    /// Per object, in the evaluation's order.
    pub objects: Vec<ObjectSummary>,
    /// Per slip level, ascending.
    pub slips: Vec<SlipSummary>,
}

impl Summary {
    /// The figures of `runs` over objects `names` (indexed by [`super::RunSpec::object`]) and
    /// slip levels `slips`.
    pub fn of(runs: &[RunRecord], names: &[String], slips: &[f64]) -> Self {
        let of_mode = |keep: &dyn Fn(&RunRecord) -> bool| {
            Mode::BOTH.map(|mode| ModeStats::of(runs.iter().filter(|r| r.spec.mode == mode && keep(r))))
        };
        Self {
            overall: of_mode(&|_| true),
            objects: names
                .iter()
                .enumerate()
                .map(|(i, name)| ObjectSummary { name: name.clone(), modes: of_mode(&|r| r.spec.object == i) })
                .collect(),
            slips: slips.iter().map(|&slip| SlipSummary { slip, modes: of_mode(&|r| r.spec.slip == slip) }).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::RunSpec;
    use crate::record::{SessionOutcome, Verdict};

    fn run(object: usize, slip: f64, mode: Mode, outcome: Result<(bool, f64), &str>) -> RunRecord {
        let spec = RunSpec { object, task: 0, slip, seed: 0, mode, scenario_file: "t.toml".into(), scenario_toml: String::new() };
        let outcome = outcome.map_err(str::to_string).map(|(success, error)| SessionOutcome {
            success,
            seed: 0,
            pushes_executed: 2,
            replans: if mode == Mode::ClosedLoop { 3 } else { 0 },
            position_error_m: error,
            angle_error_rad: error * 10.0,
            estimate_error_m: 0.0,
            estimate_error_rad: 0.0,
            verdict: if success { Verdict::Reached } else { Verdict::MaxPushes },
            calibration: EstimateCalibration { checked: 4, covered: if success { 4 } else { 3 } },
            // Two frames each: none of the robot, and a hundredth of it when the run failed.
            robot_point_fractions: vec![0.0, if success { 0.0 } else { 0.01 }],
            // Two estimates each: a millimetre and a milliradian off, and more when it failed.
            registered_errors_m: vec![0.001, if success { 0.001 } else { 0.005 }],
            registered_errors_rad: vec![0.001, if success { 0.002 } else { 0.02 }],
        });
        RunRecord { spec, outcome, why: None }
    }

    #[test]
    fn counts_rates_and_errors_per_object_mode_and_slip() {
        let runs = [
            run(0, 0.0, Mode::ClosedLoop, Ok((true, 0.004))),
            run(0, 0.3, Mode::ClosedLoop, Ok((true, 0.010))),
            run(0, 0.3, Mode::OpenLoop, Ok((false, 0.050))),
            run(1, 0.0, Mode::ClosedLoop, Err("the lab could not be built")),
            run(1, 0.0, Mode::OpenLoop, Ok((true, 0.002))),
        ];
        let summary = Summary::of(&runs, &["a".into(), "b".into()], &[0.0, 0.3]);
        let [closed, open] = &summary.overall;
        assert_eq!((closed.runs, closed.successes, closed.errors), (3, 2, 1));
        assert_eq!((open.runs, open.successes, open.errors), (2, 1, 0));
        assert!((closed.success_rate - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(closed.median_position_error_m, Some(0.004));
        assert_eq!(closed.p95_position_error_m, Some(0.010));
        assert_eq!(closed.mean_replans, Some(3.0));
        assert_eq!(closed.verdicts.get("error"), Some(&1));
        assert_eq!(closed.verdicts.get("reached"), Some(&2));
        assert_eq!(closed.failures.get("error"), Some(&1));
        assert_eq!(open.failures.get("push_budget"), Some(&1), "{:?}", open.failures);
        assert_eq!((closed.false_reached, open.false_reached), (0, 0));
        // Successes covered 4 of 4 estimates, failures 3 of 4; an error counts none.
        assert_eq!(closed.calibration, EstimateCalibration { checked: 8, covered: 8 });
        assert_eq!(open.calibration, EstimateCalibration { checked: 8, covered: 7 });
        // Closed loop: four frames, all clean; open loop: one of four with robot points.
        assert_eq!(closed.robot_points, RobotPointStats { frames: 4, median: Some(0.0), p95: Some(0.0) });
        assert_eq!(open.robot_points, RobotPointStats { frames: 4, median: Some(0.0), p95: Some(0.01) });
        // Closed loop: four estimates of two successes; open loop: two of a failure, two of a success.
        let expected = |estimates, p95_m, median_rad, p95_rad| EstimateErrorStats { estimates, median_m: Some(0.001), p95_m: Some(p95_m), median_rad: Some(median_rad), p95_rad: Some(p95_rad) };
        assert_eq!(closed.estimate_errors, expected(4, 0.001, 0.001, 0.002));
        assert_eq!(open.estimate_errors, expected(4, 0.005, 0.001, 0.02));
        let a = &summary.objects[0].modes;
        assert_eq!((a[0].successes, a[0].runs, a[1].successes, a[1].runs), (2, 2, 0, 1));
        let slip_03 = &summary.slips[1];
        assert_eq!((slip_03.slip, slip_03.modes[0].runs, slip_03.modes[1].runs), (0.3, 1, 1));
        assert_eq!(summary.slips[0].modes[1].successes, 1);
    }

    #[test]
    fn a_reached_verdict_on_a_grasp_outside_the_test_is_a_false_reached() {
        let mut false_success = run(0, 0.0, Mode::ClosedLoop, Ok((false, 0.03)));
        let mut stalled = run(0, 0.0, Mode::ClosedLoop, Ok((false, 0.05)));
        false_success.outcome.as_mut().unwrap().verdict = Verdict::Reached;
        let outcome = stalled.outcome.as_mut().unwrap();
        (outcome.verdict, outcome.pushes_executed) = (Verdict::NoPlan, 0);
        let stats = ModeStats::of([&false_success, &stalled]);
        assert_eq!(stats.false_reached, 1);
        assert_eq!(stats.failures.get("false_reached"), Some(&1));
        assert_eq!(stats.failures.get("no_plan_at_start"), Some(&1));
    }

    #[test]
    fn nearest_rank_percentiles() {
        let values = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(percentile(&values, 0.5), Some(3.0));
        assert_eq!(percentile(&values, 0.95), Some(5.0));
        assert_eq!(percentile(&values, 0.2), Some(1.0));
        assert_eq!(percentile(&[7.0], 0.95), Some(7.0));
        assert_eq!(percentile(&[], 0.5), None);
    }
}
