//! Push feasibility and push points (section III-E).
//!
//! A motion direction d of the fingertip is obtained by pushing the object along −d at a border
//! point whose outward normal n satisfies n·d > 0 and |n⊥·d| / (‖n⊥‖‖d‖) ≤ η. The normal comes
//! from the opposite surface when the cloud shows one (points with in-plane normals), otherwise
//! from the visible border of the footprint. Push points near the grasping gripper are invalid,
//! the pusher must be able to come in, and the caller's predicate (the pushing arm's reach) has
//! the last word. Every refusal names its rule ([`Rule`]).

use super::admissible::CandidatePush;
use super::context::PlanningContext;
use super::explain::{Rejection, Rule};
use super::PushMotion;
use crate::geometry::{angle_between, cross2, perp, unit_at, PlanarGrasp};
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

/// The rotational push points at one configuration for one sense of rotation, best first, and
/// the rejection of the candidate that came closest when there are none.
#[derive(Debug, Clone)]
pub(super) struct RotationPushPoints {
    pub points: Vec<PushPoint>,
    pub closest: Rejection,
    /// The turn the search would go on from when none of `points` is admitted.
    pub next_turn: Option<i32>,
}

/// How far outside the push point the pusher's approach must be free of the object, metres.
const APPROACH_LENGTH: f64 = 0.02;

