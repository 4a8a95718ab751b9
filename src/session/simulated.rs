//! The simulated lab as the loop sees it: the simulator's robot behind [`DualArm`], its camera
//! behind [`DepthSource`], and its truth behind [`GroundTruth`]. Both share one world.

use super::source::{DepthSource, GroundTruth};
use super::task::Task;
use crate::control::{Arm, Contact, DualArm, GripperCommand, JointVector};
use crate::geometry::Pose;
use crate::perception::DepthFrame;
use crate::scenario::Scenario;
use crate::sim::{DepthCamera, Faults, SimRobot, SurfaceLabel};
use nalgebra::Point3;
use crate::{Error, Result};
use std::cell::RefCell;
use std::rc::Rc;

/// The simulated arms (a handle on the shared simulator) and the scenario's deliberate faults
/// (applied after every step, each once its push count is reached).
#[derive(Debug, Clone)]
pub struct SimArms(Rc<RefCell<SimRobot>>, Faults);

/// The simulated depth camera and the simulator's truth.
#[derive(Debug)]
pub struct SimCamera {
    robot: Rc<RefCell<SimRobot>>,
    camera: DepthCamera,
    next_frame: u64,
    faults: Faults,
    /// The simulator's label of each pixel of the last frame (shared with [`SimTruth`]).
    labels: Rc<RefCell<Vec<SurfaceLabel>>>,
    /// `[camera] render_arms`: the arms' links and the body in view, not only the grippers.
    render_arms: bool,
}

/// Builds the simulated lab of a scenario: its object in the scenario's grasp, the YuMi in the
/// `[robot]` configuration, the `[sim]` errors with `seed`, and the `[camera]`.
pub fn simulated_lab(scenario: &Scenario, task: &Task, seed: u64) -> Result<(SimArms, SimCamera)> {
    let object = scenario.object.model()?.ok_or_else(|| {
        Error::file(&scenario.path, "a simulated session needs an object with a surface ([object] mesh or shape)")
    })?;
    let sim = crate::sim::SimConfig { seed, ..scenario.sim.clone() };
    let robot = SimRobot::new(object, task.initial_object_in_fingertip, &scenario.robot, sim)?;
    let camera = DepthCamera::new(&scenario.camera, robot.world())?;
    let robot = Rc::new(RefCell::new(robot));
    let faults = scenario.faults.clone();
    let labels = Rc::default();
    Ok((SimArms(robot.clone(), faults.clone()), SimCamera { robot, camera, next_frame: 0, faults, labels, render_arms: scenario.camera.render_arms }))
}

impl SimArms {
    /// The simulator behind the arms.
    pub fn simulator(&self) -> std::cell::Ref<'_, SimRobot> {
        self.0.borrow()
    }
}

impl DualArm for SimArms {
    fn joint_positions(&self) -> JointVector {
        self.0.borrow().joint_positions()
    }
    fn joint_velocities(&self) -> JointVector {
        self.0.borrow().joint_velocities()
    }
    fn finger_position(&self, arm: Arm) -> f64 {
        self.0.borrow().finger_position(arm)
    }
    fn command_joint_velocities(&mut self, joint_velocities: &JointVector, dt: f64) -> Result<()> {
        let mut robot = self.0.borrow_mut();
        robot.command_joint_velocities(joint_velocities, dt)?;
        robot.world_mut().apply_faults(&self.1);
        Ok(())
    }
    fn command_gripper(&mut self, arm: Arm, command: GripperCommand) -> Result<()> {
        self.0.borrow_mut().command_gripper(arm, command)
    }
    fn contact(&self, arm: Arm) -> Option<Contact> {
        self.0.borrow().contact(arm)
    }
}

impl DepthSource for SimCamera {
    fn capture(&mut self, time: f64) -> Result<Option<DepthFrame>> {
        let robot = self.robot.borrow();
        let mut parts = robot.surfaces()?;
        if !self.render_arms {
            parts.retain(|part| part.label != SurfaceLabel::RobotArm);
        }
        let rendered = self.camera.render_lab(robot.world(), &parts, self.next_frame, time)?;
        *self.labels.borrow_mut() = rendered.labels;
        let mut frame = rendered.frame;
        self.faults.damage_frame(self.next_frame, &mut frame.depth, frame.intrinsics.width as usize);
        self.next_frame += 1;
        Ok(Some(frame))
    }
}

