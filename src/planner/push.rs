//! Push feasibility and push points (section III-E).
//!
//! A motion direction d of the fingertip is obtained by pushing the object along −d at a border
//! point whose outward normal n satisfies n·d > 0 and |n⊥·d| / (‖n⊥‖‖d‖) ≤ η. The normal comes
//! from the opposite surface when the cloud shows one (points with in-plane normals), otherwise
//! from the visible border of the footprint. Push points near the grasping gripper are invalid.

use super::context::PlanningContext;
use crate::geometry::{cross2, unit_at, PlanarGrasp};
use nalgebra::{Point3, Rotation2, Vector2};
use serde::Serialize;

/// Where and how the pusher touches the object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PushPoint {
    /// The push point on the object's border, sliding-plane frame.
    pub point_plane: Vector2<f64>,
    /// The same point in the object frame (at the height of the surface pushed).
    pub point_object: Point3<f64>,
    /// The pusher's unit motion relative to the grasping gripper, sliding-plane frame (−d for a
    /// translation; the initial direction of the orbit for a rotation).
    pub direction_plane: Vector2<f64>,
    /// The outward normal n of the surface pushed, sliding-plane frame.
    pub normal_plane: Vector2<f64>,
}

/// The largest angle between a candidate direction and the direction to the goal, radians.
const MAX_TURN_FROM_GOAL: f64 = std::f64::consts::FRAC_PI_2 + 1e-9;

/// How far outside the push point the pusher's approach must be free of the object, metres.
const APPROACH_LENGTH: f64 = 0.02;

