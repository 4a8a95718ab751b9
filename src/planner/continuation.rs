//! Holding on to a plan: the pushes a closed loop has left of its previous plan, re-anchored on
//! the grasp it estimates after a push, and checked again under every rule of Algorithm 3.
//!
//! The loop re-plans after every push (section VI). A push seldom ends exactly where it was
//! planned to (the object slips in the hand), and a new search from the slipped grasp may pick
//! another route of as many pushes (another face, another detour), so that the loop turns
//! between routes and runs out of pushes. Re-anchoring keeps the route: the remaining rotations
//! are corrected by the angle error (on the first rotation, so the later translations run at the
//! angles planned), the remaining translations by the position error, each along its own
//! direction (the least change that closes the gap, so the directions the η rule admitted stay),
//! or, with one direction only, along it when that ends well within the tolerance and turned
//! towards the goal otherwise. When that fails after a translation that fell short, the rest of
//! that translation comes first. The result is
//! checked push by push as a new plan is: the push points (III-E), the fingertip's path and the
//! finger's body (III-F), the swept sectors, the caller's say.

use super::context::PlanningContext;
use super::explain::{Rejection, Rule};
use super::{Plan, Push, PushMotion, Sequences};
use crate::geometry::{angle_between, wrap_angle, PlanarGrasp, SlidingPlane, Tolerance};
use nalgebra::{Matrix2, Point3, Vector2, Vector3};

/// Closing axes further apart than this (radians) are different grasps: nothing is continued.
const SAME_AXIS_RAD: f64 = 0.1;

/// Directions closer than this (radians) are one: a first motion left along the executed
/// translation's direction finishes it already.
const SAME_DIRECTION_RAD: f64 = 0.1;

/// Translation directions whose 2×2 scatter has a determinant below this are one direction for
/// the correction (an angle under about 13° between two of them).
const DISTINCT_DIRECTIONS: f64 = 0.05;

/// The share of the position tolerance a single translation left may end off the goal and
/// keep its direction (the rest is the push's own slip).
const KEPT_DIRECTION_SHARE: f64 = 0.5;

/// Motions shorter than this (metres, radians) are dropped.
const NEGLIGIBLE: f64 = 1e-6;

/// The pushes left of a plan once the loop has executed (part of) its first push.
#[derive(Debug, Clone, PartialEq)]
pub struct Continuation {
    /// The closing axis of the plan, object frame.
    axis: Vector3<f64>,
    /// The motions left: translations as object-frame vectors, rotations in radians.
    motions: Vec<Motion>,
    /// Where the plan ends: the contact (object frame) and the finger angle.
    end: (Point3<f64>, f64),
    /// When the executed push was a translation: where it was planned to leave the contact
    /// (object frame) and its direction, for finishing a push that fell short.
    resume: Option<(Point3<f64>, Vector3<f64>)>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    Translation(Vector3<f64>),
    Rotation(f64),
}

impl Continuation {
    /// What is left of `plan` after the loop executed `executed` of its first push (the whole
    /// push, or the shorter step a closed loop takes along a long translation); `None` when
    /// nothing is.
    pub fn after_first_push(plan: &Plan, executed: &Push) -> Option<Self> {
        let plane = &plan.plane;
        let (first, rest) = plan.pushes.split_first()?;
        let left_of_first = match (first.motion, executed.motion) {
            (PushMotion::Translation(t), PushMotion::Translation(done)) => Some(PushMotion::Translation(t - done)),
            (PushMotion::Rotation(r), PushMotion::Rotation(done)) => Some(PushMotion::Rotation(r - done)),
            _ => None,
        };
        let motions: Vec<Motion> = left_of_first
            .into_iter()
            .chain(rest.iter().map(|push| push.motion))
            .filter_map(|motion| match motion {
                PushMotion::Translation(t) if t.norm() > NEGLIGIBLE => Some(Motion::Translation(plane.direction_to_object(&t))),
                PushMotion::Rotation(r) if r.abs() > NEGLIGIBLE => Some(Motion::Rotation(r)),
                _ => None,
            })
            .collect();
        let resume = match executed.motion {
            PushMotion::Translation(done) => done
                .try_normalize(NEGLIGIBLE)
                .map(|u| (plane.to_object(&(first.before.contact + done), 0.0), plane.direction_to_object(&u))),
            PushMotion::Rotation(_) => None,
        };
        let end = (plane.to_object(&plan.final_grasp.contact, 0.0), plan.final_grasp.angle);
        (!motions.is_empty()).then(|| Self { axis: plane.normal(), motions, end, resume })
    }

