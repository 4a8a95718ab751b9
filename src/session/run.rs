//! The interactive-perception loop (the paper's future work, section VI): observe → segment →
//! register and fuse → estimate the grasp → stop if reached → re-plan from the estimate → execute
//! the first push → repeat. `open_loop` executes the first plan without feedback (section V).

use super::estimator::{Estimate, GraspEstimator, Observation};
use super::robot_bodies::{robot_view, RobotView};
use super::source::{DepthSource, GroundTruth};
use super::decide;
use super::outcome;
use super::recorded_arms::{robot_state, RecordedArms};
use super::task::{predicted_object_in_fingertip, Task};
use super::planning::LoopPlanning;
use super::push_effect::PushEffects;
use super::SessionConfig;
use crate::control::{
    execute_push, park_pusher, turn_held_object, DualArm, DualArmModel, PushCommand, PushMotion as ArmMotion, PushReport, PushStep, RobotConfig, StepOutcome,
};
use crate::geometry::Pose;
use crate::perception::GraspEstimate;
use crate::planner::{Plan, Push, PushMotion};
use crate::record::{
    GraspRecord, PlanRecord, PlannedPush, PlaneChange, PushRecord, Recorder,
    SessionInfo, SessionOutcome, StepRecord, Verdict,
};
use crate::{Error, Result};
use nalgebra::Point3;

/// What the loop drives and looks through.
pub struct SessionParts<'a> {
    /// The arms (simulated or real).
    pub robot: &'a mut dyn DualArm,
    /// The camera.
    pub source: &'a mut dyn DepthSource,
    /// The simulator's truth, when there is one (for the outcome's errors and the records).
    pub truth: Option<&'a dyn GroundTruth>,
    /// Where every step goes.
    pub recorder: &'a mut dyn Recorder,
}

impl std::fmt::Debug for SessionParts<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SessionParts")
    }
}

/// Runs a session to its verdict. The recorder is started first and finished on every exit
/// path, errors included.
pub fn run_session(
    task: &Task,
    robot_config: &RobotConfig,
    config: &SessionConfig,
    info: &SessionInfo,
    parts: SessionParts<'_>,
) -> Result<SessionOutcome> {
    let SessionParts { robot, source, truth, recorder } = parts;
    recorder.start(info)?;
    let estimator = GraspEstimator::for_session(config, task.plane)?;
    let mut session = Session {
        task,
        robot_config,
        config,
        model: DualArmModel::yumi(),
        robot,
        source,
        truth,
        recorder: &mut *recorder,
        estimator,
        planning: LoopPlanning::new(config, &task.planner),
        clock: 0.0,
        step: 0,
        pushes: 0,
        plans: 0,
        last: None,
        last_frame_times: Vec::new(),
        missed_in_a_row: 0,
        push_effects: PushEffects::default(),
        view_turns: 0,
        view_offset: 0.0,
        held_after_look: None,
        continuation: None,
        checks: outcome::TruthChecks::default(),
    };
    let result = session.run(info.seed);
    let outcome = match &result {
        Ok(outcome) => outcome.clone(),
        Err(_) => session.outcome(Verdict::NoPlan, info.seed),
    };
    let finished = recorder.finish(&outcome);
    let outcome = result?;
    finished?;
    Ok(outcome)
}

struct Session<'a> {
    task: &'a Task,
    robot_config: &'a RobotConfig,
    config: &'a SessionConfig,
    model: DualArmModel,
    robot: &'a mut dyn DualArm,
    source: &'a mut dyn DepthSource,
    truth: Option<&'a dyn GroundTruth>,
    recorder: &'a mut dyn Recorder,
    estimator: GraspEstimator,
    planning: LoopPlanning,
    clock: f64,
    step: usize,
    pushes: usize,
    plans: usize,
    /// The latest trusted estimate.
    last: Option<Estimate>,
    /// Timestamps of the frames behind the latest estimate.
    last_frame_times: Vec<f64>,
    /// Executed pushes in a row whose guarded approach touched nothing.
    missed_in_a_row: usize,
    /// The push points that did not move the grasp as planned (avoided from then on).
    push_effects: PushEffects,
    /// Looks from another view since the last executed push, and the object's yaw then and
    /// now from where that push left it, radians.
    view_turns: usize,
    view_offset: f64,
    /// After a look: the estimate the next view is fused at (the grasp was not touched).
    held_after_look: Option<GraspEstimate>,
    /// What is left of the last executed plan, for the next re-plan to hold on to.
    continuation: Option<crate::planner::Continuation>,
    /// The registered estimates and the views, checked against the truth.
    checks: outcome::TruthChecks,
}

