//! A progress display on stderr, fed by the session's events like any recorder.

use crate::record::{Recorder, RobotState, SessionInfo, SessionOutcome, StepRecord};
use crate::Result;
use indicatif::{ProgressBar, ProgressStyle};

/// A spinner that shows each cycle's decision.
#[derive(Debug)]
pub(super) struct Progress {
    bar: ProgressBar,
}

impl Progress {
    pub(super) fn new(quiet: bool) -> Self {
        let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new_spinner() };
        bar.set_style(ProgressStyle::with_template("{spinner} {elapsed} {msg}").unwrap_or_else(|_| ProgressStyle::default_spinner()));
        Self { bar }
    }
}

impl Recorder for Progress {
    fn start(&mut self, info: &SessionInfo) -> Result<()> {
        self.bar.set_message(format!("{} (seed {}): observing", info.scenario_name, info.seed));
        Ok(())
    }
    fn robot_state(&mut self, _: &RobotState) -> Result<()> {
        self.bar.tick();
        Ok(())
    }
    fn step(&mut self, record: &StepRecord) -> Result<()> {
        let estimate = record.estimate.as_ref().map_or(String::new(), |e| {
            format!(" estimate ({:+.4}, {:+.4}) m {:+.3} rad", e.grasp.contact[0], e.grasp.contact[1], e.grasp.angle)
        });
        self.bar.set_message(format!("step {}:{estimate}: {}", record.step, record.decision));
        Ok(())
    }
    fn finish(&mut self, outcome: &SessionOutcome) -> Result<()> {
        self.bar.finish_and_clear();
        tracing::info!(verdict = outcome.verdict.as_str(), pushes = outcome.pushes_executed, "session finished");
        Ok(())
    }
}