    /// The rest of the executed translation when the grasp at `plane`'s origin stopped short of
    /// where it was planned to leave the contact (the object slipped): a translation along the
    /// same direction up to there. `None` when it did not fall short, or when the first motion
    /// left goes on along that direction anyway.
    fn finishing(&self, plane: &SlidingPlane, motions: &[PushMotion]) -> Option<Vector2<f64>> {
        let (resume_at, direction) = self.resume?;
        let u = plane.project_direction(&direction).try_normalize(NEGLIGIBLE)?;
        if let Some(PushMotion::Translation(t)) = motions.first()
            && angle_between(t, &u) < SAME_DIRECTION_RAD
        {
            return None;
        }
        let short = plane.project(&resume_at).dot(&u);
        (short > NEGLIGIBLE).then(|| u * short)
    }

    /// The motions in `plane`'s frame (translations projected on it), when its closing axis is
    /// the plan's.
    fn motions_in(&self, plane: &SlidingPlane) -> Option<Vec<PushMotion>> {
        if self.axis.angle(&plane.normal()) > SAME_AXIS_RAD {
            return None;
        }
        let mut motions: Vec<PushMotion> = Vec::new();
        for motion in &self.motions {
            let next = match motion {
                Motion::Translation(t) => PushMotion::Translation(plane.project_direction(t)),
                Motion::Rotation(r) => PushMotion::Rotation(*r),
            };
            // Consecutive motions of one kind (and direction) are one push.
            match (motions.last_mut(), next) {
                (Some(PushMotion::Rotation(r)), PushMotion::Rotation(more)) => *r += more,
                (Some(PushMotion::Translation(t)), PushMotion::Translation(more)) if angle_between(t, &more) < 1e-9 => *t += more,
                _ => motions.push(next),
            }
        }
        Some(motions)
    }
}

/// Why a continuation was not taken.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Discontinued {
    /// The grasp's closing axis is not the plan's.
    OtherAxis,
    /// A translation left would have to turn back to close the gap.
    TurnsBack,
    /// A push broke a rule.
    Rejected(Rejection),
    /// The pushes end off the goal's tolerance (a tighter one than the plan's).
    EndsOff,
}

impl std::fmt::Display for Discontinued {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Discontinued::OtherAxis => f.write_str("the closing axis moved"),
            Discontinued::TurnsBack => f.write_str("a translation left would turn back"),
            Discontinued::Rejected(rejection) => write!(f, "a push is rejected by {}", rejection.rule.name()),
            Discontinued::EndsOff => f.write_str("its end is off the goal's tolerance"),
        }
    }
}

impl From<Rejection> for Discontinued {
    fn from(rejection: Rejection) -> Self {
        Discontinued::Rejected(rejection)
    }
}

/// The sequences of `continuation` re-anchored from `initial` to where its plan ends (module
/// docs), when they reach `goal` within `tolerance`, or why not.
pub(super) fn continued(
    context: &PlanningContext<'_>,
    initial: &PlanarGrasp,
    goal: &PlanarGrasp,
    tolerance: &Tolerance,
    continuation: &Continuation,
) -> Result<Sequences, Discontinued> {
    let motions = continuation.motions_in(&context.plane).ok_or(Discontinued::OtherAxis)?;
    let (end_point, end_angle) = continuation.end;
    let target = PlanarGrasp::new(context.plane.project(&end_point), end_angle);
    let anchor = |from: &PlanarGrasp, motions: Vec<PushMotion>| {
        re_anchored(motions, from, &target, goal, tolerance).ok_or(Discontinued::TurnsBack)
    };
    let held = anchor(initial, motions.clone()).and_then(|anchored| checked(context, initial, &anchored));
    let sequences = match held {
        Ok(sequences) => sequences,
        // The first push fell short and what is left does not work from there: finish it first.
        Err(why) => {
            let finish = continuation.finishing(&context.plane, &motions).ok_or(why)?;
            let mut anchored = anchor(&PlanarGrasp::new(initial.contact + finish, initial.angle), motions)?;
            anchored.insert(0, PushMotion::Translation(finish));
            checked(context, initial, &anchored)?
        }
    };
    if !tolerance.reached(&sequences.end(initial), goal) {
        return Err(Discontinued::EndsOff);
    }
    Ok(sequences)
}

