//! Algorithm 3 (in_hand_path): the greedy sequence r⁰, t⁰, r¹, …, t^{K−1}, r^K from c0 to cd.

use super::context::PlanningContext;
use super::push::PushPoint;
use super::Sequences;
use crate::geometry::{PlanarGrasp, Tolerance};
use nalgebra::Vector2;
use std::collections::HashSet;

/// Where and why the greedy search stopped without reaching cd.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct GreedyFailure {
    /// The configuration it was stuck at.
    pub at: PlanarGrasp,
    /// What stopped it, in words.
    pub detail: String,
}

/// Lines 6-29 of Algorithm 3 (section III-F): the initial rotation r⁰ at p0, then, while the
/// reached test fails, a step of t_Δ along the feasible direction closest to d = p_d − p_c (the
/// DESIGN's sign: the fingertip's motion), reconfigured by Algorithm 2 when the step is
/// inadmissible, then a rotation towards α_d by Algorithm 1. Where the reached test stops short
/// of p_d and the direct push is feasible, one last translation lands the contact on p_d. The
/// search gives up at max_it, where no feasible direction is left, and where it comes back to a
/// configuration it has been in (a greedy cycle never ends otherwise, now that candidate
/// directions go round the whole circle).
pub(super) fn greedy_path(
    context: &PlanningContext<'_>,
    initial: &PlanarGrasp,
    goal: &PlanarGrasp,
    tolerance: &Tolerance,
) -> Result<Sequences, GreedyFailure> {
    let config = context.config;
    let mut trace = Sequences::default();
    let (r0, push0) = context.rotation_towards_goal(&initial.contact, initial.angle, goal.angle);
    trace.rotations.push(r0);
    trace.rotation_pushes.push(push0);
    let mut contact = initial.contact;
    let mut angle_before = initial.angle;
    let mut angle = initial.angle + r0;
    let mut visited = HashSet::new();
    let mut k = 1;
    while !tolerance.reached(&PlanarGrasp::new(contact, angle), goal) {
        let here = PlanarGrasp::new(contact, angle);
        let stop = |detail: String| GreedyFailure { at: here, detail };
        if k >= config.max_iterations {
            return Err(stop(format!("not reached within {k} iterations")));
        }
        if !visited.insert(configuration_key(&here)) {
            return Err(stop(format!("the greedy path came back to a configuration after {k} iterations")));
        }
        let to_goal = goal.contact - contact;
        let remaining = to_goal.norm();
        if remaining < 1e-9 {
            return Err(stop("no feasible rotation to α_d at the goal contact".into()));
        }
        let towards = to_goal / remaining;
        let (d, push) = context
            .feasible_direction(&here, &towards)
            .ok_or_else(|| stop(format!("no feasible push direction at ({:.4}, {:.4})", contact.x, contact.y)))?;
        let next = contact + d * context.step_length(&d, &towards, remaining);
        let (translation, translation_push, rotation) = if context.segment_admissible(&contact, &next, angle).is_ok() {
            (next - contact, push, context.rotation_towards_goal(&next, angle, goal.angle))
        } else {
            let found = context
                .find_admissible_reconfiguration(&contact, &next, angle_before, angle, goal.angle, &towards, remaining)
                .ok_or_else(|| stop(format!("no admissible step from ({:.4}, {:.4})", contact.x, contact.y)))?;
            if let Some((r, p)) = found.replaced_rotation {
                *trace.rotations.last_mut().expect("r⁰ is always recorded") = r;
                *trace.rotation_pushes.last_mut().expect("r⁰ is always recorded") = p;
                angle = angle_before + r;
            }
            (found.translation, found.translation_push, found.next_rotation)
        };
        trace.translations.push(translation);
        trace.translation_pushes.push(translation_push);
        trace.rotations.push(rotation.0);
        trace.rotation_pushes.push(rotation.1);
        contact += translation;
        angle_before = angle;
        angle += rotation.0;
        k += 1;
    }
    trace.iterations = k;
    land_on_goal(context, &mut trace, &mut contact, angle, goal);
    Ok(trace)
}

/// A configuration to micrometres and microradians, for spotting a cycle.
fn configuration_key(grasp: &PlanarGrasp) -> (i64, i64, i64) {
    let q = |v: f64| (v * 1e6).round() as i64;
    (q(grasp.contact.x), q(grasp.contact.y), q(grasp.angle))
}

/// Appends the direct translation onto p_d (with a zero rotation after it) when the reached
/// test stopped short of it and that push is feasible and admissible.
fn land_on_goal(
    context: &PlanningContext<'_>,
    trace: &mut Sequences,
    contact: &mut Vector2<f64>,
    angle: f64,
    goal: &PlanarGrasp,
) {
    let to_goal = goal.contact - *contact;
    let Some(d) = to_goal.try_normalize(1e-6) else {
        return;
    };
    let grasp = PlanarGrasp::new(*contact, angle);
    if context.segment_admissible(contact, &goal.contact, angle).is_err() {
        return;
    }
    if let Ok(push) = context.translation_push(&grasp, &d) {
        push_translation(trace, to_goal, push);
        *contact = goal.contact;
    }
}

/// Appends a translation followed by a zero rotation.
pub(super) fn push_translation(trace: &mut Sequences, translation: Vector2<f64>, push: PushPoint) {
    trace.translations.push(translation);
    trace.translation_pushes.push(push);
    trace.rotations.push(0.0);
    trace.rotation_pushes.push(None);
}
