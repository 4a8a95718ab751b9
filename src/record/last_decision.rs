//! A recorder that keeps only the last step's decision: why a session ended the way it did
//! (`inhand run` prints it as `why:`, `inhand eval` writes it into `runs.json`).

use super::{Recorder, StepRecord};
use crate::Result;
use std::cell::RefCell;
use std::rc::Rc;

/// Keeps the decision of the last [`Recorder::step`]; read it through [`Self::handle`] once the
/// recorder has been handed to the session.
#[derive(Debug, Default)]
pub struct LastDecision(Rc<RefCell<String>>);

impl LastDecision {
    /// A recorder that has seen no step yet (its decision is empty).
    pub fn new() -> Self {
        Self::default()
    }

    /// The decision as the session goes on.
    pub fn handle(&self) -> Rc<RefCell<String>> {
        self.0.clone()
    }
}

impl Recorder for LastDecision {
    fn step(&mut self, record: &StepRecord) -> Result<()> {
        self.0.replace(record.decision.clone());
        Ok(())
    }
}