/// `motions` corrected so that they end at `target` from `initial`, a rotation or a translation
/// added when none is left and `initial` is off `goal` by more than `tolerance`; `None` when a
/// translation would have to turn back.
fn re_anchored(
    mut motions: Vec<PushMotion>,
    initial: &PlanarGrasp,
    target: &PlanarGrasp,
    goal: &PlanarGrasp,
    tolerance: &Tolerance,
) -> Option<Vec<PushMotion>> {
    let turned: f64 = motions.iter().map(|m| if let PushMotion::Rotation(r) = m { *r } else { 0.0 }).sum();
    let angle_error = wrap_angle(wrap_angle(target.angle - initial.angle) - turned);
    match motions.iter_mut().find_map(|m| if let PushMotion::Rotation(r) = m { Some(r) } else { None }) {
        Some(r) => *r = wrap_angle(*r + angle_error),
        None if !tolerance.angle_reached(initial.angle, goal.angle) => motions.insert(0, PushMotion::Rotation(angle_error)),
        None => {}
    }
    let slid: Vector2<f64> = motions.iter().map(|m| if let PushMotion::Translation(t) = m { *t } else { Vector2::zeros() }).sum();
    let gap = target.contact - initial.contact - slid;
    let directions: Vec<(usize, Vector2<f64>)> = motions
        .iter()
        .enumerate()
        .filter_map(|(i, m)| if let PushMotion::Translation(t) = m { t.try_normalize(NEGLIGIBLE).map(|u| (i, u)) } else { None })
        .collect();
    let scatter: Matrix2<f64> = directions.iter().map(|(_, u)| u * u.transpose()).sum();
    match scatter.try_inverse().filter(|_| scatter.determinant() >= DISTINCT_DIRECTIONS) {
        // The least-norm lengthening s = Uᵀ (U Uᵀ)⁻¹ gap along the translations' own directions.
        Some(inverse) => {
            let along = inverse * gap;
            for (i, u) in &directions {
                let PushMotion::Translation(t) = &mut motions[*i] else { unreachable!("indexed translations") };
                let longer = t.norm() + u.dot(&along);
                if longer <= NEGLIGIBLE {
                    return None;
                }
                *t = u * longer;
            }
        }
        // One direction: along it when that ends well within the tolerance, else turned to the goal.
        None => match directions.last() {
            Some((i, u)) => {
                let PushMotion::Translation(t) = &mut motions[*i] else { unreachable!("indexed translations") };
                let along = u.dot(&gap);
                if (gap - u * along).norm() <= KEPT_DIRECTION_SHARE * tolerance.position {
                    if t.norm() + along <= NEGLIGIBLE {
                        return None;
                    }
                    *t = u * (t.norm() + along);
                } else {
                    *t += gap;
                }
            }
            None if !tolerance.position_reached(initial, goal) => motions.push(PushMotion::Translation(gap)),
            None => {}
        },
    }
    motions.retain(|m| match m {
        PushMotion::Translation(t) => t.norm() > NEGLIGIBLE,
        PushMotion::Rotation(r) => r.abs() > NEGLIGIBLE,
    });
    Some(motions)
}

