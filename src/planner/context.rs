//! Everything Algorithms 1-3 consult while planning one task: the cloud, the plane frame, the
//! planar maps, the finger, and the derived constants, built once per call.

use super::finger::FingerModel;
use super::slice::{MapSettings, SliceMap};
use super::{Coverage, PlannerConfig};
use crate::cloud::PointCloud;
use crate::geometry::{angle_of, PlanarGrasp, SlidingPlane};
use nalgebra::{Vector2, Vector3};
use std::collections::BTreeSet;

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
#[derive(Debug)]
pub struct PlanningContext<'a> {
    pub(super) cloud: &'a PointCloud,
    pub(super) plane: SlidingPlane,
    pub(super) config: &'a PlannerConfig,
    pub(super) map: SliceMap,
    pub(super) finger: FingerModel,
    /// The footprint's border where it has a normal: the surfaces a pusher can push.
    pub(super) border: Vec<BorderPoint>,
    /// Distinct directions of the border normals, radians (translation candidates).
    pub(super) normal_directions: Vec<f64>,
    /// The pushing arm's side projected on the plane, when configured.
    pub(super) pusher_side_plane: Option<Vector2<f64>>,
    /// Radius of the neighbourhood used to estimate a border's normal, metres.
    pub(super) normal_radius: f64,
    /// Push points to stay away from, plane frame.
    pub(super) avoid: Vec<Vector2<f64>>,
}

impl<'a> PlanningContext<'a> {
    /// Builds the maps of `cloud` around `plane`.
    pub fn new(cloud: &'a PointCloud, plane: SlidingPlane, coverage: Coverage, config: &'a PlannerConfig) -> Self {
        Self::with_settings(cloud, plane, MapSettings::for_planner(config, coverage), config)
    }

    /// Builds the maps of `cloud` around `plane` with explicit map settings.
    pub fn with_settings(
        cloud: &'a PointCloud,
        plane: SlidingPlane,
        settings: MapSettings,
        config: &'a PlannerConfig,
    ) -> Self {
        let map = SliceMap::new(cloud, &plane, &settings);
        let normal_radius = (3.0 * map.cell_size()).max(0.006);
        let border: Vec<BorderPoint> = map
            .border_cells()
            .into_iter()
            .filter_map(|point| {
                let (normal, height) = map.surface_at(cloud, &plane, &point, normal_radius)?;
                Some(BorderPoint { point, normal, height })
            })
            .collect();
        // Directions quantised to 0.5° so that a straight face contributes one candidate.
        let quantum = 0.5f64.to_radians();
        let keys: BTreeSet<i64> = border.iter().map(|b| (angle_of(&b.normal) / quantum).round() as i64).collect();
        let normal_directions = keys.into_iter().map(|k| k as f64 * quantum).collect();
        let pusher_side_plane = config
            .pusher_side
            .map(|s| plane.project_direction(&Vector3::from(s)))
            .and_then(|v| v.try_normalize(1e-6));
        let finger = FingerModel { length: config.finger_length, width: config.finger_width };
        Self { cloud, plane, config, map, finger, border, normal_directions, pusher_side_plane, normal_radius, avoid: Vec::new() }
    }

    /// The same context, refusing push points within [`super::AVOID_RADIUS`] of `points` (object
    /// frame).
    pub fn avoiding(mut self, points: &[nalgebra::Point3<f64>]) -> Self {
        self.avoid = points.iter().map(|p| self.plane.project(p)).collect();
        self
    }

    /// Whether a push point is allowed (not near an avoided one).
    pub(super) fn allowed(&self, point: &Vector2<f64>) -> bool {
        self.avoid.iter().all(|a| (a - point).norm() > super::AVOID_RADIUS)
    }

    /// Whether the fingertip can slide from `from` to `to` with the finger at `angle`: every
    /// sample of the segment passes the fingertip test and the body is free at each end
    /// (section III-F, the second and third infeasibility cases).
    pub fn segment_admissible(&self, from: &Vector2<f64>, to: &Vector2<f64>, angle: f64) -> bool {
        self.segment_fingertip_admissible(from, to) && !self.body_collides_along(from, to, angle)
    }

    /// The fingertip test along a segment. Samples within [`START_TOLERANCE`] of the start are
    /// not tested: the fingertip is there already (an estimated contact may sit just past the
    /// sliding area's mapped edge), and a step back onto the area must stay possible.
    pub fn segment_fingertip_admissible(&self, from: &Vector2<f64>, to: &Vector2<f64>) -> bool {
        self.samples(from, to)
            .filter(|p| (p - from).norm() > START_TOLERANCE)
            .all(|p| self.map.fingertip_admissible(&p))
    }

    /// The body test along a segment (every few cells and at the end).
    pub fn body_collides_along(&self, from: &Vector2<f64>, to: &Vector2<f64>, angle: f64) -> bool {
        self.samples(from, to)
            .step_by(4)
            .chain(std::iter::once(*to))
            .any(|p| self.finger.body_collides(&self.map, &PlanarGrasp::new(p, angle)))
    }

    fn samples(&self, from: &Vector2<f64>, to: &Vector2<f64>) -> impl Iterator<Item = Vector2<f64>> {
        let n = ((to - from).norm() / (self.map.cell_size() * 0.5)).ceil().max(1.0) as usize;
        let (from, to) = (*from, *to);
        (1..=n).map(move |k| from + (to - from) * (k as f64 / n as f64))
    }
}