/// The simulator's truth (a handle on the shared simulator, and the last frame's labels).
#[derive(Debug, Clone)]
pub struct SimTruth(Rc<RefCell<SimRobot>>, Rc<RefCell<Vec<SurfaceLabel>>>);

impl SimCamera {
    /// The simulator's truth, to hand to the loop beside the camera.
    pub fn truth(&self) -> SimTruth {
        SimTruth(self.robot.clone(), self.labels.clone())
    }
}

impl GroundTruth for SimTruth {
    fn object_in_fingertip(&self) -> Pose {
        self.0.borrow().world().object_in_fingertip()
    }

    /// Each point is projected back to its pixel through the pose perception back-projected it
    /// with and counted when the simulator drew an arm link, the body or a gripper there.
    fn robot_points(&self, points: &[Point3<f64>], frame: &DepthFrame, camera_in_world: &Pose) -> Option<usize> {
        let labels = self.1.borrow();
        let k = &frame.intrinsics;
        let world_in_camera = camera_in_world.inverse();
        let label_at = |p: &Point3<f64>| {
            let c = world_in_camera * p;
            let [col, row] = k.project(&c).map(f64::round);
            let inside = c.z > 0.0 && (0.0..f64::from(k.width)).contains(&col) && (0.0..f64::from(k.height)).contains(&row);
            inside.then(|| labels.get(row as usize * k.width as usize + col as usize)).flatten()
        };
        (labels.len() == k.width as usize * k.height as usize).then(|| points.iter().filter(|p| label_at(p).is_some_and(|l| l.is_robot())).count())
    }
}

/// What a simulated session of a scenario is run with (the `run` command's options).
#[derive(Debug, Clone)]
pub struct SimulatedRun {
    /// The scenario file's text, as read (recorded so a replay can rebuild the session).
    pub scenario_toml: String,
    /// Seed of the simulator's slip and the camera noise.
    pub seed: u64,
    /// Execute the first plan without visual feedback.
    pub open_loop: bool,
    /// The bound on pushes.
    pub max_pushes: usize,
    /// Set to stop the session cleanly at the next cycle.
    pub interrupted: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// Runs one session of `scenario` in its simulated lab, the loop planning on what
/// `[perception] plan_on` says, every event going to `recorder`.
pub fn run_simulated(scenario: &Scenario, run: &SimulatedRun, recorder: &mut dyn crate::record::Recorder) -> Result<crate::record::SessionOutcome> {
    use super::{run_session, PlanOn, PlanningModel, SessionConfig, SessionParts};
    let task = Task::from_scenario(scenario)?;
    let planning_model = match scenario.perception.plan_on {
        PlanOn::Model => PlanningModel::Known(std::sync::Arc::new(scenario.object.cloud()?)),
        PlanOn::Perceived => PlanningModel::Perceived,
    };
    let config = SessionConfig {
        planning_model,
        max_pushes: run.max_pushes,
        open_loop: run.open_loop,
        perception: scenario.perception.clone(),
        interrupted: run.interrupted.clone(),
        ..SessionConfig::default()
    };
    let info = crate::record::SessionInfo {
        scenario_name: scenario.name.clone(),
        scenario_toml: run.scenario_toml.clone(),
        scenario_path: scenario.path.display().to_string(),
        seed: run.seed,
        open_loop: run.open_loop,
        max_pushes: run.max_pushes,
        version: env!("CARGO_PKG_VERSION").to_string(),
        grasping_arm: match scenario.robot.grasping_arm {
            Arm::Left => "left".into(),
            Arm::Right => "right".into(),
        },
        joint_names: joint_names(),
    };
    let (mut arms, mut camera) = simulated_lab(scenario, &task, run.seed)?;
    let truth = camera.truth();
    let parts = SessionParts { robot: &mut arms, source: &mut camera, truth: Some(&truth), recorder };
    run_session(&task, &scenario.robot, &config, &info, parts)
}

/// The 14 joint names of the YuMi model, left arm then right, chain order.
fn joint_names() -> Vec<String> {
    let model = crate::control::DualArmModel::yumi();
    [Arm::Left, Arm::Right].iter().flat_map(|&arm| model.arm(arm).joints.iter().map(|j| j.name.to_string()).collect::<Vec<_>>()).collect()
}
