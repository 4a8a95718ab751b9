//! Global re-localisation in the sliding plane: when no registration from the expected poses is
//! trusted (the object jumped in the hand, further than a local search reaches), a grid of
//! grasps around the expected one (contact offsets within the finger's reach, turns either way)
//! is scored by the registration's own robust cost ([`alignment_costs`]), and the best distinct
//! cells are refined by planar registration. The grasp can only slide and turn in its plane
//! (section III-C), so three freedoms are searched, not six.

use super::{IcpConfig, IcpMotion, IcpResult, IcpTarget, alignment_costs, register};
use crate::Result;
use crate::cloud::{PointCloud, voxel_downsample};
use crate::geometry::Pose;
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector2, Vector3};

/// The grid the search scores (defaults: a 5 cm slide is inside it with a cell to spare).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelocaliseConfig {
    /// Contact offsets from the expected grasp up to this, along each plane axis, metres.
    pub reach_m: f64,
    /// Grid spacing of the offsets, metres.
    pub step_m: f64,
    /// Turns from the expected grasp up to this either way, radians.
    pub turn_rad: f64,
    /// Grid spacing of the turns, radians.
    pub turn_step_rad: f64,
    /// The view is downsampled to this voxel size for scoring, metres.
    pub source_voxel_m: f64,
    /// Distinct best cells refined by registration.
    pub refine: usize,
}

impl Default for RelocaliseConfig {
    fn default() -> Self {
        Self {
            reach_m: 0.075,
            step_m: 0.015,
            turn_rad: 0.6,
            turn_step_rad: 0.15,
            source_voxel_m: 0.015,
            refine: 4,
        }
    }
}

/// The registrations of `source` refined from the best cells of a grid of planar motions of
/// `initial` (a target_from_source pose): turns about `normal` through `centre` and slides
/// across `normal` (target frame: the sliding plane's normal and the contact).
pub fn relocalise(
    source: &PointCloud,
    target: &IcpTarget,
    initial: &Pose,
    (normal, centre): (&Vector3<f64>, &Point3<f64>),
    icp: &IcpConfig,
    config: &RelocaliseConfig,
) -> Result<Vec<IcpResult>> {
    let motion = IcpMotion::Planar { normal: *normal };
    let Some(plane) = PlaneMotions::new(normal, centre) else {
        return Ok(Vec::new());
    };
    let cells = grid(config);
    let candidates: Vec<Pose> = cells.iter().map(|&(offset, turn)| plane.moved(initial, offset, turn)).collect();
    let coarse = voxel_downsample(source, config.source_voxel_m);
    let costs = alignment_costs(&coarse, target, &candidates, config.step_m, 3.0 * icp.kernel_scale_m, icp.max_normal_angle_deg);
    let mut order: Vec<usize> = (0..cells.len()).collect();
    order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
    let mut kept: Vec<usize> = Vec::with_capacity(config.refine);
    for i in order {
        if kept.len() == config.refine {
            break;
        }
        let apart = |j: &usize| {
            let (a, b) = (cells[i], cells[*j]);
            (a.0 - b.0).norm() > 1.5 * config.step_m || (a.1 - b.1).abs() > 1.5 * config.turn_step_rad
        };
        if kept.iter().all(apart) {
            kept.push(i);
        }
    }
    kept.into_iter().map(|i| register(source, target, &candidates[i], motion, icp)).collect()
}

/// The grasp's own motions of a pose (target_from_source): turns about the sliding plane's
/// normal through a centre and slides across it, along the planar registration's axes
/// ([`IcpMotion::Planar`]; target frame).
pub(super) struct PlaneMotions {
    centre: Point3<f64>,
    normal: Vector3<f64>,
    axes: [Vector3<f64>; 2],
}

impl PlaneMotions {
    /// The motions about `centre` in the plane across `normal`; `None` for an unusable normal.
    pub(super) fn new(normal: &Vector3<f64>, centre: &Point3<f64>) -> Option<Self> {
        let basis = IcpMotion::Planar { normal: *normal }.basis();
        let [_, e1, e2] = basis[..] else {
            return None;
        };
        let axes = [e1.fixed_rows::<3>(3).into_owned(), e2.fixed_rows::<3>(3).into_owned()];
        Some(Self { centre: *centre, normal: normal.normalize(), axes })
    }

    /// `pose` moved by the slide `offset` (along the two axes) and the turn `turn` (radians).
    pub(super) fn moved(&self, pose: &Pose, offset: Vector2<f64>, turn: f64) -> Pose {
        let slide = self.axes[0] * offset.x + self.axes[1] * offset.y;
        let planar = Translation3::from(self.centre.coords + slide)
            * UnitQuaternion::from_scaled_axis(self.normal * turn)
            * Translation3::from(-self.centre.coords);
        planar * pose
    }
}

/// The grid's cells: (contact offset in the plane, turn), the expected grasp first.
fn grid(config: &RelocaliseConfig) -> Vec<(Vector2<f64>, f64)> {
    let steps = |range: f64, step: f64| {
        let n = if step > 0.0 { (range / step + 1e-9).floor() as i64 } else { 0 };
        (-n..=n).map(move |i| i as f64 * step)
    };
    let mut cells = Vec::new();
    for turn in steps(config.turn_rad, config.turn_step_rad) {
        for x in steps(config.reach_m, config.step_m) {
            for y in steps(config.reach_m, config.step_m) {
                cells.push((Vector2::new(x, y), turn));
            }
        }
    }
    cells.sort_by(|a, b| (a.0.norm() + a.1.abs()).total_cmp(&(b.0.norm() + b.1.abs())));
    cells
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_covers_its_reach_and_turns_and_starts_at_the_expected_grasp() {
        let config = RelocaliseConfig::default();
        let cells = grid(&config);
        assert_eq!(cells.len(), 11 * 11 * 9);
        assert_eq!(cells[0], (Vector2::zeros(), 0.0));
        assert!(cells.iter().any(|(o, t)| (o.x - 0.045).abs() < 1e-9 && o.y.abs() < 1e-9 && *t == 0.0));
        assert!(cells.iter().all(|(o, t)| o.x.abs() <= 0.075 + 1e-9 && t.abs() <= 0.6 + 1e-9));
    }
}
