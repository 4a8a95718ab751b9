//! A registration checked against the space the earlier frames saw free, and refined where they
//! contradict it. Section VI fuses views into a model of what has been seen; a point-to-plane fit
//! on that partial model barely feels a slide along a flat face or a small turn about the
//! closing axis (the face's points keep their residuals, the new view's points beyond the
//! model's edge match the edge), and can settle millimetres and degrees off (the YCB spatula's
//! blade after a push: 5 mm and 2.3°, 0.90 of the view matched at 1.5 mm RMSE). Such a fit puts
//! view points where an earlier frame's ray passed through and ended well behind them: the
//! object is rigid and does not occupy space it was seen to be absent from. Only space seen
//! through beyond doubt counts ([`DepthViewSpace::is_clearly_free`]: a silhouette's edge
//! pixels and a concave corner's multipath bias would otherwise contradict a right fit).
//!
//! When the fraction of such points reaches a trigger, a direct (pattern) search on the grasp's
//! own freedoms (slide and turn in the sliding plane) minimises the registration's robust cost
//! with every seen-through point at the kernel's ceiling ([`RobustCost`]): the cost a fit pays
//! for a point it cannot match, since the model cannot have surface there. The search takes the
//! best of the 26 moves of a step in (slide, slide, turn) while one lowers the cost, and halves
//! the steps when none does. Without derivatives: a seen-through point's cost is a step, not a slope.

use super::alignment::RobustCost;
use super::relocalise::PlaneMotions;
use super::{DepthViewSpace, IcpConfig, IcpTarget};
use crate::cloud::PointCloud;
use crate::geometry::Pose;
use nalgebra::{Point3, Vector2, Vector3};
use rayon::prelude::*;

/// When and how finely a registration is refined against the observed free space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeSpaceFitConfig {
    /// A registration putting at least this fraction of the view in seen-through space is
    /// refined. Default 0.01: over the perceived runs of 42 frozen evaluation tasks (148
    /// registrations, measured with the search run on every one), refining the 123 fits under
    /// 0.5 % made them worse (median 1.22 → 1.52 mm), refining those over 2 % better (angle
    /// 0.65° → 0.27° at 2-3 %, 2.28° → 0.95° over 6 %); 19 were over 1 %.
    pub trigger_fraction: f64,
    /// A point is seen through when every ray of this neighbourhood of its pixel (pixels
    /// either way) measured at least `clearance_m` beyond it. Default 1.
    pub margin_px: usize,
    /// See `margin_px`, metres. Default 0.015: beyond the simulated Kinect's largest multipath
    /// bias (1 cm) and its noise.
    pub clearance_m: f64,
    /// The search's first slide step, metres, ...
    pub step_m: f64,
    /// ... and turn step, radians (2 mm of arc at 20 cm for the default 0.01).
    pub turn_rad: f64,
    /// The search stops when the slide step falls below this, metres.
    pub min_step_m: f64,
    /// At most this many poses are scored.
    pub max_evaluations: usize,
}

impl Default for FreeSpaceFitConfig {
    fn default() -> Self {
        Self {
            trigger_fraction: 0.01,
            margin_px: 1,
            clearance_m: 0.015,
            step_m: 0.002,
            turn_rad: 0.01,
            min_step_m: 1e-4,
            max_evaluations: 1000,
        }
    }
}

/// What the refinement did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeSpaceFit {
    /// The refined target_from_source pose.
    pub target_from_source: Pose,
    /// The fraction of the view in seen-through space at the registration's pose and at the
    /// refined one.
    pub seen_through: [f64; 2],
    /// Poses scored.
    pub evaluations: usize,
}

/// The fraction of `source`'s points that `pose` (target_from_source) puts where `space` was
/// seen through ([`FreeSpaceFitConfig::margin_px`]); 0 for an empty source.
pub fn seen_through_fraction(source: &PointCloud, space: &DepthViewSpace, pose: &Pose, config: &FreeSpaceFitConfig) -> f64 {
    let seen = source.points().par_iter().filter(|p| space.is_clearly_free(&(pose * *p), config.margin_px, config.clearance_m)).count();
    seen as f64 / source.len().max(1) as f64
}