impl PlanningContext<'_> {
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
        let step = self.slice.cell_size();
        let steps = (APPROACH_LENGTH / step).ceil() as usize;
        (2..=steps.max(2)).all(|k| !self.slice.in_footprint(&(point - motion * (k as f64 * step))))
    }

    /// The caller's predicate on a push.
    fn admit(&self, grasp: &PlanarGrasp, point: &PushPoint, motion: PushMotion) -> Result<(), Rejection> {
        let Some(predicate) = self.admissibility else { return Ok(()) };
        let candidate = CandidatePush { plane: &self.plane, before: *grasp, point, motion };
        predicate.check(&candidate).map_err(|why| Rejection { rule: Rule::Unreachable, detail: Some(why) })
    }

    /// The translational push point for fingertip direction `d` (unit) at `grasp` (section
    /// III-E-1): where the ray from the contact along d leaves the border, if the normal there
    /// admits d within η, the point is clear of the gripper, the pusher can get to it, and the
    /// caller admits a push of t_Δ from there.
    pub fn translation_push(&self, grasp: &PlanarGrasp, d: &Vector2<f64>) -> Result<PushPoint, Rejection> {
        let point = self.translation_push_point(grasp, d)?;
        self.admit_translation(grasp, &point, d)?;
        Ok(point)
    }

    /// [`Self::translation_push`] without asking the caller: the object's own rules.
    pub(super) fn translation_push_point(&self, grasp: &PlanarGrasp, d: &Vector2<f64>) -> Result<PushPoint, Rejection> {
        let exit = self.slice.footprint_exit(&grasp.contact, d)?;
        let (n, height) = self.slice.surface_at(&exit).ok_or(Rule::NoBorder)?;
        if n.dot(d) <= 0.0 {
            return Err(Rule::NormalAway.into());
        }
        if Self::misalignment(&n, d) > self.config.eta {
            return Err(Rule::Eta.into());
        }
        if !self.clear_of_gripper(grasp, &exit) {
            return Err(Rule::NearGripper.into());
        }
        if !self.approach_free(&exit, &-d) {
            return Err(Rule::ApproachBlocked.into());
        }
        let point = PushPoint {
            point_plane: exit,
            point_object: self.plane.to_object(&exit, height),
            direction_plane: -d,
            normal_plane: n,
        };
        Ok(point)
    }

    /// The caller's say on a translational push of t_Δ along `d` from `point` at `grasp`.
    pub(super) fn admit_translation(&self, grasp: &PlanarGrasp, point: &PushPoint, d: &Vector2<f64>) -> Result<(), Rejection> {
        self.admit(grasp, point, PushMotion::Translation(d * self.config.t_delta))
    }

    /// The rotational push point for a finger rotation `rotation` at `grasp` (section III-E-2,
    /// Fig. 4): the best of [`PlanningContext::rotation_push_points`] the caller admits.
    pub fn rotation_push(&self, grasp: &PlanarGrasp, rotation: f64) -> Result<PushPoint, Rejection> {
        self.admitted_rotation_push(grasp, rotation, &self.rotation_push_points(grasp, rotation.signum(), 0))
    }

    /// The first of `points` (best first) the caller admits for the rotation.
    pub(super) fn admitted_rotation_push(
        &self,
        grasp: &PlanarGrasp,
        rotation: f64,
        points: &RotationPushPoints,
    ) -> Result<PushPoint, Rejection> {
        if rotation == 0.0 {
            return Err(Rule::NoBorder.into());
        }
        let mut closest = points.closest.clone();
        for point in &points.points {
            match self.admit(grasp, point, PushMotion::Rotation(rotation)) {
                Ok(()) => return Ok(*point),
                Err(rejection) => closest = rejection,
            }
        }
        // None admitted: the candidates turned further.
        match points.next_turn {
            Some(turn) => match self.admitted_rotation_push(grasp, rotation, &self.rotation_push_points(grasp, rotation.signum(), turn)) {
                Ok(point) => Ok(point),
                Err(further) if further.rule.stage() >= closest.rule.stage() => Err(further),
                Err(_) => Err(closest),
            },
            None => Err(closest),
        }
    }

    /// The geometrically valid rotational push points for a rotation of sign `sign` at `grasp`,
    /// best first (section III-E-2, Fig. 4). The finger divides the object into a left and a
    /// right side; the object must turn by −rotation, so the push runs along the finger direction
    /// on one side and against it on the other. Candidates start along the finger direction and
    /// turn away in steps of r_Δ, round the whole circle, while none is valid; among valid ones
    /// the side facing the pushing arm is preferred, then the point furthest from the contact.
    /// The normal must admit within η_rotation both the push and the push point's arc: while the
    /// object turns about the contact the pusher moves the point along its arc (the ECTS
    /// rotation of section IV-B), and a point whose arc runs along the border instead of into it
    /// is one the pusher slides along, turning the object little or not at all once the contact
    /// has friction (`sim/friction.rs`). Beside the finger, as in Fig. 4, the arc runs along the
    /// finger direction and both tests pass; far along the finger (a long tool's tip) the paper's
    /// direction d' is across the arc. The search starts at turn `first_turn` and stops at the
    /// first turn with valid points.
    pub(super) fn rotation_push_points(&self, grasp: &PlanarGrasp, sign: f64, first_turn: i32) -> RotationPushPoints {
        let f = grasp.finger_direction();
        let object_turn = -sign;
        let pusher = self.pusher_side_plane;
        let max_turns = ((std::f64::consts::PI - 1e-3) / self.config.r_delta).floor() as i32;
        let mut closest = Rejection::by(Rule::NoBorder);
        let mut note = |rule: Rule| {
            if rule.stage() >= closest.rule.stage() {
                closest = rule.into();
            }
        };
        for j in first_turn..=max_turns {
            let mut valid: Vec<((bool, f64), PushPoint)> = Vec::new();
            for side in [1.0, -1.0] {
                let base = f * (sign * side);
                let turns: &[i32] = if j == 0 { &[0] } else { &[1, -1] };
                for &turn in turns {
                    let u = Rotation2::new(turn as f64 * j as f64 * self.config.r_delta) * base;
                    for border in &self.border {
                        let (q, n) = (&border.point, &border.normal);
                        let rel = q - grasp.contact;
                        if cross2(&f, &rel) * side <= 0.0 || cross2(&rel, &u) * object_turn <= 0.0 {
                            continue;
                        }
                        let arc = perp(&rel) * object_turn;
                        let rule = if n.dot(&u) >= 0.0 {
                            Some(Rule::NormalAway)
                        } else if Self::misalignment(n, &u) > self.config.eta_rotation
                            || n.dot(&arc) >= 0.0
                            || Self::misalignment(n, &arc.normalize()) > self.config.eta_rotation
                        {
                            Some(Rule::Eta)
                        } else if !self.clear_of_gripper(grasp, q) {
                            Some(Rule::NearGripper)
                        } else {
                            None
                        };
                        if let Some(rule) = rule {
                            note(rule);
                            continue;
                        }
                        let faces_pusher = pusher.is_some_and(|p| n.dot(&p) > 0.0);
                        let point = PushPoint {
                            point_plane: *q,
                            point_object: self.plane.to_object(q, border.height),
                            direction_plane: u,
                            normal_plane: *n,
                        };
                        valid.push(((faces_pusher, rel.norm()), point));
                    }
                }
            }
            // Best first; a stable sort keeps the first of equal scores.
            valid.sort_by(|a, b| b.0.0.cmp(&a.0.0).then(b.0.1.total_cmp(&a.0.1)));
            let points: Vec<PushPoint> = valid
                .into_iter()
                .map(|(_, point)| point)
                .filter(|point| {
                    let free = self.approach_free(&point.point_plane, &point.direction_plane);
                    if !free {
                        note(Rule::ApproachBlocked);
                    }
                    free
                })
                .collect();
            if !points.is_empty() {
                return RotationPushPoints { points, closest, next_turn: (j < max_turns).then_some(j + 1) };
            }
        }
        RotationPushPoints { points: Vec::new(), closest, next_turn: None }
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
            .find_map(|d| self.translation_push(grasp, &d).ok().map(|p| (d, p)))?;
        if angle_between(&d, towards) < 1e-9 {
            return Some((d, push));
        }
        let normal = push.normal_plane;
        match self.translation_push(grasp, &normal) {
            Ok(snapped) if angle_between(&snapped.normal_plane, &normal) < 1e-3 => Some((normal, snapped)),
            _ => Some((d, push)),
        }
    }

    /// Candidate fingertip directions at `contact` for the goal direction `towards` (unit), the
    /// whole circle, nearest to `towards` first (section III-F: "the direction of the translation
    /// is rotated until it becomes a feasible motion"): `towards` turned in steps of r_Δ, the
    /// border normals' directions (so that a push aligned with a face is not lost to the
    /// discretisation), and the directions towards border points whose normal passes (within η)
    /// through the contact (on curved borders these are the only feasible pushes, and they are
    /// narrow), one per heading bin of r_Δ / 2 (the nearest to `towards`): the lattice search
    /// tells headings apart at that resolution, and a curved border otherwise gives one
    /// direction per border cell.
    pub fn candidate_directions(&self, contact: &Vector2<f64>, towards: &Vector2<f64>) -> Vec<Vector2<f64>> {
        let steps = (std::f64::consts::PI / self.config.r_delta).floor() as i32;
        let mut candidates: Vec<(f64, Vector2<f64>)> = (-steps..=steps)
            .map(|k| {
                let angle = k as f64 * self.config.r_delta;
                (angle.abs(), Rotation2::new(angle) * towards)
            })
            .collect();
        candidates.extend(self.normal_directions.iter().map(|&a| {
            let n = unit_at(a);
            (angle_between(&n, towards), n)
        }));
        let mut facing: Vec<(f64, Vector2<f64>)> = self
            .border
            .iter()
            .filter_map(|b| {
                let d = (b.point - contact).try_normalize(1e-9)?;
                let facing = b.normal.dot(&d) > 0.0 && Self::misalignment(&b.normal, &d) <= self.config.eta;
                facing.then(|| (angle_between(&d, towards), d))
            })
            .collect();
        facing.sort_by(|a, b| a.0.total_cmp(&b.0).then(cross2(&a.1, towards).total_cmp(&cross2(&b.1, towards))));
        let bin = 0.5 * self.config.r_delta;
        let mut bins = std::collections::HashSet::new();
        candidates.extend(facing.into_iter().filter(|(_, d)| bins.insert((d.y.atan2(d.x) / bin).round() as i64)));
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(cross2(&a.1, towards).total_cmp(&cross2(&b.1, towards))));
        candidates.dedup_by(|a, b| angle_between(&a.1, &b.1) < 1e-12);
        candidates.into_iter().map(|(_, d)| d).collect()
    }
}
