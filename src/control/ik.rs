//! Inverse kinematics of one pose for one arm: damped least squares on the geometric Jacobian
//! from a starting configuration, joints clamped to their limits at every iteration. It is the
//! cheap check of whether a pose can be reached (tens of microseconds), not a motion: the push
//! primitive's own ECTS integration (section IV-A) is what moves the robot.

use super::arm::ArmJoints;
use super::kinematics::ArmChain;
use crate::geometry::Pose;
use nalgebra::{Matrix6, Vector6};

/// Tolerances and effort of the solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkConfig {
    /// Iterations before giving up.
    pub max_iterations: usize,
    /// λ of the damped least squares J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹.
    pub damping: f64,
    /// Position error of a solution, metres.
    pub position_tolerance: f64,
    /// Orientation error of a solution, radians.
    pub angle_tolerance: f64,
    /// Give up when this many iterations in a row took less than 2 % off the error (position
    /// plus 0.1 m/rad times orientation): the solver is held at a joint limit. 0: never (run all
    /// `max_iterations`); at most 32.
    pub stall_iterations: usize,
}

/// The share of the error a stalled solver takes off in `stall_iterations` iterations at most.
const STALL_PROGRESS: f64 = 0.02;

/// Metres per radian of orientation error in the stall test (a 10 cm lever).
const STALL_ANGLE_WEIGHT: f64 = 0.1;

impl Default for IkConfig {
    fn default() -> Self {
        Self { max_iterations: 60, damping: 0.02, position_tolerance: 1e-3, angle_tolerance: 0.01, stall_iterations: 0 }
    }
}

impl IkConfig {
    /// The solver as a cheap screen of many poses (the planner's reach predicate): it gives up
    /// after 10 iterations without progress. Measured on two closed-loop sessions (ycb_hammer
    /// task 0, paper_spatula task 0 of the frozen 42-task set): 92 % of the failing solves stop
    /// after 11-15 of their 60 iterations, 0.2 % of the solves that succeed in 60 are given up.
    pub fn screening() -> Self {
        Self { stall_iterations: 10, ..Self::default() }
    }
}

/// The longest stall window the solver keeps.
const MAX_STALL_WINDOW: usize = 32;

/// What the solver found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkOutcome {
    /// Joint positions within the limits that reach the pose within the tolerances.
    Solved(ArmJoints),
    /// No solution from the start: the remaining errors, and the joint (chain index) held at
    /// its limit at the end, if any.
    Failed {
        /// Position error left, metres.
        position_error: f64,
        /// Orientation error left, radians.
        angle_error: f64,
        /// A joint at its limit when the solver stopped.
        joint_at_limit: Option<usize>,
        /// Iterations run before it stopped (all of them, or fewer when it stalled).
        iterations: usize,
    },
}

/// Solves `tool_in_flange` of `chain` to `target` (base frame) from `start`.
pub fn solve_pose(chain: &ArmChain, tool_in_flange: &Pose, target: &Pose, start: &ArmJoints, config: &IkConfig) -> IkOutcome {
    let (lower, upper) = (chain.lower_limits(), chain.upper_limits());
    let mut q = start.zip_zip_map(&lower, &upper, |v, lo, hi| v.clamp(lo, hi));
    let mut errors = (f64::INFINITY, f64::INFINITY);
    let mut iterations = 0;
    // The weighted error of the last iterations, for the stall test (a ring of its window).
    let mut recent = [f64::INFINITY; MAX_STALL_WINDOW];
    let window = config.stall_iterations.min(MAX_STALL_WINDOW);
    for iteration in 0..config.max_iterations {
        iterations = iteration + 1;
        let (pose, jacobian) = chain.tool_pose_and_jacobian(&q, tool_in_flange);
        let position = target.translation.vector - pose.translation.vector;
        let rotation = (target.rotation * pose.rotation.inverse()).scaled_axis();
        errors = (position.norm(), rotation.norm());
        if errors.0 <= config.position_tolerance && errors.1 <= config.angle_tolerance {
            return IkOutcome::Solved(q);
        }
        if window > 0 {
            let error = errors.0 + STALL_ANGLE_WEIGHT * errors.1;
            let slot = &mut recent[iteration % window];
            if iteration >= window && error > (1.0 - STALL_PROGRESS) * *slot {
                break;
            }
            *slot = error;
        }
        let error = Vector6::new(position.x, position.y, position.z, rotation.x, rotation.y, rotation.z);
        let damped = jacobian * jacobian.transpose() + Matrix6::identity() * config.damping.powi(2);
        let Some(step) = damped.cholesky().map(|c| jacobian.transpose() * c.solve(&error)) else { break };
        q = (q + step).zip_zip_map(&lower, &upper, |v, lo, hi| v.clamp(lo, hi));
    }
    let at_limit = (0..q.len()).find(|&i| q[i] <= lower[i] + 1e-9 || q[i] >= upper[i] - 1e-9);
    IkOutcome::Failed { position_error: errors.0, angle_error: errors.1, joint_at_limit: at_limit, iterations }
}