/// What one observation left the loop with.
enum Seen {
    Estimate(Estimate),
    Stop(Verdict),
}

impl Session<'_> {
    fn run(&mut self, seed: u64) -> Result<SessionOutcome> {
        let initial = self.task.initial_object_in_fingertip;
        let verdict = if self.config.open_loop { self.run_open_loop(&initial)? } else { self.run_closed_loop(&initial)? };
        Ok(self.outcome(verdict, seed))
    }

    /// The session's result ([`outcome::session_outcome`]).
    fn outcome(&self, verdict: Verdict, seed: u64) -> SessionOutcome {
        let truth = self.truth.map(|t| self.task.grasp_of(&t.object_in_fingertip()));
        let estimate = self.last.as_ref().map(|e| e.grasp.grasp);
        let counts = outcome::Counts { pushes: self.pushes, plans: self.plans, checks: self.checks.clone() };
        outcome::session_outcome(self.task, truth, estimate, counts, verdict, seed)
    }

    fn run_closed_loop(&mut self, initial: &Pose) -> Result<Verdict> {
        let mut expected = *initial;
        let mut guesses = vec![*initial];
        'cycle: loop {
            self.check_interrupted()?;
            let estimate = match self.observe(&expected, &guesses)? {
                Seen::Estimate(estimate) => estimate,
                Seen::Stop(verdict) => return Ok(verdict),
            };
            if let Some(why) = self.push_effects.judge(self.config, &estimate.grasp) {
                tracing::info!(step = self.step, "{why}");
            }
            if self.reached(&estimate) {
                self.record(Some(&estimate), None, None, "reached")?;
                return Ok(Verdict::Reached);
            }
            if self.pushes >= self.config.max_pushes {
                self.record(Some(&estimate), None, None, "max_pushes")?;
                return Ok(Verdict::MaxPushes);
            }
            let object_in_fingertip = estimate.grasp.object_in_fingertip;
            // Push points that did not work stay avoided; unreachable ones for this estimate.
            let mut avoid: Vec<Point3<f64>> = self.push_effects.failed().to_vec();
            let failed = avoid.len();
            let (plan, push_record, decision) = loop {
                let (plan, decision) = match self.plan(&object_in_fingertip, &estimate.grasp, &avoid)? {
                    Ok(plan) => (plan, "push".to_string()),
                    Err(refused) if refused.verdict == Verdict::NoPlan && self.look_from_another_view(&estimate, &refused.why)? => {
                        continue 'cycle;
                    }
                    // Every view looked from: push as far towards the goal as what has been seen
                    // allows, which shows the camera more (the fingers uncover what they hid).
                    Err(decide::Refused { progress: Some(progress), why, .. }) if self.perceived() => {
                        (progress, decide::progress_decision(&why))
                    }
                    Err(refused) => {
                        self.record(Some(&estimate), None, None, &refused.decision())?;
                        return Ok(refused.verdict);
                    }
                };
                let Some(first) = plan.pushes.first().map(|p| decide::closed_loop_step(self.config, p)) else {
                    let why = "no_plan: the planner calls the estimate reached, the loop does not";
                    self.record(Some(&estimate), None, None, why)?;
                    return Ok(Verdict::NoPlan);
                };
                let record = self.execute(&plan, 0, &first, &object_in_fingertip)?;
                if record.executed || avoid.len() - failed >= self.config.max_unreachable {
                    break (plan, record, decision);
                }
                // Unreachable: re-plan without that push point (the next candidate).
                avoid.push(first.point.point_object);
            };
            if !push_record.executed {
                let why = decide::unreachable_decision(avoid.len() - failed + 1);
                self.record(Some(&estimate), Some(&plan), Some(push_record), &why)?;
                return Ok(Verdict::NoPlan);
            }
            if self.missed_in_a_row == 0 {
                // A push that touched nothing is counted as a miss instead (`max_missed_pushes`).
                self.push_effects.executed(&plan.plane, &decide::closed_loop_step(self.config, &plan.pushes[0]), &estimate.grasp);
            }
            self.record_with_avoided(Some(&estimate), Some(&plan), Some(push_record), &decision, &avoid)?;
            if self.missed_in_a_row >= self.config.max_missed_pushes {
                let why = format!("{} in {} pushes in a row", decide::MISSED_CONTACTS, self.missed_in_a_row);
                self.record(None, None, None, &why)?;
                return Ok(Verdict::NoPlan);
            }
            (expected, guesses) = decide::guesses_after(self.config, &object_in_fingertip, &plan);
            self.continuation = decide::continuation_after(self.config, &plan);
        }
    }

    /// Section V's open loop: the first plan executed without visual feedback. Each push is
    /// placed where the plan expects the object to be; a push the arm cannot reach is planned
    /// around from that expectation (the kinematic model is known beforehand, no new
    /// observation is used), as the closed loop does from its estimates.
    fn run_open_loop(&mut self, initial: &Pose) -> Result<Verdict> {
        let estimate = match self.observe(initial, &[*initial])? {
            Seen::Estimate(estimate) => estimate,
            Seen::Stop(verdict) => return Ok(verdict),
        };
        let mut expected = estimate.grasp.object_in_fingertip;
        // The open loop plans to the tolerances of its one estimate.
        let first_grasp = estimate.grasp;
        let mut estimate = Some(estimate);
        let mut avoid: Vec<Point3<f64>> = Vec::new();
        let mut plan = None;
        let mut index = 0;
        let mut plan_recorded = false;
        while self.pushes < self.config.max_pushes {
            self.check_interrupted()?;
            let current = match plan.take() {
                Some(current) => current,
                None => match self.plan(&expected, &first_grasp, &avoid)? {
                    Ok(new_plan) => new_plan,
                    Err(refused) => {
                        self.record(estimate.take().as_ref(), None, None, &refused.decision())?;
                        return Ok(refused.verdict);
                    }
                },
            };
            let Some(push) = current.pushes.get(index).copied() else { break };
            let record = self.execute(&current, index, &push, &expected)?;
            if !record.executed {
                if avoid.len() >= self.config.max_unreachable {
                    let why = decide::unreachable_decision(avoid.len() + 1);
                    self.record(estimate.take().as_ref(), (!plan_recorded).then_some(&current), Some(record), &why)?;
                    return Ok(Verdict::NoPlan);
                }
                // Unreachable: plan again from the expectation without that push point.
                avoid.push(push.point.point_object);
                (index, plan_recorded) = (0, false);
                continue;
            }
            let shown_plan = (!plan_recorded).then_some(&current);
            self.record_with_avoided(estimate.take().as_ref(), shown_plan, Some(record), "push (open loop)", &avoid)?;
            let (translation, rotation) = decide::motion_of(&push);
            expected = predicted_object_in_fingertip(&expected, &current.plane, &translation, rotation);
            avoid.clear();
            (index, plan_recorded) = (index + 1, true);
            plan = Some(current);
        }
        let guesses = [expected];
        let verdict = match self.observe(&expected, &guesses)? {
            Seen::Estimate(estimate) if self.reached(&estimate) => {
                self.record(Some(&estimate), None, None, "reached")?;
                Verdict::Reached
            }
            Seen::Estimate(estimate) => {
                self.record(Some(&estimate), None, None, "plan executed, not reached")?;
                Verdict::MaxPushes
            }
            Seen::Stop(verdict) => verdict,
        };
        Ok(verdict)
    }

    /// Observes until a trusted estimate (looking again after a failed registration, up to
    /// `max_looks` times, and once more when the last look's estimate awaits confirmation), or a
    /// verdict.
    fn observe(&mut self, expected: &Pose, guesses: &[Pose]) -> Result<Seen> {
        let view = self.robot_view()?;
        let mut budget = self.config.max_looks.max(1);
        let mut look = 0;
        while look < budget {
            look += 1;
            let Some(frame) = self.source.capture(self.clock)? else {
                self.record(None, None, None, "no more frames")?;
                return Ok(Seen::Stop(Verdict::PerceptionFailed));
            };
            self.recorder.depth_frame(self.step, &frame)?;
            let observation = match &self.held_after_look {
                Some(held) => self.estimator.observe_held(&frame, &view, held)?,
                None => self.estimator.observe(&frame, &view, expected, guesses)?,
            };
            if let (Some(truth), Some(view)) = (self.truth, self.estimator.last_view()) {
                self.checks.view(truth, view, &frame);
            }
            match observation {
                Observation::Estimated(estimate) => {
                    if let Some(truth) = self.truth {
                        self.checks.estimate(self.config, self.task, truth, &estimate);
                    }
                    self.held_after_look = None;
                    self.planning.observed(&mut self.estimator)?;
                    if let Some(model) = self.estimator.model_cloud() {
                        self.recorder.object_model(self.step, self.clock, &model, &estimate.object_in_world)?;
                    }
                    self.last = Some(estimate.clone());
                    self.last_frame_times = vec![frame.timestamp];
                    return Ok(Seen::Estimate(estimate));
                }
                Observation::Lost(why) => {
                    self.record(None, None, None, &format!("object lost: {why}"))?;
                    return Ok(Seen::Stop(Verdict::ObjectLost));
                }
                Observation::Failed(why) => self.record(None, None, None, &format!("look again: {why}"))?,
                Observation::Unconfirmed(why) => {
                    self.record(None, None, None, &format!("look again: {why}"))?;
                    if look == budget && budget == self.config.max_looks.max(1) {
                        budget += 1; // the look that can confirm it
                    }
                }
            }
        }
        Ok(Seen::Stop(Verdict::PerceptionFailed))
    }

    fn check_interrupted(&self) -> Result<()> {
        match &self.config.interrupted {
            Some(flag) if flag.load(std::sync::atomic::Ordering::SeqCst) => Err(Error::Interrupted),
            _ => Ok(()),
        }
    }

    /// The reached test with the estimate's uncertainty taken off the tolerances.
    fn reached(&self, estimate: &Estimate) -> bool {
        decide::stop_tolerance(self.config, self.task, &estimate.grasp).reached(&estimate.grasp.grasp, &self.task.goal)
    }

    /// Algorithm 3 from the grasp `object_in_fingertip` on the planning model, to the tolerances
    /// the loop stops at for `estimate` (the one the grasp comes from, or the open loop's first).
    fn plan(&mut self, object_in_fingertip: &Pose, estimate: &GraspEstimate, avoid: &[Point3<f64>]) -> Result<std::result::Result<Plan, decide::Refused>> {
        self.plans += 1;
        let (joints, fingers) = self.joint_state();
        let arms = decide::ArmState { model: &self.model, robot: self.robot_config, joints, fingers, avoid };
        let tolerance = decide::stop_tolerance(self.config, self.task, estimate);
        // (Only the closed loop sets a continuation.)
        decide::replan(self.task, self.planning.planner()?, object_in_fingertip, tolerance, &arms, self.continuation.as_ref())
    }

    /// Look before planning (perceived models only): turns the held object to the next view of
    /// [`decide::VIEW_TURNS`] through an absolute motion of eq. 5 (the grasp untouched), the
    /// step and the arms' motion recorded; `false` when no view is left.
    fn look_from_another_view(&mut self, estimate: &Estimate, why: &str) -> Result<bool> {
        let budget = self.config.max_view_turns.min(decide::VIEW_TURNS.len());
        if !self.perceived() || self.view_turns >= budget {
            return Ok(false);
        }
        // The schedule is relative to where the object was when planning stalled.
        let angle = decide::VIEW_TURNS[self.view_turns] - self.view_offset;
        let decision = format!(
            "{} no plan on what has been seen ({why}); turning the object {angle:+.2} rad about the vertical for view {} of {budget}",
            decide::LOOK_DECISION,
            self.view_turns + 1
        );
        self.record(Some(estimate), None, None, &decision)?;
        let config = self.robot_config;
        let report = turn_held_object(&mut self.recorded_arms(), config, &nalgebra::Vector3::z_axis(), angle)?;
        tracing::info!(step = self.step, turned = report.turned, limit = ?report.stopped_by, "view turn");
        self.clock += report.duration;
        self.view_offset += report.turned;
        self.view_turns += 1;
        self.held_after_look = Some(estimate.grasp);
        self.robot_view()?;
        Ok(true)
    }

    /// Whether the loop plans on the fused model (what the camera has seen).
    fn perceived(&self) -> bool {
        matches!(self.config.planning_model, super::PlanningModel::Perceived)
    }

    /// The arms, recording their state as they move from the session's clock on.
    fn recorded_arms(&mut self) -> RecordedArms<'_> {
        RecordedArms {
            arms: &mut *self.robot,
            recorder: &mut *self.recorder,
            model: &self.model,
            config: self.robot_config,
            clock: self.clock,
            since_recorded: 0.0,
        }
    }

    fn joint_state(&self) -> (crate::control::JointVector, [f64; 2]) {
        let fingers = [self.robot.finger_position(crate::control::Arm::Left), self.robot.finger_position(crate::control::Arm::Right)];
        (self.robot.joint_positions(), fingers)
    }

    /// Executes one planned push through the push primitive (IV-B) with the grasp
    /// `object_in_fingertip` placing it in the fingertip frame.
    fn execute(&mut self, plan: &Plan, index: usize, push: &Push, object_in_fingertip: &Pose) -> Result<PushRecord> {
        let motion = match push.motion {
            // The object moves by −t: the pusher travels |t| along u = −d.
            PushMotion::Translation(t) => ArmMotion::Translation { distance: t.norm() },
            // A finger rotation r turns the object by −r about z_F.
            PushMotion::Rotation(r) => ArmMotion::Rotation { angle: -r },
        };
        let command = PushCommand::from_object_frame(
            object_in_fingertip,
            &push.point.point_object,
            &push.direction_object(&plan.plane),
            motion,
        )?;
        let config = self.robot_config;
        let report = execute_push(&mut self.recorded_arms(), config, &command)?;
        let (executed, lines) = match &report {
            PushReport::Unreachable { step, outcome } => (false, vec![format!("unreachable at {step:?}: {outcome:?}")]),
            PushReport::Executed { steps } => {
                self.clock += steps.iter().map(|s| s.duration).sum::<f64>();
                let missed = steps.iter().any(|s| s.step == PushStep::GuardedApproach && s.outcome == StepOutcome::NoContact);
                self.missed_in_a_row = if missed { self.missed_in_a_row + 1 } else { 0 };
                (true, steps.iter().map(|s| format!("{:?}: {:?}", s.step, s.outcome)).collect())
            }
        };
        // With the whole robot in the camera's view, the retreated pusher hides the grasp. (After
        // the push's time is on the clock: the states recorded on the way carry later stamps.)
        self.clock += park_pusher(&mut self.recorded_arms(), config)?;
        tracing::info!(step = self.step, executed, "push {index}: {}", lines.join("; "));
        if executed {
            self.pushes += 1;
            // The object moved: a new stall may look from every view again.
            (self.view_turns, self.view_offset) = (0, 0.0);
        }
        self.robot_view()?;
        Ok(PushRecord {
            plan_index: index,
            push: PlannedPush::from_push(push, PlaneChange { from: &plan.plane, to: &self.task.plane }),
            report: lines,
            executed,
        })
    }

    /// The fingertip frame and the robot's parts from the joint state (forward kinematics); the
    /// state is recorded.
    fn robot_view(&mut self) -> Result<RobotView> {
        let (q, fingers) = self.joint_state();
        let state = robot_state(&self.model, self.robot_config, &*self.robot, self.clock);
        self.recorder.robot_state(&state)?;
        Ok(robot_view(&self.model, self.robot_config, &q, fingers))
    }

    fn record(&mut self, estimate: Option<&Estimate>, plan: Option<&Plan>, push: Option<PushRecord>, decision: &str) -> Result<()> {
        self.record_with_avoided(estimate, plan, push, decision, &[])
    }

    fn record_with_avoided(
        &mut self,
        estimate: Option<&Estimate>,
        plan: Option<&Plan>,
        push: Option<PushRecord>,
        decision: &str,
        avoided: &[Point3<f64>],
    ) -> Result<()> {
        match estimate {
            Some(e) => {
                let (p, angle) = (e.grasp.grasp.contact, e.grasp.grasp.angle);
                tracing::info!(step = self.step, time = self.clock, "estimate ({:+.4}, {:+.4}) {angle:+.3} rad: {decision}", p.x, p.y);
            }
            None => tracing::info!(step = self.step, time = self.clock, "{decision}"),
        }
        let record = StepRecord {
            step: self.step,
            time: self.clock,
            estimate: estimate.map(|e| e.record(&self.last_frame_times)),
            truth: self.truth.map(|t| {
                let pose = t.object_in_fingertip();
                GraspRecord::new(&self.task.grasp_of(&pose), &pose)
            }),
            plan: plan.map(|p| PlanRecord::from_plan(p, &self.task.plane)),
            push,
            decision: decision.to_string(),
            avoided: avoided.iter().map(|p| [p.x, p.y, p.z]).collect(),
        };
        self.step += 1;
        self.recorder.step(&record)
    }
}
