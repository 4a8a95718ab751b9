//! Algorithm 3 (in_hand_path): the greedy sequence r⁰, t⁰, r¹, …, t^{K−1}, r^K from c0 to cd.

use super::context::PlanningContext;
use super::push::PushPoint;
use super::slice::{goal_visibility, GoalVisibility, MapSettings};
use super::{merge, Coverage, GoalContact, Plan, PlanRequest, PlannerConfig};
use crate::geometry::{PlanarGrasp, SlidingPlane, Tolerance};
use crate::{Error, Infeasible, Result};
use nalgebra::Vector2;

/// Plans the in-hand path of Algorithm 3 (section III-F) and the solution of section III-G.
///
/// Lines 1-5: P_s (eq. 1), A_d and P_d (eq. 2); a visible goal off the sliding area needs a
/// regrasp; an invisible one is assumed to lie on the plane, free of obstacles (for a full model
/// it is off the object). Lines 6-12: the initial rotation r⁰ at p0. Lines 13-29: while the
/// reached test fails, step t_Δ along the feasible direction closest to d = p_d − p_c (the
/// DESIGN's sign: the fingertip's motion), reconfigure by Algorithm 2 when the step is
/// inadmissible, then rotate towards α_d by Algorithm 1. Where the reached test stops short of
/// p_d and the direct push is feasible, one last translation lands the contact on p_d.
pub fn in_hand_path(request: &PlanRequest<'_>, config: &PlannerConfig) -> Result<Plan> {
    config.validate()?;
    request.validate()?;
    let cloud = request.cloud;
    let plane = SlidingPlane::new(request.initial.contact, &request.initial.closing_axis)?;
    let nearest = cloud
        .points()
        .iter()
        .map(|p| (p - request.initial.contact).norm())
        .fold(f64::INFINITY, f64::min);
    if nearest > config.max_contact_distance {
        return Err(Error::InvalidGrasp(format!(
            "the contact {} is {nearest:.3} m from the nearest cloud point (max_contact_distance {} m)",
            request.initial.contact, config.max_contact_distance
        )));
    }
    let (goal_object, goal_plane) = match request.goal.contact {
        GoalContact::Offset(offset) => (plane.to_object(&offset, 0.0), offset),
        GoalContact::Contact(p) => (p, plane.project(&p)),
    };
    let mut settings = MapSettings::for_planner(config, request.coverage);
    match goal_visibility(cloud, &plane, &goal_object, config.epsilon, config.delta) {
        GoalVisibility::OffSlidingArea => return Err(Infeasible::RegraspNeeded.into()),
        GoalVisibility::NotVisible if request.coverage == Coverage::Full => {
            return Err(Infeasible::GoalOffObject.into());
        }
        // Not visible in a partial view: assume the goal area lies on the plane, free (III-D).
        GoalVisibility::NotVisible => settings.assumed_free = Some((goal_plane, config.delta)),
        GoalVisibility::OnSlidingArea => {}
    }
    let context = PlanningContext::with_settings(cloud, plane, settings, config).avoiding(request.avoid);
    let goal = PlanarGrasp::new(goal_plane, request.goal.angle);
    let initial = PlanarGrasp::new(Vector2::zeros(), request.initial.angle);
    let tolerance = Tolerance::from_paper(config.delta, config.r_delta);
    let no_progress = |iterations: usize, detail: String| Error::from(Infeasible::MaxIterations { iterations, detail });

    let mut trace = Trace::default();
    let (r0, push0) = context.rotation_towards_goal(&initial.contact, initial.angle, goal.angle);
    trace.rotations.push(r0);
    trace.rotation_pushes.push(push0);
    let mut contact = initial.contact;
    let mut angle_before = initial.angle;
    let mut angle = initial.angle + r0;
    let mut k = 1;
    while !tolerance.reached(&PlanarGrasp::new(contact, angle), &goal) {
        if k >= config.max_iterations {
            return Err(no_progress(k, format!("stopped at contact ({:.4}, {:.4})", contact.x, contact.y)));
        }
        let to_goal = goal.contact - contact;
        let remaining = to_goal.norm();
        if remaining < 1e-9 {
            return Err(no_progress(k, "no feasible rotation to α_d at the goal contact".into()));
        }
        let towards = to_goal / remaining;
        let grasp = PlanarGrasp::new(contact, angle);
        let (d, push) = context
            .feasible_direction(&grasp, &towards)
            .ok_or_else(|| {
                no_progress(k, format!("no feasible push direction at ({:.4}, {:.4})", contact.x, contact.y))
            })?;
        let next = contact + d * context.step_length(&d, &towards, remaining);
        let (translation, translation_push, rotation) = if context.segment_admissible(&contact, &next, angle) {
            (next - contact, push, context.rotation_towards_goal(&next, angle, goal.angle))
        } else {
            let found = context
                .find_admissible_reconfiguration(
                    &contact, &next, &push, angle_before, angle, goal.angle, &towards, remaining,
                )
                .ok_or_else(|| {
                    no_progress(k, format!("no admissible step from ({:.4}, {:.4})", contact.x, contact.y))
                })?;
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
    land_on_goal(&context, &mut trace, &mut contact, angle, &goal);
    let final_grasp = PlanarGrasp::new(contact, angle);
    let pushes = merge::executable_pushes(&initial, &trace.translations, &trace.rotations, &trace.translation_pushes, &trace.rotation_pushes);
    Ok(Plan {
        plane,
        initial,
        goal,
        translations: trace.translations,
        rotations: trace.rotations,
        translation_pushes: trace.translation_pushes,
        rotation_pushes: trace.rotation_pushes,
        pushes,
        final_grasp,
        iterations: k,
    })
}

/// The sequences T, R, P_ct, P_cr as Algorithm 3 builds them.
#[derive(Debug, Default)]
struct Trace {
    translations: Vec<Vector2<f64>>,
    rotations: Vec<f64>,
    translation_pushes: Vec<PushPoint>,
    rotation_pushes: Vec<Option<PushPoint>>,
}

/// Appends the direct translation onto p_d (with a zero rotation after it) when the reached
/// test stopped short of it and that push is feasible and admissible.
fn land_on_goal(
    context: &PlanningContext<'_>,
    trace: &mut Trace,
    contact: &mut Vector2<f64>,
    angle: f64,
    goal: &PlanarGrasp,
) {
    let to_goal = goal.contact - *contact;
    let Some(d) = to_goal.try_normalize(1e-6) else {
        return;
    };
    let grasp = PlanarGrasp::new(*contact, angle);
    if !context.segment_admissible(contact, &goal.contact, angle) {
        return;
    }
    if let Some(push) = context.translation_push(&grasp, &d) {
        trace.translations.push(to_goal);
        trace.translation_pushes.push(push);
        trace.rotations.push(0.0);
        trace.rotation_pushes.push(None);
        *contact = goal.contact;
    }
}