/// The sequences T, R, P_ct, P_cr of `motions` from `initial`, each push checked as the lattice
/// search checks its edges: a rotation's sector and push point, a translation's push point and
/// segment at every step of t_Δ.
fn checked(context: &PlanningContext<'_>, initial: &PlanarGrasp, motions: &[PushMotion]) -> Result<Sequences, Discontinued> {
    let mut sequences = Sequences::default();
    let mut grasp = *initial;
    let mut rotation: (f64, Option<super::PushPoint>) = (0.0, None);
    for motion in motions {
        match *motion {
            PushMotion::Rotation(r) => {
                if !context.finger.free_rotations(&context.slice, &grasp).allows(r) {
                    return Err(Rejection::from(Rule::SweepCollides).into());
                }
                let point = context.admitted_rotation_push(&grasp, r, &context.rotation_push_points(&grasp, r.signum(), 0))?;
                rotation = (r, Some(point));
                grasp = PlanarGrasp::new(grasp.contact, grasp.angle + r);
            }
            PushMotion::Translation(t) => {
                let direction = t.normalize();
                let steps = (t.norm() / context.config.t_delta).ceil().max(1.0) as usize;
                for _ in 0..steps {
                    let step = t / steps as f64;
                    let point = context.translation_push_point(&grasp, &direction)?;
                    let next = grasp.contact + step;
                    context.segment_admissible(&grasp.contact, &next, grasp.angle).map_err(Rejection::by)?;
                    context.admit_translation(&grasp, &point, &direction)?;
                    sequences.rotations.push(rotation.0);
                    sequences.rotation_pushes.push(rotation.1);
                    rotation = (0.0, None);
                    sequences.translations.push(step);
                    sequences.translation_pushes.push(point);
                    grasp = PlanarGrasp::new(next, grasp.angle);
                }
            }
        }
    }
    sequences.rotations.push(rotation.0);
    sequences.rotation_pushes.push(rotation.1);
    Ok(sequences)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// δ = 10 mm, r_Δ / 2 = 0.085 rad.
    const TOLERANCE: Tolerance = Tolerance { position: 0.01, angle: 0.085 };

    /// `motions` re-anchored from `from` onto `to`, the goal.
    fn anchored(motions: Vec<PushMotion>, from: PlanarGrasp, to: PlanarGrasp) -> Option<Vec<PushMotion>> {
        re_anchored(motions, &from, &to, &to, &TOLERANCE)
    }

    fn grasp(x: f64, y: f64, angle: f64) -> PlanarGrasp {
        PlanarGrasp::new(Vector2::new(x, y), angle)
    }

    fn translations(motions: &[PushMotion]) -> Vec<Vector2<f64>> {
        motions.iter().filter_map(|m| if let PushMotion::Translation(t) = m { Some(*t) } else { None }).collect()
    }

    #[test]
    fn two_directions_absorb_a_slip_along_their_own_directions() {
        // Planned: 40 mm along x, then 30 mm along y; the grasp slipped 5 mm short in x and
        // 2 mm over in y before them.
        let motions = vec![PushMotion::Translation(Vector2::new(0.04, 0.0)), PushMotion::Translation(Vector2::new(0.0, 0.03))];
        let result = anchored(motions, grasp(-0.005, 0.002, 0.3), grasp(0.04, 0.03, 0.3)).expect("re-anchored");
        let t = translations(&result);
        assert_eq!(result.len(), 2, "{result:?}");
        assert!((t[0] - Vector2::new(0.045, 0.0)).norm() < 1e-12, "{t:?}");
        assert!((t[1] - Vector2::new(0.0, 0.028)).norm() < 1e-12, "{t:?}");
    }

    #[test]
    fn the_angle_error_goes_to_the_first_rotation_and_one_direction_turns_to_the_goal_when_far_off() {
        let motions = vec![PushMotion::Translation(Vector2::new(0.02, 0.0)), PushMotion::Rotation(0.5), PushMotion::Rotation(0.1)];
        let result = anchored(motions.clone(), grasp(0.0, 0.0, 0.05), grasp(0.02, 0.008, 0.6)).expect("re-anchored");
        assert_eq!(result[0], PushMotion::Translation(Vector2::new(0.02, 0.008)));
        assert!(matches!(result[1], PushMotion::Rotation(r) if (r - 0.45).abs() < 1e-12), "{result:?}");
        assert!(matches!(result[2], PushMotion::Rotation(r) if (r - 0.1).abs() < 1e-12), "{result:?}");
        // 3 mm aside is within half of δ: the direction stays, the length changes.
        let kept = anchored(motions, grasp(0.0, 0.0, 0.05), grasp(0.025, 0.003, 0.6)).expect("re-anchored");
        assert_eq!(kept[0], PushMotion::Translation(Vector2::new(0.025, 0.0)));
    }

    #[test]
    fn a_translation_that_would_turn_back_is_not_continued() {
        // 10 mm along x left, but the grasp is already 15 mm past the goal in x.
        let motions = vec![PushMotion::Translation(Vector2::new(0.01, 0.0)), PushMotion::Translation(Vector2::new(0.0, 0.02))];
        assert_eq!(anchored(motions, grasp(0.025, 0.0, 0.0), grasp(0.01, 0.02, 0.0)), None);
    }

    #[test]
    fn a_missing_rotation_is_added_first_only_when_the_angle_is_off_its_tolerance() {
        let motions = vec![PushMotion::Translation(Vector2::new(0.02, 0.0))];
        let result = anchored(motions.clone(), grasp(0.0, 0.0, 0.0), grasp(0.02, 0.0, -0.2)).expect("re-anchored");
        assert!(matches!(result[0], PushMotion::Rotation(r) if (r + 0.2).abs() < 1e-12), "{result:?}");
        assert_eq!(result.len(), 2);
        let within = anchored(motions, grasp(0.0, 0.0, 0.0), grasp(0.02, 0.0, -0.05)).expect("re-anchored");
        assert_eq!(within, vec![PushMotion::Translation(Vector2::new(0.02, 0.0))]);
    }
}
