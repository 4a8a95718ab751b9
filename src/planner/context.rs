//! Everything Algorithms 1-3 and the lattice search consult while planning one task: the slice
//! of the kept index at the contact, the plane frame, the finger, the border's push surfaces,
//! the caller's admissibility predicate, and a tally of the rules that rejected motions.

use super::admissible::PushAdmissibility;
use super::explain::{Rejection, Rule, RuleCounts};
use super::finger::FingerModel;
use super::slice::Slice;
use super::PlannerConfig;
use crate::geometry::{angle_of, PlanarGrasp, SlidingPlane};
use nalgebra::{Vector2, Vector3};
use std::cell::RefCell;
use std::collections::BTreeMap;

/// Radius around the current contact that the fingertip test leaves out, metres.
const START_TOLERANCE: f64 = 0.004;

/// A point of the footprint's border with the surface there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BorderPoint {
    /// Plane frame, metres.
    pub point: Vector2<f64>,
    /// Outward unit normal, plane frame.
    pub normal: Vector2<f64>,
    /// Height z̃ᵀ(p̃ − p̃0) of the surface pushed, metres.
    pub height: f64,
}

/// The planner's view of one task.
pub struct PlanningContext<'a> {
    pub(super) slice: Slice<'a>,
    pub(super) plane: SlidingPlane,
    pub(super) config: &'a PlannerConfig,
    pub(super) finger: FingerModel,
    /// The footprint's border where it has a normal: the surfaces a pusher can push.
    pub(super) border: Vec<BorderPoint>,
    /// Distinct directions of the border normals, radians (translation candidates).
    pub(super) normal_directions: Vec<f64>,
    /// The pushing arm's side projected on the plane, when configured.
    pub(super) pusher_side_plane: Option<Vector2<f64>>,
    /// The caller's say on each push.
    pub(super) admissibility: Option<&'a dyn PushAdmissibility>,
    /// Rejections of every motion evaluated, by rule.
    pub(super) tally: RefCell<RuleCounts>,
}

impl std::fmt::Debug for PlanningContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlanningContext")
            .field("plane", &self.plane)
            .field("border_points", &self.border.len())
            .field("admissibility", &self.admissibility.is_some())
            .finish_non_exhaustive()
    }
}

impl<'a> PlanningContext<'a> {
    /// The context of a plan on `slice` in `plane`.
    pub(super) fn new(
        slice: Slice<'a>,
        plane: SlidingPlane,
        config: &'a PlannerConfig,
        admissibility: Option<&'a dyn PushAdmissibility>,
    ) -> Self {
        let border: Vec<BorderPoint> =
            slice.border().map(|(point, normal, height)| BorderPoint { point, normal, height }).collect();
        // Directions quantised to 0.5°, so that a straight face contributes one candidate; a
        // normal that fewer than three border cells share lies on a curved border, whose pushes
        // the directions towards its facing border points cover.
        let quantum = 0.5f64.to_radians();
        let mut shared: BTreeMap<i64, usize> = BTreeMap::new();
        for b in &border {
            *shared.entry((angle_of(&b.normal) / quantum).round() as i64).or_default() += 1;
        }
        let normal_directions = shared.into_iter().filter(|&(_, n)| n >= 3).map(|(k, _)| k as f64 * quantum).collect();
        let pusher_side_plane = config
            .pusher_side
            .map(|s| plane.project_direction(&Vector3::from(s)))
            .and_then(|v| v.try_normalize(1e-6));
        let finger = FingerModel { length: config.finger_length, width: config.finger_width };
        Self {
            slice,
            plane,
            config,
            finger,
            border,
            normal_directions,
            pusher_side_plane,
            admissibility,
            tally: RefCell::new(RuleCounts::default()),
        }
    }

    /// The slice of the model the plan reads.
    pub fn slice(&self) -> &Slice<'a> {
        &self.slice
    }

    /// The sliding-plane frame.
    pub fn plane(&self) -> &SlidingPlane {
        &self.plane
    }

    /// Counts a rejection and passes it on.
    pub(super) fn rejected<T>(&self, result: Result<T, Rejection>) -> Result<T, Rejection> {
        if let Err(rejection) = &result {
            self.tally.borrow_mut().add(rejection.rule);
        }
        result
    }

    /// Whether the fingertip can slide from `from` to `to` with the finger at `angle`: every
    /// sample of the segment passes the fingertip test and the body is free at each end
    /// (section III-F, the second and third infeasibility cases).
    pub fn segment_admissible(&self, from: &Vector2<f64>, to: &Vector2<f64>, angle: f64) -> Result<(), Rule> {
        if !self.segment_fingertip_admissible(from, to) {
            return Err(Rule::FingertipLeavesSlice);
        }
        if self.body_collides_along(from, to, angle) {
            return Err(Rule::FingerBodyCollides);
        }
        Ok(())
    }

    /// The fingertip test along a segment. Samples within [`START_TOLERANCE`] of the start are
    /// not tested: the fingertip is there already (an estimated contact may sit just past the
    /// sliding area's mapped edge), and a step back onto the area must stay possible.
    pub fn segment_fingertip_admissible(&self, from: &Vector2<f64>, to: &Vector2<f64>) -> bool {
        self.samples(from, to)
            .filter(|p| (p - from).norm() > START_TOLERANCE)
            .all(|p| self.slice.fingertip_admissible(&p))
    }

    /// The body test along a segment (every few cells and at the end).
    pub fn body_collides_along(&self, from: &Vector2<f64>, to: &Vector2<f64>, angle: f64) -> bool {
        self.samples(from, to)
            .step_by(4)
            .chain(std::iter::once(*to))
            .any(|p| self.finger.body_collides(&self.slice, &PlanarGrasp::new(p, angle)))
    }

    fn samples(&self, from: &Vector2<f64>, to: &Vector2<f64>) -> impl Iterator<Item = Vector2<f64>> {
        let n = ((to - from).norm() / (self.slice.cell_size() * 0.5)).ceil().max(1.0) as usize;
        let (from, to) = (*from, *to);
        (1..=n).map(move |k| from + (to - from) * (k as f64 / n as f64))
    }
}
