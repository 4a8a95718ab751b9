//! The loop's planner, kept for the whole session: a [`Planner`] on the planning model (the known
//! mesh, or the fused model updated view by view), so that re-plans read structures built once.
//! `run` and `replay` both plan through it, so the two cannot drift apart.

use super::estimator::GraspEstimator;
use super::{PlanningModel, SessionConfig};
use crate::planner::{Coverage, Planner, PlannerConfig};
use crate::{Error, Result};

/// The planner of a session and the model it plans on.
#[derive(Debug)]
pub(super) struct LoopPlanning {
    model: PlanningModel,
    config: PlannerConfig,
    planner: Option<Planner>,
}

impl LoopPlanning {
    /// Plans on `model` with the loop's planner settings ([`super::loop_planner`]).
    pub(super) fn new(config: &SessionConfig, planner: &PlannerConfig) -> Self {
        Self { model: config.planning_model.clone(), config: super::loop_planner(config, planner), planner: None }
    }

    /// After an observation fused a view: a perceived model's planner takes the change (or is
    /// built, on the first view); a known model's ignores it.
    /// A perceived model's planner also reads what the fused frames saw of the space around
    /// the object (unknown space is not free space).
    pub(super) fn observed(&mut self, estimator: &mut GraspEstimator) -> Result<()> {
        let delta = estimator.take_model_delta();
        if !matches!(self.model, PlanningModel::Perceived) {
            return Ok(());
        }
        if !delta.is_empty() {
            let cloud = estimator.model_cloud().ok_or_else(|| Error::InvalidCloud("the fused model is empty".into()))?;
            match &mut self.planner {
                Some(planner) => planner.update_model(cloud, &delta),
                None => {
                    let spacing = estimator.model_spacing();
                    self.planner = Some(Planner::with_sample_spacing(cloud, Coverage::Partial, self.config.clone(), spacing)?);
                }
            }
        }
        if let Some(planner) = &mut self.planner {
            planner.observe_space(estimator.observed_space());
        }
        Ok(())
    }

    /// The planner, built on first use for a known model.
    pub(super) fn planner(&mut self) -> Result<&mut Planner> {
        if self.planner.is_none() {
            let PlanningModel::Known(cloud) = &self.model else {
                return Err(Error::InvalidCloud("no object model yet".into()));
            };
            self.planner = Some(Planner::new(cloud.clone(), Coverage::Full, self.config.clone())?);
        }
        Ok(self.planner.as_mut().expect("built above"))
    }
}
