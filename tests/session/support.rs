//! Running sessions from the tests: a scenario with overrides, and an in-memory recorder.

use inhand::cloud::PointCloud;
use inhand::geometry::Pose;
use inhand::perception::DepthFrame;
use inhand::record::{Recorder, RobotState, SessionInfo, SessionOutcome, StepRecord};
use inhand::scenario::Scenario;
use inhand::session::{run_session, simulated_lab, PlanningModel, SessionConfig, SessionParts, Task};

use std::sync::Arc;

/// Everything a session recorded, kept in memory.
#[derive(Debug, Default)]
pub(crate) struct Collected {
    pub(crate) steps: Vec<StepRecord>,
    pub(crate) frames: usize,
    pub(crate) robot_states: usize,
    pub(crate) finished: Option<SessionOutcome>,
}

impl Recorder for Collected {
    fn start(&mut self, _: &SessionInfo) -> inhand::Result<()> {
        Ok(())
    }
    fn robot_state(&mut self, _: &RobotState) -> inhand::Result<()> {
        self.robot_states += 1;
        Ok(())
    }
    fn depth_frame(&mut self, _: usize, _: &DepthFrame) -> inhand::Result<()> {
        self.frames += 1;
        Ok(())
    }
    fn object_model(&mut self, _: usize, _: f64, _: &PointCloud, _: &Pose) -> inhand::Result<()> {
        Ok(())
    }
    fn step(&mut self, record: &StepRecord) -> inhand::Result<()> {
        self.steps.push(record.clone());
        Ok(())
    }
    fn finish(&mut self, outcome: &SessionOutcome) -> inhand::Result<()> {
        self.finished = Some(outcome.clone());
        Ok(())
    }
}

/// A shipped scenario with extra TOML appended (e.g. a `[sim]` table).
pub(crate) fn scenario_with(stem: &str, extra: &str) -> (Scenario, String) {
    let path = crate::support::repo_path(&format!("scenarios/{stem}.toml"));
    let text = format!("{}\n{extra}\n", std::fs::read_to_string(&path).unwrap());
    (Scenario::parse(&text, &path).unwrap(), text)
}

/// Runs one simulated session and returns its outcome and records.
pub(crate) fn run(scenario: &Scenario, text: &str, seed: u64, open_loop: bool) -> (SessionOutcome, Collected) {
    let task = Task::from_scenario(scenario).unwrap();
    let config = SessionConfig {
        open_loop,
        perception: scenario.perception.clone(),
        planning_model: PlanningModel::Known(Arc::new(scenario.object.cloud().unwrap())),
        ..SessionConfig::default()
    };
    let info = SessionInfo {
        scenario_name: scenario.name.clone(),
        scenario_toml: text.to_string(),
        scenario_path: scenario.path.display().to_string(),
        seed,
        open_loop,
        max_pushes: config.max_pushes,
        version: "test".into(),
        grasping_arm: "left".into(),
        joint_names: Vec::new(),
    };
    let (mut arms, mut camera) = simulated_lab(scenario, &task, seed).unwrap();
    let truth = camera.truth();
    let mut collected = Collected::default();
    let parts = SessionParts { robot: &mut arms, source: &mut camera, truth: Some(&truth), recorder: &mut collected };
    let outcome = run_session(&task, &scenario.robot, &config, &info, parts).unwrap();
    (outcome, collected)
}