impl PlanningContext<'_> {
    fn surface_at(&self, at: &Vector2<f64>) -> Option<(Vector2<f64>, f64)> {
        self.map.surface_at(self.cloud, &self.plane, at, self.normal_radius)
    }

    /// |n⊥·d| / (‖n⊥‖‖d‖) for unit n and d: the sine of the angle between them.
    fn misalignment(n: &Vector2<f64>, d: &Vector2<f64>) -> f64 {
        cross2(n, d).abs()
    }

    /// Whether `point` keeps `gripper_clearance` from the grasping gripper at `grasp`: its
    /// finger and body, modelled as a band of the finger's width that starts a quarter width
    /// before the contact (the fingertip's rounded end) and runs along the finger direction.
    pub(super) fn clear_of_gripper(&self, grasp: &PlanarGrasp, point: &Vector2<f64>) -> bool {
        let f = grasp.finger_direction();
        let rel = point - grasp.contact;
        let half_width = self.config.finger_width / 2.0;
        let behind_tip = (-self.config.finger_width / 4.0 - rel.dot(&f)).max(0.0);
        let beside = (cross2(&f, &rel).abs() - half_width).max(0.0);
        behind_tip.hypot(beside) >= self.config.gripper_clearance
    }

    /// Whether the pusher can come to `point` along `motion` without touching the object first.
    fn approach_free(&self, point: &Vector2<f64>, motion: &Vector2<f64>) -> bool {
        let step = self.map.cell_size();
        let steps = (APPROACH_LENGTH / step).ceil() as usize;
        (2..=steps.max(2)).all(|k| !self.map.in_footprint(&(point - motion * (k as f64 * step))))
    }

    /// The translational push point for fingertip direction `d` (unit) at `grasp` (section
    /// III-E-1): where the ray from the contact along d leaves the border, if the normal there
    /// admits d within η, the point is clear of the gripper, and the pusher can get to it.
    pub fn translation_push(&self, grasp: &PlanarGrasp, d: &Vector2<f64>) -> Option<PushPoint> {
        let exit = self.map.footprint_exit(&grasp.contact, d)?;
        let (n, height) = self.surface_at(&exit)?;
        if n.dot(d) <= 0.0 || Self::misalignment(&n, d) > self.config.eta {
            return None;
        }
        if !self.clear_of_gripper(grasp, &exit) || !self.approach_free(&exit, &-d) || !self.allowed(&exit) {
            return None;
        }
        Some(PushPoint {
            point_plane: exit,
            point_object: self.plane.to_object(&exit, height),
            direction_plane: -d,
            normal_plane: n,
        })
    }

    /// The rotational push point for a finger rotation `rotation` at `grasp` (section III-E-2,
    /// Fig. 4). The finger divides the object into a left and a right side; the object must turn
    /// by −rotation, so the push runs along the finger direction on one side and against it on
    /// the other. Candidates start along the finger direction and turn away in steps of r_Δ
    /// while none is valid; among valid ones the side facing the pushing arm is preferred, then
    /// the point furthest from the contact. The normal must admit the push within η_rotation.
    pub fn rotation_push(&self, grasp: &PlanarGrasp, rotation: f64) -> Option<PushPoint> {
        if rotation == 0.0 {
            return None;
        }
        let f = grasp.finger_direction();
        let object_turn = -rotation.signum();
        let pusher = self.pusher_side_plane;
        let max_turns = ((std::f64::consts::FRAC_PI_2 - 1e-3) / self.config.r_delta).floor() as i32;
        for j in 0..=max_turns {
            let mut best: Option<((bool, f64), PushPoint)> = None;
            for side in [1.0, -1.0] {
                let base = f * (rotation.signum() * side);
                let turns: &[i32] = if j == 0 { &[0] } else { &[1, -1] };
                for &turn in turns {
                    let u = Rotation2::new(turn as f64 * j as f64 * self.config.r_delta) * base;
                    for border in &self.border {
                        let (q, n) = (&border.point, &border.normal);
                        let rel = q - grasp.contact;
                        let valid = cross2(&f, &rel) * side > 0.0
                            && cross2(&rel, &u) * object_turn > 0.0
                            && n.dot(&u) < 0.0
                            && Self::misalignment(n, &u) <= self.config.eta_rotation
                            && self.clear_of_gripper(grasp, q)
                            && self.allowed(q)
                            && self.approach_free(q, &u);
                        if !valid {
                            continue;
                        }
                        let faces_pusher = pusher.is_some_and(|p| n.dot(&p) > 0.0);
                        let score = (faces_pusher, rel.norm());
                        if best.as_ref().is_none_or(|(s, _)| score > *s) {
                            let point = PushPoint {
                                point_plane: *q,
                                point_object: self.plane.to_object(q, border.height),
                                direction_plane: u,
                                normal_plane: *n,
                            };
                            best = Some((score, point));
                        }
                    }
                }
            }
            if let Some((_, point)) = best {
                return Some(point);
            }
        }
        None
    }

    /// The feasible translation closest to `towards` (Algorithm 3, line 14): the first candidate
    /// direction with a push point. A candidate turned off `towards` is snapped to the normal of
    /// the face it pushes when that push is feasible too: a push along a face's normal is the one
    /// a pusher executes most reliably, and consecutive steps against one face then share one
    /// direction and merge into one push (section III-G).
    pub fn feasible_direction(&self, grasp: &PlanarGrasp, towards: &Vector2<f64>) -> Option<(Vector2<f64>, PushPoint)> {
        let (d, push) = self
            .candidate_directions(&grasp.contact, towards)
            .into_iter()
            .find_map(|d| self.translation_push(grasp, &d).map(|p| (d, p)))?;
        if crate::geometry::angle_between(&d, towards) < 1e-9 {
            return Some((d, push));
        }
        let normal = push.normal_plane;
        match self.translation_push(grasp, &normal) {
            Some(snapped) if crate::geometry::angle_between(&snapped.normal_plane, &normal) < 1e-3 => {
                Some((normal, snapped))
            }
            _ => Some((d, push)),
        }
    }

    /// Candidate fingertip directions at `contact` for the goal direction `towards` (unit):
    /// `towards` turned in steps of r_Δ, the border normals' directions (so that a push aligned
    /// with a face is not lost to the discretisation), and the directions towards border points
    /// that face the contact, nearest to `towards` first. None turns more than 90° from
    /// `towards`: a step that takes the contact away from the goal is never "as close as
    /// possible" to it (section III-F), and the greedy path would wander off.
    pub fn candidate_directions(&self, contact: &Vector2<f64>, towards: &Vector2<f64>) -> Vec<Vector2<f64>> {
        let steps = (MAX_TURN_FROM_GOAL / self.config.r_delta).floor() as i32;
        let mut candidates: Vec<(f64, Vector2<f64>)> = (-steps..=steps)
            .map(|k| {
                let angle = k as f64 * self.config.r_delta;
                (angle.abs(), Rotation2::new(angle) * towards)
            })
            .collect();
        candidates.extend(
            self.normal_directions
                .iter()
                .map(|&a| {
                    let n = unit_at(a);
                    (crate::geometry::angle_between(&n, towards), n)
                })
                .filter(|(angle, _)| *angle <= MAX_TURN_FROM_GOAL),
        );
        // The directions towards border points whose normal passes (within η) through the
        // contact: on curved borders these are the only feasible pushes, and they are narrow.
        candidates.extend(self.border.iter().filter_map(|b| {
            let d = (b.point - contact).try_normalize(1e-9)?;
            let facing = b.normal.dot(&d) > 0.0 && Self::misalignment(&b.normal, &d) <= self.config.eta;
            let angle = crate::geometry::angle_between(&d, towards);
            (facing && angle <= MAX_TURN_FROM_GOAL).then_some((angle, d))
        }));
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(cross2(&a.1, towards).total_cmp(&cross2(&b.1, towards))));
        candidates.into_iter().map(|(_, d)| d).collect()
    }
}
