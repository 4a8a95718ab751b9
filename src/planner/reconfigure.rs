//! Algorithm 1 (rotation_and_contact) and Algorithm 2 (find_admissible_reconfiguration).

use super::context::PlanningContext;
use super::push::PushPoint;
use crate::geometry::{wrap_angle, PlanarGrasp};
use nalgebra::Vector2;

/// A rotation of the finger and the push that produces it (`None` for a zero rotation).
pub(super) type Rotation = (f64, Option<PushPoint>);

/// What Algorithm 2 found when the straight step was inadmissible.
#[derive(Debug, Clone)]
pub(super) struct Reconfiguration {
    /// A new rotation at the current contact that replaces the last one (the body-collision
    /// branch: rotate first so that the translation becomes free).
    pub replaced_rotation: Option<Rotation>,
    /// The translation t and its push point.
    pub translation: Vector2<f64>,
    pub translation_push: PushPoint,
    /// The rotation towards α_d after the translation.
    pub next_rotation: Rotation,
}

impl PlanningContext<'_> {
    /// Algorithm 1 with p1 = Null: the feasible rotation closest to α_d − α_c at `contact`
    /// (resolution r_Δ): the full rotation, shortened by r_Δ until its swept sector is free and a
    /// rotational push point exists; zero when α_c already equals α_d (the reached test).
    pub(super) fn rotation_towards_goal(&self, contact: &Vector2<f64>, angle: f64, goal_angle: f64) -> Rotation {
        let tolerance = self.config.r_delta / 2.0;
        let full = wrap_angle(goal_angle - angle);
        if full.abs() <= tolerance {
            return (0.0, None);
        }
        let start = PlanarGrasp::new(*contact, angle);
        let mut rotation = full;
        while rotation * full.signum() > 1e-12 {
            if !self.finger.sweep_collides(&self.slice, &start, rotation) {
                if let Ok(push) = self.rotation_push(&start, rotation) {
                    return (rotation, Some(push));
                }
            }
            rotation -= self.config.r_delta * full.signum();
        }
        (0.0, None)
    }

    /// Algorithm 1 with p1, p2: a rotation r from α_c, found by turning in steps of r_Δ either
    /// way (nearest α_d first at equal steps), such that the finger is free at <p1, α_c + r> and
    /// <p2, α_c + r> and the sector swept at p1 is free. `None` when there is none.
    pub(super) fn rotation_clearing_collision(
        &self,
        p1: &Vector2<f64>,
        p2: &Vector2<f64>,
        angle: f64,
        goal_angle: f64,
    ) -> Option<Rotation> {
        let steps = (std::f64::consts::PI / self.config.r_delta).ceil() as i32;
        let mut candidates: Vec<(i32, f64, f64)> = (-steps..=steps)
            .map(|k| {
                let r = k as f64 * self.config.r_delta;
                (k.abs(), wrap_angle(angle + r - goal_angle).abs(), r)
            })
            .collect();
        let to_goal = wrap_angle(goal_angle - angle);
        candidates.push(((to_goal / self.config.r_delta).abs().ceil() as i32, 0.0, to_goal));
        candidates.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let start = PlanarGrasp::new(*p1, angle);
        for (_, _, r) in candidates {
            let new_angle = angle + r;
            if self.finger.sweep_collides(&self.slice, &start, r) || self.body_collides_along(p1, p2, new_angle) {
                continue;
            }
            if r == 0.0 {
                return Some((0.0, None));
            }
            if let Ok(push) = self.rotation_push(&start, r) {
                return Some((r, Some(push)));
            }
        }
        None
    }

    /// The first candidate direction (nearest to `towards`) with a feasible translational push
    /// whose step from `contact` is admissible with the finger at `angle`; `remaining` is the
    /// distance to the goal, which shortens a step taken straight towards it.
    pub(super) fn admissible_direction(
        &self,
        contact: &Vector2<f64>,
        angle: f64,
        towards: &Vector2<f64>,
        remaining: f64,
    ) -> Option<(Vector2<f64>, PushPoint)> {
        let grasp = PlanarGrasp::new(*contact, angle);
        self.candidate_directions(contact, towards).into_iter().find_map(|d| {
            let step = self.step_length(&d, towards, remaining);
            let next = contact + d * step;
            self.segment_admissible(contact, &next, angle).ok()?;
            self.translation_push(&grasp, &d).ok().map(|push| (d * step, push))
        })
    }

    /// t_Δ, or the remaining distance when `d` points straight at the goal (so the last step
    /// lands on p_d instead of overshooting it).
    pub(super) fn step_length(&self, d: &Vector2<f64>, towards: &Vector2<f64>, remaining: f64) -> f64 {
        if crate::geometry::angle_between(d, towards) < 1e-9 {
            self.config.t_delta.min(remaining)
        } else {
            self.config.t_delta
        }
    }

    /// Algorithm 2. `angle_before` is α_c (the angle on arrival at `p1`, before the last
    /// rotation), `angle` is α (after it), `p2 = p1 + t_Δ d` the inadmissible next point.
    /// When the fingertip is fine at p2 but the finger body collides there, a different rotation
    /// at p1 is tried first (lines 1-4), with the push re-checked at the new angle (its clearance
    /// from the gripper and the caller's predicate depend on it); otherwise, or when that fails,
    /// another direction whose step is admissible (lines 6-10).
    pub(super) fn find_admissible_reconfiguration(
        &self,
        p1: &Vector2<f64>,
        p2: &Vector2<f64>,
        angle_before: f64,
        angle: f64,
        goal_angle: f64,
        towards: &Vector2<f64>,
        remaining: f64,
    ) -> Option<Reconfiguration> {
        let body_only = self.segment_fingertip_admissible(p1, p2) && self.body_collides_along(p1, p2, angle);
        if body_only {
            if let Some(rotation) = self.rotation_clearing_collision(p1, p2, angle_before, goal_angle) {
                let new_angle = angle_before + rotation.0;
                let grasp = PlanarGrasp::new(*p1, new_angle);
                let direction = (p2 - p1).normalize();
                if let Ok(translation_push) = self.translation_push(&grasp, &direction) {
                    return Some(Reconfiguration {
                        replaced_rotation: Some(rotation),
                        translation: p2 - p1,
                        translation_push,
                        next_rotation: self.rotation_towards_goal(p2, new_angle, goal_angle),
                    });
                }
            }
        }
        let (translation, translation_push) =
            self.admissible_direction(p1, angle, towards, remaining)?;
        let next = p1 + translation;
        Some(Reconfiguration {
            replaced_rotation: None,
            translation,
            translation_push,
            next_rotation: self.rotation_towards_goal(&next, angle, goal_angle),
        })
    }
}
