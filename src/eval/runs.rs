//! The evaluation's runs: every task of every object at every slip level and seed, closed loop
//! and open loop, run in parallel, each a simulated session like `inhand run`.

use crate::record::{LastDecision, Recorders, SessionOutcome, Verdict};
use crate::scenario::Scenario;
use crate::session::{run_simulated, SimulatedRun};
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Closed loop (the project's loop) or open loop (the paper's experiments).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Mode {
    /// Re-plan from every new estimate.
    ClosedLoop,
    /// Execute the first plan without feedback.
    OpenLoop,
}

impl Mode {
    /// Both, in the order the reports show them.
    pub const BOTH: [Mode; 2] = [Mode::ClosedLoop, Mode::OpenLoop];

    /// The name in files: `closed_loop` or `open_loop`.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::ClosedLoop => "closed_loop",
            Mode::OpenLoop => "open_loop",
        }
    }

    /// The name in tables.
    pub fn label(self) -> &'static str {
        match self {
            Mode::ClosedLoop => "closed loop",
            Mode::OpenLoop => "open loop",
        }
    }
}

/// One run to make.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Index of the object in the evaluation.
    pub object: usize,
    /// The task's index among the object's tasks.
    pub task: usize,
    /// The slip level (`[sim] slip` and `rotation_slip`).
    pub slip: f64,
    /// The session's seed.
    pub seed: u64,
    /// Closed or open loop.
    pub mode: Mode,
    /// The task's scenario file (written before the runs start).
    pub scenario_file: PathBuf,
    /// Its text.
    pub scenario_toml: String,
}

/// A run made.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// What was run.
    pub spec: RunSpec,
    /// How the session ended, or why it could not run.
    pub outcome: Result<SessionOutcome, String>,
    /// Why a session that ended otherwise than `reached` ended so: its last decision (for a
    /// `no_plan`, the planner's explanation or the loop's own reason).
    pub why: Option<String>,
}

impl RunRecord {
    /// Whether the true grasp reached the goal.
    pub fn success(&self) -> bool {
        self.outcome.as_ref().is_ok_and(|o| o.success)
    }
}

/// Runs every spec on `pool`, telling `on_done` about each run as it ends. Once
/// `interrupted` is set, runs not yet started and runs it stopped are left out of the result;
/// the result keeps the specs' order.
pub fn run_all(
    specs: &[RunSpec],
    max_pushes: usize,
    pool: &rayon::ThreadPool,
    interrupted: &Arc<AtomicBool>,
    on_done: &(dyn Fn(&RunRecord) + Sync),
) -> Vec<RunRecord> {
    pool.install(|| {
        specs
            .par_iter()
            .with_max_len(1)
            .filter_map(|spec| {
                if interrupted.load(Ordering::SeqCst) {
                    return None;
                }
                let (outcome, why) = run_one(spec, max_pushes, interrupted);
                if outcome.is_err() && interrupted.load(Ordering::SeqCst) {
                    return None; // stopped part-way: not a run
                }
                let record = RunRecord { spec: spec.clone(), outcome, why };
                on_done(&record);
                Some(record)
            })
            .collect()
    })
}

/// One session, and its last decision when it did not end `reached`; a panic inside it (a bug)
/// is reported as this run's error, not the end of the evaluation.
fn run_one(spec: &RunSpec, max_pushes: usize, interrupted: &Arc<AtomicBool>) -> (Result<SessionOutcome, String>, Option<String>) {
    let last = LastDecision::new();
    let decision = last.handle();
    let outcome = session_outcome(spec, max_pushes, interrupted, last);
    let why = outcome.as_ref().is_ok_and(|o| o.verdict != Verdict::Reached).then(|| decision.borrow().clone());
    (outcome, why)
}

fn session_outcome(spec: &RunSpec, max_pushes: usize, interrupted: &Arc<AtomicBool>, last: LastDecision) -> Result<SessionOutcome, String> {
    let attempt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let scenario = Scenario::parse(&spec.scenario_toml, &spec.scenario_file)?;
        let run = SimulatedRun {
            scenario_toml: spec.scenario_toml.clone(),
            seed: spec.seed,
            open_loop: spec.mode == Mode::OpenLoop,
            max_pushes,
            interrupted: Some(interrupted.clone()),
        };
        let mut recorders = Recorders::none();
        recorders.push(Box::new(last));
        run_simulated(&scenario, &run, &mut recorders)
    }));
    match attempt {
        Ok(Ok(outcome)) => Ok(outcome),
        Ok(Err(e)) => Err(e.to_string()),
        Err(panic) => Err(format!(
            "the session panicked: {}",
            panic.downcast_ref::<String>().map(String::as_str).or(panic.downcast_ref::<&str>().copied()).unwrap_or("?")
        )),
    }
}