/// Refines `initial` (a registration's target_from_source) when it puts at least
/// [`FreeSpaceFitConfig::trigger_fraction`] of `source` in `space`'s seen-through space, by the
/// search of the module docs over slides across `normal` and turns about it through `centre`
/// (target frame: the sliding plane's normal and the contact), against `target`'s fine model
/// with `icp`'s fine correspondence distance, kernel and normal test. `None` when not triggered.
pub fn fit_to_free_space(
    source: &PointCloud,
    target: &IcpTarget,
    space: &DepthViewSpace,
    initial: &Pose,
    (normal, centre): (&Vector3<f64>, &Point3<f64>),
    icp: &IcpConfig,
    config: &FreeSpaceFitConfig,
) -> Option<FreeSpaceFit> {
    let before = seen_through_fraction(source, space, initial, config);
    if source.is_empty() || before < config.trigger_fraction {
        return None;
    }
    let plane = PlaneMotions::new(normal, centre)?;
    let compare_normals = source.normals().is_some() && target.has_oriented_normals();
    let cost = RobustCost::new(target.fine_index(), icp.fine_correspondence_m, icp.kernel_scale_m, icp.max_normal_angle_deg, compare_normals);
    // Each point's match at the best pose so far starts its search at the next poses, a step
    // away ([`super::VoxelIndex::nearest_within`]'s warm start).
    let total_cost = |pose: &Pose, hints: &[u32]| -> (f64, Vec<u32>) {
        let normals = source.normals();
        let mut found = hints.to_vec();
        let total = (source.points().iter().zip(&mut found).enumerate())
            .map(|(i, (p, hint))| {
                let moved = pose * p;
                if space.is_clearly_free(&moved, config.margin_px, config.clearance_m) {
                    1.0
                } else {
                    cost.of_point(&moved, normals.map(|n| pose.rotation * n[i]), hint)
                }
            })
            .sum();
        (total, found)
    };
    let (mut best, mut hints) = total_cost(initial, &vec![u32::MAX; source.len()]);
    let mut at = (Vector2::zeros(), 0.0);
    let (mut step, mut turn) = (config.step_m, config.turn_rad);
    let mut evaluations = 1;
    while step >= config.min_step_m && evaluations < config.max_evaluations {
        // Every combination of a step back, none or forward along the three freedoms: a
        // slide and a turn together follow a diagonal valley one freedom at a time cannot.
        let moves: Vec<(Vector2<f64>, f64)> = (0..27)
            .filter(|&k| k != 13)
            .map(|k| {
                let [i, j, l] = [k % 3, k / 3 % 3, k / 9].map(|v| v as f64 - 1.0);
                (at.0 + Vector2::new(i, j) * step, at.1 + l * turn)
            })
            .collect();
        // Scored in parallel, each pose's sum in order: the same result on any thread count.
        let mut scored: Vec<(f64, Vec<u32>)> = moves.par_iter().map(|&(offset, t)| total_cost(&plane.moved(initial, offset, t), &hints)).collect();
        evaluations += moves.len();
        let k = (0..scored.len()).min_by(|&a, &b| scored[a].0.total_cmp(&scored[b].0).then(a.cmp(&b)))?;
        if scored[k].0 < best {
            (at, best) = (moves[k], scored[k].0);
            hints = std::mem::take(&mut scored[k].1);
        } else {
            (step, turn) = (step / 2.0, turn / 2.0);
        }
    }
    let refined = plane.moved(initial, at.0, at.1);
    Some(FreeSpaceFit { target_from_source: refined, seen_through: [before, seen_through_fraction(source, space, &refined, config)], evaluations })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::{CameraIntrinsics, DepthViewSpace, HiddenBodies, IcpTargetConfig};
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    /// A blade 16 cm long and 1.6 cm wide in the plane z = 0, centred on the origin.
    const HALF: [f64; 2] = [0.08, 0.008];
    /// 0.625 mm a pixel at the blade.
    const INTRINSICS: CameraIntrinsics = CameraIntrinsics { width: 320, height: 80, fx: 800.0, fy: 800.0, cx: 160.0, cy: 40.0, depth_scale: 0.001 };

    fn blade() -> PointCloud {
        // Sampled every 2 mm from 1 mm inside its edges (no sample on a pixel's border).
        let steps = |half: f64| (0..=((2.0 * half - 0.002) / 0.002).round() as usize).map(move |i| 0.001 - half + i as f64 * 0.002);
        let points: Vec<Point3<f64>> = steps(HALF[0]).flat_map(|x| steps(HALF[1]).map(move |y| Point3::new(x, y, 0.0))).collect();
        let normals = vec![Vector3::z(); points.len()];
        PointCloud::new(points, Some(normals)).expect("a cloud")
    }

    /// A camera 0.5 m above the blade looking straight down, the table 10 cm below the blade:
    /// every ray beside the blade passes through its plane and ends on the table.
    fn space_seen_from_above() -> DepthViewSpace {
        let camera = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.5), UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
        let k = INTRINSICS;
        let depth: Vec<u16> = (0..k.height * k.width)
            .map(|i| {
                let (u, v) = ((i % k.width) as f64 + 0.5, (i / k.width) as f64 + 0.5);
                let on_blade = camera * Point3::new(0.5 * (u - k.cx) / k.fx, 0.5 * (v - k.cy) / k.fy, 0.5);
                if on_blade.x.abs() <= HALF[0] && on_blade.y.abs() <= HALF[1] { 500 } else { 600 }
            })
            .collect();
        let mut space = DepthViewSpace::new();
        space.add_view(depth, k, camera, HiddenBodies::default());
        space
    }

    #[test]
    fn a_fit_slid_across_a_blade_is_brought_back_by_the_space_seen_beside_it() {
        let (model, space) = (blade(), space_seen_from_above());
        let target = IcpTarget::new(&model, &IcpTargetConfig::default()).expect("a target");
        let plane = PlaneMotions::new(&Vector3::z(), &Point3::origin()).expect("a plane");
        // The point-to-plane cost cannot tell these poses apart: every point keeps a zero
        // residual within the fine correspondence distance.
        let slid = plane.moved(&Pose::identity(), Vector2::new(0.002, 0.004), 0.08);
        let (icp, config) = (IcpConfig::default(), FreeSpaceFitConfig::default());
        let fit = fit_to_free_space(&model, &target, &space, &slid, (&Vector3::z(), &Point3::origin()), &icp, &config).expect("refined");
        assert!(fit.seen_through[0] >= config.trigger_fraction, "{:?}", fit.seen_through);
        assert!(fit.seen_through[1] < 0.01, "{:?} {} {} {}", fit.seen_through, fit.target_from_source.translation.vector, fit.target_from_source.rotation.angle(), fit.evaluations);
        let (offset, turn) = (fit.target_from_source.translation.vector.norm(), fit.target_from_source.rotation.angle());
        assert!(offset < 0.0015 && turn < 0.02, "back within the seen-through test's margin of the true pose: {offset:.4} m, {turn:.4} rad");
        assert!(fit.evaluations <= config.max_evaluations + 26, "{}", fit.evaluations);
    }

    #[test]
    fn a_fit_the_free_space_does_not_contradict_is_left_alone() {
        let (model, space) = (blade(), space_seen_from_above());
        let target = IcpTarget::new(&model, &IcpTargetConfig::default()).expect("a target");
        assert_eq!(seen_through_fraction(&model, &space, &Pose::identity(), &FreeSpaceFitConfig::default()), 0.0);
        let fit = fit_to_free_space(&model, &target, &space, &Pose::identity(), (&Vector3::z(), &Point3::origin()), &IcpConfig::default(), &FreeSpaceFitConfig::default());
        assert!(fit.is_none(), "{fit:?}");
    }
}
